//! `impactless report`.

use crate::app::output::FileSet;

use crate::certify::certificate::{
    certificate_of, check_law_and_program, check_report_size, CERTIFICATE_FIGURES,
};
use crate::failure::Failure;
use std::io::IsTerminal;
use std::process::ExitCode;

use super::options::WalkOptions;
use clap::Args;
use std::path::PathBuf;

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
