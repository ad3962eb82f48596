//! What `impactless walk` prints (README "impactless walk"): the CSV, the per-phase summary
//! with the validation measurements and the feasibility verdicts, or the feasibility report.

use super::{phase_summaries, write_csv, write_summary};
use crate::config::{walk_input_checked, InputOptions, Precision, WalkInput};
use crate::failure::{BadInput, Failure};
use crate::feasibility::{
    feasibility, instant_bound, write_report, write_table, write_verdicts, FootExtent,
};
use crate::reference::{with_precision, Mp};
use crate::sample::values;
use crate::scalar::Real;
use crate::validation::{Checks, REACH_MARGIN};
use crate::walk::{nominal_walk, Sample, WalkPlan};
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
/// and renders `what`.
pub fn walk_output(
    opts: &InputOptions,
    what: WalkOutput,
    precision: Precision,
) -> Result<Vec<u8>, Failure> {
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
    match precision {
        Precision::F64 => render_walk::<f64>(&input, &checks, what),
        Precision::Bits(bits) => with_precision(bits, || render_walk::<Mp>(&input, &checks, what)),
    }
}

/// Refuses a walk with a value f64 (or the MPFR exponent range) cannot represent: no NaN or
/// infinity ever reaches the output.
fn check_finite<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> Result<(), BadInput> {
    for s in samples {
        if !values(&s.state).all(|v| v.to_f64().is_finite()) {
            return Err(BadInput(format!(
                "the walk reaches a value out of the floating-point range at t = {} s ({}); \
                 the parameters are too extreme to compute",
                s.t.to_f64(),
                plan.timeline.phases[s.phase].name()
            )));
        }
    }
    Ok(())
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

/// Computes the walk of `input` in S and renders `what`.
pub fn render_walk<S: Real>(
    input: &WalkInput,
    checks: &Checks,
    what: WalkOutput,
) -> Result<Vec<u8>, Failure> {
    let (plan, samples) = nominal_walk::<S>(&input.model, &input.gait, input.dt.rational())?;
    check_finite(&plan, &samples)?;
    let mut buf = Vec::new();
    let foot = FootExtent::of(&input.foot);
    match what {
        WalkOutput::Csv => write_csv(&mut buf, &plan, &samples).expect("writing to memory"),
        WalkOutput::JointCsv => {
            crate::export::write_joint_csv(&mut buf, &plan, &samples).expect("writing to memory")
        }
        WalkOutput::Summary => {
            write_summary(&mut buf, &phase_summaries(&plan, &samples)).expect("writing to memory");
            write_checks(&mut buf, checks).expect("writing to memory");
            let report = feasibility(&plan, input.dt.rational(), foot)?;
            writeln!(buf, "\n## Feasibility (ground reactions)\n").expect("writing to memory");
            write_verdicts(&mut buf, &report).expect("writing to memory");
            writeln!(buf).expect("writing to memory");
            write_table(&mut buf, &report).expect("writing to memory");
        }
        WalkOutput::Feasibility => {
            let report = feasibility(&plan, input.dt.rational(), foot)?;
            write_report(&mut buf, &report).expect("writing to memory");
        }
    }
    Ok(buf)
}
