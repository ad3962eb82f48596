//! Validation of every input before a walk is computed: one message per problem, all of
//! them collected (not only the first), each naming the key and where it was set.
//!
//! Three stages, each run only when the previous one found nothing (a later stage needs
//! the earlier ones to hold: the periods need v0 > 0, the program needs the periods, the
//! matrices need the legs to reach):
//!
//! 1. **Parameters**, exactly (rational comparisons of the decimals as written): masses,
//!    lengths, J and g positive; J ≥ m c² for every link and the trunk (positive inertia
//!    about the centre of mass; J is about the proximal joint); 0 ≤ c1 ≤ l1, 0 ≤ c2 ≤ l2,
//!    c3, c_T ≥ 0 (the centre of mass on the link); s_d > 0, s > s_d, v0 > 0, s0 > 0 (so
//!    T_d, T_s, T0 > 0), h0 > 0, h_A ≥ 0, K ≥ 2, dt > 0; heel, toe ≥ 0; every number within
//!    [1/[`MIN_MAGNITUDE_RECIPROCAL`], [`MAX_MAGNITUDE`]] = [1e-12, 1e12] (or 0) so f64 can carry it through the equations.
//! 2. **Resources and reach**: the number of rows against the limit; the hip–ankle distance
//!    r of both legs from the program itself (`program_targets`, f64) at every sample
//!    instant: r < (l1 + l2)(1 − [`REACH_MARGIN`]) (the knee does not straighten) and
//!    r > |l1 − l2| (it does not fold), with the worst instant reported.
//! 3. **Conditioning** along the walk: κ₁ of C (Eq. 8), D_c Bᵀ (Eq. 9), M and
//!    C_c M⁻¹ C_cᵀ (Eq. 6) at the sample instants (at most [`CONDITION_INSTANTS`] of
//!    them, evenly spread, for very long outputs); singular or κ₁ > [`MAX_CONDITION`] is an
//!    error. The worst κ₁ of each matrix and where it occurs are returned in [`Checks`].

use crate::config::{Config, Sources};
use crate::model::{Leg, Model, ModelSpec};
use crate::program::{nominal_motion, program_targets, GaitSpec, PhaseProgram, Timeline};
use crate::report::conditioning::{matrix_conditioning, MATRICES};
use crate::scalar::{Decimal, Real};
use crate::walk::{for_each_sample_time, sample_times};
use rayon::prelude::*;
use rug::{Integer, Rational};
use std::fmt;

/// Largest hip–ankle distance accepted, as a fraction short of l1 + l2: r < (l1 + l2)(1 − 0.01).
/// Near full extension C (and with it ẏ, ÿ, τ) blows up; 1 % keeps the knee bent by at
/// least ~16° for Table 1 (the default walk uses at most 89.5 % of the reach).
pub const REACH_MARGIN: f64 = 0.01;

/// Largest accepted condition number κ₁ of the matrices solved at every sample: an f64 solve
/// loses about log10 κ of its 16 digits, so 1e10 still leaves about 6.
pub const MAX_CONDITION: f64 = 1e10;

/// Largest number of instants at which the conditioning is checked (longer outputs are
/// checked on an even grid of this many instants plus every phase switch).
pub const CONDITION_INSTANTS: u64 = 20_000;

/// Largest magnitude of any number (SI units): beyond it f64 products overflow or lose all
/// meaning in the equations.
pub const MAX_MAGNITUDE: i64 = 1_000_000_000_000;

/// Smallest magnitude of a non-zero number (SI units), 1/[`MAX_MAGNITUDE`].
pub const MIN_MAGNITUDE_RECIPROCAL: i64 = MAX_MAGNITUDE;

/// An instant of the program: phase, time, leg.
#[derive(Clone, Debug, PartialEq)]
pub struct Instant {
    /// Phase name (`SS0`, `DS1`, …).
    pub phase: String,
    /// Walk time, s.
    pub t: f64,
}

impl fmt::Display for Instant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t = {} s ({})", self.t, self.phase)
    }
}

/// The extremes of the hip–ankle distance over the sample instants.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// Largest hip–ankle distance, m, the leg and the instant.
    pub max: f64,
    pub max_leg: Leg,
    pub max_at: Instant,
    /// Smallest hip–ankle distance, m, the leg and the instant.
    pub min: f64,
    pub min_leg: Leg,
    pub min_at: Instant,
    /// (l1 + l2)(1 − margin), m.
    pub limit: f64,
    /// l1 + l2, m.
    pub full: f64,
    /// |l1 − l2|, m.
    pub fold: f64,
    /// Number of instants checked.
    pub instants: u64,
}

/// The worst condition number of one matrix along the walk.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditioning {
    /// `C`, `D_c Bᵀ`, `M` or `C_c M⁻¹ C_cᵀ`.
    pub matrix: &'static str,
    /// The equation the matrix is solved in.
    pub equation: &'static str,
    /// Largest κ₁ (infinite if singular somewhere).
    pub worst: f64,
    pub at: Instant,
}

/// What validation measured (for the summary and the feasibility report).
#[derive(Clone, Debug, PartialEq)]
pub struct Checks {
    /// Rows of the output (an upper bound: grid times on a switch are not repeated).
    pub rows: u64,
    pub reach: Reach,
    pub conditioning: Vec<Conditioning>,
    /// Instants at which the conditioning was checked.
    pub conditioning_instants: usize,
}

/// Validates `config` (all three stages); on failure, every problem found, one per entry.
pub fn validate(config: &Config, max_rows: u64) -> Result<Checks, Vec<String>> {
    validate_spec(
        &config.model,
        &config.gait,
        &config.dt,
        max_rows,
        &config.sources,
    )
}

/// As [`validate`], for a model, gait and sampling interval given directly.
pub fn validate_spec(
    model: &ModelSpec,
    gait: &GaitSpec,
    dt: &Decimal,
    max_rows: u64,
    sources: &Sources,
) -> Result<Checks, Vec<String>> {
    let problems = check_parameters(model, gait, dt, sources);
    if !problems.is_empty() {
        return Err(problems);
    }
    let rows = row_count(gait, dt.rational());
    if rows > max_rows {
        return Err(vec![format!(
            "{}: the walk ({} s) would have about {rows} rows, over the limit of {max_rows}; \
             use a larger dt or raise the limit with --max-rows",
            sources.describe("dt", dt),
            f64::from_rational(&walk_duration(gait))
        )]);
    }
    let rows = rows.to_u64().unwrap_or(u64::MAX);
    let timeline = Timeline::new(gait);
    let reach = check_reach(model, gait, &timeline, dt.rational());
    let problems = reach_problems(&reach, model, gait, sources);
    if !problems.is_empty() {
        return Err(problems);
    }
    let grid = if rows <= CONDITION_INSTANTS {
        dt.rational().clone()
    } else {
        timeline.end() / Rational::from(CONDITION_INSTANTS)
    };
    let (conditioning, instants) = check_conditioning(model, gait, &timeline, &grid);
    let problems: Vec<String> = conditioning
        .iter()
        .filter(|c| c.worst.is_nan() || c.worst > MAX_CONDITION)
        .map(|c| {
            if c.worst.is_infinite() {
                format!(
                    "the matrix {} of Eq. ({}) is singular at {}: the walk cannot be computed there",
                    c.matrix, c.equation, c.at
                )
            } else {
                format!(
                    "the matrix {} of Eq. ({}) is ill-conditioned: condition number {:.3e} at {}, \
                     over the limit {MAX_CONDITION:e} (f64 would keep fewer than 6 digits)",
                    c.matrix, c.equation, c.worst, c.at
                )
            }
        })
        .collect();
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(Checks {
        rows,
        reach,
        conditioning,
        conditioning_instants: instants,
    })
}

fn positive(d: &Decimal) -> bool {
    *d.rational() > 0
}

fn non_negative(d: &Decimal) -> bool {
    *d.rational() >= 0
}

/// Stage 1: every parameter on its own and the relations between them, exactly.
pub fn check_parameters(
    model: &ModelSpec,
    gait: &GaitSpec,
    dt: &Decimal,
    sources: &Sources,
) -> Vec<String> {
    let mut out = Vec::new();
    let at = |key: &str, d: &Decimal| sources.describe(key, d);
    let big = Rational::from(MAX_MAGNITUDE);
    let small = Rational::from((1, MIN_MAGNITUDE_RECIPROCAL));
    let mut numbers: Vec<(&str, &Decimal)> = model.entries().to_vec();
    numbers.extend(gait.entries());
    numbers.push(("dt", dt));
    if let Some(h) = &model.heel {
        numbers.push(("heel", h));
    }
    if let Some(t) = &model.toe {
        numbers.push(("toe", t));
    }
    for (key, d) in &numbers {
        let a = Rational::from(d.rational().abs_ref());
        if a > big || (a != 0 && a < small) {
            out.push(format!(
                "{}: out of the supported range (a magnitude from 1e-12 to 1e12 in SI units, or 0)",
                at(key, d)
            ));
        }
    }
    if !out.is_empty() {
        // Relations between out-of-range numbers would only repeat the same problem.
        return out;
    }

    let links = [
        (
            "thigh", "m1", &model.m1, "J1", &model.j1, "c1", &model.c1, "the hip",
        ),
        (
            "shank", "m2", &model.m2, "J2", &model.j2, "c2", &model.c2, "the knee",
        ),
        (
            "foot",
            "m3",
            &model.m3,
            "J3",
            &model.j3,
            "c3",
            &model.c3,
            "the ankle",
        ),
        (
            "trunk", "mT", &model.m_t, "JT", &model.j_t, "cT", &model.c_t, "the hip",
        ),
    ];
    for (link, mk, m, _, _, _, _, _) in links {
        if !positive(m) {
            out.push(format!(
                "{}: the {link} mass must be positive (kg)",
                at(mk, m)
            ));
        }
    }
    for (mk, l, link) in [("l1", &model.l1, "thigh"), ("l2", &model.l2, "shank")] {
        if !positive(l) {
            out.push(format!(
                "{}: the {link} length must be positive (m)",
                at(mk, l)
            ));
        }
    }
    for (link, _, _, jk, j, ck, c, joint) in links {
        if !non_negative(c) {
            out.push(format!(
                "{}: the distance from {joint} to the {link} centre of mass must not be negative (m)",
                at(ck, c)
            ));
        }
        if !positive(j) {
            out.push(format!(
                "{}: the {link} moment of inertia (about {joint}) must be positive (kg m^2)",
                at(jk, j)
            ));
        }
    }
    for (link, mk, m, jk, j, ck, c, joint) in links {
        if positive(m) && positive(j) && non_negative(c) {
            let mc2 = Rational::from(m.rational() * c.rational()) * c.rational();
            if *j.rational() < mc2 {
                out.push(format!(
                    "{}: the {link} moment of inertia about {joint} must be at least {mk}*{ck}^2 = {} kg m^2 \
                     ({mk} = {m} {}, {ck} = {c} {}); less would be a negative inertia about the centre of mass",
                    at(jk, j),
                    Decimal::from_rational(mc2.clone()),
                    sources.origin(mk),
                    sources.origin(ck),
                ));
            }
        }
    }
    for (link, ck, c, lk, l) in [
        ("thigh", "c1", &model.c1, "l1", &model.l1),
        ("shank", "c2", &model.c2, "l2", &model.l2),
    ] {
        if positive(l) && non_negative(c) && c.rational() > l.rational() {
            out.push(format!(
                "{}: the {link} centre of mass lies beyond the end of the link ({lk} = {l} {}); \
                 it must satisfy 0 <= {ck} <= {lk}",
                at(ck, c),
                sources.origin(lk)
            ));
        }
    }
    if !positive(&model.g) {
        out.push(format!(
            "{}: gravity must be positive (m/s^2)",
            at("g", &model.g)
        ));
    }
    for (k, d) in [("heel", &model.heel), ("toe", &model.toe)] {
        if let Some(d) = d {
            if !non_negative(d) {
                out.push(format!(
                    "{}: a foot extent from the ankle must not be negative (m)",
                    at(k, d)
                ));
            }
        }
    }

    if !positive(&gait.v0) {
        out.push(format!(
            "{}: the walking speed must be positive (m/s); every period is a distance over v0",
            at("v0", &gait.v0)
        ));
    }
    if !positive(&gait.s0) {
        out.push(format!(
            "{}: the first-step hip travel must be positive (m), so that T0 = 2 s0/v0 > 0",
            at("s0", &gait.s0)
        ));
    }
    if !positive(&gait.s_d) {
        out.push(format!(
            "{}: the double-support hip travel must be positive (m), so that T_d = s_d/v0 > 0",
            at("s_d", &gait.s_d)
        ));
    }
    if gait.s.rational() <= gait.s_d.rational() {
        out.push(format!(
            "{}: the step length must exceed s_d = {} {}, so that T_s = (s - s_d)/v0 > 0",
            at("s", &gait.s),
            gait.s_d,
            sources.origin("s_d")
        ));
    }
    if !positive(&gait.h0) {
        out.push(format!(
            "{}: the hip height must be positive (m)",
            at("h0", &gait.h0)
        ));
    }
    if !non_negative(&gait.h_a) {
        out.push(format!(
            "{}: the swing-ankle lift must not be negative (m); the ankle would go below the ground",
            at("h_A", &gait.h_a)
        ));
    }
    if gait.steps < 2 {
        out.push(format!(
            "{}: a walk needs at least 2 steps (a start step and a stop step)",
            sources.describe("steps", &gait.steps)
        ));
    }
    if !positive(dt) {
        out.push(format!(
            "{}: the sampling interval must be positive (s)",
            at("dt", dt)
        ));
    }
    out
}

/// Duration of the walk, 2 T0 + (K − 1) T_d + (K − 2) T_s (exact; needs v0 ≠ 0, K ≥ 2).
pub fn walk_duration(gait: &GaitSpec) -> Rational {
    let p = gait.periods();
    let k = i64::from(gait.steps);
    2 * p.t0
        + Rational::from(&p.t_d * Integer::from(k - 1))
        + Rational::from(&p.t_s * Integer::from(k - 2))
}

/// Rows of the output without laying out the walk: ⌊T/dt⌋ + 1 grid rows plus two per phase
/// (an upper bound: a grid time on a phase boundary is one of those two).
pub fn row_count(gait: &GaitSpec, dt: &Rational) -> Integer {
    let grid = Integer::from((walk_duration(gait) / dt).floor_ref());
    let phases = 2 * Integer::from(gait.steps) - 1u32;
    grid + 1u32 + 2 * phases
}

/// Intervals per phase of the reach grid, which is a property of the program, not of dt.
///
/// Between two grid points the hip–ankle distance r(t) can exceed the larger of them by at
/// most ½·max|r̈|·h². For the paper's gait |r̈| ≲ 40 m/s² (swing-ankle acceleration 2s·5.8/T_s²
/// plus the centripetal term) and h = T/1024 ≤ 0.6 s/1024, so the grid misses at most ~1e-5 m,
/// far inside the 1 % margin (6.5 mm); sampling only the output rows missed excursions
/// beyond full reach at dt = 0.2 s (tests/validation_messages.rs).
pub const REACH_GRID: u32 = 1024;

/// Stage 2: hip–ankle distance of both legs, from the program of motion (hip (x_Hn, h0),
/// ankle footprint or swing program), in f64, at every sample instant and on a grid of
/// [`REACH_GRID`] intervals per phase, so that acceptance does not depend on dt.
pub fn check_reach(
    model: &ModelSpec,
    gait: &GaitSpec,
    timeline: &Timeline,
    dt: &Rational,
) -> Reach {
    let (l1, l2) = (model.l1.to_f64(), model.l2.to_f64());
    let programs: Vec<PhaseProgram<f64>> = timeline
        .phases
        .iter()
        .map(|p| PhaseProgram::new(p, gait))
        .collect();
    let origin = Instant {
        phase: String::new(),
        t: 0.0,
    };
    let mut reach = Reach {
        max: f64::NEG_INFINITY,
        max_leg: Leg::R,
        max_at: origin.clone(),
        min: f64::INFINITY,
        min_leg: Leg::R,
        min_at: origin,
        limit: (l1 + l2) * (1.0 - REACH_MARGIN),
        full: l1 + l2,
        fold: (l1 - l2).abs(),
        instants: 0,
    };
    let mut visit = |p: usize, t: &Rational, local: &Rational| {
        reach.instants += 1;
        let targets = program_targets(&programs[p], &f64::from_rational(local));
        for leg in Leg::BOTH {
            let a = &targets.ankle[leg.index()].pos;
            let r = (a.x - targets.hip_x.pos).hypot(a.y - targets.hip_y);
            // A NaN distance counts as the worst.
            if r.is_nan() || r > reach.max {
                reach.max = r;
                reach.max_leg = leg;
                reach.max_at = instant(timeline, p, t);
            }
            if r.is_nan() || r < reach.min {
                reach.min = r;
                reach.min_leg = leg;
                reach.min_at = instant(timeline, p, t);
            }
        }
    };
    for_each_sample_time(timeline, dt, &mut visit);
    for (p, phase) in timeline.phases.iter().enumerate() {
        for j in 1..REACH_GRID {
            let local = &phase.duration * Rational::from((j, REACH_GRID));
            let t = Rational::from(&phase.start + &local);
            visit(p, &t, &local);
        }
    }
    reach
}

fn instant(timeline: &Timeline, phase: usize, t: &Rational) -> Instant {
    Instant {
        phase: timeline.phases[phase].name(),
        t: f64::from_rational(t),
    }
}

fn reach_problems(
    reach: &Reach,
    model: &ModelSpec,
    gait: &GaitSpec,
    sources: &Sources,
) -> Vec<String> {
    let full = Decimal::from_rational(Rational::from(model.l1.rational() + model.l2.rational()));
    let mut out = Vec::new();
    let set_by = |keys: &[&str]| -> String {
        keys.iter()
            .map(|k| format!("{k} {}", sources.origin(k)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if reach.max.is_nan() || reach.max >= reach.limit {
        out.push(format!(
            "kinematic reach: the hip-ankle distance of leg {} is {:.6} m at {}, beyond \
             (1 - {REACH_MARGIN})(l1 + l2) = {:.6} m: the knee would straighten (l1 + l2 = {} m); \
             lower h0 = {} or shorten the steps, or lengthen the legs [{}]",
            reach.max_leg.name(),
            reach.max,
            reach.max_at,
            reach.limit,
            full,
            gait.h0,
            set_by(&["h0", "s", "s0", "x_stance0", "x_swing0", "l1", "l2"])
        ));
    }
    if reach.min.is_nan() || reach.min <= reach.fold {
        out.push(format!(
            "kinematic reach: the hip-ankle distance of leg {} is {:.6} m at {}, not above \
             |l1 - l2| = {:.6} m: the knee would fold completely; raise h0 = {} or lower h_A = {} [{}]",
            reach.min_leg.name(),
            reach.min,
            reach.min_at,
            reach.fold,
            gait.h0,
            gait.h_a,
            set_by(&["h0", "h_A", "l1", "l2"])
        ));
    }
    out
}

/// Stage 3: the worst κ₁ of C, D_c Bᵀ, M and C_c M⁻¹ C_cᵀ over the instants of the grid
/// `dt` (f64), and the number of instants.
pub fn check_conditioning(
    spec: &ModelSpec,
    gait: &GaitSpec,
    timeline: &Timeline,
    dt: &Rational,
) -> (Vec<Conditioning>, usize) {
    let model: Model<f64> = spec.to_model();
    let programs: Vec<PhaseProgram<f64>> = timeline
        .phases
        .iter()
        .map(|p| PhaseProgram::new(p, gait))
        .collect();
    let times = sample_times(timeline, dt);
    let per_instant: Vec<[f64; 4]> = times
        .par_iter()
        .map(|st| {
            let prog = &programs[st.phase];
            let targets = program_targets(prog, &f64::from_rational(&st.local));
            conditioning_at(&model, prog.standing, &targets)
        })
        .collect();
    let mut out: Vec<Conditioning> = MATRICES
        .iter()
        .map(|&(matrix, equation)| Conditioning {
            matrix,
            equation,
            worst: 0.0,
            at: Instant {
                phase: String::new(),
                t: 0.0,
            },
        })
        .collect();
    for (st, ks) in times.iter().zip(&per_instant) {
        for (slot, &k) in out.iter_mut().zip(ks) {
            if k.is_nan() || k > slot.worst {
                slot.worst = if k.is_nan() { f64::INFINITY } else { k };
                slot.at = instant(timeline, st.phase, &st.t);
            }
        }
    }
    (out, times.len())
}

/// κ₁ of C, D_c Bᵀ, M, C_c M⁻¹ C_cᵀ at one instant (∞ where singular or not computable).
fn conditioning_at(
    model: &Model<f64>,
    standing: Leg,
    targets: &crate::program::ProgramTargets<f64>,
) -> [f64; 4] {
    let Ok(motion) = nominal_motion(model, targets) else {
        return [f64::INFINITY; 4];
    };
    matrix_conditioning(model, &motion.y, &motion.c, standing)
        .map(|k| k.filter(|k| k.is_finite()).unwrap_or(f64::INFINITY))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_count_bounds_the_rows_and_counts_switches_on_the_grid() {
        let gait = GaitSpec {
            steps: 3,
            ..GaitSpec::default()
        };
        let timeline = Timeline::new(&gait);
        for dt in [
            Rational::from((1, 100)),
            Rational::from((7, 100)),
            Rational::from(1),
        ] {
            let rows = sample_times(&timeline, &dt).len();
            // Every phase boundary (t = 0, each switch, the end) that is a multiple of dt is a
            // grid row already counted in the phase's own start/end rows.
            let mut bounds: Vec<Rational> =
                timeline.phases.iter().map(|p| p.start.clone()).collect();
            bounds.push(timeline.end());
            let on_grid = bounds
                .iter()
                .filter(|b| Rational::from(*b / &dt).denom() == &1u32)
                .count();
            assert_eq!(
                row_count(&gait, &dt),
                Integer::from(rows + on_grid),
                "dt = {dt}"
            );
        }
    }
}
