//! The precision-drift report (`impactless drift`; spec/04-numerics.md §4.4): f64 against the
//! MPFR reference column by column, the reference against itself at successive precisions
//! (the ladder), the conditioning along the walk, and the growth from the first to the last
//! step.

use super::table::{
    column_drift, drift_markdown, group_worst, sci3, worst, ColumnDrift, Lift, Table,
};
use crate::analysis::conditioning::{walk_conditioning, WalkConditioning};
use crate::config::WalkInput;
use crate::markdown;
use crate::progress::Progress;
use crate::reference::{with_precision, Mp, MAX_PRECISION};
use crate::sample::Group;
use crate::scalar::Real;
use crate::walk::{
    evaluate_all_with_progress, sample_times, Sample, SampleTime, WalkError, WalkPlan,
};
use serde::Serialize;

/// The report (JSON keys are part of the interface: README "drift JSON").
#[derive(Serialize)]
pub struct DriftReport {
    /// Steps K of the walk.
    pub steps: u32,
    /// Sampling interval dt, s (exact decimal text).
    pub dt: String,
    /// Rows compared.
    pub rows: usize,
    /// Precision of the reference, bits.
    pub reference_bits: u32,
    /// f64 against the reference, per column.
    pub columns: Vec<ColumnDrift>,
    /// The worst column of each group (y, yd, ydd, tau, lambda).
    pub groups: Vec<ColumnDrift>,
    /// The column that drifts most.
    pub worst: Option<ColumnDrift>,
    /// The reference against itself at successive precisions.
    pub ladder: Vec<Rung>,
    /// κ₁ of the solved matrices along the walk.
    pub conditioning: WalkConditioning,
    /// f64 error in the first and the last step.
    pub growth: Vec<StepDrift>,
}

/// Two successive precisions of the reference.
#[derive(Serialize)]
pub struct Rung {
    /// The lower precision of the rung, bits.
    pub bits_low: u32,
    /// The higher precision it is compared with, bits.
    pub bits_high: u32,
    /// The column that differs most between them.
    pub worst: Option<ColumnDrift>,
}

/// f64 drift over the rows of one step, relative to the peaks over those rows.
#[derive(Serialize)]
pub struct StepDrift {
    /// Phase name.
    pub phase: String,
    /// Phase start, s.
    pub start: f64,
    /// The column that drifts most in this step.
    pub worst: Option<ColumnDrift>,
    /// |x_H(f64) − x_H(ref)| at the step's end, m.
    pub hip_x_abs_error_at_end: f64,
    /// |t(f64) − t(exact)| at the step's end, s (the time base is exact rationals, so this is
    /// one rounding, not an accumulation).
    pub time_abs_error_at_end: f64,
}

/// The walk computed in one arithmetic: its plan, its samples, and their values lifted to
/// the top precision.
struct PrecisionRun<S: Real> {
    plan: WalkPlan<S>,
    samples: Vec<Sample<S>>,
    table: Table,
}

/// The walk in `S` at `times`, its values lifted to `bits`; its progress is one stage,
/// `label`, counting samples.
fn run_at<S: Real + Lift>(
    input: &WalkInput,
    times: &[SampleTime],
    bits: u32,
    label: &str,
    progress: &dyn Progress,
) -> Result<PrecisionRun<S>, WalkError> {
    let plan = WalkPlan::<S>::new(&input.model, &input.gait)?;
    progress.stage(label, Some(times.len() as u64), "samples");
    let samples = evaluate_all_with_progress(&plan, times, &|| progress.advance(1));
    progress.finish();
    let samples = samples?;
    let names: Vec<String> = plan.timeline.phases.iter().map(|p| p.name()).collect();
    let table = Table::from_samples(&samples, &names, bits);
    Ok(PrecisionRun {
        plan,
        samples,
        table,
    })
}

/// What the reference's precision must be: the one text of the command line (`drift
/// --precision`) and of the Python package (`drift(precision=…)`), each after its argument's
/// name.
pub fn reference_bits_rule() -> String {
    use crate::reference::MIN_PRECISION;
    format!(
        "the reference's precision is a number of bits from {MIN_PRECISION} to {MAX_PRECISION} \
         (drift measures f64 against it)"
    )
}

/// The precisions the reference is run at: 64, 113, `bits` and twice `bits`, the last
/// limited to [`MAX_PRECISION`] (the precision every run is clamped to, so the labels say
/// what was computed), increasing, without repeats.
pub fn ladder(bits: u32) -> Vec<u32> {
    let top = bits.saturating_mul(2).min(MAX_PRECISION).max(bits);
    let mut v = vec![64, 113, bits, top];
    v.retain(|b| *b <= top);
    v.sort_unstable();
    v.dedup();
    v
}

/// Computes the report of `input` against the reference at `bits`, telling `progress` of
/// each run (one stage per precision, counting samples).
pub fn drift_report(
    input: &WalkInput,
    bits: u32,
    progress: &dyn Progress,
) -> Result<DriftReport, WalkError> {
    let timeline = crate::program::Timeline::new(&input.gait);
    let times = sample_times(&timeline, input.dt.rational());
    let top = *ladder(bits).last().expect("non-empty ladder");
    let run = run_at::<f64>(input, &times, top, &bar_label(top), progress)?;
    let (report, _) = drift_against(
        input,
        &times,
        (&run.plan, &run.samples, &run.table),
        bits,
        progress,
    )?;
    Ok(report)
}

/// [`drift_report`] of an f64 walk already computed (the certificate's: `samples` are the
/// rows of `plan` at the input's dt, in the order of [`sample_times`]), also returning the
/// `bits` reference's rows (lifted exactly to the ladder's top precision), so that the caller
/// draws the drift figure from the very runs the report compares.
pub fn drift_of_walk(
    input: &WalkInput,
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    bits: u32,
    progress: &dyn Progress,
) -> Result<(DriftReport, Table), WalkError> {
    let times = sample_times(&plan.timeline, input.dt.rational());
    let top = *ladder(bits).last().expect("non-empty ladder");
    let names: Vec<String> = plan.timeline.phases.iter().map(|p| p.name()).collect();
    let table = Table::from_samples(samples, &names, top);
    drift_against(input, &times, (plan, samples, &table), bits, progress)
}

/// Every bar is labelled with the top precision, as the command always drew them.
fn bar_label(top: u32) -> String {
    format!("{top}-bit walk")
}

/// The report of the f64 walk (plan, samples at `times`, their table) against the ladder of
/// [`ladder`]`(bits)`, and the `bits` reference's table.
fn drift_against(
    input: &WalkInput,
    times: &[SampleTime],
    (plan64, samples64, f64_table): (&WalkPlan<f64>, &[Sample<f64>], &Table),
    bits: u32,
    progress: &dyn Progress,
) -> Result<(DriftReport, Table), WalkError> {
    let ladder_bits = ladder(bits);
    let top = *ladder_bits.last().expect("non-empty ladder");
    let label = bar_label(top);
    let mut tables = Vec::new();
    for b in &ladder_bits {
        let run = with_precision(*b, || run_at::<Mp>(input, times, top, &label, progress))?;
        tables.push((*b, run.table));
    }
    let at = tables
        .iter()
        .position(|(b, _)| *b == bits)
        .expect("bits in ladder");
    let reference = &tables[at].1;
    let columns = column_drift(f64_table, reference, None);
    let ladder = tables
        .windows(2)
        .map(|w| Rung {
            bits_low: w[0].0,
            bits_high: w[1].0,
            worst: worst(&column_drift(&w[0].1, &w[1].1, None)).cloned(),
        })
        .collect();
    let conditioning = walk_conditioning(plan64, samples64);
    let last_ss = plan64.timeline.phases.len() - 1;
    let growth = [0, last_ss]
        .iter()
        .map(|&p| {
            let rows: Vec<usize> = times
                .iter()
                .enumerate()
                .filter(|(_, st)| st.phase == p)
                .map(|(i, _)| i)
                .collect();
            let end = *rows.last().expect("every phase has rows");
            // x_H, the first column of y.
            let x_h = Group::Y.columns().start;
            let x_err = (f64_table.rows[end][x_h].clone() - &reference.rows[end][x_h])
                .abs()
                .to_f64();
            let t_exact = rug::Float::with_val(top, &times[end].t);
            let t_err = (rug::Float::with_val(top, f64::from_rational(&times[end].t)) - t_exact)
                .abs()
                .to_f64();
            StepDrift {
                phase: plan64.timeline.phases[p].name(),
                start: f64::from_rational(&plan64.timeline.phases[p].start),
                worst: worst(&column_drift(f64_table, reference, Some(&rows))).cloned(),
                hip_x_abs_error_at_end: x_err,
                time_abs_error_at_end: t_err,
            }
        })
        .collect();
    let report = DriftReport {
        steps: input.gait.steps,
        dt: input.dt.to_string(),
        rows: times.len(),
        reference_bits: bits,
        groups: group_worst(&columns),
        worst: worst(&columns).cloned(),
        columns,
        ladder,
        conditioning,
        growth,
    };
    Ok((report, tables.swap_remove(at).1))
}

fn fmt_worst(w: &Option<ColumnDrift>) -> String {
    match w {
        Some(c) => format!(
            "{} ({:.1} digits) in {} at t = {} s ({})",
            sci3(c.max_rel, &c.exact_rel),
            c.digits,
            c.column,
            c.t,
            c.phase
        ),
        None => "—".into(),
    }
}

impl DriftReport {
    /// The JSON form of the report (README "drift JSON").
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serializable") + "\n"
    }

    /// The Markdown form of the report.
    pub fn markdown(&self) -> String {
        let r = self;
        let mut s = format!(
            "# Precision drift: f64 against the {}-bit MPFR reference\n\nWalk: {} steps, dt = {} s, {} rows.\n\n",
            r.reference_bits, r.steps, r.dt, r.rows
        );
        s.push_str("## f64 against the reference, per column\n\nRelative differences are relative to the column's peak magnitude.\n\n");
        s.push_str(&drift_markdown(&r.columns));
        s.push_str("\n## Worst column per group\n\n");
        let mut groups = markdown::Table::new(["group", "worst"]);
        for g in &r.groups {
            groups.row([g.group.to_string(), fmt_worst(&Some(g.clone()))]);
        }
        s.push_str(&groups.finish());
        s.push_str("\n## The reference's own convergence\n\n");
        let mut ladder = markdown::Table::new(["bits", "against", "worst relative difference"]);
        for rung in &r.ladder {
            ladder.row([
                rung.bits_low.to_string(),
                rung.bits_high.to_string(),
                fmt_worst(&rung.worst),
            ]);
        }
        s.push_str(&ladder.finish());
        s.push_str("\n## Conditioning along the walk (κ₁)\n\n");
        let mut conditioning = markdown::Table::new([
            "matrix",
            "min κ₁",
            "max κ₁",
            "at t s",
            "phase",
            "f64 digits at risk",
        ]);
        for c in &r.conditioning {
            conditioning.row([
                c.matrix.to_string(),
                format!("{:.3e}", c.min),
                format!("{:.3e}", c.max),
                c.t.to_string(),
                c.phase.clone(),
                format!("{:.1}", c.max.log10()),
            ]);
        }
        s.push_str(&conditioning.finish());
        s.push_str("\n## Growth over the walk: first and last step\n\n");
        let mut growth = markdown::Table::new([
            "step",
            "starts s",
            "worst f64 relative difference",
            "\\|x_H error\\| at end m",
            "\\|t error\\| at end s",
        ]);
        for g in &r.growth {
            growth.row([
                g.phase.clone(),
                g.start.to_string(),
                fmt_worst(&g.worst),
                format!("{:.3e}", g.hip_x_abs_error_at_end),
                format!("{:.3e}", g.time_abs_error_at_end),
            ]);
        }
        s.push_str(&growth.finish());
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ladder_names_the_precisions_it_computes() {
        assert_eq!(ladder(256), [64, 113, 256, 512]);
        assert_eq!(ladder(53), [53, 64, 106]);
        assert_eq!(ladder(100), [64, 100, 113, 200]);
        // Twice 40000 bits is beyond the largest precision: the top rung is 65536.
        assert_eq!(ladder(40_000), [64, 113, 40_000, MAX_PRECISION]);
        assert_eq!(ladder(MAX_PRECISION), [64, 113, MAX_PRECISION]);
    }
}
