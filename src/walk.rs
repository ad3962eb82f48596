//! A whole walk: the timeline, each phase's program in the scalar type, the λ_b0 of every
//! double-support phase (Eq. 6 at the end of the preceding SS phase), and the samples
//! (spec/03-inverse-dynamics.md §3.6; samples: spec/02-program-of-motion.md §2.9).

pub use crate::inverse_dynamics::WalkErrorCause;
use crate::inverse_dynamics::{evaluate, InverseDynamics};
use crate::model::{Leg, Model, ModelSpec, Reaction};
use crate::program::{GaitSpec, PhaseKind, PhaseProgram, Timeline};
use crate::scalar::Real;
use rayon::prelude::*;
use rug::{Integer, Rational};
use std::fmt;

/// Why a walk cannot be computed at some instant.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkError {
    /// Phase name (`SS0`, `DS1`, …).
    pub phase: String,
    /// Time into the walk, s.
    pub t: f64,
    pub cause: WalkErrorCause,
}

impl fmt::Display for WalkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at t = {} s: ", self.phase, self.t)?;
        match &self.cause {
            WalkErrorCause::Kinematics(e) => write!(f, "{e}"),
            WalkErrorCause::Singular(what) => write!(f, "{what} is singular"),
        }
    }
}

impl std::error::Error for WalkError {}

/// The walk before sampling: timeline, per-phase programs and force-program amplitudes.
#[derive(Clone, Debug)]
pub struct WalkPlan<S: Real> {
    pub model: Model<S>,
    pub timeline: Timeline,
    pub programs: Vec<PhaseProgram<S>>,
    /// λ_b0 of each phase (Some for double support).
    pub lambda_b0: Vec<Option<Reaction<S>>>,
}

impl<S: Real> WalkPlan<S> {
    /// Lays out the walk and computes every λ_b0 (Eq. 6 at the end of each SS phase that
    /// precedes a DS phase). The gait must be valid (K ≥ 2, v0 > 0).
    pub fn new(spec: &ModelSpec, gait: &GaitSpec) -> Result<Self, WalkError> {
        let model = spec.to_model::<S>();
        let timeline = Timeline::new(gait);
        let programs = timeline.programs::<S>(gait);
        let mut plan = WalkPlan {
            model,
            timeline,
            programs,
            lambda_b0: Vec::new(),
        };
        let mut lambda_b0 = vec![None; plan.programs.len()];
        for (i, phase) in plan.timeline.phases.iter().enumerate() {
            if phase.kind == PhaseKind::Double {
                let prev = &plan.programs[i - 1];
                let end = plan.state(i - 1, &prev.duration)?;
                lambda_b0[i] = Some(end.reactions[prev.standing.index()].clone());
            }
        }
        plan.lambda_b0 = lambda_b0;
        Ok(plan)
    }

    /// The leg under constraints (c) in phase `phase`.
    pub fn standing(&self, phase: usize) -> Leg {
        self.programs[phase].standing
    }

    /// The inverse dynamics at time `t_local` into phase `phase` (an index into the timeline).
    pub fn state(&self, phase: usize, t_local: &S) -> Result<InverseDynamics<S>, WalkError> {
        let prog = &self.programs[phase];
        let err = |cause| WalkError {
            phase: self.timeline.phases[phase].name(),
            t: (S::from_rational(&self.timeline.phases[phase].start) + t_local.clone()).to_f64(),
            cause,
        };
        let lambda_b0 = self.lambda_b0.get(phase).and_then(Option::as_ref);
        evaluate(&self.model, prog, lambda_b0, t_local).map_err(err)
    }
}

/// When a sample is taken: exact time, phase and time into the phase.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleTime {
    /// Index of the phase in the timeline.
    pub phase: usize,
    /// t (exact): i·dt for grid rows, the switch instant for switch rows.
    pub t: Rational,
    /// t* = t − phase start (exact).
    pub local: Rational,
}

/// Rows of the output: t = i·dt up to and including the end of the walk, and at every
/// switch two rows with the same t, the left limit (old phase at its end) first, then the
/// right limit (new phase at t* = 0). A grid time on a switch is not repeated.
pub fn sample_times(timeline: &Timeline, dt: &Rational) -> Vec<SampleTime> {
    let mut rows = Vec::new();
    for_each_sample_time(timeline, dt, |phase, t, local| {
        rows.push(SampleTime {
            phase,
            t: t.clone(),
            local: local.clone(),
        })
    });
    rows
}

/// Calls `f(phase, t, t_local)` for every instant [`sample_times`] produces, in the same
/// order, without holding them all.
pub fn for_each_sample_time(
    timeline: &Timeline,
    dt: &Rational,
    mut f: impl FnMut(usize, &Rational, &Rational),
) {
    for (p, phase) in timeline.phases.iter().enumerate() {
        let end = phase.end();
        f(p, &phase.start, &Rational::new());
        // First grid index strictly after the start.
        let mut i = Integer::from(Rational::from(&phase.start / dt).floor_ref()) + 1u32;
        loop {
            let t = Rational::from(dt * &i);
            if t >= end {
                break;
            }
            let local = Rational::from(&t - &phase.start);
            f(p, &t, &local);
            i += 1u32;
        }
        f(p, &end, &phase.duration);
    }
}

/// A sample: its time and the inverse dynamics there.
#[derive(Clone, Debug)]
pub struct Sample<S: Real> {
    pub phase: usize,
    pub t: S,
    pub t_local: S,
    pub state: InverseDynamics<S>,
}

/// Computes all samples of the walk, in parallel (samples are independent once each
/// phase's λ_b0 is known); the scalar's context (MPFR precision) is carried into each worker.
pub fn evaluate_all<S: Real>(
    plan: &WalkPlan<S>,
    times: &[SampleTime],
) -> Result<Vec<Sample<S>>, WalkError> {
    evaluate_all_with_progress(plan, times, &|| {})
}

/// As [`evaluate_all`], calling `tick` once per finished sample (progress reporting).
pub fn evaluate_all_with_progress<S: Real>(
    plan: &WalkPlan<S>,
    times: &[SampleTime],
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Sample<S>>, WalkError> {
    let ctx = S::context();
    times
        .par_iter()
        .map(|st| {
            S::in_context(ctx, || {
                let t_local = S::from_rational(&st.local);
                let state = plan.state(st.phase, &t_local)?;
                tick();
                Ok(Sample {
                    phase: st.phase,
                    t: S::from_rational(&st.t),
                    t_local,
                    state,
                })
            })
        })
        .collect()
}

/// The nominal walk for `spec`, `gait`, sampled every `dt` (plus switch rows).
pub fn nominal_walk<S: Real>(
    spec: &ModelSpec,
    gait: &GaitSpec,
    dt: &Rational,
) -> Result<(WalkPlan<S>, Vec<Sample<S>>), WalkError> {
    let plan = WalkPlan::<S>::new(spec, gait)?;
    let times = sample_times(&plan.timeline, dt);
    let samples = evaluate_all(&plan, &times)?;
    Ok((plan, samples))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::KinematicsError;

    #[test]
    fn an_unreachable_instant_is_an_error_naming_phase_and_time() {
        let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        // SS1 starts at 0.8 s; 10 s into it the hip (v0 = 0.5 m/s) is ~5 m past the standing R
        // foot, far out of reach (validation never lets a walk get there; `state` still says so).
        let e = plan.state(2, &10.0).unwrap_err();
        assert_eq!(e.phase, "SS1");
        assert!((e.t - 10.8).abs() < 1e-12, "t = {}", e.t);
        assert!(matches!(
            e.cause,
            WalkErrorCause::Kinematics(KinematicsError::OutOfReach { .. })
        ));
        assert!(
            e.to_string()
                .starts_with("SS1 at t = 10.8 s: leg R: hip–ankle distance"),
            "{e}"
        );
    }
}
