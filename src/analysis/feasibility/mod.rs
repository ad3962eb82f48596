//! Physical feasibility of the walk's demands on the ground, which the paper does not check
//! (`impactless walk --feasibility`, and a section of `--summary`).
//!
//! For every loaded foot — the standing foot, and in double support also the managed
//! (trailing) foot — with its ground reaction λ = [F_x, F_y, M] (force on the foot at the
//! ankle A, moment on the foot counter-clockwise positive, Fig. 3):
//!
//! * **unilateral contact**: the ground can push but not pull, F_y ≥ 0;
//! * **friction ratio** |F_x| / F_y: the Coulomb friction coefficient the contact needs;
//! * **centre of pressure** (CoP): the point P of the sole line through which the resultant
//!   ground force acts. The ankle is at the sole level (y_A = 0, as in the model), so
//!   P = (x_A + d, 0), and the force F at P has the moment (P − A) × F = d F_y − 0·F_x about A;
//!   it equals the wrench (F at A, M) iff d F_y = M:
//!
//!   **d = x_P − x_A = M / F_y** (positive: ahead of the ankle, in the walking direction).
//!
//!   Standing still at t = 0 this puts the CoP under the whole-body centre of mass
//!   (tests/feasibility.rs checks it), which fixes the sign.
//!
//! A foot is *loaded* at an instant when F_y > [`LOAD_FRACTION`] · m g; below that (a foot
//! at the very instant of touchdown, or of lift-off, where F_y is zero up to rounding) the
//! ratios are 0/0 and are not evaluated; such instants are counted as unloaded.
//!
//! **Touchdown.** At the start of each double-support phase the new standing foot takes over
//! continuously from zero load (λ is continuous), but its moment M grows linearly in t* while
//! F_y starts with a small slope, so M/F_y starts metres ahead of the ankle and falls back
//! only over the first tens of milliseconds. [`LandingFoot`] quantifies this with probes at
//! fixed times after touchdown and the time until the CoP comes (and stays) within a given
//! distance of the ankle. With a foot extent (`heel`, `toe`), [`Excursion`]s say where and for
//! how long the CoP leaves the foot.
//!
//! Sampling: the walk's own instants (t = i·dt and both ends of every phase) plus, near both
//! ends of every phase, a fine grid of [`ZOOM_STEP`] over [`ZOOM_WINDOW`] and the probes;
//! excursion boundaries and "within" times are refined by bisection to [`BISECTION_TOL`].
//!
//! The parts, one file each: what is measured (`report.rs`), at which instants
//! (`schedule.rs`), the reaction at one instant and the bisection (`bisect.rs`), the streamed
//! accumulation (`track.rs`) and the Markdown (`render.rs`).

mod bisect;
mod render;
mod report;
mod schedule;
#[cfg(test)]
mod tests;
mod track;

pub use render::{write_report, write_table, write_transfers, write_verdicts};
pub use report::{
    Cause, Excursion, Extreme, FeasibilityReport, FootExtent, FootPhase, LandingFoot, Probe, Role,
    Side,
};
pub use schedule::instant_bound;

use crate::force_program::ManagedProgram;
use crate::scalar::Real;
use crate::walk::{evaluate_one, stream_tagged, Sample, SampleTime, WalkError, WalkPlan};
use rug::Rational;
use schedule::EvaluationInstants;
use track::Accumulator;

/// A foot is loaded when F_y exceeds this fraction of the body weight m g. 1e-9 m g is
/// ~3e-7 N for Table 1: a thousand times the rounding noise of F_y at the instant of
/// touchdown (~1e-12 N), and reached within ~0.1 µs after it.
pub const LOAD_FRACTION: f64 = 1e-9;

/// Width of the finely sampled windows at both ends of every phase, s.
pub const ZOOM_WINDOW: f64 = 0.02;

/// Step of the fine grid in those windows, s (exact 1/10000 s).
pub const ZOOM_STEP: (i64, i64) = (1, 10_000);

/// Times after touchdown at which the new standing foot is probed, s.
pub const TOUCHDOWN_PROBES: [f64; 11] = [
    1e-6, 1e-5, 1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1,
];

/// Distances from the ankle for which the time until the CoP comes within them is reported, m.
pub const WITHIN: [f64; 3] = [1.0, 0.5, 0.25];

/// Resolution of the bisection of boundary times, s.
pub const BISECTION_TOL: f64 = 1e-7;

/// The feasibility report of `plan`, sampled at the walk's instants for `dt` plus the fine
/// windows near every switch (see the module documentation). The instants stream through
/// one phase at a time: memory does not grow with the number of rows.
pub fn feasibility<S: Real>(
    plan: &WalkPlan<S>,
    dt: &Rational,
    foot: FootExtent,
) -> Result<FeasibilityReport, WalkError> {
    feasibility_with_rows(plan, dt, foot, |_, _| Ok(()))
}

/// [`feasibility`], handing each of the walk's own samples (its rows at `dt`, in order) to
/// `row` as it streams by: a caller that needs both the rows and the report (the summary)
/// evaluates every instant once.
pub fn feasibility_with_rows<S, E>(
    plan: &WalkPlan<S>,
    dt: &Rational,
    foot: FootExtent,
    mut row: impl FnMut(&SampleTime, &Sample<S>) -> Result<(), E> + Send,
) -> Result<FeasibilityReport, E>
where
    S: Real,
    E: From<WalkError> + Send,
{
    let mut acc = Accumulator::new(plan, foot);
    stream_tagged(
        plan,
        EvaluationInstants::new(&plan.timeline, dt),
        |_| 0,
        |st, is_row, s| -> Result<(), E> {
            if is_row {
                row(st, s)?;
            }
            Ok(acc.add(st, s)?)
        },
    )?;
    Ok(acc.finish()?)
}

/// [`feasibility_with_rows`] of several walks that differ only in their force programs (the
/// same model, program of motion and timeline: the points of a sweep that vary
/// `gait.force_program` alone, spec/05 §5.3), in one pass over the instants, in the calling
/// thread: at an instant of a phase where no walk manages a leg (single support, where a
/// force program does nothing) the sample is evaluated once and handed to every walk — it
/// is the same sample, to the bit — and elsewhere once per walk.
///
/// Walk k's result, and the rows handed to `row(k, …)`, are those of
/// `feasibility_with_rows(plans[k], dt, foot, …)`: the instants in the same order, the first
/// error of walk k (of its evaluation or of its `row`) ending walk k alone.
pub fn feasibility_of_programs<S, E>(
    plans: &[&WalkPlan<S>],
    dt: &Rational,
    foot: FootExtent,
    mut row: impl FnMut(usize, &SampleTime, &Sample<S>) -> Result<(), E>,
) -> Vec<Result<FeasibilityReport, E>>
where
    S: Real,
    E: From<WalkError>,
{
    let Some(first) = plans.first() else {
        return Vec::new();
    };
    let cancel = crate::progress::current();
    let mut accs: Vec<Result<Accumulator<S>, E>> = plans
        .iter()
        .map(|plan| Ok(Accumulator::new(plan, foot)))
        .collect();
    // The phase of the last instant, and whether its samples are shared.
    let mut phase: Option<(usize, bool)> = None;
    for (st, is_row) in EvaluationInstants::new(&first.timeline, dt) {
        if crate::progress::is_cancelled(&cancel) {
            for acc in accs.iter_mut().filter(|a| a.is_ok()) {
                *acc = Err(E::from(WalkError::interrupted()));
            }
            break;
        }
        let shared = match phase {
            Some((p, shared)) if p == st.phase => shared,
            _ => {
                let shared = plans
                    .iter()
                    .all(|plan| matches!(plan.managed(st.phase), ManagedProgram::None));
                phase = Some((st.phase, shared));
                shared
            }
        };
        let mut sample: Option<Result<Sample<S>, WalkError>> = None;
        for (k, (plan, slot)) in plans.iter().zip(accs.iter_mut()).enumerate() {
            let Ok(acc) = slot else { continue };
            let own;
            let s = if shared {
                sample.get_or_insert_with(|| evaluate_one(first, &st))
            } else {
                own = evaluate_one(plan, &st);
                &own
            };
            let step = match s {
                Ok(s) => (if is_row { row(k, &st, s) } else { Ok(()) })
                    .and_then(|()| Ok(acc.add(&st, s)?)),
                Err(e) => Err(E::from(e.clone())),
            };
            if let Err(e) = step {
                *slot = Err(e);
            }
        }
    }
    accs.into_iter().map(|acc| Ok(acc?.finish()?)).collect()
}
