//! Recording a closed-loop run (spec/06-feedback-and-simulation.md §6.8–§6.12): the loop
//! tells an [`Observer`] what happens — every output row, every integrator step, each
//! touchdown and lift-off, a fall and the end of the walk — in the order it happens, once
//! each; every method does nothing unless implemented (as Rapier's `EventHandler`). The
//! per-step summary is one observer ([`super::summary`]'s recorder), the CSV another, a
//! figure's trace a third.

use super::contact::ContactEvent;
use super::controller::LoopInstant;
use super::events::{Fall, Liftoff, TouchdownRecord};
use crate::model::{Coords, Leg, Reaction, Torques};
use crate::program::PhaseKind;
use crate::scalar::Real;

/// One output row: the plant's state, the torques applied and the feedback signals.
#[derive(Clone, Debug)]
pub struct Row<S: Real> {
    /// Walk time, s.
    pub t: S,
    /// Index of the phase in the timeline.
    pub phase: usize,
    /// The standing leg.
    pub standing: Leg,
    /// y.
    pub y: Coords<S>,
    /// ẏ.
    pub yd: Coords<S>,
    /// ÿ.
    pub ydd: Coords<S>,
    /// τ applied = τ_n + Δτ.
    pub tau: Torques<S>,
    /// Plant reactions λ_R, λ_L (zero on a free foot).
    pub reactions: [Reaction<S>; 2],
    /// max_i |φ*_i| of the true state, m or rad.
    pub phi_star: S,
    /// λ_b − λ_bn of the true plant reaction (zero in SS).
    pub delta_lambda: Reaction<S>,
    /// Δτ of the feedback law, N·m.
    pub delta_tau: Torques<S>,
    /// The nominal y_n at t (for the tracking error).
    pub y_nominal: Coords<S>,
}

/// The closed loop at an integrator step's end (and at each right limit of a switch):
/// what the summary measures.
pub struct StepSample<'a, S: Real> {
    /// Walk time, s.
    pub t: f64,
    /// Index of the phase in the timeline.
    pub phase: usize,
    /// Single or double support.
    pub kind: PhaseKind,
    /// The standing leg.
    pub standing: Leg,
    /// The plant's y.
    pub y: &'a Coords<S>,
    /// The nominal y_n at t.
    pub y_nominal: &'a Coords<S>,
    /// The loop's evaluation there.
    pub(crate) instant: &'a LoopInstant<S>,
}

impl<S: Real> StepSample<'_, S> {
    /// max |φ*| of the true state.
    pub fn phi_star(&self) -> &S {
        &self.instant.phi_star
    }
    /// λ_b − λ_bn (zero in SS).
    pub fn delta_lambda(&self) -> &Reaction<S> {
        &self.instant.delta_lambda
    }
    /// Δτ.
    pub fn delta_tau(&self) -> &Torques<S> {
        &self.instant.delta_tau
    }
    /// The plant's reactions λ_R, λ_L.
    pub fn reactions(&self) -> &[Reaction<S>; 2] {
        &self.instant.reactions
    }
    /// max |φ_i| and max |C_i ẏ| of the material constraints.
    pub fn drift(&self) -> (&S, &S) {
        (&self.instant.drift.0, &self.instant.drift.1)
    }
}

/// The plant and the nominal at the end of the walk (after the final touchdown).
pub struct WalkEnd<'a, S: Real> {
    /// y.
    pub y: &'a Coords<S>,
    /// ẏ.
    pub yd: &'a Coords<S>,
    /// y_n.
    pub y_nominal: &'a Coords<S>,
    /// ẏ_n.
    pub yd_nominal: &'a Coords<S>,
}

/// What a closed-loop run tells whoever records it, event by event, each once and in time
/// order. Every method does nothing by default.
pub trait Observer<S: Real> {
    /// An output row (t = i·dt, and both limits at each phase switch).
    fn row(&mut self, _row: &Row<S>) {}
    /// The loop at the end of an integrator step (and at the right limit of a switch).
    fn step(&mut self, _sample: &StepSample<'_, S>) {}
    /// A foot touched down (placement and plastic impact).
    fn touchdown(&mut self, _touchdown: &TouchdownRecord) {}
    /// A foot lifted off.
    fn liftoff(&mut self, _liftoff: &Liftoff) {}
    /// A standing foot of the unilateral plant changed its contact mode (spec/06 §6.14).
    fn contact(&mut self, _event: &ContactEvent) {}
    /// The biped fell; the run stops here.
    fn fall(&mut self, _fall: &Fall) {}
    /// The walk ended without a fall.
    fn end(&mut self, _end: &WalkEnd<'_, S>) {}
}

/// Every row handed to a closure (`simulate(setup, &mut |row| …)`).
pub struct Rows<'f, S: Real>(pub &'f mut dyn FnMut(&Row<S>));

impl<S: Real> Observer<S> for Rows<'_, S> {
    fn row(&mut self, row: &Row<S>) {
        (self.0)(row)
    }
}

/// Every event told to both observers, `.0` first.
pub struct Both<'a, S: Real>(pub &'a mut dyn Observer<S>, pub &'a mut dyn Observer<S>);

impl<S: Real> Observer<S> for Both<'_, S> {
    fn row(&mut self, row: &Row<S>) {
        self.0.row(row);
        self.1.row(row);
    }
    fn step(&mut self, sample: &StepSample<'_, S>) {
        self.0.step(sample);
        self.1.step(sample);
    }
    fn touchdown(&mut self, touchdown: &TouchdownRecord) {
        self.0.touchdown(touchdown);
        self.1.touchdown(touchdown);
    }
    fn liftoff(&mut self, liftoff: &Liftoff) {
        self.0.liftoff(liftoff);
        self.1.liftoff(liftoff);
    }
    fn contact(&mut self, event: &ContactEvent) {
        self.0.contact(event);
        self.1.contact(event);
    }
    fn fall(&mut self, fall: &Fall) {
        self.0.fall(fall);
        self.1.fall(fall);
    }
    fn end(&mut self, end: &WalkEnd<'_, S>) {
        self.0.end(end);
        self.1.end(end);
    }
}

/// (t, max |φ*|) of every output row, in f64 (the closed-loop figure's trace).
#[derive(Clone, Debug, Default)]
pub struct PhiTrace(pub Vec<(f64, f64)>);

impl<S: Real> Observer<S> for PhiTrace {
    fn row(&mut self, row: &Row<S>) {
        self.0.push((row.t.to_f64(), row.phi_star.to_f64()));
    }
}
