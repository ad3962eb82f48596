//! The command line (README "Command line"): the clap definitions of the commands and their
//! arguments (each command's beside its `*_cmd.rs`), the parsing, and one call of the
//! application layer ([`crate::app`]) per command; the exit status is the app's
//! ([`crate::app::status`]).

mod compare_cmd;
mod config_cmd;
mod drift_cmd;
mod export_cmd;
mod golden_cmd;
mod options;
mod plot_cmd;
mod report_cmd;
mod simulate_cmd;
mod sweep_cmd;
mod values;
mod walk_cmd;

use crate::app::status::{exit_status, say};
use clap::{Parser, Subcommand};
use std::ffi::OsString;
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
    Walk(walk_cmd::WalkArgs),
    /// Configuration files: `config --default` prints the default file, commented, with units.
    Config(config_cmd::ConfigArgs),
    /// Precision-drift report: f64 against the MPFR reference, column by column.
    Drift(drift_cmd::DriftArgs),
    /// Certify a CSV from another implementation against this reference (exit 0 agree, 1 not).
    Compare(compare_cmd::CompareArgs),
    /// Print a golden file's text (256-bit reference, 30 digits) for the compiled-in defaults.
    Golden(golden_cmd::GoldenArgs),
    /// The closed loop (Eqs. 10–13) on a simulated, perturbed biped: per-step summary of
    /// impulses, errors and reactions; the CSV with --out.
    Simulate(simulate_cmd::SimulateArgs),
    /// Figures of the walk as SVG: torques.svg (Fig. 4), reactions.svg (Fig. 5), walk.svg
    /// (Fig. 2), swing.svg, cop.svg (centre of pressure), drift.svg (f64 drift),
    /// closed_loop.svg.
    Plot(plot_cmd::PlotArgs),
    /// The certificate of the model: every certified property measured now, with tolerance
    /// and reason, as one self-contained HTML file and Markdown (exit 0 certified, 1 not).
    Report(report_cmd::ReportArgs),
    /// The model as URDF or MJCF, for Pinocchio, MuJoCo and other tools (joint coordinates:
    /// spec/07-interoperability.md).
    Export(export_cmd::ExportArgs),
    /// The crate's M(y) and h(ẏ, y) of Eq. (1) at the states of a CSV file (for peer checks).
    Dynamics(export_cmd::DynamicsArgs),
    /// A gait sweep: a grid over keys of the parameter table, one CSV row per point with its
    /// verdict, torques, work, ground demands and conditioning; heat maps with --plot.
    Sweep(sweep_cmd::SweepArgs),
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
        Command::Golden(args) => golden_cmd::run(&args),
        Command::Simulate(args) => simulate_cmd::run(&args),
        Command::Plot(args) => plot_cmd::run(&args),
        Command::Report(args) => report_cmd::run(&args),
        Command::Export(args) => export_cmd::run(&args),
        Command::Dynamics(args) => export_cmd::run_dynamics(&args),
        Command::Sweep(args) => sweep_cmd::run(&args),
    };
    exit_status(result)
}
