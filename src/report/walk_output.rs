//! What `impactless walk` prints (README "impactless walk"): the CSV, the per-phase summary
//! with the validation measurements and the feasibility verdicts, or the feasibility report.

use super::{csv_header, csv_row, write_summary, PhaseSummaries};
use crate::analysis::feasibility::{
    feasibility_with_rows, instant_bound, write_report, write_table, write_verdicts, FootExtent,
};
use crate::app::input::{walk_input_checked, InputOptions};
use crate::config::{Precision, WalkInput};
use crate::failure::{BadInput, Failure};
use crate::reference::{with_precision, Mp};
use crate::sample::values;
use crate::scalar::Real;
use crate::validation::{Checks, REACH_MARGIN};
use crate::walk::{stream_rendered, Sample, SampleTimes, WalkPlan};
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

/// `impactless walk`: resolves and validates the input, computes the walk in `precision`
/// and renders `what` into memory (see [`WalkJob`] for the streamed form).
pub fn walk_output(
    opts: &InputOptions,
    what: WalkOutput,
    precision: Precision,
) -> Result<Vec<u8>, Failure> {
    let job = WalkJob::prepare(opts, what, precision)?;
    let mut buf = Vec::new();
    job.write(&mut buf)?;
    Ok(buf)
}

/// A validated `impactless walk`: everything that can be refused has been (so the output
/// can be opened), and [`WalkJob::write`] streams the result.
pub struct WalkJob {
    input: WalkInput,
    checks: Checks,
    what: WalkOutput,
    precision: Precision,
}

impl WalkJob {
    /// Resolves and validates the input, and the instants the diagnostics would evaluate.
    pub fn prepare(
        opts: &InputOptions,
        what: WalkOutput,
        precision: Precision,
    ) -> Result<WalkJob, Failure> {
        let (input, checks) = walk_input_checked(opts)?;
        if !matches!(what, WalkOutput::Csv | WalkOutput::JointCsv) {
            let max_rows = opts.max_rows();
            let phases = input.gait.phase_count();
            let instants = instant_bound(checks.rows, phases);
            if instants > max_rows {
                return Err(BadInput(format!(
                    "the feasibility diagnostics would evaluate about {instants} instants ({phases} phases), \
                     over the limit of {max_rows}; use fewer steps or raise the limit with --max-rows"
                ))
                .into());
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
    /// whole (memory does not grow with the number of rows).
    pub fn write(&self, out: &mut (dyn Write + Send)) -> Result<(), Failure> {
        self.write_with_progress(out, false)
    }

    /// As [`WalkJob::write`], with a bar over the rows on standard error when `show` (and it is
    /// a terminal).
    pub fn write_with_progress(
        &self,
        out: &mut (dyn Write + Send),
        show: bool,
    ) -> Result<(), Failure> {
        let (input, checks, what) = (&self.input, &self.checks, self.what);
        let label = match self.precision {
            Precision::F64 => "f64 walk".to_string(),
            Precision::Bits(b) => format!("{b}-bit walk"),
        };
        let bar = crate::app::progress::bar(checks.rows, show, label, "rows");
        let result = match self.precision {
            Precision::F64 => render::<f64>(input, checks, what, out, &bar),
            Precision::Bits(bits) => {
                with_precision(bits, || render::<Mp>(input, checks, what, out, &bar))
            }
        };
        bar.finish_and_clear();
        result
    }
}

/// Capacity of a CSV line: an f64 row is about 700 bytes (39 numbers of up to ~20
/// characters); longer MPFR rows grow it once.
const LINE: usize = 1024;

/// Refuses a sample with a value f64 (or the MPFR exponent range) cannot represent: no NaN
/// or infinity ever reaches the output.
fn check_finite<S: Real>(plan: &WalkPlan<S>, s: &Sample<S>) -> Result<(), BadInput> {
    if values(&s.state).all(|v| v.to_f64().is_finite()) {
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
    render::<S>(input, checks, what, out, &indicatif::ProgressBar::hidden())
}

fn render<S: Real>(
    input: &WalkInput,
    checks: &Checks,
    what: WalkOutput,
    out: &mut (dyn Write + Send),
    bar: &indicatif::ProgressBar,
) -> Result<(), Failure> {
    let plan = WalkPlan::<S>::new(&input.model, &input.gait)?;
    let dt = input.dt.rational();
    let times = SampleTimes::new(&plan.timeline, dt);
    let foot = FootExtent::of(&input.foot);
    match what {
        WalkOutput::Csv => {
            writeln!(out, "{}", csv_header())?;
            // Lines are formatted where their samples are computed (every core).
            let render = |s: &Sample<S>| -> Result<String, Failure> {
                check_finite(&plan, s)?;
                let mut line = String::with_capacity(LINE);
                csv_row(&mut line, &plan, s, &S::push_text);
                Ok(line)
            };
            stream_rendered(&plan, times, render, |line| -> Result<(), Failure> {
                bar.inc(1);
                Ok(out.write_all(line.as_bytes())?)
            })?;
        }
        WalkOutput::JointCsv => {
            writeln!(out, "{}", crate::export::joint_csv_header())?;
            let render = |s: &Sample<S>| -> Result<String, Failure> {
                check_finite(&plan, s)?;
                let mut line = String::with_capacity(LINE);
                crate::export::joint_csv_row(&mut line, &plan, s);
                Ok(line)
            };
            stream_rendered(&plan, times, render, |line| -> Result<(), Failure> {
                bar.inc(1);
                Ok(out.write_all(line.as_bytes())?)
            })?;
        }
        WalkOutput::Summary => {
            // The diagnostics' instants include the walk's rows: one stream serves both.
            let mut peaks = PhaseSummaries::new(&plan);
            let report = feasibility_with_rows(&plan, dt, foot, |_, s| -> Result<(), Failure> {
                bar.inc(1);
                check_finite(&plan, s)?;
                peaks.add(s);
                Ok(())
            })?;
            write_summary(out, &peaks.finish())?;
            write_checks(out, checks)?;
            writeln!(out, "\n## Feasibility (ground reactions)\n")?;
            write_verdicts(out, &report)?;
            writeln!(out)?;
            write_table(out, &report)?;
        }
        WalkOutput::Feasibility => {
            let report = feasibility_with_rows(&plan, dt, foot, |_, s| -> Result<(), Failure> {
                bar.inc(1);
                Ok(check_finite(&plan, s)?)
            })?;
            write_report(out, &report)?;
        }
    }
    Ok(())
}
