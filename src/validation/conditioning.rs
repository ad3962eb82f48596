//! Stage 3 of validation (spec/05-validation-and-feasibility.md §5.1): the conditioning of the
//! four matrices solved at every sample, reduced by [`WalkConditioning::along`] (the reduction
//! the drift report uses too), against the limit set by the digits an f64 solve keeps.

use super::instants::{At, CheckInstants, Grid};
use super::{Instant, Matrix, WalkConditioning};
use crate::analysis::conditioning::{conditioning_at, projected_input_conditioning};
use crate::model::{Leg, Model, ModelSpec};
use crate::program::{nominal_motion, program_targets, GaitSpec, Timeline};
use rayon::prelude::*;

/// Fewest correct digits an f64 solve must keep: the walk is refused where the drift bound
/// ε·κ₁ (ε = 2^−52) leaves fewer (spec/05 §5.1).
pub const MIN_DIGITS: i32 = 6;

/// Largest accepted condition number κ₁ of the matrices solved at every sample:
/// ε·κ₁ ≤ 10^−[`MIN_DIGITS`], i.e. κ₁ ≤ 10⁻⁶/2^−52 ≈ 4.50e9.
pub const MAX_CONDITION: f64 = 1e-6 / f64::EPSILON;

/// The conditioning grid (spec/05 §5.1): [`CONDITION_GRID`] intervals per phase, the first
/// and the last divided again into [`CONDITION_ZOOM`] around the switches.
pub const CONDITION: Grid = Grid {
    intervals: CONDITION_GRID,
    zoom: CONDITION_ZOOM,
};

/// Intervals per phase of the conditioning grid, a property of the program, not of dt.
///
/// The matrices are functions of the configuration, which moves on the program's time scale:
/// within a phase every target is a polynomial of degree ≤ 6 in σ = t*/T (spec/02 §2.6–2.8),
/// so the grid is a fraction of the phase, not of dt. Measured against 8192 intervals
/// (spec/05 §5.1), the maxima on 128 intervals fall short by at most 4e-5 (relative) for the
/// paper's walk, 1e-2 for κ₁(C) next to the fold margin (h_A = 0.4934, κ₁(C) = 223) and 8e-7
/// for κ₁(M) = 3.7e9 next to the limit (J3 = 1e-8): a verdict can differ only within 1 % of the
/// limit, where the reach check's margin already refuses the singular configurations.
pub const CONDITION_GRID: u32 = 128;

/// Subdivisions of the first and last interval of each phase (the switch neighbourhoods).
pub const CONDITION_ZOOM: u32 = 8;

/// The worst κ₁ of the four matrices (f64) on the grid [`CONDITION`] of one phase of each
/// congruence class (`instants.rs`: the same instants whatever dt or the walk's length), and
/// the number of instants.
pub fn check_conditioning(
    spec: &ModelSpec,
    gait: &GaitSpec,
    timeline: &Timeline,
) -> (WalkConditioning, usize) {
    let model: Model<f64> = spec.to_model();
    let instants = CheckInstants::new(timeline, CONDITION);
    let programs = instants.programs(gait);
    let times: Vec<At> = instants.points().collect();
    let projected_input = Leg::BOTH.map(projected_input_conditioning::<f64>);
    let per_instant: Vec<[Option<f64>; 4]> = times
        .par_iter()
        .map(|at| {
            let prog = &programs[at.rep];
            let targets = program_targets(prog, &instants.local_f64(at));
            // Out of reach or C singular: every matrix counts as singular there.
            nominal_motion(&model, &targets).map_or([None; 4], |motion| {
                let dbt = projected_input[prog.standing.index()];
                conditioning_at(&model, &motion.trig, &motion.c, prog.standing, dbt)
            })
        })
        .collect();
    let along = times
        .iter()
        .zip(per_instant)
        .map(|(at, k)| (|| instants.instant(at), k));
    (WalkConditioning::along(along), times.len())
}

/// The digits an f64 solve keeps at condition number κ: −log10(ε κ).
pub fn f64_digits(kappa: f64) -> f64 {
    -(f64::EPSILON * kappa).log10()
}

/// One message per matrix that is singular or over [`MAX_CONDITION`] somewhere.
pub(super) fn conditioning_problems(w: &WalkConditioning) -> Vec<String> {
    w.iter()
        .filter(|c| c.max.is_nan() || c.max > MAX_CONDITION)
        .map(|c| problem(c.matrix, c.max, &c.at()))
        .collect()
}

fn problem(matrix: Matrix, kappa: f64, at: &Instant) -> String {
    let eq = matrix.equation();
    if kappa.is_infinite() {
        format!("the matrix {matrix} of Eq. ({eq}) is singular at {at}: the walk cannot be computed there")
    } else {
        format!(
            "the matrix {matrix} of Eq. ({eq}) is ill-conditioned: condition number {kappa:.3e} at {at}, \
             over the limit {MAX_CONDITION:.3e} (an f64 solve would keep {:.1} digits, fewer than {MIN_DIGITS})",
            f64_digits(kappa)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_is_where_f64_keeps_min_digits() {
        // ε·κ = 10^-6 exactly at the limit (to rounding of the division and log).
        assert!((f64_digits(MAX_CONDITION) - f64::from(MIN_DIGITS)).abs() < 1e-12);
        assert!(f64_digits(MAX_CONDITION * 1.01) < f64::from(MIN_DIGITS));
        assert!((MAX_CONDITION - 4.5036e9).abs() < 1e5, "{MAX_CONDITION}");
    }
}
