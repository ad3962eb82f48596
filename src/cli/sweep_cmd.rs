//! `impactless sweep`: its arguments, and their conversion into a [`SweepRequest`].

use super::options::WalkOptions;
use super::values::{every, reference_bits, tau_max};
use crate::app::sweep::{sweep, SweepRequest};
use crate::failure::Failure;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `impactless sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// A varied key: `section.key=START:STOP:COUNT` (COUNT equally spaced exact values) or
    /// `section.key=A,B,…` (e.g. gait.v0=0.3:0.8:11, gait.force_program=paper,zmp-blend);
    /// repeat for more keys (the first varies slowest). Unless gait.force_program is varied
    /// or set in --config, every force program is a last axis.
    #[arg(
        long,
        value_name = "KEY=START:STOP:COUNT",
        required = true,
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// Input and walk options (the keys not varied).
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Write the rows to FILE (written in place as the points finish: a stopped run leaves
    /// complete rows, which --resume continues); standard output without it.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// One JSON object per line instead of CSV.
    #[arg(long)]
    pub json: bool,
    /// Continue the sweep in --out FILE after its last complete row (the file must be this
    /// sweep's: same columns and the same values at every point).
    #[arg(long, requires = "out", conflicts_with = "json")]
    pub resume: bool,
    /// With --every: the drift of the f64 walk against an MPFR reference of BITS bits.
    #[arg(long, value_name = "BITS", requires = "every", allow_negative_numbers = true,
          value_parser = reference_bits)]
    pub precision: Option<u32>,
    /// With --precision: the drift at every Nth point (points 0, N, 2N, …).
    #[arg(long, value_name = "N", requires = "precision", allow_negative_numbers = true,
          value_parser = every)]
    pub every: Option<u64>,
    /// The torque limit of the feasible region, N·m (max |τ| of every joint at most this).
    #[arg(long, value_name = "NM", allow_negative_numbers = true, value_parser = tau_max)]
    pub tau_max: Option<f64>,
    /// Draw heat maps of the figures over the first two varied numeric keys into DIR (SVG),
    /// the feasible regions outlined (the whole walk, the steady steps), the configured gait
    /// marked; one set per value of the other keys (e.g. per force program). Without --out
    /// the rows go to DIR/sweep.csv.
    #[arg(long, value_name = "DIR", conflicts_with = "json")]
    pub plot: Option<PathBuf>,
}

/// Runs `impactless sweep` ([`crate::app::sweep`]).
pub fn run(args: &SweepArgs) -> Result<ExitCode, Failure> {
    sweep(&SweepRequest {
        input: args.opts.input(),
        vary: args.vary.clone(),
        out: args.out.clone(),
        json: args.json,
        resume: args.resume,
        drift: args.precision.zip(args.every),
        tau_max: args.tau_max,
        plot: args.plot.clone(),
    })
}
