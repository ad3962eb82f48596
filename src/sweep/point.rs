//! One point of a sweep (spec/05 §5.3): the configuration with the point's values, its
//! validation (the same messages `walk` gives), and the figures of the walk read off the
//! summary and the feasibility report `walk --summary` prints, and off the drift report.

use super::grid::{assign, Value};
use super::work::PositiveWork;
use crate::analysis::drift::drift_report;
use crate::analysis::feasibility::FeasibilityReport;
use crate::config::{Config, Param, Precision, RowLimit, Source, WalkInput};
use crate::failure::Failure;
use crate::model::DEFAULT_SOLE;
use crate::report::PhaseSummary;
use crate::report::{summarize_programs, WalkJob, WalkOutput};
use crate::validation::{check_parameters_of, measure_walk, Checks, Scope};
use crate::walk::WalkPlan;

/// What every point of a sweep is computed with beyond its configuration.
#[derive(Clone, Copy, Debug)]
pub struct PointOptions {
    /// The row limit of the walks (as `walk --max-rows`).
    pub limit: RowLimit,
    /// The torque limit of the feasible region, N·m (`None`: torques are not limited).
    pub tau_max: Option<f64>,
    /// The drift report against this many bits, at the points that get one.
    pub drift_bits: Option<u32>,
}

/// The figures of a valid point's walk.
#[derive(Clone, Debug, PartialEq)]
pub struct Figures {
    /// The walk's duration t_end, s.
    pub duration: f64,
    /// max |τ_j| over the walk's rows, per joint (order of `TORQUE_NAMES`), N·m.
    pub max_tau: [f64; 6],
    /// Where each first occurs, s.
    pub max_tau_t: [f64; 6],
    /// Positive mechanical work of the six joints over the walk, J.
    pub work: f64,
    /// Cost of transport W⁺ / (m g Δx_H).
    pub cost_of_transport: f64,
    /// Largest F_y of either foot over the walk's rows, N.
    pub max_fy: f64,
    /// Smallest F_y of a loaded foot over the feasibility report's instants, N.
    pub min_fy: f64,
    /// Whether the ground never pulls (the report's `pulling` is empty).
    pub fy_ok: bool,
    /// The largest friction ratio |F_x|/F_y and its time (`None`: never loaded).
    pub max_friction: Option<(f64, f64)>,
    /// μ of `[ground]`.
    pub mu: f64,
    /// Time with a CoP off its foot, s, by cause: the force program's, the lift-off ZMP's,
    /// the motion's (`FeasibilityReport::time_outside_by_cause`).
    pub cop_off: [f64; 3],
    /// Whether a foot extent was given (otherwise the CoP is not measured against a foot).
    pub foot_given: bool,
    /// The worst κ₁ of C, D_cBᵀ, M, C_cM⁻¹C_cᵀ along the walk (validation's).
    pub kappa: [f64; 4],
    /// The f64 drift: worst relative difference and its column (points that get one).
    pub drift: Option<(f64, String)>,
    /// The torque limit the point was judged against.
    pub tau_max: Option<f64>,
    /// The same conditions over the steady steps alone (see [`Steady`]).
    pub steady: Steady,
    /// The sole every loaded CoP of the walk is on: (heel, toe) = (max(0, −min CoP),
    /// max(0, max CoP)) over the report's loaded instants, m. The CoP never leaves a foot
    /// [−heel′, toe′] iff heel′ ≥ heel and toe′ ≥ toe (the excursions are found at the same
    /// instants): the foot that makes the walk feasible (spec/05 §5.3).
    pub sole_needed: (f64, f64),
}

/// The figures of the feasible region over the **steady steps**: every phase of the walk but
/// the first (SS0, the start from rest) and the last (the stop step), whose CoP the motion
/// alone puts off a short foot whatever the force program (spec/05 §5.3). Reduced from the
/// same per-phase figures as the whole walk's (the summary's phase peaks, the feasibility
/// report's feet and excursions).
#[derive(Clone, Debug, PartialEq)]
pub struct Steady {
    /// max |τ_j| over the steady phases' rows, N·m.
    pub max_tau: [f64; 6],
    /// Whether no loaded foot of a steady phase pulls.
    pub fy_ok: bool,
    /// The largest friction ratio of a steady phase (`None`: never loaded).
    pub max_friction: Option<f64>,
    /// Time with a CoP off its foot in the steady phases, s.
    pub cop_off: f64,
    /// The sole the steady phases' CoPs need (see [`Figures::sole_needed`]).
    pub sole_needed: (f64, f64),
}

impl Figures {
    /// Whether the walk is in the feasible region: the ground pushes, friction ≤ μ, the CoP
    /// stays on the foot, |τ| ≤ τ_max (spec/05 §5.3). `None` without a foot extent (the CoP
    /// condition cannot be judged).
    pub fn feasible(&self) -> Option<bool> {
        if !self.foot_given {
            return None;
        }
        let cop = self.cop_off.iter().sum::<f64>() == 0.0;
        Some(cop && self.ground_and_torque())
    }

    /// The conditions of [`Figures::feasible`] but the CoP's: the ground pushes, friction
    /// ≤ μ, |τ| ≤ τ_max (judged with or without a foot extent).
    pub fn ground_and_torque(&self) -> bool {
        let friction = self.max_friction.is_none_or(|(f, _)| f <= self.mu);
        self.fy_ok && friction && self.torque_within(&self.max_tau)
    }

    /// Whether the steady steps alone are in the feasible region (the four conditions of
    /// [`Figures::feasible`] over [`Steady`]'s phases).
    pub fn feasible_steady(&self) -> Option<bool> {
        if !self.foot_given {
            return None;
        }
        let s = &self.steady;
        let friction = s.max_friction.is_none_or(|f| f <= self.mu);
        Some(s.fy_ok && friction && s.cop_off == 0.0 && self.torque_within(&s.max_tau))
    }

    fn torque_within(&self, max_tau: &[f64; 6]) -> bool {
        self.tau_max
            .is_none_or(|lim| max_tau.iter().all(|t| *t <= lim))
    }
}

/// What became of a point.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Validation refused it: every problem, as `walk` prints them (one per entry).
    Invalid(Vec<String>),
    /// It passed validation and the computation failed (as `walk`'s exit status 3).
    Failed(String),
    /// The walk's figures.
    Walk(Box<Figures>),
}

/// One row of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// The point's index in the grid.
    pub point: u64,
    /// The texts of the varied keys' values, in axis order.
    pub values: Vec<String>,
    /// Its verdict and figures.
    pub outcome: Outcome,
}

/// The row of point `point`: `base` with `assignments` (each key's value, set from the
/// source `source(key)`), validated for a walk, and the figures of its f64 walk; the drift
/// against `options.drift_bits` when `with_drift`.
pub fn sweep_point(
    base: &Config,
    assignments: &[(&'static Param, Value, String)],
    source: &dyn Fn(&'static Param) -> Source,
    point: u64,
    options: &PointOptions,
    with_drift: bool,
) -> SweepRow {
    let member = Member {
        assignments,
        point,
        with_drift,
    };
    let mut rows = sweep_points(base, &[member], source, options);
    rows.pop().expect("one row per member")
}

/// One point of a group ([`sweep_points`]): its assignments (as [`sweep_point`]'s), index
/// and whether it gets the drift.
#[derive(Clone, Copy)]
pub struct Member<'a> {
    /// Each varied key's value and its text.
    pub assignments: &'a [(&'static Param, Value, String)],
    /// The point's index in the grid.
    pub point: u64,
    /// Whether the drift report is computed.
    pub with_drift: bool,
}

/// The rows of `members`, each [`sweep_point`]'s row, computed together: points whose
/// configurations differ in `gait.force` alone (a sweep's `gait.force_program` axis) share
/// what does not depend on the force program — validation's reach and conditioning
/// (`validation::measure_walk`) and every single-support sample of the walk
/// (`report::summarize_programs`) — and the rest is computed for each.
pub fn sweep_points(
    base: &Config,
    members: &[Member],
    source: &dyn Fn(&'static Param) -> Source,
    options: &PointOptions,
) -> Vec<SweepRow> {
    let configs: Vec<Config> = members
        .iter()
        .map(|m| {
            let mut config = base.clone();
            for (p, v, _) in m.assignments {
                assign(&mut config, p, v, &source(p));
            }
            config
        })
        .collect();
    // The last stage 2–3 measurement, and the configuration it was made for.
    let mut measured: Option<(&Config, Result<Checks, Vec<String>>)> = None;
    let prepared: Vec<Result<Prepared, Failure>> = configs
        .iter()
        .map(|c| prepare(c, options, &mut measured))
        .collect();
    // The walks streamed together: those that differ in `gait.force` alone from the first
    // that could be laid out (any other alone).
    let ready: Vec<usize> = (0..members.len())
        .filter(|&k| prepared[k].is_ok())
        .collect();
    let mut streamed: Vec<Option<Result<Streamed, Failure>>> =
        (0..members.len()).map(|_| None).collect();
    let mut left = ready;
    while let Some(&lead) = left.first() {
        let (together, rest): (Vec<usize>, Vec<usize>) = left
            .iter()
            .partition(|&&k| same_but_force(&configs[lead], &configs[k]));
        let ps: Vec<&Prepared> = together
            .iter()
            .map(|&k| prepared[k].as_ref().expect("ready"))
            .collect();
        let plans: Vec<&WalkPlan<f64>> = ps.iter().map(|p| &p.plan).collect();
        let mut works = vec![PositiveWork::default(); together.len()];
        let results = summarize_programs(&plans, &ps[0].input, |k, s| works[k].add(s));
        for ((k, r), work) in together.iter().zip(results).zip(works) {
            streamed[*k] = Some(r.map(|(phases, report)| Streamed {
                phases,
                report,
                work,
            }));
        }
        left = rest;
    }
    members
        .iter()
        .zip(&configs)
        .zip(prepared.into_iter().zip(streamed))
        .map(|((m, config), (prepared, streamed))| {
            let figures = prepared.and_then(|p| {
                let s = streamed.expect("every walk laid out is streamed")?;
                finish(config, &p, s, options, m.with_drift)
            });
            let outcome = match figures {
                Ok(f) => Outcome::Walk(Box::new(f)),
                Err(Failure::BadInput(b)) => {
                    Outcome::Invalid(b.0.lines().map(str::to_string).collect())
                }
                Err(e) => Outcome::Failed(format!("computation failed: {e}")),
            };
            SweepRow {
                point: m.point,
                values: m.assignments.iter().map(|(_, _, t)| t.clone()).collect(),
                outcome,
            }
        })
        .collect()
}

/// Whether `a` and `b` differ in `gait.force` alone (then their validations' stages 2–3
/// and their single-support samples are the same).
fn same_but_force(a: &Config, b: &Config) -> bool {
    let mut b = b.clone();
    b.gait.force.clone_from(&a.gait.force);
    *a == b
}

/// A point validated and laid out.
struct Prepared {
    input: WalkInput,
    kappa: [f64; 4],
    plan: WalkPlan<f64>,
}

/// What the stream gives a walk.
struct Streamed {
    phases: Vec<PhaseSummary<f64>>,
    report: FeasibilityReport,
    work: PositiveWork,
}

/// `config` validated as `walk` validates it (`validate_scope` with the walk's scope: stage
/// 1, then stages 2–3, taken from `measured` when it was made for a configuration that
/// differs in `gait.force` alone), with the summary's refusal of too many instants, and its
/// walk laid out.
fn prepare<'c>(
    config: &'c Config,
    options: &PointOptions,
    measured: &mut Option<(&'c Config, Result<Checks, Vec<String>>)>,
) -> Result<Prepared, Failure> {
    let bad = |problems: Vec<String>| crate::failure::BadInput(problems.join("\n"));
    let problems = check_parameters_of(config, Scope::Walk);
    if !problems.is_empty() {
        return Err(bad(problems).into());
    }
    let checks = match measured {
        Some((c, r)) if same_but_force(c, config) => r.clone(),
        _ => {
            let r = measure_walk(config, options.limit);
            *measured = Some((config, r.clone()));
            r
        }
    }
    .map_err(bad)?;
    let input = WalkInput::of(&with_sole(config));
    let kappa = std::array::from_fn(|i| checks.conditioning.iter().nth(i).map_or(0.0, |c| c.max));
    // The summary's own refusal of too many diagnostic instants.
    WalkJob::prepare(
        input.clone(),
        checks,
        WalkOutput::Summary,
        Precision::F64,
        options.limit.rows,
    )
    .map_err(|e| crate::failure::BadInput(e.to_string()))?;
    let plan = WalkPlan::<f64>::new(&input.model, &input.gait)?;
    Ok(Prepared { input, kappa, plan })
}

/// The figures of a prepared point from its stream.
fn finish(
    config: &Config,
    prepared: &Prepared,
    streamed: Streamed,
    options: &PointOptions,
    with_drift: bool,
) -> Result<Figures, Failure> {
    let Prepared { input, kappa, plan } = prepared;
    let Streamed {
        phases,
        report,
        work,
    } = streamed;
    let mut max_tau = [0.0; 6];
    let mut max_tau_t = [0.0; 6];
    let mut max_fy = 0.0f64;
    for (k, ph) in phases.iter().enumerate() {
        for j in 0..6 {
            if k == 0 || ph.peak_tau[j] > max_tau[j] {
                max_tau[j] = ph.peak_tau[j];
                max_tau_t[j] = ph.peak_tau_t[j];
            }
        }
        max_fy = max_fy.max(ph.peak_fy[0]).max(ph.peak_fy[1]);
    }
    let steady = steady_figures(&phases, &report);
    let min_fy = report
        .feet
        .iter()
        .map(|f| f.min_fy.value)
        .fold(f64::INFINITY, f64::min);
    let drift = match (options.drift_bits, with_drift) {
        (Some(bits), true) => {
            let r = drift_report(input, bits, &crate::progress::Quiet)?;
            r.worst.map(|w| (w.max_rel, w.column))
        }
        _ => None,
    };
    Ok(Figures {
        duration: plan.timeline.phases.last().map_or(0.0, |p| {
            crate::scalar::Real::to_f64(&<f64 as crate::scalar::Real>::from_rational(&p.end()))
        }),
        max_tau,
        max_tau_t,
        work: work.total(),
        cost_of_transport: work.cost_of_transport(report.weight),
        max_fy,
        min_fy,
        fy_ok: report.pulling().is_empty(),
        max_friction: report.max_friction().map(|(_, e)| (e.value, e.t)),
        mu: config.ground.mu.to_f64(),
        cop_off: report.time_outside_by_cause(),
        foot_given: report.foot.is_given(),
        kappa: *kappa,
        drift,
        tau_max: options.tau_max,
        steady,
        sole_needed: sole_needed(report.feet.iter()),
    })
}

/// (max(0, −min CoP), max(0, max CoP)) over `feet`' loaded instants, m.
fn sole_needed<'a>(
    feet: impl Iterator<Item = &'a crate::analysis::feasibility::FootPhase>,
) -> (f64, f64) {
    feet.fold((0.0f64, 0.0f64), |(heel, toe), f| {
        (
            f.cop_min.map_or(heel, |e| heel.max(-e.value)),
            f.cop_max.map_or(toe, |e| toe.max(e.value)),
        )
    })
}

/// `config` with the sole [`DEFAULT_SOLE`] on each side `[foot]` leaves out — the sole the
/// unilateral plant stands on (spec/06 §6.14) — so that every point's CoP is judged against
/// a foot (spec/05 §5.3).
fn with_sole(config: &Config) -> Config {
    let mut c = config.clone();
    let side = |d: &str| Some(d.parse().expect("a literal decimal"));
    if c.foot.heel.is_none() {
        c.foot.heel = side(DEFAULT_SOLE.0);
    }
    if c.foot.toe.is_none() {
        c.foot.toe = side(DEFAULT_SOLE.1);
    }
    c
}

/// The steady steps' figures ([`Steady`]) from the walk's phase peaks and report.
fn steady_figures(phases: &[PhaseSummary<f64>], report: &FeasibilityReport) -> Steady {
    let last = phases.len().saturating_sub(1);
    let steady = |p: usize| p > 0 && p < last;
    let mut max_tau = [0.0f64; 6];
    for (_, ph) in phases.iter().enumerate().filter(|(k, _)| steady(*k)) {
        for (m, t) in max_tau.iter_mut().zip(&ph.peak_tau) {
            *m = m.max(*t);
        }
    }
    let feet = || report.feet.iter().filter(|f| steady(f.phase_index));
    let (first, stop) = (&phases[0].name, &phases[last].name);
    Steady {
        max_tau,
        fy_ok: feet().all(|f| f.min_fy.value >= -report.load_threshold),
        max_friction: feet()
            .filter_map(|f| f.max_friction.map(|e| e.value))
            .reduce(f64::max),
        cop_off: report
            .excursions
            .iter()
            .filter(|e| e.phase != *first && e.phase != *stop)
            .map(|e| e.duration())
            .sum(),
        sole_needed: sole_needed(feet()),
    }
}
