//! What the figures draw, computed: the walk sampled every 1 ms and thinned
//! ([`fine_walk`]), the f64 drift against the MPFR reference at the walk's own sampling
//! ([`drift_points`]), the two runs of the closed-loop figure ([`closed_loop_runs`]); and
//! `impactless plot`'s whole pipeline ([`all_figures`]). Both walks are streamed: the memory
//! does not grow with the walk or with dt.

use super::{
    centre_of_pressure, closed_loop, drift, reactions, swing, torques, walk, DriftPoints, Figure,
    FigureError, LoopTrace, PlotError, Thinning, CLOSED_LOOP_SCENARIO, FIGURE_DT, STICK_EVERY,
};
use crate::analysis::feasibility::FootExtent;
use crate::config::WalkInput;
use crate::feedback::GainSpec;
use crate::model::{GroundSpec, ModelSpec};
use crate::program::GaitSpec;
use crate::simulation::output::{scenario_run, ScenarioRun};
use crate::simulation::{PhiTrace, Setup, SimError};
use crate::walk::{stream_samples, Sample, SampleTimes, WalkError, WalkPlan};

/// Largest number of samples of the figures' 1 ms walk (a resource limit: every figure holds
/// its walk's samples; 200 000 is a walk of 200 s, 100 steps, and figures far wider than a
/// screen).
pub const MAX_FIGURE_SAMPLES: u64 = 200_000;

/// Refuses a walk too long to draw: its 1 ms sampling must stay within [`MAX_FIGURE_SAMPLES`].
pub fn check_size(input: &WalkInput) -> Result<(), crate::failure::BadInput> {
    let rows = crate::validation::row_count(&input.gait, &rug::Rational::from(FIGURE_DT));
    if rows > MAX_FIGURE_SAMPLES {
        return Err(crate::failure::BadInput(format!(
            "the figures sample the walk every 1 ms: {rows} samples ({} steps), over the limit of \
             {MAX_FIGURE_SAMPLES}; draw a walk of fewer steps",
            input.gait.steps
        )));
    }
    Ok(())
}

/// The most rows `gait` has at the sampling interval `dt` (the thinning's bound).
fn row_bound(gait: &GaitSpec, dt: &rug::Rational) -> u64 {
    crate::validation::row_count(gait, dt)
        .to_u64()
        .unwrap_or(u64::MAX)
}

/// The samples of `plan`'s walk every [`FIGURE_DT`] that the figures draw ([`Thinning`]).
pub fn fine_walk(plan: &WalkPlan<f64>, gait: &GaitSpec) -> Result<Vec<Sample<f64>>, WalkError> {
    let fine = rug::Rational::from(FIGURE_DT);
    let mut thinning = Thinning::new(plan, row_bound(gait, &fine));
    stream_samples(plan, SampleTimes::new(&plan.timeline, &fine), |_, s| {
        thinning.add(s);
        Ok::<(), WalkError>(())
    })?;
    Ok(thinning.finish())
}

/// The five figures of the walk itself, drawn from its 1 ms samples ([`fine_walk`]): Fig. 4,
/// Fig. 5, Fig. 2, the swing ankle and the centre of pressure (with the foot `foot`).
pub fn walk_figures(
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    foot: FootExtent,
) -> Result<Vec<Figure>, FigureError> {
    Ok(vec![
        torques(plan, samples)?,
        reactions(plan, samples)?,
        walk(plan, samples, STICK_EVERY)?,
        swing(plan, samples)?,
        centre_of_pressure(plan, samples, foot)?,
    ])
}

/// The drift figure's points of the walk `input` (the f64 `plan`) at its sampling dt
/// against the MPFR reference at `reference_bits`, both walks streamed side by side.
pub fn drift_points(
    input: &WalkInput,
    plan: &WalkPlan<f64>,
    reference_bits: u32,
) -> Result<DriftPoints, WalkError> {
    use crate::reference::{with_precision, Mp};
    use crate::scalar::Real;
    let (model, gait, dt) = (&input.model, &input.gait, input.dt.rational());
    let mut points = DriftPoints::new(row_bound(gait, dt), end_of(plan));
    with_precision(reference_bits, || {
        let reference = WalkPlan::<Mp>::new(model, gait)?;
        stream_samples(&reference, SampleTimes::new(&plan.timeline, dt), |st, r| {
            let s = plan.state(st.phase, &f64::from_rational(&st.local))?;
            points.add_values(
                r.t.to_f64(),
                crate::sample::values(&s).copied(),
                crate::sample::values(&r.state).map(|v| &v.0),
                reference_bits,
            );
            Ok::<(), WalkError>(())
        })
    })?;
    Ok(points)
}

/// The end of `plan`'s walk, s.
pub fn end_of(plan: &WalkPlan<f64>) -> f64 {
    plan.timeline.phases.last().map_or(0.0, |p| {
        <f64 as crate::scalar::Real>::from_rational(&p.end())
    })
}

/// The two runs of the closed-loop figure: [`CLOSED_LOOP_SCENARIO`] on `model`, `gait` with
/// `gains`, with and without the feedback.
pub struct ClosedLoopRuns {
    /// The run with the feedback of Eq. (11).
    pub with: LoopTrace,
    /// The same run without it.
    pub without: LoopTrace,
}

impl ClosedLoopRuns {
    /// The figure's two runs out of runs already made: the rows of [`CLOSED_LOOP_SCENARIO`]
    /// with and without feedback (the certificate's table holds them), `None` if one is
    /// missing.
    pub fn of(runs: &[ScenarioRun]) -> Option<ClosedLoopRuns> {
        let find = |feedback: bool| {
            runs.iter()
                .find(|r| r.scenario == CLOSED_LOOP_SCENARIO && r.feedback == feedback)
                .map(|r| LoopTrace {
                    phi: r.phi_trace.clone(),
                    outcome: r.outcome.clone(),
                })
        };
        Some(ClosedLoopRuns {
            with: find(true)?,
            without: find(false)?,
        })
    }
}

/// Runs `setup` in f64 and keeps what the closed-loop figure shows.
pub fn loop_trace(setup: &Setup) -> Result<LoopTrace, SimError> {
    let mut trace = PhiTrace::default();
    let outcome = crate::simulation::observe::<f64>(setup, &mut trace)?;
    Ok(LoopTrace {
        phi: trace.0,
        outcome,
    })
}

/// The figure's two runs ([`ClosedLoopRuns`]): the runs of [`scenario_run`], with the
/// default step, output interval and seed of [`Setup::default`].
pub fn closed_loop_runs(
    model: &ModelSpec,
    gait: &GaitSpec,
    gains: &GainSpec,
) -> Result<ClosedLoopRuns, SimError> {
    let runs = [true, false].map(|feedback| {
        // The figure draws φ* and the reactions, which μ does not change: the default ground.
        scenario_run(
            model,
            gait,
            gains,
            &GroundSpec::default(),
            CLOSED_LOOP_SCENARIO,
            feedback,
        )
    });
    let [with, without] = runs;
    Ok(ClosedLoopRuns::of(&[with?, without?]).expect("both runs of the figure's scenario"))
}

/// The closed-loop figure of `runs` on `plan`'s time axis.
pub fn closed_loop_figure(
    plan: &WalkPlan<f64>,
    runs: &ClosedLoopRuns,
) -> Result<Figure, FigureError> {
    closed_loop(plan, CLOSED_LOOP_SCENARIO.name(), &runs.with, &runs.without)
}

/// Every figure of `impactless plot` ([`super::FILES`]) of the walk `input` (which must have
/// passed validation), the closed loop with `gains`; the drift figure at the input's
/// sampling against the MPFR reference at `reference_bits`. Each walk is computed once and
/// dropped when its figures are drawn.
pub fn all_figures(
    input: &WalkInput,
    gains: &GainSpec,
    reference_bits: u32,
) -> Result<Vec<Figure>, PlotError> {
    let plan = WalkPlan::<f64>::new(&input.model, &input.gait)?;
    let samples = fine_walk(&plan, &input.gait)?;
    let mut figures = walk_figures(&plan, &samples, FootExtent::of(&input.foot))?;
    drop(samples);
    let points = drift_points(input, &plan, reference_bits)?;
    figures.push(drift(&plan, &points.rows, &points.peaks, reference_bits)?);
    let runs = closed_loop_runs(&input.model, &input.gait, gains)?;
    figures.push(closed_loop_figure(&plan, &runs)?);
    Ok(figures)
}

/// The drift figure's points of rows already computed (the certificate's): `samples`, the f64
/// rows of `plan` at the input's dt, against `reference`, the same rows of the MPFR walk at
/// `reference_bits` (lifted exactly, [`crate::analysis::drift::drift_of_walk`]).
pub fn drift_points_of(
    input: &WalkInput,
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    reference: &crate::analysis::table::Table,
    reference_bits: u32,
) -> DriftPoints {
    let rows = row_bound(&input.gait, input.dt.rational());
    let mut points = DriftPoints::new(rows, end_of(plan));
    for ((s, exact), t) in samples.iter().zip(&reference.rows).zip(&reference.t) {
        points.add_values(
            *t,
            crate::sample::values(&s.state).copied(),
            exact.iter(),
            reference_bits,
        );
    }
    points
}
