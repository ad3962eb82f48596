//! The certificate of a model (`impactless report`; spec/04-numerics.md §4.4): every
//! certified property of the exact model and gait of the input, measured when the report is
//! made, with its tolerance and the reason for the tolerance; the parameters with their
//! fingerprint, the program of motion, the errata, the drift and conditioning, the
//! feasibility diagnostics, both force programs, the closed loop, the build and the figures.
//! Rendering: [`super::certificate_render`].
//!
//! Each thing is computed once and handed to every part that shows it: the f64 walk at the
//! input's dt (streamed by the feasibility report, which hands over its rows) feeds the drift
//! report, the properties, the program and the drift figure; the drift ladder runs the
//! reference once per precision, its 256-bit rows also drawn in the drift figure; the 1 ms
//! walk of the input's force program feeds both the figures and the force-program section.
//!
//! The properties are computed with the library's own functions (the same code the walk
//! uses); where a property needs h, with the chosen [`ForceLaw`], so that certifying the
//! printed Appendix h (errata E1, E2) shows the erratum's consequence: its energy identity
//! fails (spec/01-model.md §1.7).

use crate::analysis::drift::{drift_of_walk, DriftReport};
use crate::analysis::feasibility::{
    feasibility_with_rows, write_table, write_verdicts, FeasibilityReport, FootExtent,
};
use crate::config::WalkInput;
use crate::failure::{BadInput, Failure};
use crate::feedback::GainSpec;
use crate::figures::{drift, fine_walk, walk_figures, Figure};
use crate::progress::Progress;
use crate::report::golden::{fingerprint, render, Golden};
use crate::scalar::Decimal;
use crate::walk::{Sample, WalkError, WalkPlan};

pub use super::energy::{RANDOM_STATES, SEED};
pub use super::force_law::ForceLaw;
pub use super::force_programs::{CERTIFICATE_FIGURES, EXAMPLE_FOOT};
pub use super::program::{PhaseRow, Program};
pub use super::property::{Property, CERTIFICATE_BITS};

/// The command texts the certificate quotes, worded by the application layer (the library
/// names no option of the command line): each is shown as code.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CommandTexts {
    /// What asks for this certificate's h (the command line's option with the law's name,
    /// `src/app/report.rs`).
    pub forces: String,
    /// The command that lists every excursion of the centre of pressure (the command line's
    /// walk command with its feasibility option).
    pub every_excursion: String,
}

/// The certificate.
/// The certificate.
pub struct Certificate {
    /// The h the properties use.
    pub forces: ForceLaw,
    /// The command texts it quotes (the application layer's words).
    pub commands: CommandTexts,
    /// `key: value` parameter lines (model, gait, pose, foot, sampling, forces, precision).
    pub parameters: Vec<(&'static str, String)>,
    /// First 16 hex digits of SHA-256 over the parameter lines (as the goldens').
    pub fingerprint: String,
    /// The program of motion.
    pub program: Program,
    /// The certified properties, in the table's order.
    pub properties: Vec<Property>,
    /// spec/errata.md as it is.
    pub errata: &'static str,
    /// The errata golden (printed against derived h at the probe state, 256 bits), CSV.
    pub errata_h: String,
    /// The f64 drift against the MPFR reference.
    pub drift: DriftReport,
    /// The feasibility verdicts and per-phase table (Markdown).
    pub feasibility: String,
    /// Both force programs side by side on this walk (Markdown table; spec/03 §3.13).
    pub force_programs: String,
    /// The gaits around this one, both force programs (Markdown; spec/05 §5.3).
    pub gait_map: String,
    /// Every named scenario of the closed loop with and without feedback (README "Closed
    /// loop", spec/06-feedback-and-simulation.md): measured results, not certified properties.
    pub closed_loop: Vec<crate::simulation::output::ScenarioRun>,
    /// (what, value) of the build.
    pub build: Vec<(&'static str, String)>,
    /// The figures, as SVG.
    pub figures: Vec<Figure>,
}

impl Certificate {
    /// Whether every property passed.
    pub fn certified(&self) -> bool {
        self.properties.iter().all(|p| p.pass)
    }

    /// The properties that failed.
    pub fn failed(&self) -> Vec<&Property> {
        self.properties.iter().filter(|p| !p.pass).collect()
    }
}

/// spec/errata.md, compiled in.
pub const ERRATA: &str = include_str!("../../spec/errata.md");

/// Refuses the printed Appendix h with the ZMP blend: that certificate re-derives the paper's
/// force program (Eq. 19) under the printed law, and the blend has no printed counterpart.
pub fn check_law_and_program(input: &WalkInput, forces: ForceLaw) -> Result<(), BadInput> {
    if forces != ForceLaw::Derived
        && input.gait.force.kind == crate::force_program::ForceProgramKind::ZmpBlend
    {
        return Err(BadInput(format!(
            "the certificate of the {} h re-derives the paper's force program (Eq. 19) under that law; \
             it is not defined for force_program = \"zmp-blend\" (certify the blend with the derived h)",
            forces.name()
        )));
    }
    Ok(())
}

/// Most rows of a report's walk at its sampling interval dt (a resource limit: the drift
/// ladder, up to 512 bits, and the properties hold every row, ≈ 41 kB a row measured; README
/// "impactless report"). The default walk has 351 rows, at dt = 0.001 s 3411.
pub const MAX_REPORT_ROWS: u64 = 5_000;

/// A walk with more rows than the report holds ([`MAX_REPORT_ROWS`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TooManyRows {
    /// The walk's rows at its dt.
    pub rows: rug::Integer,
    /// Its sampling interval dt, s.
    pub dt: Decimal,
    /// Its steps K.
    pub steps: u32,
}

impl std::fmt::Display for TooManyRows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the report holds every row of its walk: dt = {} s gives {} rows ({} steps), over \
             the report's limit of {MAX_REPORT_ROWS}",
            self.dt, self.rows, self.steps
        )
    }
}

/// Refuses a walk whose rows at its dt exceed [`MAX_REPORT_ROWS`] (before anything is
/// computed).
pub fn check_report_size(walk: &WalkInput) -> Result<(), TooManyRows> {
    let rows = crate::validation::row_count(&walk.gait, walk.dt.rational());
    if rows > MAX_REPORT_ROWS {
        return Err(TooManyRows {
            rows,
            dt: walk.dt.clone(),
            steps: walk.gait.steps,
        });
    }
    Ok(())
}

/// The certificate of the walk `input` (validated, within [`check_report_size`] and
/// [`crate::figures::check_size`], [`check_law_and_program`]) for `forces`, the closed loop
/// (table and figure) with `gains`; `commands` are the texts it quotes; each stage announced
/// to `progress`.
pub fn certificate(
    input: &WalkInput,
    gains: &GainSpec,
    forces: ForceLaw,
    commands: CommandTexts,
    progress: &dyn Progress,
) -> Result<Certificate, Failure> {
    let plan = WalkPlan::<f64>::new(&input.model, &input.gait)?;
    progress.stage("walk and feasibility", None, "");
    let WalkAtDt {
        samples,
        feasibility,
        feasibility_text,
    } = walk_and_feasibility(&plan, input)?;
    // The drift ladder announces each precision's run itself.
    let (drift_report, reference) =
        drift_of_walk(input, &plan, &samples, CERTIFICATE_BITS, progress)?;
    progress.stage("properties", None, "");
    let properties = super::properties::properties(input, &plan, &samples, &drift_report, forces)?;
    progress.stage("figures", None, "");
    let fine = fine_walk(&plan, &input.gait)?;
    let mut figures = walk_figures(&plan, &fine, FootExtent::of(&input.foot))?;
    let points = crate::figures::walks::drift_points_of(
        input,
        &plan,
        &samples,
        &reference,
        CERTIFICATE_BITS,
    );
    figures.push(drift(&plan, &points.rows, &points.peaks, CERTIFICATE_BITS)?);
    progress.stage(
        "closed loop: every scenario with and without feedback",
        None,
        "",
    );
    let closed_loop = super::closed_loop::closed_loop(input, gains)?;
    figures.push(crate::figures::closed_loop_figure(
        &plan,
        &closed_loop.figure,
    )?);
    progress.stage("force programs side by side", None, "");
    let programs = super::force_programs::force_programs(
        input,
        (&plan, &fine, &feasibility),
        &commands.every_excursion,
    )?;
    figures.push(programs.figure);
    progress.stage("the gaits around this one", None, "");
    let gait_map = super::gait_map::gait_map(input)?;
    figures.extend(gait_map.figures);
    progress.stage("errata", None, "");
    let errata_h = render(Golden::Errata, &input.model, &input.gait)?;
    progress.finish();
    let parameters = parameter_lines(input, forces);
    Ok(Certificate {
        forces,
        commands,
        fingerprint: fingerprint(&parameters),
        parameters,
        program: super::program::program(&plan, &samples),
        properties,
        errata: ERRATA,
        errata_h,
        drift: drift_report,
        feasibility: feasibility_text,
        force_programs: programs.markdown,
        gait_map: gait_map.markdown,
        closed_loop: closed_loop.table,
        build: build(),
        figures,
    })
}

/// The one f64 walk at the input's dt: its rows, and the feasibility report that streamed
/// them (with the input's foot) with its text (verdicts, then the per-phase table).
struct WalkAtDt {
    samples: Vec<Sample<f64>>,
    feasibility: FeasibilityReport,
    feasibility_text: String,
}

/// Walks `plan` at the input's dt once, through its feasibility report ([`WalkAtDt`]).
fn walk_and_feasibility(plan: &WalkPlan<f64>, input: &WalkInput) -> Result<WalkAtDt, WalkError> {
    let mut samples = Vec::new();
    let feasibility = feasibility_with_rows(
        plan,
        input.dt.rational(),
        FootExtent::of(&input.foot),
        |_, s| {
            samples.push(s.clone());
            Ok::<(), WalkError>(())
        },
    )?;
    let mut text = Vec::new();
    write_verdicts(&mut text, &feasibility).expect("memory");
    text.push(b'\n');
    write_table(&mut text, &feasibility).expect("memory");
    Ok(WalkAtDt {
        samples,
        feasibility,
        feasibility_text: String::from_utf8(text).expect("UTF-8"),
    })
}

/// The parameters the certificate is of, as exact decimals.
fn parameter_lines(input: &WalkInput, forces: ForceLaw) -> Vec<(&'static str, String)> {
    let join = |e: Vec<(&'static str, Decimal)>| {
        e.iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let model = format!(
        "{} knee={}",
        join(input.model.entries()),
        input.model.knee.name()
    );
    let gait = format!("{} steps={}", join(input.gait.entries()), input.gait.steps);
    let side = |d: &Option<Decimal>| d.as_ref().map_or("-".to_string(), |d| d.to_string());
    vec![
        ("model", model),
        ("gait", gait),
        (
            "foot",
            format!(
                "heel={} toe={}",
                side(&input.foot.heel),
                side(&input.foot.toe)
            ),
        ),
        ("sampling", format!("dt={}", input.dt)),
        // The h of Eq. (1) is part of the model certified.
        ("forces", forces.name().to_string()),
        (
            "precision",
            format!("f64 against MPFR {CERTIFICATE_BITS} bits (ladder to 512)"),
        ),
    ]
}

/// The build: versions, precision, platform.
fn build() -> Vec<(&'static str, String)> {
    use gmp_mpfr_sys::{gmp, mpfr};
    vec![
        ("impactless", env!("CARGO_PKG_VERSION").to_string()),
        (
            "GMP",
            format!(
                "{}.{}.{}",
                gmp::VERSION,
                gmp::VERSION_MINOR,
                gmp::VERSION_PATCHLEVEL
            ),
        ),
        (
            "MPFR",
            format!(
                "{}.{}.{}",
                mpfr::VERSION_MAJOR,
                mpfr::VERSION_MINOR,
                mpfr::VERSION_PATCHLEVEL
            ),
        ),
        (
            "precision",
            format!("f64 (53-bit significand) and MPFR {CERTIFICATE_BITS} bits, correctly rounded; ladder 64, 113, 256, 512 bits"),
        ),
        (
            "platform",
            format!(
                "{} {} ({})",
                std::env::consts::ARCH,
                std::env::consts::OS,
                std::env::consts::FAMILY
            ),
        ),
    ]
}
