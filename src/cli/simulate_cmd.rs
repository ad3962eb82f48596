//! `impactless simulate`.

use crate::app::output::{emit, write_with};
use crate::app::progress::on_terminal;
use crate::app::simulate::{simulate_with_bar, SimulateOptions};
use crate::failure::Failure;
use std::process::ExitCode;

use super::options::WalkOptions;
use super::values::seed;
use crate::config::Precision;
use crate::scalar::Decimal;
use clap::Args;
use std::path::PathBuf;

/// `impactless simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// nominal, offset, mass, push or noise (replaces the file's `[perturbation]` section).
    #[arg(long, value_name = "NAME")]
    pub scenario: Option<String>,
    /// Feedforward τ_n only (no Δτ).
    #[arg(long)]
    pub no_feedback: bool,
    /// Largest integrator step in seconds, an exact decimal [default: 0.004].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub step: Option<Decimal>,
    /// Arithmetic: `f64` or MPFR bits (e.g. 256).
    #[arg(long, value_name = "f64|BITS", default_value = "f64")]
    pub precision: Precision,
    /// Seed of the measurement noise [default: 1].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = seed)]
    pub seed: Option<u64>,
    /// The summary as JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
    /// Also write the CSV (the walk's columns, the plant's values, plus phi_star, dlam_*,
    /// dtau_*) to FILE (atomically).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Runs `impactless simulate`: the CSV (with `--out`) streams into its file as the closed loop
/// runs (written whole or not at all), then the summary goes to standard output.
pub fn run(args: &SimulateArgs) -> Result<ExitCode, Failure> {
    let opts = SimulateOptions {
        input: args.opts.input(),
        scenario: args.scenario.clone(),
        no_feedback: args.no_feedback,
        step: args.step.clone(),
        precision: Some(args.precision),
        seed: args.seed,
        json: args.json,
    };
    let show = on_terminal();
    let summary = match &args.out {
        Some(path) => {
            let mut summary = Vec::new();
            write_with(Some(path), |out| {
                summary = simulate_with_bar(&opts, Some(out), show)?;
                Ok(())
            })?;
            summary
        }
        None => simulate_with_bar(&opts, None, show)?,
    };
    emit(None, &summary)?;
    Ok(ExitCode::SUCCESS)
}
