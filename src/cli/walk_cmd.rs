//! `impactless walk`.

use super::output::emit;
use super::{Precision, UsageError, WalkArgs, WalkOptions};
use crate::config::{self, Config};
use crate::feasibility::{
    feasibility, instant_bound, write_report, write_table, write_verdicts, FootExtent,
};
use crate::model::ModelSpec;
use crate::program::GaitSpec;
use crate::reference::{with_precision, Mp};
use crate::report::{phase_summaries, write_csv, write_summary};
use crate::scalar::{Decimal, Real};
use crate::validation::{validate, Checks, REACH_MARGIN};
use crate::walk::{nominal_walk, Sample, WalkPlan};
use std::io::Write;
use std::process::ExitCode;

/// Largest number of rows a walk may have before it is refused (a resource limit).
pub const MAX_ROWS: u64 = 5_000_000;

/// The walk a command computes: model, gait, sampling interval.
pub struct WalkInput {
    pub model: ModelSpec,
    pub gait: GaitSpec,
    pub dt: Decimal,
}

/// Resolves the options to a validated walk input: the defaults, then the `--config` file,
/// then `--steps`/`--dt`; then every check of [`crate::validation`] (all problems, one line
/// each).
pub fn walk_input(opts: &WalkOptions) -> Result<WalkInput, UsageError> {
    walk_input_checked(opts).map(|(input, ..)| input)
}

/// As [`walk_input`], also returning what validation measured (reach, conditioning) and the
/// `[foot]` extent for the feasibility diagnostics.
pub fn walk_input_checked(
    opts: &WalkOptions,
) -> Result<(WalkInput, Checks, FootExtent), UsageError> {
    let mut config = match &opts.config {
        Some(path) => config::load(path).map_err(|e| UsageError(e.to_string()))?,
        None => Config::default(),
    };
    if let Some(k) = opts.steps {
        config.set_steps(k, "--steps");
    }
    if let Some(dt) = &opts.dt {
        config.set_dt(dt.clone(), "--dt");
    }
    let max_rows = opts.max_rows.unwrap_or(MAX_ROWS);
    let checks = validate(&config, max_rows).map_err(|problems| UsageError(problems.join("\n")))?;
    let foot = FootExtent::of(&config.foot);
    let Config {
        model, gait, dt, ..
    } = config;
    Ok((WalkInput { model, gait, dt }, checks, foot))
}

/// Refuses a walk with a value f64 (or the MPFR exponent range) cannot represent: no NaN or
/// infinity ever reaches the output.
fn check_finite<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> Result<(), UsageError> {
    for s in samples {
        let st = &s.state;
        let m = &st.motion;
        let finite =
            m.y.iter()
                .chain(m.yd.iter())
                .chain(m.ydd.iter())
                .chain(st.tau.iter())
                .chain(st.reactions[0].iter())
                .chain(st.reactions[1].iter())
                .all(|v| v.to_f64().is_finite());
        if !finite {
            return Err(UsageError(format!(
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

/// What `impactless walk` prints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Output {
    Csv,
    Summary,
    Feasibility,
}

fn render<S: Real>(
    input: &WalkInput,
    checks: &Checks,
    foot: FootExtent,
    what: Output,
) -> Result<Vec<u8>, UsageError> {
    let (plan, samples) = nominal_walk::<S>(&input.model, &input.gait, input.dt.rational())?;
    check_finite(&plan, &samples)?;
    let mut buf = Vec::new();
    match what {
        Output::Csv => write_csv(&mut buf, &plan, &samples).expect("writing to memory"),
        Output::Summary => {
            write_summary(&mut buf, &phase_summaries(&plan, &samples)).expect("writing to memory");
            write_checks(&mut buf, checks).expect("writing to memory");
            let report = feasibility(&plan, input.dt.rational(), foot)?;
            writeln!(buf, "\n## Feasibility (ground reactions)\n").expect("writing to memory");
            write_verdicts(&mut buf, &report).expect("writing to memory");
            writeln!(buf).expect("writing to memory");
            write_table(&mut buf, &report).expect("writing to memory");
        }
        Output::Feasibility => {
            let report = feasibility(&plan, input.dt.rational(), foot)?;
            write_report(&mut buf, &report).expect("writing to memory");
        }
    }
    Ok(buf)
}

/// Runs `impactless walk`.
pub fn run(args: &WalkArgs) -> Result<ExitCode, UsageError> {
    let (input, checks, foot) = walk_input_checked(&args.opts)?;
    let what = if args.feasibility {
        Output::Feasibility
    } else if args.summary {
        Output::Summary
    } else {
        Output::Csv
    };
    if what != Output::Csv {
        let max_rows = args.opts.max_rows.unwrap_or(MAX_ROWS);
        let phases = input.gait.phase_count();
        let instants = instant_bound(checks.rows, phases);
        if instants > max_rows {
            return Err(UsageError(format!(
                "the feasibility diagnostics would evaluate about {instants} instants ({phases} phases), \
                 over the limit of {max_rows}; use fewer steps or raise the limit with --max-rows"
            )));
        }
    }
    let bytes = match args.precision {
        Precision::F64 => render::<f64>(&input, &checks, foot, what)?,
        Precision::Bits(bits) => {
            with_precision(bits, || render::<Mp>(&input, &checks, foot, what))?
        }
    };
    emit(args.out.as_deref(), &bytes)?;
    Ok(ExitCode::SUCCESS)
}
