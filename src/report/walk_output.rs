//! What `impactless walk` prints (README "impactless walk"): the CSV, the per-phase summary
//! with the validation measurements and the feasibility verdicts, or the feasibility report.

use super::{csv_header, write_summary, CsvBlock, PhaseSummaries, PhaseSummary};
use crate::analysis::feasibility::{
    feasibility_of_programs, feasibility_with_rows, instant_bound, write_report, write_table,
    write_verdicts, FeasibilityReport, FootExtent,
};
use crate::config::{Precision, WalkInput};
use crate::failure::{BadInput, Failure};
use crate::progress::{Progress, Quiet};
use crate::reference::{with_precision, Mp};
use crate::sample::values;
use crate::scalar::Real;
use crate::validation::{Checks, REACH_MARGIN};
use crate::walk::{stream_blocks, stream_rendered, Sample, SampleTimes, WalkPlan, BLOCK};
use std::fmt;
use std::io::Write;

/// The output of `impactless walk`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WalkOutput {
    /// Every sample (README "CSV columns").
    Csv,
    /// Every sample in the exported model's joint coordinates (README "Joint-coordinate CSV").
    JointCsv,
    /// The per-phase table, the validation measurements, the feasibility verdicts.
    Summary,
    /// The ground-feasibility report.
    Feasibility,
}

/// The feasibility diagnostics (the summary and the feasibility report evaluate more
/// instants than the walk's rows) would evaluate more instants than the row limit
/// `max_rows` allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooManyInstants {
    /// About how many instants the diagnostics would evaluate.
    pub instants: u64,
    /// The walk's phases.
    pub phases: u64,
    /// The limit in force.
    pub max_rows: u64,
}

impl TooManyInstants {
    /// The problem, without the remedy (the caller says which flag or key raises the limit).
    pub fn problem(&self) -> String {
        format!(
            "the feasibility diagnostics would evaluate about {} instants ({} phases), \
             over the limit of {}",
            self.instants, self.phases, self.max_rows
        )
    }
}

impl fmt::Display for TooManyInstants {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}; use fewer steps or raise max_rows", self.problem())
    }
}

impl std::error::Error for TooManyInstants {}

/// A validated `impactless walk`: everything that can be refused has been (so the output
/// can be opened), and [`WalkJob::write`] streams the result.
pub struct WalkJob {
    input: WalkInput,
    checks: Checks,
    what: WalkOutput,
    precision: Precision,
}

impl WalkJob {
    /// A walk of the validated `input` (with what its validation measured, `checks`) that
    /// writes `what` in `precision`; refused when the diagnostics `what` needs would evaluate
    /// more instants than `max_rows`.
    pub fn prepare(
        input: WalkInput,
        checks: Checks,
        what: WalkOutput,
        precision: Precision,
        max_rows: u64,
    ) -> Result<WalkJob, TooManyInstants> {
        if !matches!(what, WalkOutput::Csv | WalkOutput::JointCsv) {
            let phases = input.gait.phase_count();
            let instants = instant_bound(checks.rows, phases);
            if instants > max_rows {
                return Err(TooManyInstants {
                    instants,
                    phases,
                    max_rows,
                });
            }
        }
        Ok(WalkJob {
            input,
            checks,
            what,
            precision,
        })
    }

    /// Computes the walk and writes the output to `out` as it goes: the walk is never held
    /// whole (memory does not grow with the number of rows). The rows are counted on
    /// `progress`, one stage ("f64 walk", "256-bit walk").
    pub fn write(
        &self,
        out: &mut (dyn Write + Send),
        progress: &dyn Progress,
    ) -> Result<(), Failure> {
        let (input, checks, what) = (&self.input, &self.checks, self.what);
        progress.stage(&precision_label(self.precision), Some(checks.rows), "rows");
        let result = match self.precision {
            Precision::F64 => render::<f64>(input, checks, what, out, progress),
            Precision::Bits(bits) => {
                with_precision(bits, || render::<Mp>(input, checks, what, out, progress))
            }
        };
        progress.finish();
        result
    }
}

/// The label of a walk's progress stage in `precision`: "f64 walk", "256-bit walk".
pub fn precision_label(precision: Precision) -> String {
    match precision {
        Precision::F64 => "f64 walk".to_string(),
        Precision::Bits(b) => format!("{b}-bit walk"),
    }
}

/// Capacity of a CSV line: an f64 row is about 700 bytes (39 numbers of up to ~20
/// characters); longer MPFR rows grow it once.
const LINE: usize = 1024;

/// Refuses a sample with a value f64 (or the MPFR exponent range) cannot represent: no NaN
/// or infinity ever reaches the output.
pub(super) fn check_finite<S: Real>(plan: &WalkPlan<S>, s: &Sample<S>) -> Result<(), BadInput> {
    // A fold, not `all`: no early exit in the hot loop (the 39 values of every row are
    // finite but the last few rows of a failing walk), so the chained iterators fold as
    // plain loops (`all` went through `Chain::try_fold`: 5 % of a 34 000-row summary).
    if values(&s.state).fold(true, |ok, v| ok & v.to_f64().is_finite()) {
        return Ok(());
    }
    Err(BadInput(format!(
        "the walk reaches a value out of the floating-point range at t = {} s ({}); \
         the parameters are too extreme to compute",
        s.t.to_f64(),
        plan.timeline.phases[s.phase].name()
    )))
}

/// The validation measurements, as a section of the summary.
fn write_checks(out: &mut dyn Write, checks: &Checks) -> std::io::Result<()> {
    let r = &checks.reach;
    writeln!(out, "\n## Validation\n")?;
    writeln!(
        out,
        "- Reach: hip-ankle distance from {:.6} m (leg {}, {}) to {:.6} m (leg {}, {}); \
         at most {:.1} % of l1 + l2 (limit {:.0} %), above |l1 - l2| = {:.6} m; {} instants.",
        r.min,
        r.min_leg.name(),
        r.min_at,
        r.max,
        r.max_leg.name(),
        r.max_at,
        100.0 * r.max / r.full,
        100.0 * (1.0 - REACH_MARGIN),
        r.fold,
        r.instants
    )?;
    for c in &checks.conditioning {
        writeln!(
            out,
            "- Condition number of {} (Eq. {}): at most {:.4e}, at {} ({} instants).",
            c.matrix,
            c.matrix.equation(),
            c.max,
            c.at(),
            checks.conditioning_instants
        )?;
    }
    Ok(())
}

/// Computes the walk of `input` in S and writes `what` to `out`, streaming the samples.
pub fn render_walk<S: Real>(
    input: &WalkInput,
    checks: &Checks,
    what: WalkOutput,
    out: &mut (dyn Write + Send),
) -> Result<(), Failure> {
    render::<S>(input, checks, what, out, &Quiet)
}

/// The per-phase summary and the feasibility report of the walk `plan` of `input` (what
/// `impactless walk --summary` prints, and the sweep's figures of a point): the diagnostics'
/// instants include the walk's rows, so one stream serves both; each row, checked finite,
/// is also handed to `row` in order.
pub fn summarize<S: Real>(
    plan: &WalkPlan<S>,
    input: &WalkInput,
    mut row: impl FnMut(&Sample<S>) + Send,
) -> Result<(Vec<PhaseSummary<S>>, FeasibilityReport), Failure> {
    let mut peaks = PhaseSummaries::new(plan);
    let foot = FootExtent::of(&input.foot);
    let report = feasibility_with_rows(
        plan,
        input.dt.rational(),
        foot,
        |_, s| -> Result<(), Failure> {
            row(s);
            check_finite(plan, s)?;
            peaks.add(s);
            Ok(())
        },
    )?;
    Ok((peaks.finish(), report))
}

/// What [`summarize`] gives a walk: its per-phase summary and its feasibility report.
pub type Summarized<S> = (Vec<PhaseSummary<S>>, FeasibilityReport);

/// [`summarize`] of several walks of one gait under different force programs (inputs that
/// differ from `input` in `gait.force` alone, laid out as `plans`; a sweep varying
/// `gait.force_program`), in one pass in the calling thread ([`feasibility_of_programs`]: a
/// single-support sample is evaluated once for all of them). Walk k's result, and the rows
/// handed to `row(k, …)`, are `summarize(plans[k], …)`'s.
pub fn summarize_programs<S: Real>(
    plans: &[&WalkPlan<S>],
    input: &WalkInput,
    mut row: impl FnMut(usize, &Sample<S>),
) -> Vec<Result<Summarized<S>, Failure>> {
    let mut peaks: Vec<PhaseSummaries<S>> =
        plans.iter().map(|plan| PhaseSummaries::new(plan)).collect();
    let foot = FootExtent::of(&input.foot);
    let reports = feasibility_of_programs(
        plans,
        input.dt.rational(),
        foot,
        |k, _, s| -> Result<(), Failure> {
            row(k, s);
            check_finite(plans[k], s)?;
            peaks[k].add(s);
            Ok(())
        },
    );
    reports
        .into_iter()
        .zip(peaks)
        .map(|(report, peaks)| Ok((peaks.finish(), report?)))
        .collect()
}

fn render<S: Real>(
    input: &WalkInput,
    checks: &Checks,
    what: WalkOutput,
    out: &mut (dyn Write + Send),
    progress: &dyn Progress,
) -> Result<(), Failure> {
    let plan = WalkPlan::<S>::new(&input.model, &input.gait)?;
    let dt = input.dt.rational();
    let times = SampleTimes::new(&plan.timeline, dt);
    let foot = FootExtent::of(&input.foot);
    match what {
        WalkOutput::JointCsv => {
            writeln!(out, "{}", crate::export::joint_csv_header())?;
            // Lines are formatted where their samples are computed (every core).
            let render = |s: &Sample<S>| -> Result<String, Failure> {
                check_finite(&plan, s)?;
                let mut line = String::with_capacity(LINE);
                crate::export::joint_csv_row(&mut line, &plan, s);
                Ok(line)
            };
            stream_rendered(&plan, times, render, |line| -> Result<(), Failure> {
                progress.advance(1);
                Ok(out.write_all(line.as_bytes())?)
            })?;
        }
        WalkOutput::Csv => {
            writeln!(out, "{}", csv_header())?;
            // Blocks of consecutive lines are formatted where their samples are computed
            // (every core), each written at once.
            let block = || CsvBlock::with_capacity(BLOCK, LINE);
            let render = |block: &mut CsvBlock, s: &Sample<S>| -> Result<(), Failure> {
                check_finite(&plan, s)?;
                block.row(&plan, s, &S::push_text_bytes);
                Ok(())
            };
            stream_blocks(&plan, times, block, render, |block, rows| {
                progress.advance(rows as u64);
                Ok::<(), Failure>(out.write_all(block.bytes())?)
            })?;
        }
        WalkOutput::Summary => {
            let (peaks, report) = summarize(&plan, input, |_| progress.advance(1))?;
            write_summary(out, &peaks)?;
            write_checks(out, checks)?;
            writeln!(out, "\n## Feasibility (ground reactions)\n")?;
            write_verdicts(out, &report)?;
            writeln!(out)?;
            write_table(out, &report)?;
        }
        WalkOutput::Feasibility => {
            let report = feasibility_with_rows(&plan, dt, foot, |_, s| -> Result<(), Failure> {
                progress.advance(1);
                Ok(check_finite(&plan, s)?)
            })?;
            write_report(out, &report)?;
        }
    }
    Ok(())
}
