//! `impactless`: the command-line tool (README "Command line").

use std::process::ExitCode;

fn main() -> ExitCode {
    impactless::cli::run(std::env::args_os())
}
