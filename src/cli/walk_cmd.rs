//! `impactless walk`.

use super::output::emit;
use super::{Precision, UsageError, WalkArgs, WalkOptions};
use crate::model::ModelSpec;
use crate::program::GaitSpec;
use crate::reference::{with_precision, Mp};
use crate::report::{phase_summaries, write_csv, write_summary};
use crate::scalar::{Decimal, Real};
use crate::walk::{nominal_walk, sample_count, WalkError};
use std::process::ExitCode;

/// Largest number of rows a walk may have before it is refused (a resource limit).
pub const MAX_ROWS: u64 = 5_000_000;

/// The walk a command computes: model, gait, sampling interval.
pub struct WalkInput {
    pub model: ModelSpec,
    pub gait: GaitSpec,
    pub dt: Decimal,
}

/// Resolves the options to a validated walk input.
pub fn walk_input(opts: &WalkOptions) -> Result<WalkInput, UsageError> {
    let model = ModelSpec::default();
    let mut gait = GaitSpec::default();
    if let Some(k) = opts.steps {
        gait.steps = k;
    }
    let dt = opts
        .dt
        .clone()
        .unwrap_or_else(|| "0.01".parse().expect("literal"));
    let mut problems = Vec::new();
    if gait.steps < 2 {
        problems.push(format!(
            "--steps must be at least 2 (a start step and a stop step), got {}",
            gait.steps
        ));
    }
    if *dt.rational() <= 0 {
        problems.push(format!("--dt must be positive, got {dt}"));
    }
    if problems.is_empty() {
        let timeline = crate::program::Timeline::new(&gait);
        let rows = sample_count(&timeline, dt.rational());
        if rows > MAX_ROWS {
            problems.push(format!(
                "--dt {dt} gives about {rows} rows, over the limit of {MAX_ROWS}"
            ));
        }
    }
    if !problems.is_empty() {
        return Err(UsageError(problems.join("; ")));
    }
    Ok(WalkInput { model, gait, dt })
}

fn render<S: Real>(input: &WalkInput, summary: bool) -> Result<Vec<u8>, WalkError> {
    let (plan, samples) = nominal_walk::<S>(&input.model, &input.gait, input.dt.rational())?;
    let mut buf = Vec::new();
    if summary {
        write_summary(&mut buf, &phase_summaries(&plan, &samples)).expect("writing to memory");
    } else {
        write_csv(&mut buf, &plan, &samples).expect("writing to memory");
    }
    Ok(buf)
}

/// Runs `impactless walk`.
pub fn run(args: &WalkArgs) -> Result<ExitCode, UsageError> {
    let input = walk_input(&args.opts)?;
    let bytes = match args.precision {
        Precision::F64 => render::<f64>(&input, args.summary)?,
        Precision::Bits(bits) => with_precision(bits, || render::<Mp>(&input, args.summary))?,
    };
    emit(args.out.as_deref(), &bytes)?;
    Ok(ExitCode::SUCCESS)
}
