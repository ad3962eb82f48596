//! The command line: argument parsing, one library call per command, printing, and the
//! exit-status contract (README "Command line"): 0 success; 1 a check that did not pass;
//! 2 bad input, with a one-line reason per problem (validation reports every problem it
//! finds, each on its own line); 3 a computation that failed on input that passed
//! validation.

mod compare_cmd;
mod config_cmd;
mod drift_cmd;
mod export_cmd;
mod output;
mod plot_cmd;
mod report_cmd;
mod simulate_cmd;
mod walk_cmd;

use crate::config::{InputOptions, Precision};
use crate::failure::{BadInput, Failure};
use crate::scalar::Decimal;
use clap::{Args, Parser, Subcommand};
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

/// The certified numerical reference for the impactless walk of Blajer & Schiehlen (1992).
#[derive(Parser, Debug)]
#[command(name = "impactless", version, about)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// The nominal impactless walk: y, ẏ, ÿ, τ_n (Eq. 9) and ground reactions (Eqs. 6, 19) as CSV.
    Walk(WalkArgs),
    /// Configuration files: `config --default` prints the default file, commented, with units.
    Config(config_cmd::ConfigArgs),
    /// Precision-drift report: f64 against the MPFR reference, column by column.
    Drift(DriftArgs),
    /// Certify a CSV from another implementation against this reference (exit 0 agree, 1 not).
    Compare(CompareArgs),
    /// Print a golden file's text (256-bit reference, 30 digits) for the compiled-in defaults.
    Golden(GoldenArgs),
    /// The closed loop (Eqs. 10–13) on a simulated, perturbed biped: per-step summary of
    /// impulses, errors and reactions; the CSV with --out.
    Simulate(SimulateArgs),
    /// Figures of the walk as SVG: torques.svg (Fig. 4), reactions.svg (Fig. 5), walk.svg
    /// (Fig. 2), swing.svg, cop.svg (centre of pressure), drift.svg (f64 drift),
    /// closed_loop.svg.
    Plot(PlotArgs),
    /// The certificate of the model: every certified property measured now, with tolerance
    /// and reason, as one self-contained HTML file and Markdown (exit 0 certified, 1 not).
    Report(ReportArgs),
    /// The model as URDF or MJCF, for Pinocchio, MuJoCo and other tools (joint coordinates:
    /// spec/07-interoperability.md).
    Export(ExportArgs),
    /// The crate's M(y) and h(ẏ, y) of Eq. (1) at the states of a CSV file (for peer checks).
    Dynamics(DynamicsArgs),
}

/// `impactless report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Directory certificate.html, certificate.md and the SVG figures are written to.
    #[arg(long, value_name = "DIR", default_value = "certificate")]
    pub out: PathBuf,
    /// The h of Eq. (1) to certify: `derived`, or the paper's `printed-appendix` (erratum E1).
    #[arg(
        long,
        value_name = "derived|printed-appendix",
        default_value = "derived"
    )]
    pub forces: crate::certify::ForceLaw,
}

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

/// `impactless export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// `urdf` or `mjcf`.
    #[arg(long, value_name = "urdf|mjcf")]
    pub format: crate::export::Format,
    /// Read the model from a TOML file (`impactless config --default` prints one).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// `impactless dynamics`.
#[derive(Args, Debug)]
pub struct DynamicsArgs {
    /// CSV of states: header `x_H,...,th_T,d_x_H,...,d_th_T`, one y, ẏ per line.
    #[arg(long, value_name = "FILE")]
    pub states: PathBuf,
    /// Read the model from a TOML file.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// `impactless plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Directory the SVG files are written to (created if missing).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
}

/// `impactless golden`.
#[derive(Args, Debug)]
pub struct GoldenArgs {
    /// default-walk, shortest-walk, long-walk, summary, model-matrices or errata.
    pub name: String,
}

/// `impactless drift`.
#[derive(Args, Debug)]
pub struct DriftArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Precision of the reference, in bits.
    #[arg(long, value_name = "BITS", default_value_t = crate::reference::DEFAULT_PRECISION,
          allow_negative_numbers = true, value_parser = reference_bits)]
    pub precision: u32,
    /// JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

/// `impactless compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The CSV to certify (the columns of `impactless walk`).
    pub file: PathBuf,
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Reference arithmetic: `f64` or MPFR bits.
    #[arg(
        long,
        value_name = "f64|BITS",
        default_value = "256",
        allow_negative_numbers = true
    )]
    pub against: Precision,
    /// Largest accepted difference, relative to each column's peak.
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true, value_parser = tolerance)]
    pub tol: f64,
    /// JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

/// Options shared by every command that computes a walk.
#[derive(Args, Debug, Clone)]
pub struct WalkOptions {
    /// Number of steps K (SS phases), at least 2 [default: 6].
    #[arg(long, value_name = "K", allow_negative_numbers = true, value_parser = steps)]
    pub steps: Option<u32>,
    /// Sampling interval in seconds (an exact decimal) [default: 0.01].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<Decimal>,
    /// Read the model, gait and output settings from a TOML file (`impactless config
    /// --default` prints one); --steps and --dt override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Refuse walks (and `compare` files) with more rows than this (a resource limit)
    /// [default: 5000000].
    #[arg(long, value_name = "ROWS", allow_negative_numbers = true, value_parser = max_rows)]
    pub max_rows: Option<u64>,
}

impl WalkOptions {
    /// The library's form of these options.
    pub fn input(&self) -> InputOptions {
        InputOptions {
            config: self.config.clone(),
            steps: self.steps,
            dt: self.dt.clone(),
            max_rows: self.max_rows,
        }
    }
}

/// `impactless walk`.
#[derive(Args, Debug)]
pub struct WalkArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Arithmetic: `f64` or MPFR bits (e.g. 256).
    #[arg(
        long,
        value_name = "f64|BITS",
        default_value = "f64",
        allow_negative_numbers = true
    )]
    pub precision: Precision,
    /// Write the CSV to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the per-phase summary table instead of the CSV.
    #[arg(long)]
    pub summary: bool,
    /// Print the ground-feasibility report (F_y >= 0, friction, centre of pressure) instead
    /// of the CSV.
    #[arg(long, conflicts_with = "summary")]
    pub feasibility: bool,
    /// `absolute` (the paper's y) or `joint` (the exported model's joint coordinates and
    /// ankle wrenches; README "Joint-coordinate CSV").
    #[arg(long, value_name = "absolute|joint", default_value = "absolute",
          conflicts_with_all = ["summary", "feasibility"])]
    pub coordinates: crate::export::Coordinates,
}

/// A whole number from text, for the messages of the value parsers below: the number, or
/// why it is none (negative, fractional, not a number, out of range).
fn whole(s: &str, max: u64) -> Result<u64, &'static str> {
    let t = s.trim();
    if t.starts_with('-') && t[1..].bytes().all(|b| b.is_ascii_digit()) && t.len() > 1 {
        return Err("it is negative");
    }
    let unsigned = t.strip_prefix('+').unwrap_or(t);
    let digits = !unsigned.is_empty() && unsigned.bytes().all(|b| b.is_ascii_digit());
    match t.parse::<u64>() {
        Ok(n) if n <= max => Ok(n),
        // Digits only, beyond the range (also beyond u64): out of range, not fractional.
        Ok(_) => Err("it is out of range"),
        Err(_) if digits => Err("it is out of range"),
        Err(_) if t.parse::<f64>().is_ok() => Err("it is not a whole number"),
        Err(_) => Err("it is not a number"),
    }
}

/// `--steps K`: a whole number (validation says why 0 and 1 do not walk).
fn steps(s: &str) -> Result<u32, String> {
    whole(s, u64::from(u32::MAX))
        .map(|n| n as u32)
        .map_err(|why| {
            format!(
                "{why}: the number of steps is a whole number from 2 to {}",
                u32::MAX
            )
        })
}

/// `simulate --seed N`: any whole number from 0 to 2^64 − 1.
fn seed(s: &str) -> Result<u64, String> {
    whole(s, u64::MAX).map_err(|why| {
        format!(
            "{why}: the noise seed is a whole number from 0 to {}",
            u64::MAX
        )
    })
}

/// `--max-rows ROWS`: a whole number of rows, at least 1.
fn max_rows(s: &str) -> Result<u64, String> {
    match whole(s, u64::MAX) {
        Ok(0) => Err("the row limit must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(why) => Err(format!(
            "{why}: the row limit is a whole number of rows, at least 1"
        )),
    }
}

/// `drift --precision BITS`: the MPFR reference's bits (f64 is what drift measures).
fn reference_bits(s: &str) -> Result<u32, String> {
    use crate::reference::{MAX_PRECISION, MIN_PRECISION};
    match whole(s, u64::from(u32::MAX)) {
        Ok(b) if (u64::from(MIN_PRECISION)..=u64::from(MAX_PRECISION)).contains(&b) => Ok(b as u32),
        _ => Err(crate::certify::drift::reference_bits_rule()),
    }
}

/// `compare --tol REL`: a finite non-negative number.
fn tolerance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(crate::certify::TOLERANCE_RULE.into()),
    }
}

/// The message for `impactless` without a command: every command clap knows, in the order
/// of `impactless --help`.
fn missing_command() -> String {
    use clap::CommandFactory;
    let cli = Cli::command();
    let names: Vec<&str> = cli
        .get_subcommands()
        .map(|c| c.get_name())
        .filter(|n| *n != "help")
        .collect();
    let list = match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => names.join(""),
    };
    format!("a command is required: {list} (`impactless --help` describes them)")
}

/// clap's error message as one line: its first paragraph (the problem, with what it lists,
/// such as the missing argument), without the usage and tips that follow.
fn one_line(text: &str) -> String {
    let first = text
        .split("\n\n")
        .next()
        .unwrap_or("invalid arguments")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let first = shorten_quoted(first.trim_start_matches("error: "));
    if first.is_empty() {
        "invalid arguments".into()
    } else {
        first
    }
}

/// clap quotes the offending value whole, `'…'`: a long one is cut to its start and length.
fn shorten_quoted(text: &str) -> String {
    const SHOWN: usize = 24;
    let parts: Vec<&str> = text.split('\'').collect();
    let mut out = String::new();
    for (i, part) in parts.iter().enumerate() {
        if i > 0 {
            out.push('\'');
        }
        // Odd parts are inside quotes (when the quotes pair up).
        let n = part.chars().count();
        if i % 2 == 1 && i + 1 < parts.len() && n > 2 * SHOWN {
            let head: String = part.chars().take(SHOWN).collect();
            out.push_str(&format!("{head}…' ({n} characters)"));
            // The closing quote was written with the length.
            continue;
        }
        out.push_str(part);
    }
    out.replace("characters)'", "characters)")
}

fn golden_cmd(args: &GoldenArgs) -> Result<ExitCode, Failure> {
    use crate::report::golden::{render, Golden};
    let golden = Golden::from_name(&args.name).ok_or_else(|| {
        let names: Vec<&str> = Golden::ALL.iter().map(|g| g.name()).collect();
        BadInput(format!(
            "no golden `{}`; the goldens are {}",
            args.name,
            names.join(", ")
        ))
    })?;
    let text = render(
        golden,
        &crate::model::ModelSpec::default(),
        &crate::program::GaitSpec::default(),
    )?;
    output::emit(None, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// Parses `args` and runs the command; returns the process exit status.
pub fn run<I: IntoIterator<Item = OsString>>(args: I) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    // Asked for: standard output, success (a closed pipe is not an error).
                    let _ = e.print();
                    return ExitCode::SUCCESS;
                }
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                | ErrorKind::MissingSubcommand => {
                    // `impactless` alone: nothing was asked, so it is not a success.
                    say(&missing_command());
                }
                _ => say(&one_line(&e.to_string())),
            }
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Walk(args) => walk_cmd::run(&args),
        Command::Config(args) => config_cmd::run(&args),
        Command::Drift(args) => drift_cmd::run(&args),
        Command::Compare(args) => compare_cmd::run(&args),
        Command::Golden(args) => golden_cmd(&args),
        Command::Simulate(args) => simulate_cmd::run(&args),
        Command::Plot(args) => plot_cmd::run(&args),
        Command::Report(args) => report_cmd::run(&args),
        Command::Export(args) => export_cmd::run(&args),
        Command::Dynamics(args) => export_cmd::run_dynamics(&args),
    };
    exit_status(result)
}

/// One line on standard error, `impactless: error: …` (a closed standard error is not
/// worth a panic).
fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "impactless: error: {line}");
}

/// The exit-status contract: prints a failure on standard error and gives its status.
fn exit_status(result: Result<ExitCode, Failure>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(Failure::BadInput(e)) => {
            // One line per problem (validation reports all of them).
            for line in e.0.lines().filter(|l| !l.trim().is_empty()) {
                say(line);
            }
            ExitCode::from(2)
        }
        Err(e @ (Failure::Computation(_) | Failure::Drawing(_))) => {
            say(&e.to_string());
            ExitCode::from(3)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelSpec;
    use crate::program::GaitSpec;
    use crate::walk::WalkPlan;

    #[test]
    fn a_computation_failure_is_exit_3_and_says_so() {
        // A real failure of the computation: 10 s into SS1 the hip is ~5 m past the standing
        // foot (validation never lets a walk get there).
        let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        let failure = Failure::from(plan.state(2, &10.0).unwrap_err());
        let text = failure.to_string();
        assert!(
            text.starts_with("computation failed: SS1 at t = 10.8 s: leg R:"),
            "{text}"
        );
        assert_eq!(exit_status(Err(failure)), ExitCode::from(3));
        let bad = Failure::from(BadInput(
            "--tol must be a finite non-negative number".into(),
        ));
        assert_eq!(exit_status(Err(bad)), ExitCode::from(2));
        assert_eq!(exit_status(Ok(ExitCode::from(1))), ExitCode::from(1));
    }
}
