//! `impactless report`.

use super::output::FileSet;
use super::ReportArgs;
use crate::certify::certificate::{
    certificate_of, check_law_and_program, check_report_size, CERTIFICATE_FIGURES,
};
use crate::failure::Failure;
use std::io::IsTerminal;
use std::process::ExitCode;

/// Runs `impactless report`: the certificate as HTML and Markdown and its figures, written
/// as one set (see `plot`); exit 0 when every property is certified, 1 when one is not (the
/// verdict and the certificate's path on standard error).
pub fn run(args: &ReportArgs) -> Result<ExitCode, Failure> {
    let input = args.opts.input();
    let prepared = crate::figures::prepare(&input)?;
    check_report_size(&prepared)?;
    check_law_and_program(&prepared.walk, args.forces)?;
    let files: Vec<&'static str> = crate::figures::FILES
        .into_iter()
        .chain(CERTIFICATE_FIGURES)
        .chain(["certificate.md", "certificate.html"])
        .collect();
    let mut set = FileSet::open(&args.out, &files)?;
    let cert = certificate_of(&prepared, args.forces, std::io::stderr().is_terminal())?;
    for f in &cert.figures {
        set.write(f.file, f.svg.as_bytes())?;
    }
    set.write("certificate.md", cert.markdown().as_bytes())?;
    set.write("certificate.html", cert.html().as_bytes())?;
    set.commit()?;
    if cert.certified() {
        return Ok(ExitCode::SUCCESS);
    }
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "impactless: {} The certificate: `{}`",
        cert.verdict(),
        args.out.join("certificate.html").display()
    );
    Ok(ExitCode::from(1))
}
