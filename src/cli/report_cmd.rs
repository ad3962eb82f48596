//! `impactless report`.

use super::output::emit;
use super::ReportArgs;
use crate::certify::certificate::certificate_with_progress;
use crate::failure::{BadInput, Failure};
use std::io::IsTerminal;
use std::process::ExitCode;

/// Runs `impactless report`: the certificate as HTML and Markdown and its figures, each file
/// written whole (temporary file, rename); exit 0 when every property is certified, 1 when
/// one is not.
pub fn run(args: &ReportArgs) -> Result<ExitCode, Failure> {
    let cert = certificate_with_progress(
        &args.opts.input(),
        args.forces,
        std::io::stderr().is_terminal(),
    )?;
    std::fs::create_dir_all(&args.out).map_err(|e| {
        BadInput(format!(
            "cannot create the directory `{}`: {e}",
            args.out.display()
        ))
    })?;
    for f in &cert.figures {
        emit(Some(&args.out.join(f.file)), f.svg.as_bytes())?;
    }
    emit(
        Some(&args.out.join("certificate.md")),
        cert.markdown().as_bytes(),
    )?;
    emit(
        Some(&args.out.join("certificate.html")),
        cert.html().as_bytes(),
    )?;
    Ok(if cert.certified() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
