//! The certificate of a model (`impactless report`; spec/04-numerics.md §4.4): every
//! certified property of the exact model and gait of the input, measured when the report is
//! made, with its tolerance and the reason for the tolerance; the parameters with their
//! fingerprint, the program of motion, the errata, the drift and conditioning, the
//! feasibility diagnostics, the build and the figures. Rendering: [`super::certificate_render`].
//!
//! The properties are computed with the library's own functions (the same code the walk
//! uses); where a property needs h, with the chosen [`ForceLaw`], so that certifying the
//! printed Appendix h (errata E1, E2) shows the erratum's consequence: its energy identity
//! fails (spec/01-model.md §1.7).

use crate::analysis::conditioning::{matrix_conditioning, Matrix};
use crate::analysis::drift::{drift_report, DriftReport};
use crate::analysis::feasibility::{feasibility, write_table, write_verdicts, FootExtent};
use crate::app::input::InputOptions;
use crate::config::WalkInput;
use crate::failure::Failure;
use crate::figures::{all_figures, footprints, Figure, FigureInput};
use crate::inverse_dynamics::{control_torques, reaction_standing_leg};
use crate::linalg::Lu;
use crate::markdown::time_text;
use crate::model::{
    forces, forces_printed_appendix, input_matrix, mass_matrix, potential_gradient, Coords, Leg,
    Model, Reaction, N,
};
use crate::program::{complement, leg_rows, nominal_motion, program_targets, PhaseKind};
use crate::reference::{with_precision, Mp, DEFAULT_PRECISION};
use crate::report::golden::{fingerprint, render, Golden};
use crate::rng::SplitMix64;
use crate::sample::{column_names, values, Group};
use crate::scalar::{Decimal, Real};
use crate::walk::{evaluate_all, sample_times, Sample, WalkError, WalkPlan};
use rug::ops::Pow;
use rug::{Float, Integer, Rational};
use std::fmt;
use std::str::FromStr;

/// The h of Eq. (1) a certificate is made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceLaw {
    /// The derived h (spec/01-model.md §1.5): the normative model.
    Derived,
    /// The paper's printed Appendix h (errata E1, E2): kept to show its consequence.
    PrintedAppendix,
}

impl ForceLaw {
    /// Both, in the order of the `--forces` help.
    pub const ALL: [ForceLaw; 2] = [ForceLaw::Derived, ForceLaw::PrintedAppendix];

    /// The `--forces` value.
    pub fn name(self) -> &'static str {
        match self {
            ForceLaw::Derived => "derived",
            ForceLaw::PrintedAppendix => "printed-appendix",
        }
    }

    /// What the law is, for the report.
    pub fn describe(self) -> &'static str {
        match self {
            ForceLaw::Derived => "the derived h of spec/01-model.md §1.5",
            ForceLaw::PrintedAppendix => {
                "the paper's printed Appendix h (errata E1, E2; spec/errata.md)"
            }
        }
    }

    /// h(ẏ, y) of this law.
    pub fn h<S: Real>(self, model: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> Coords<S> {
        match self {
            ForceLaw::Derived => forces(model, y, yd),
            ForceLaw::PrintedAppendix => forces_printed_appendix(model, y, yd),
        }
    }
}

impl fmt::Display for ForceLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ForceLaw {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ForceLaw::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| format!("expected `derived` or `printed-appendix`, got `{s}`"))
    }
}

/// One certified property, measured when the report is made.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    /// What is certified, with its formula (also the verdict's name for it).
    pub name: &'static str,
    /// Where the property is stated, e.g. `spec/01-model.md §1.7`.
    pub spec: &'static str,
    /// The measured residual (relative unless the reason says otherwise).
    pub measured: f64,
    /// The largest measured value that passes.
    pub tolerance: f64,
    /// Why the tolerance has its size (one line).
    pub reason: String,
    /// Where the worst residual occurs.
    pub at: String,
    /// Whether `measured` ≤ `tolerance`.
    pub pass: bool,
}

impl Property {
    fn new(
        name: &'static str,
        spec: &'static str,
        (measured, at): (f64, String),
        tolerance: f64,
        reason: impl Into<String>,
    ) -> Property {
        Property {
            name,
            spec,
            measured,
            tolerance,
            reason: reason.into(),
            at,
            // NaN never passes.
            pass: measured <= tolerance,
        }
    }
}

/// A phase of the program of motion (spec/02-program-of-motion.md §2.6), times exact.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseRow {
    /// Phase name (`SS0`, `DS1`, …).
    pub name: String,
    /// Start time, s (exact).
    pub start: Decimal,
    /// End time, s (exact).
    pub end: Decimal,
    /// The standing leg.
    pub standing: Leg,
    /// Single or double support.
    pub kind: PhaseKind,
}

/// The program of motion: phases, periods and footprints.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Every phase of the walk, in order.
    pub phases: Vec<PhaseRow>,
    /// T0 (first and last step), T_s (single support), T_d (double support), s.
    pub t0: Decimal,
    /// Single-support period T_s, s (exact).
    pub t_s: Decimal,
    /// Double-support period T_d, s (exact).
    pub t_d: Decimal,
    /// Where each foot stands (leg, ankle x in m), in order of appearance.
    pub footprints: Vec<(Leg, f64)>,
}

/// The certificate.
pub struct Certificate {
    /// The h the properties use.
    pub forces: ForceLaw,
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

/// Precision of the reference the certificate measures against, bits.
pub const CERTIFICATE_BITS: u32 = DEFAULT_PRECISION;

/// Number of seeded random states of the energy identity.
pub const RANDOM_STATES: usize = 64;

/// Seed of the random states (fixed: the report is deterministic).
pub const SEED: u64 = 0x1992_0b5c_41e1_e7a5;

/// Resolves and validates `opts`, then makes the certificate of that walk for `forces`.
pub fn certificate(opts: &InputOptions, forces: ForceLaw) -> Result<Certificate, Failure> {
    certificate_with_progress(opts, forces, false)
}

/// As [`certificate`], with a spinner over the long stages on standard error when
/// `show_progress` (indicatif draws only on a terminal).
pub fn certificate_with_progress(
    opts: &InputOptions,
    forces: ForceLaw,
    show_progress: bool,
) -> Result<Certificate, Failure> {
    let input = crate::figures::prepare(opts)?;
    check_report_size(&input)?;
    check_law_and_program(&input.walk, forces)?;
    // The closed-loop section reads the file's gains: check them with the rest, up front.
    crate::simulation::output::check_scenarios(&input.walk.model, &input.walk.gait, &input.gains)?;
    certificate_of(&input, forces, show_progress)
}

/// Refuses the printed Appendix h with the ZMP blend: that certificate re-derives the paper's
/// force program (Eq. 19) under the printed law, and the blend has no printed counterpart.
pub fn check_law_and_program(
    input: &WalkInput,
    forces: ForceLaw,
) -> Result<(), crate::failure::BadInput> {
    if forces != ForceLaw::Derived
        && input.gait.force.kind == crate::force_program::ForceProgramKind::ZmpBlend
    {
        return Err(crate::failure::BadInput(format!(
            "the certificate of the {} h re-derives the paper's force program (Eq. 19) under that law; \
             it is not defined for force_program = \"zmp-blend\" (certify the blend with the derived h)",
            forces.name()
        )));
    }
    Ok(())
}

/// Most rows of a report's walk at its `--dt` (a resource limit: the drift ladder, up to 512
/// bits, and the properties hold every row, ≈ 41 kB a row measured; README "impactless
/// report"). The default walk has 351 rows, at dt = 0.001 s 3411.
pub const MAX_REPORT_ROWS: u64 = 5_000;

/// Refuses a walk whose rows at `--dt` exceed [`MAX_REPORT_ROWS`] (before anything is
/// computed).
pub fn check_report_size(input: &FigureInput) -> Result<(), crate::failure::BadInput> {
    let walk = &input.walk;
    let rows = crate::validation::row_count(&walk.gait, walk.dt.rational());
    if rows > MAX_REPORT_ROWS {
        return Err(crate::failure::BadInput(format!(
            "the report holds every row of its walk: dt = {} s gives {rows} rows ({} steps), \
             over the report's limit of {MAX_REPORT_ROWS}; take a larger --dt or fewer steps",
            walk.dt, walk.gait.steps
        )));
    }
    Ok(())
}

/// The certificate of `input` ([`crate::figures::prepare`], [`check_report_size`]) for
/// `forces`; the closed loop (table and figure) with the input's `[feedback]` gains.
pub fn certificate_of(
    prepared: &FigureInput,
    forces: ForceLaw,
    show_progress: bool,
) -> Result<Certificate, Failure> {
    let input = &prepared.walk;
    let stage = Stages::new(show_progress);
    stage.set("drift against the MPFR reference (64…512 bits)");
    // The drift report draws its own bars (one per precision); the spinner waits meanwhile.
    let drift = stage.0.suspend(|| {
        let bars = crate::app::progress::Bars::new(show_progress, "");
        drift_report(input, CERTIFICATE_BITS, &bars)
    })?;
    stage.set("figures");
    let figures = all_figures(input, &prepared.gains, CERTIFICATE_BITS)?;
    stage.set("walk, program and properties");
    let times = sample_times(
        &crate::program::Timeline::new(&input.gait),
        input.dt.rational(),
    );
    let plan = WalkPlan::<f64>::new(&input.model, &input.gait)?;
    let samples = evaluate_all(&plan, &times)?;
    let properties = properties(input, &plan, &samples, &drift, forces)?;
    stage.set("feasibility");
    let report = feasibility(&plan, input.dt.rational(), FootExtent::of(&input.foot))?;
    let mut text = Vec::new();
    write_verdicts(&mut text, &report).expect("memory");
    text.push(b'\n');
    write_table(&mut text, &report).expect("memory");
    stage.set("force programs side by side");
    let (force_programs, cop_figure) = force_programs(input, &report)?;
    let mut figures = figures;
    figures.push(cop_figure);
    stage.set("closed loop: every scenario with and without feedback");
    let closed_loop =
        crate::simulation::output::scenario_table(&input.model, &input.gait, &prepared.gains)
            .map_err(|e| Failure::Drawing(e.to_string()))?;
    stage.set("errata");
    let errata_h = render(Golden::Errata, &input.model, &input.gait)?;
    stage.finish();
    let parameters = parameter_lines(input, forces);
    Ok(Certificate {
        forces,
        fingerprint: fingerprint(&parameters),
        parameters,
        program: program(&plan, &samples),
        properties,
        errata: ERRATA,
        errata_h,
        drift,
        feasibility: String::from_utf8(text).expect("UTF-8"),
        force_programs,
        closed_loop,
        build: build(),
        figures,
    })
}

/// The figures of the certificate beyond `impactless plot`'s ([`crate::figures::FILES`]).
pub const CERTIFICATE_FIGURES: [&str; 1] = ["cop_programs.svg"];

/// The example foot of the force-program comparison when the input gives none, m (README
/// "Ground feasibility").
pub const EXAMPLE_FOOT: (f64, f64) = (0.05, 0.15);

/// Both force programs on the walk of `input` (spec/03 §3.13): a Markdown table of what the
/// feasibility report measures for each, and the CoP figure of both. The foot is the input's,
/// or [`EXAMPLE_FOOT`]; `configured` is the feasibility report already made of the input's
/// own program with the input's foot, reused where the comparison needs that same report.
fn force_programs(
    input: &WalkInput,
    configured: &crate::analysis::feasibility::FeasibilityReport,
) -> Result<(String, crate::figures::Figure), Failure> {
    use crate::force_program::ForceProgramKind;
    use crate::walk::{stream_samples, SampleTimes};
    let given = FootExtent::of(&input.foot);
    let foot = if given.is_given() {
        given
    } else {
        FootExtent {
            heel: Some(EXAMPLE_FOOT.0),
            toe: Some(EXAMPLE_FOOT.1),
        }
    };
    let mut md = format!(
        "The paper's Eq. (19) against the ZMP blend ({}), on this walk with a foot {} m behind and {} m ahead of the ankle{}. Landing CoP: at the first loaded instant after touchdown; trailing CoP: at the last before lift-off (m ahead of the ankle).\n\n",
        input.gait.force.blend_words().join(", "),
        foot.heel.unwrap_or(0.0),
        foot.toe.unwrap_or(0.0),
        if given.is_given() { "" } else { " (an example: the input gives none)" }
    );
    md.push_str("| force program | landing CoP 1 µs after touchdown | first loaded landing CoP | trailing CoP at lift-off | CoP off the foot in double support ms | of it, with loads no moment sharing carries ms | in single support ms (the CoP is the ZMP) | min F_y N | max abs(F_x)/F_y |\n|---|---|---|---|---|---|---|---|---|\n");
    let fine = rug::Rational::from(crate::figures::FIGURE_DT);
    let mut walks = Vec::new();
    for kind in ForceProgramKind::ALL {
        let mut gait = input.gait.clone();
        gait.force.kind = kind;
        let plan = WalkPlan::<f64>::new(&input.model, &gait)?;
        let made;
        let r = if given.is_given() && kind == input.gait.force.kind {
            configured
        } else {
            made = feasibility(&plan, input.dt.rational(), foot)?;
            &made
        };
        let td = r.touchdowns.first();
        let probe = td
            .and_then(|t| t.probes.iter().find(|p| p.after == 1e-6))
            .and_then(|p| p.cop)
            .map_or("unloaded".into(), |c| format!("{c:.4}"));
        let first = |role| {
            r.feet
                .iter()
                .find(|f| f.role == role && f.phase.starts_with("DS"))
        };
        let landing = first(crate::analysis::feasibility::Role::Standing)
            .and_then(|f| f.first_loaded)
            .map_or("-".into(), |e| format!("{:.4}", e.value));
        let trailing = first(crate::analysis::feasibility::Role::Managed)
            .and_then(|f| f.last_loaded)
            .map_or("-".into(), |e| format!("{:.4}", e.value));
        let [program, forced, motion] = r.time_outside_by_cause();
        let min_fy = r
            .feet
            .iter()
            .map(|f| f.min_fy.value)
            .fold(f64::INFINITY, f64::min);
        let friction = r.max_friction().map_or(0.0, |(_, e)| e.value);
        md.push_str(&format!(
            "| {} | {probe} | {landing} | {trailing} | {:.1} | {:.1} | {:.1} | {min_fy:.3e} | {friction:.4} |\n",
            kind.name(),
            (program + forced) * 1e3,
            forced * 1e3,
            motion * 1e3,
        ));
        let bound = crate::validation::row_count(&gait, &fine)
            .to_u64()
            .unwrap_or(u64::MAX);
        let mut thinning = crate::figures::Thinning::new(&plan, bound);
        stream_samples(&plan, SampleTimes::new(&plan.timeline, &fine), |_, s| {
            thinning.add(s);
            Ok::<(), WalkError>(())
        })?;
        let samples = thinning.finish();
        walks.push((kind.name(), plan, samples));
    }
    md.push_str("\nIn single support the standing foot's CoP is the whole-body ZMP whatever the program; before lift-off the landing foot's must reach it (spec/03 §3.13, spec/05 §5.2; `walk --feasibility` gives every excursion).\n");
    let figure = crate::figures::force_programs_cop(
        &walks
            .iter()
            .map(|(n, p, s)| (*n, p, s.as_slice()))
            .collect::<Vec<_>>(),
        foot,
    )
    .map_err(|e| Failure::Drawing(e.to_string()))?;
    Ok((md, figure))
}

/// A spinner naming the stage in progress (hidden when not asked for).
struct Stages(indicatif::ProgressBar);

impl Stages {
    fn new(show: bool) -> Stages {
        if !show {
            return Stages(indicatif::ProgressBar::hidden());
        }
        let bar = indicatif::ProgressBar::new_spinner();
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} certificate: {msg} ({elapsed})")
                .expect("static template"),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        Stages(bar)
    }
    fn set(&self, msg: &'static str) {
        self.0.set_message(msg);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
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

fn program(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> Program {
    let d = |q: Rational| Decimal::from_rational(q);
    let phases = plan
        .timeline
        .phases
        .iter()
        .map(|p| PhaseRow {
            name: p.name(),
            start: d(p.start.clone()),
            end: d(p.end()),
            standing: p.standing,
            kind: p.kind,
        })
        .collect();
    let first = &plan.timeline.phases[0];
    let ss = plan
        .timeline
        .phases
        .iter()
        .find(|p| p.kind == PhaseKind::Single && p.index > 0);
    let ds = plan
        .timeline
        .phases
        .iter()
        .find(|p| p.kind == PhaseKind::Double);
    Program {
        phases,
        t0: d(first.duration.clone()),
        t_s: ss.map_or_else(|| d(Rational::new()), |p| d(p.duration.clone())),
        t_d: ds.map_or_else(|| d(Rational::new()), |p| d(p.duration.clone())),
        footprints: footprints(plan, samples),
    }
}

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

// ---------------------------------------------------------------------------------------------
// The properties.

fn at_sample(plan: &WalkPlan<f64>, s: &Sample<f64>) -> String {
    format!(
        "t = {} s ({})",
        time_text(s.t),
        plan.timeline.phases[s.phase].name()
    )
}

/// The largest of `items` (value, where); 0 at "—" when there are none.
fn worst(items: impl IntoIterator<Item = (f64, String)>) -> (f64, String) {
    items
        .into_iter()
        .fold((0.0, "—".to_string()), |acc, (v, at)| {
            // NaN is the worst of all.
            if v > acc.0 || (v.is_nan() && !acc.0.is_nan()) {
                (v, at)
            } else {
                acc
            }
        })
}

fn amax<const R: usize>(v: &nalgebra::SVector<f64, R>) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn properties(
    input: &WalkInput,
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    drift: &DriftReport,
    law: ForceLaw,
) -> Result<Vec<Property>, WalkError> {
    let eps = f64::EPSILON;
    let law_dynamics: Vec<LawDynamics> = samples
        .iter()
        .map(|s| law_dynamics(plan, s, law))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();

    // Energy identity at the walk's states and at seeded random states (256 bits).
    let (walk_energy, random_energy) = with_precision(CERTIFICATE_BITS, || {
        let model = input.model.to_model::<Mp>();
        let walk = worst(samples.iter().map(|s| {
            let m = &s.state.motion;
            (
                energy_residual(law, &model, &lift(&m.y), &lift(&m.yd)),
                at_sample(plan, s),
            )
        }));
        let mut rng = SplitMix64::new(SEED);
        let random = worst((0..RANDOM_STATES).map(|i| {
            let (y, yd) = random_state(&mut rng);
            (
                energy_residual(law, &model, &lift(&y), &lift(&yd)),
                format!("random state {i} (seed {SEED:#x})"),
            )
        }));
        (walk, random)
    });
    let energy_reason = "256-bit central differences of M along ẏ (δ = 1e-25): truncation δ²·|∂³M| ≈ 1e-48, roundoff ε₂₅₆/δ ≈ 1e-52 of the power scale; a wrong term of h shows at ≥ 1e-3";
    out.push(Property::new(
        "energy identity ẏᵀh + ½ẏᵀṀẏ + ∂V/∂y·ẏ = 0 at the walk's states",
        "spec/01-model.md §1.7",
        walk_energy,
        1e-40,
        energy_reason,
    ));
    out.push(Property::new(
        "energy identity at 64 seeded random states (|x_H|, |y_H| ≤ 1 m, |θ| ≤ π, |ẏ| ≤ 5)",
        "spec/01-model.md §1.7",
        random_energy,
        1e-40,
        energy_reason,
    ));

    // D_c C_cᵀ = 0 along the walk.
    out.push(Property::new(
        "D_c C_cᵀ = 0 along the walk (max entry)",
        "spec/02-program-of-motion.md §2.3",
        worst(samples.iter().map(|s| {
            let m = &s.state.motion;
            let standing = plan.standing(s.phase);
            let prod = complement(&plan.model, &m.y, standing)
                * leg_rows(&m.c, standing).transpose();
            (prod.amax(), at_sample(plan, s))
        })),
        4.0 * eps,
        "each entry is −l cos θ·1 + 1·l cos θ of the same rounded products (l ≤ 0.35): a few ulps, absolute",
    ));

    // Eq. (6) + (9) satisfy the full equation of motion (3).
    let kappa_s = worst(samples.iter().map(|s| {
        let m = &s.state.motion;
        let k = matrix_conditioning(&plan.model, &m.y, &m.c, plan.standing(s.phase))
            [Matrix::CcMinvCct as usize]
            .unwrap_or(f64::INFINITY);
        (k, at_sample(plan, s))
    }));
    out.push(Property::new(
        "Eqs. (6), (9) satisfy the full equation of motion (3): M ÿ − h − Bᵀτ − C_cᵀλ_c − C_bᵀλ_b = 0",
        "spec/03-inverse-dynamics.md §3.5",
        worst(
            samples
                .iter()
                .zip(&law_dynamics)
                .map(|(s, d)| (equation_of_motion_residual(plan, s, d), at_sample(plan, s))),
        ),
        eps * kappa_s.0,
        format!(
            "ε·κ₁(C_c M⁻¹ C_cᵀ), κ₁ = {:.1} measured at {}: the Schur solve's backward error ε amplified into λ_c; relative to the largest term",
            kappa_s.0, kappa_s.1
        ),
    ));

    // Continuity of τ, λ, ÿ at every switch.
    out.push(Property::new(
        "continuity of τ, λ, ÿ at every switch (relative to each column's peak)",
        "spec/03-inverse-dynamics.md §3.7",
        continuity(plan, samples, &law_dynamics),
        1e-9,
        "the issue's bound: far above f64 rounding of the two one-sided evaluations (~1e-14), far below a missing term of Eq. (19) or c₀ (O(1))",
    ));

    // Static check at t = 0.
    let s0 = &samples[0];
    let d0 = &law_dynamics[0];
    let standing = plan.standing(0);
    let weight = plan.model.mass * plan.model.g;
    let k0 = matrix_conditioning(
        &plan.model,
        &s0.state.motion.y,
        &s0.state.motion.c,
        standing,
    )[Matrix::CcMinvCct as usize]
        .unwrap_or(f64::INFINITY);
    let l = d0.reactions[standing.index()];
    let other = d0.reactions[standing.other().index()];
    out.push(Property::new(
        "static check at t = 0: F_y = m g and F_x = 0 on the standing foot, the other reaction zero (relative to m g)",
        "spec/03-inverse-dynamics.md §3.8",
        (
            ((l[1] - weight).abs().max(l[0].abs()).max(amax(&other))) / weight,
            format!("t = 0 s, standing foot {}, m g = {weight} N", standing.name()),
        ),
        eps * k0,
        format!("ε·κ₁(C_c M⁻¹ C_cᵀ) with κ₁ = {k0:.1} at t = 0: the Schur solve of Eq. (6) at rest"),
    ));

    // Managed leg's reaction exactly 0 at lift-off.
    out.push(Property::new(
        "managed leg's reaction exactly 0 at lift-off (end of every double support, Eq. 19)",
        "spec/03-inverse-dynamics.md §3.6",
        worst(samples.iter().zip(&law_dynamics).filter_map(|(s, d)| {
            let phase = &plan.timeline.phases[s.phase];
            let managed = phase.managed()?;
            let end = <f64 as Real>::from_rational(&phase.duration);
            (s.t_local == end).then(|| (amax(&d.reactions[managed.index()]), at_sample(plan, s)))
        })),
        0.0,
        "exact: 1 + cos π = 0 in every precision, so λ_b(T_d) is an exact zero",
    ));

    // The walk ends at rest.
    let last = samples.last().expect("rows");
    let peak = |f: &dyn Fn(&Sample<f64>) -> f64| samples.iter().map(f).fold(0.0f64, f64::max);
    let v_peak = peak(&|s| amax(&s.state.motion.yd));
    let a_peak = peak(&|s| amax(&s.state.motion.ydd));
    out.push(Property::new(
        "the walk ends at rest: ẏ and ÿ at the last row (relative to their peaks)",
        "spec/02-program-of-motion.md §2.6",
        (
            (amax(&last.state.motion.yd) / v_peak).max(amax(&last.state.motion.ydd) / a_peak),
            at_sample(plan, last),
        ),
        1e-14,
        "the stop step ends with ẋ_H = ẍ_H = 0 and the swing ankle at rest: what remains is the rounding of the programs at t* = T0 (a few ulps)",
    ));

    // ẏ_n and ÿ_n against 256-bit central differences of the program (E9).
    out.push(Property::new(
        "ẏ_n, ÿ_n equal 256-bit central differences of y_n, ẏ_n (δ = 1e-20; independent check of c₀, erratum E9)",
        "spec/02-program-of-motion.md §2.4",
        program_differences(input)?,
        1e-30,
        "truncation δ² = 1e-40 times third derivatives ≤ 1e3, roundoff ε₂₅₆/δ ≈ 1e-57; a missing c₀ term shows at O(1)",
    ));

    // f64 against the reference, and the reference against itself.
    let w = drift.worst.as_ref();
    out.push(Property::new(
        "f64 agrees with the 256-bit MPFR reference (every column, relative to its peak)",
        "spec/04-numerics.md §4.4",
        w.map_or((f64::NAN, "—".into()), |c| {
            (c.max_rel, format!("{} at t = {} s ({})", c.column, c.t, c.phase))
        }),
        1e-11,
        format!(
            "ε·κ₁(C)·κ₁(C_c M⁻¹ C_cᵀ) = {:.2e} on this walk (7.5e-12 on the paper's): the rounding of Eq. (8) amplified by the Schur solve of Eq. (6)",
            eps * drift.conditioning[Matrix::C].max * drift.conditioning[Matrix::CcMinvCct].max
        ),
    ));
    let rung = drift
        .ladder
        .iter()
        .find(|r| r.bits_low == CERTIFICATE_BITS && r.bits_high == 2 * CERTIFICATE_BITS);
    out.push(Property::new(
        "the 256-bit reference agrees with 512 bits (every column, relative to its peak)",
        "spec/04-numerics.md §4.4",
        rung.and_then(|r| r.worst.as_ref())
            .map_or((f64::NAN, "—".into()), |c| {
                (c.max_rel, format!("{} at t = {} s ({})", c.column, c.t, c.phase))
            }),
        1e-70,
        "2⁻²⁵⁶ ≈ 8.6e-78 amplified by κ₁(C)·κ₁(C_c M⁻¹ C_cᵀ) (≤ 1e5 on validated walks) stays below 1e-72: 1e-70 leaves two digits",
    ));
    Ok(out)
}

/// τ, λ of the walk for the chosen law: the walk's own for the derived h; for another law
/// τ and λ_c of that h, and the force program of the managed leg from that law's λ_b0
/// (spec/03-inverse-dynamics.md §3.6).
struct LawDynamics {
    h: Coords<f64>,
    tau: crate::model::Torques<f64>,
    reactions: [Reaction<f64>; 2],
}

fn law_dynamics(
    plan: &WalkPlan<f64>,
    s: &Sample<f64>,
    law: ForceLaw,
) -> Result<LawDynamics, WalkError> {
    let m = &s.state.motion;
    let h = law.h(&plan.model, &m.y, &m.yd);
    if law == ForceLaw::Derived {
        return Ok(LawDynamics {
            h,
            tau: s.state.tau,
            reactions: s.state.reactions,
        });
    }
    let phase = &plan.timeline.phases[s.phase];
    let lambda_b = match phase.managed() {
        Some(managed) => {
            // λ_b0 of this law: its Eq. (6) at the end of the preceding SS phase.
            let prev = s.phase - 1;
            let end = plan.state(prev, &plan.programs[prev].duration)?;
            let at_end = Sample {
                phase: prev,
                t: 0.0,
                t_local: plan.programs[prev].duration,
                state: end,
            };
            let l0 = law_dynamics(plan, &at_end, law)?.reactions[managed.index()];
            crate::force_program::cosine_law(&l0, &s.t_local, &plan.programs[s.phase].duration)
        }
        None => Reaction::zeros(),
    };
    let err = |what: &'static str| WalkError {
        phase: phase.name(),
        t: s.t,
        cause: crate::walk::WalkErrorCause::Singular(what),
    };
    let standing = phase.standing;
    let managed_force = leg_rows(&m.c, standing.other()).transpose() * lambda_b;
    let mass = mass_matrix(&plan.model, &m.y);
    let b_t = input_matrix::<f64>().transpose();
    let d_c = complement(&plan.model, &m.y, standing);
    let tau = control_torques(&d_c, &b_t, &mass, &h, &m.ydd, &managed_force)
        .map_err(|_| err("D_c Bᵀ"))?;
    let applied = h + b_t * tau + managed_force;
    let lu = Lu::new(mass).map_err(|_| err("M"))?;
    let c_c0 = m.c0.fixed_rows::<3>(3 + 3 * standing.index()).into_owned();
    let lambda_c = reaction_standing_leg(&lu, &leg_rows(&m.c, standing), &c_c0, &applied)
        .map_err(|_| err("C_c M⁻¹ C_cᵀ"))?;
    let mut reactions = [Reaction::zeros(), Reaction::zeros()];
    reactions[standing.index()] = lambda_c;
    reactions[standing.other().index()] = lambda_b;
    Ok(LawDynamics { h, tau, reactions })
}

/// max |M ÿ − h − Bᵀτ − Σ C_iᵀλ_i| relative to the largest of the terms.
fn equation_of_motion_residual(plan: &WalkPlan<f64>, s: &Sample<f64>, d: &LawDynamics) -> f64 {
    let m = &s.state.motion;
    let inertia = mass_matrix(&plan.model, &m.y) * m.ydd;
    let torque = input_matrix::<f64>().transpose() * d.tau;
    let mut reaction = Coords::<f64>::zeros();
    for leg in Leg::BOTH {
        reaction += leg_rows(&m.c, leg).transpose() * d.reactions[leg.index()];
    }
    let res = inertia - d.h - torque - reaction;
    let scale = [amax(&inertia), amax(&d.h), amax(&torque), amax(&reaction)]
        .into_iter()
        .fold(0.0, f64::max);
    amax(&res) / scale
}

/// The largest jump of ÿ, τ, λ (the law's) between the two rows of a switch, relative to
/// each column's peak over the walk.
fn continuity(plan: &WalkPlan<f64>, samples: &[Sample<f64>], law: &[LawDynamics]) -> (f64, String) {
    let names = column_names();
    let cols: Vec<usize> = [Group::Ydd, Group::Tau, Group::Lambda]
        .into_iter()
        .flat_map(Group::columns)
        .collect();
    let row = |i: usize| -> Vec<f64> {
        let mut v: Vec<f64> = values(&samples[i].state).copied().collect();
        let d = &law[i];
        v[Group::Tau.columns()].copy_from_slice(d.tau.as_slice());
        let l = Group::Lambda.columns().start;
        v[l..l + 3].copy_from_slice(d.reactions[0].as_slice());
        v[l + 3..l + 6].copy_from_slice(d.reactions[1].as_slice());
        v
    };
    let rows: Vec<Vec<f64>> = (0..samples.len()).map(row).collect();
    let peaks: Vec<f64> = (0..names.len())
        .map(|c| rows.iter().fold(0.0f64, |m, r| m.max(r[c].abs())))
        .collect();
    worst((1..samples.len()).flat_map(|i| {
        let (a, b) = (&samples[i - 1], &samples[i]);
        let switch = a.t == b.t && a.phase != b.phase;
        let (ra, rb) = (&rows[i - 1], &rows[i]);
        let cols = &cols;
        let peaks = &peaks;
        let names = &names;
        cols.iter().filter(move |_| switch).map(move |&c| {
            let jump = (ra[c] - rb[c]).abs();
            let rel = if peaks[c] > 0.0 {
                jump / peaks[c]
            } else {
                jump
            };
            (
                rel,
                format!(
                    "{} at t = {} s ({} → {})",
                    names[c],
                    time_text(b.t),
                    plan.timeline.phases[a.phase].name(),
                    plan.timeline.phases[b.phase].name()
                ),
            )
        })
    }))
}

/// Ṁ ẏ by central differences of M along ẏ (δ = 1e-25), then the relative residual of the
/// energy identity: |ẏᵀh + ½ẏᵀṀẏ + ∂V/∂y·ẏ| / Σ|terms| (0 at rest).
fn energy_residual(law: ForceLaw, model: &Model<Mp>, y: &Coords<Mp>, yd: &Coords<Mp>) -> f64 {
    let delta = Mp::from_rational(&Rational::from((
        Integer::from(1),
        Integer::from(10).pow(25),
    )));
    let step = |sign: i32| {
        Coords::<Mp>::from_fn(|i, _| {
            y[i].clone() + Mp::from_int(sign) * delta.clone() * yd[i].clone()
        })
    };
    let dm = mass_matrix(model, &step(1)) - mass_matrix(model, &step(-1));
    let two_delta = Mp::from_int(2) * delta;
    let md_yd = Coords::<Mp>::from_fn(|i, _| {
        (0..N).fold(Mp::zero(), |acc, j| {
            acc + dm[(i, j)].clone() * yd[j].clone()
        }) / two_delta.clone()
    });
    let h = law.h(model, y, yd);
    let dv = potential_gradient(model, y);
    let half = Mp::one() / Mp::from_int(2);
    let mut res = Mp::zero();
    let mut scale = Mp::zero();
    for k in 0..N {
        for term in [
            yd[k].clone() * h[k].clone(),
            half.clone() * yd[k].clone() * md_yd[k].clone(),
            dv[k].clone() * yd[k].clone(),
        ] {
            scale += term.abs();
            res += term;
        }
    }
    let scale = scale.to_f64();
    if scale == 0.0 {
        return 0.0;
    }
    res.abs().to_f64() / scale
}

use num_traits::{One, Zero};

/// An f64 vector lifted exactly to the MPFR precision in force.
fn lift(v: &Coords<f64>) -> Coords<Mp> {
    Coords::<Mp>::from_fn(|i, _| Mp(Float::with_val(crate::reference::precision(), v[i])))
}

/// A random state: x_H, y_H in [−1, 1] m, angles in [−π, π], rates in [−5, 5].
fn random_state(rng: &mut SplitMix64) -> (Coords<f64>, Coords<f64>) {
    let y = Coords::<f64>::from_fn(|i, _| {
        let u = rng.symmetric_unit();
        if i < 2 {
            u
        } else {
            u * std::f64::consts::PI
        }
    });
    let yd = Coords::<f64>::from_fn(|_, _| 5.0 * rng.symmetric_unit());
    (y, yd)
}

/// The largest relative difference between ẏ_n (ÿ_n) and the 256-bit central difference of
/// y_n (ẏ_n) of the program, at a quarter, half and three quarters of every phase; relative
/// to the peak |ẏ| (|ÿ|) of those instants.
fn program_differences(input: &WalkInput) -> Result<(f64, String), WalkError> {
    with_precision(CERTIFICATE_BITS, || {
        let model = input.model.to_model::<Mp>();
        let timeline = crate::program::Timeline::new(&input.gait);
        let programs = timeline.programs::<Mp>(&input.gait);
        let delta = Rational::from((Integer::from(1), Integer::from(10).pow(20)));
        let mut rows = Vec::new();
        for (p, (phase, prog)) in timeline.phases.iter().zip(&programs).enumerate() {
            for q in [(1, 4), (1, 2), (3, 4)] {
                let t = &phase.duration * Rational::from(q);
                let motion_at = |t: &Rational| {
                    nominal_motion(&model, &program_targets(prog, &Mp::from_rational(t))).map_err(
                        |e| WalkError {
                            phase: phase.name(),
                            t: (Rational::from(&phase.start + t)).to_f64(),
                            cause: crate::walk::WalkErrorCause::Kinematics(e),
                        },
                    )
                };
                let mid = motion_at(&t)?;
                let plus = motion_at(&Rational::from(&t + &delta))?;
                let minus = motion_at(&Rational::from(&t - &delta))?;
                let two_delta = Mp::from_rational(&Rational::from(&delta * 2u32));
                let at = format!(
                    "t = {} s ({})",
                    time_text(Rational::from(&phase.start + &t).to_f64()),
                    phase.name()
                );
                let mut dv = 0.0f64;
                let mut da = 0.0f64;
                let mut pv = 0.0f64;
                let mut pa = 0.0f64;
                for i in 0..N {
                    let v = (plus.y[i].clone() - minus.y[i].clone()) / two_delta.clone();
                    let a = (plus.yd[i].clone() - minus.yd[i].clone()) / two_delta.clone();
                    dv = dv.max((v - mid.yd[i].clone()).abs().to_f64());
                    da = da.max((a - mid.ydd[i].clone()).abs().to_f64());
                    pv = pv.max(mid.yd[i].abs().to_f64());
                    pa = pa.max(mid.ydd[i].abs().to_f64());
                }
                rows.push((p, dv, da, pv, pa, at));
            }
        }
        let pv = rows.iter().fold(0.0f64, |m, r| m.max(r.3));
        let pa = rows.iter().fold(0.0f64, |m, r| m.max(r.4));
        Ok(worst(rows.into_iter().flat_map(|(_, dv, da, _, _, at)| {
            [
                (dv / pv, format!("ẏ_n at {at}")),
                (da / pa, format!("ÿ_n at {at}")),
            ]
        })))
    })
}
