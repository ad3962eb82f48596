//! Stage 2 of validation (spec/05-validation-and-feasibility.md §5.1): resources (the number of
//! rows) and kinematic reach, the hip–ankle distance of both legs along the program of motion.

use super::instants::{At, CheckInstants, Grid};
use super::Instant;
use crate::config::{RowLimit, Sources};
use crate::model::{Leg, ModelSpec};
use crate::program::{program_targets, GaitSpec, Timeline};
use crate::scalar::{Decimal, Real};
use crate::walk::row_count;
use rayon::prelude::*;
use rug::{Integer, Rational};

/// Margin of the reach at both singular ends, as a fraction of l1 + l2: the hip–ankle distance
/// must stay below (l1 + l2)(1 − 0.01) (the knee does not straighten) and above
/// |l1 − l2| + 0.01 (l1 + l2) (it does not fold completely). At either end C is singular
/// (spec/02-program-of-motion.md §2.5, det G = 0); 1 % keeps the knee bent by at least ~16°
/// for Table 1 at the straight end (the default walk uses at most 89.5 % of the reach) and
/// 6.5 mm away from the fold (|l1 − l2| = 0.05 m; the default walk's nearest is 0.45 m).
pub const REACH_MARGIN: f64 = 0.01;

/// Intervals per phase of the reach grid, which is a property of the program, not of dt.
///
/// Between two grid points the hip–ankle distance r(t) can exceed the larger of them (or
/// undercut the smaller) by at most ½·max|r̈|·h². For the paper's gait |r̈| ≲ 40 m/s²
/// (swing-ankle acceleration 2s·5.8/T_s² plus the centripetal term) and h = T/1024 ≤
/// 0.6 s/1024, so the grid misses at most ~1e-5 m, far inside the 1 % margin (6.5 mm); sampling
/// only the output rows missed excursions beyond full reach at dt = 0.2 s
/// (tests/validation_messages.rs).
pub const REACH_GRID: u32 = 1024;

/// The reach grid: [`REACH_GRID`] intervals per phase (already finer at the switches than the
/// conditioning grid's neighbourhoods).
pub const REACH: Grid = Grid {
    intervals: REACH_GRID,
    zoom: 1,
};

/// Instants per parallel chunk of [`check_reach`]: memory stays bounded for any length (a
/// chunk is about 160 kB of indices and distances), and at ~0.2 µs an instant it is ~1 ms of
/// work, a thousand times rayon's cost of splitting it.
const REACH_CHUNK: usize = 4096;

/// The extremes of the hip–ankle distance over the instants checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// Largest hip–ankle distance, m, the leg and the instant.
    pub max: f64,
    /// The leg of the largest hip–ankle distance.
    pub max_leg: Leg,
    /// When it occurs.
    pub max_at: Instant,
    /// Smallest hip–ankle distance, m, the leg and the instant.
    pub min: f64,
    /// The leg of the smallest hip–ankle distance.
    pub min_leg: Leg,
    /// When it occurs.
    pub min_at: Instant,
    /// (l1 + l2)(1 − margin), m: the largest distance accepted is below it.
    pub limit: f64,
    /// |l1 − l2| + margin (l1 + l2), m: the smallest distance accepted is above it.
    pub fold_limit: f64,
    /// l1 + l2, m.
    pub full: f64,
    /// |l1 − l2|, m.
    pub fold: f64,
    /// Number of instants checked.
    pub instants: u64,
}

/// The row bound against `limit` (its messages name the limit as `limit` says). A walk whose
/// phases alone (two rows each) exceed the limit is refused for its number of steps before
/// anything is laid out.
pub(super) fn check_rows(
    gait: &GaitSpec,
    dt: &Decimal,
    limit: RowLimit,
    sources: &Sources,
) -> Result<u64, Vec<String>> {
    let (max_rows, named) = (limit.rows, limit.named);
    let phases = gait.phase_count();
    if phases.saturating_mul(2) > max_rows
        && *sources.get("steps") == crate::config::Source::Default
    {
        return Err(vec![format!(
            "{named} {max_rows}: the walk would have {phases} phases of at least 2 rows each, \
             over the limit of {max_rows} rows; raise the limit"
        )]);
    }
    if phases.saturating_mul(2) > max_rows {
        return Err(vec![format!(
            "{}: the walk would have {phases} phases of at least 2 rows each, over the limit of \
             {max_rows} rows; take fewer steps or raise the limit with {named}",
            sources.describe("steps", &gait.steps)
        )]);
    }
    let rows = row_count(gait, dt.rational());
    if rows > max_rows {
        let end = gait.end();
        return Err(vec![row_limit_message(
            gait, dt, sources, &rows, limit, &end,
        )]);
    }
    Ok(rows.to_u64().unwrap_or(u64::MAX))
}

/// The message for a walk over the row limit, blaming what makes it long: the settings,
/// away from their defaults, that give more rows (a smaller dt or v0; more steps; longer
/// s, s0, s_d), or the limit itself when none does (a lowered limit).
fn row_limit_message(
    gait: &GaitSpec,
    dt: &Decimal,
    sources: &Sources,
    rows: &Integer,
    limit: RowLimit,
    end: &Rational,
) -> String {
    let (max_rows, named) = (limit.rows, limit.named);
    use crate::config::{Source, DEFAULT_DT};
    let d = GaitSpec::default();
    let default_dt: Decimal = DEFAULT_DT.parse().expect("literal");
    let set = |key: &str| *sources.get(key) != Source::Default;
    // (key, value, pushes the rows up, advice)
    let candidates: [(&str, &Decimal, bool, &str); 5] = [
        (
            "dt",
            dt,
            dt.rational() < default_dt.rational(),
            "a larger dt",
        ),
        (
            "v0",
            &gait.v0,
            gait.v0.rational() < d.v0.rational(),
            "a larger v0",
        ),
        (
            "s",
            &gait.s,
            gait.s.rational() > d.s.rational(),
            "a shorter s",
        ),
        (
            "s0",
            &gait.s0,
            gait.s0.rational() > d.s0.rational(),
            "a shorter s0",
        ),
        (
            "s_d",
            &gait.s_d,
            gait.s_d.rational() > d.s_d.rational(),
            "a shorter s_d",
        ),
    ];
    let mut blamed: Vec<String> = Vec::new();
    let mut advice: Vec<&str> = Vec::new();
    for (key, value, longer, what) in candidates {
        if longer && set(key) {
            blamed.push(sources.describe(key, value));
            advice.push(what);
        }
    }
    if gait.steps > d.steps && set("steps") {
        blamed.push(sources.describe("steps", &gait.steps));
        advice.push("fewer steps");
    }
    let length = format!(
        "the walk ({} s) would have about {rows} rows, over the limit of {max_rows}",
        f64::from_rational(end)
    );
    if blamed.is_empty() {
        return format!(
            "{named} {max_rows}: {length} (at {}); raise the limit",
            sources.describe("dt", dt)
        );
    }
    format!(
        "{}: {length}; use {} or raise the limit with {named}",
        blamed.join(", "),
        advice.join(" or ")
    )
}

/// The hip–ankle distance of both legs, from the program of motion (hip (x_Hn, h0), ankle
/// footprint or swing program), in f64, on the grid [`REACH`] of one phase of each congruence
/// class (`instants.rs`): the same instants whatever dt, as many whatever the walk's length.
pub fn check_reach(model: &ModelSpec, gait: &GaitSpec, timeline: &Timeline) -> Reach {
    let (l1, l2) = (model.l1.to_f64(), model.l2.to_f64());
    let instants = CheckInstants::new(timeline, REACH);
    let programs = instants.programs(gait);
    let margin = (l1 + l2) * REACH_MARGIN;
    let mut reach = Reach {
        max: f64::NEG_INFINITY,
        max_leg: Leg::R,
        max_at: Instant::default(),
        min: f64::INFINITY,
        min_leg: Leg::R,
        min_at: Instant::default(),
        limit: (l1 + l2) * (1.0 - REACH_MARGIN),
        fold_limit: (l1 - l2).abs() + margin,
        full: l1 + l2,
        fold: (l1 - l2).abs(),
        instants: 0,
    };
    // The distances are computed in parallel chunks and reduced in order, so the extremes
    // (and which instant is named for a tie or a NaN) are those of a sequential scan.
    let distance = |at: &At| {
        let targets = program_targets(&programs[at.rep], &instants.local_f64(at));
        Leg::BOTH.map(|leg| {
            let a = &targets.ankle[leg.index()].pos;
            (a.x - targets.hip_x.pos).hypot(a.y - targets.hip_y)
        })
    };
    // Where the extremes are so far: the instants are named (their exact walk time formed)
    // once, at the end, not at every new extreme of a rising or falling run.
    let (mut max_at, mut min_at): (Option<At>, Option<At>) = (None, None);
    let mut reduce = |chunk: &[At]| {
        let rs: Vec<[f64; 2]> = chunk.par_iter().map(distance).collect();
        for (at, r) in chunk.iter().zip(rs) {
            reach.instants += 1;
            for leg in Leg::BOTH {
                let r = r[leg.index()];
                // A NaN distance counts as the worst.
                if r.is_nan() || r > reach.max {
                    reach.max = r;
                    reach.max_leg = leg;
                    max_at = Some(*at);
                }
                if r.is_nan() || r < reach.min {
                    reach.min = r;
                    reach.min_leg = leg;
                    min_at = Some(*at);
                }
            }
        }
    };
    let mut chunk = Vec::with_capacity(REACH_CHUNK);
    for at in instants.points() {
        chunk.push(at);
        if chunk.len() == REACH_CHUNK {
            reduce(&chunk);
            chunk.clear();
        }
    }
    reduce(&chunk);
    if let Some(at) = max_at {
        reach.max_at = instants.instant(&at);
    }
    if let Some(at) = min_at {
        reach.min_at = instants.instant(&at);
    }
    reach
}

/// The messages for a reach outside the margins.
pub(super) fn reach_problems(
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
    if reach.min.is_nan() || reach.min <= reach.fold_limit {
        out.push(format!(
            "kinematic reach: the hip-ankle distance of leg {} is {:.6} m at {}, not above \
             |l1 - l2| + {REACH_MARGIN}(l1 + l2) = {:.6} m: the knee would fold completely \
             (|l1 - l2| = {:.6} m); raise h0 = {} or lower h_A = {} [{}]",
            reach.min_leg.name(),
            reach.min,
            reach.min_at,
            reach.fold_limit,
            reach.fold,
            gait.h0,
            gait.h_a,
            set_by(&["h0", "h_A", "l1", "l2"])
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walk_too_long_is_refused_by_arithmetic_laying_out_no_phase() {
        use crate::config::{Config, MAX_ROWS};
        use crate::program::LAID_OUT;
        let laid_out = || LAID_OUT.with(std::cell::Cell::get);
        // Issue 25 item 14: 999 999 steps at dt = 0.01 s, ≈ 5e7 rows over the 5e6 limit (its
        // 2e6 phases took 5–12 s to lay out before the refusal).
        let mut c = Config::default();
        c.set_steps(999_999, "steps override");
        let before = laid_out();
        let e = super::super::validate(&c, MAX_ROWS).unwrap_err();
        assert!(e[0].contains("rows, over the limit of 5000000"), "{e:?}");
        assert_eq!(laid_out(), before, "phases laid out before the refusal");
        // The counter counts: an accepted walk lays out its 11 phases (at least once).
        super::super::validate(&Config::default(), MAX_ROWS).unwrap();
        assert!(laid_out() >= before + 11);
    }

    #[test]
    fn the_closed_form_end_is_the_layouts() {
        // GaitSpec::end by arithmetic against the end of the laid-out phases, for K = 0, 1
        // (laid out as K = 2) and up, with periods that do not divide each other.
        for steps in 0..=9 {
            for (s, s0, s_d, v0) in [
                ("0.25", "0.15", "0.1", "0.5"),
                ("0.31", "0.07", "0.13", "0.37"),
            ] {
                let gait = GaitSpec {
                    s: s.parse().unwrap(),
                    s0: s0.parse().unwrap(),
                    s_d: s_d.parse().unwrap(),
                    v0: v0.parse().unwrap(),
                    steps,
                    ..GaitSpec::default()
                };
                assert_eq!(
                    gait.end(),
                    Timeline::new(&gait).end(),
                    "K = {steps}, s = {s}"
                );
            }
        }
    }

    #[test]
    fn the_layout_ends_where_the_closed_form_says() {
        // spec/02 §2.6: t_end = 2 T0 + (K − 1) T_d + (K − 2) T_s = 3.4 s for the default gait.
        let gait = GaitSpec::default();
        assert_eq!(Timeline::new(&gait).end(), Rational::from((17, 5)));
        assert_eq!(Timeline::new(&gait).phases.len() as u64, gait.phase_count());
    }
}
