//! `impactless report`: resolves the input, checks what the certificate needs before
//! anything is computed, words the command texts the certificate quotes, draws its stages as
//! progress on a terminal, and writes the certificate and its figures as one set (README
//! "impactless report").

use crate::app::input::InputOptions;
use crate::app::output::FileSet;
use crate::app::plot::{prepare, Prepared};
use crate::app::progress::{on_terminal, Bars};
use crate::certify::certificate::{
    check_law_and_program, check_report_size, Certificate, CommandTexts, ForceLaw,
    CERTIFICATE_FIGURES,
};
use crate::failure::{BadInput, Failure};
use crate::progress::Progress;
use crate::simulation::Scenario;
use std::path::Path;
use std::process::ExitCode;

/// The command texts the certificate quotes for a certificate of `forces`: the option that
/// asks for its h, and the command that lists every excursion.
pub fn command_texts(forces: ForceLaw) -> CommandTexts {
    CommandTexts {
        forces: format!("--forces {}", forces.name()),
        every_excursion: "walk --feasibility".into(),
    }
}

/// Refuses, before anything is computed, a walk with more rows than the report holds (the
/// way to fix it in the command line's words) and a law the certificate is not defined for.
pub fn check(input: &Prepared, forces: ForceLaw) -> Result<(), BadInput> {
    check_report_size(&input.walk)
        .map_err(|e| BadInput(format!("{e}; take a larger --dt or fewer steps")))?;
    check_law_and_program(&input.walk, forces)?;
    input.check_closed_loops(&Scenario::ALL)
}

/// The certificate of the walk `opts` resolves to, for `forces`: prepared and checked as
/// `report` does ([`prepare`], [`check`]), each stage announced to `progress`.
pub fn certificate(
    opts: &InputOptions,
    forces: ForceLaw,
    progress: &dyn Progress,
) -> Result<Certificate, Failure> {
    let prepared = prepare(opts)?;
    check(&prepared, forces)?;
    certificate_of(&prepared, forces, progress)
}

fn certificate_of(
    prepared: &Prepared,
    forces: ForceLaw,
    progress: &dyn Progress,
) -> Result<Certificate, Failure> {
    crate::certify::certificate(
        &prepared.walk,
        &prepared.gains,
        forces,
        command_texts(forces),
        progress,
    )
}

/// Runs `impactless report`: the certificate as HTML and Markdown and its figures, written
/// to `out` as one set (see `plot`); exit 0 when every property is certified, 1 when one is
/// not (the verdict and the certificate's path on standard error).
pub fn run(opts: &InputOptions, out: &Path, forces: ForceLaw) -> Result<ExitCode, Failure> {
    let prepared = prepare(opts)?;
    check(&prepared, forces)?;
    let files: Vec<&'static str> = crate::figures::FILES
        .into_iter()
        .chain(CERTIFICATE_FIGURES)
        .chain(["certificate.md", "certificate.html"])
        .collect();
    let mut set = FileSet::open(out, &files)?;
    let cert = certificate_of(
        &prepared,
        forces,
        &Bars::new(on_terminal(), "certificate: "),
    )?;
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
        out.join("certificate.html").display()
    );
    Ok(ExitCode::from(1))
}
