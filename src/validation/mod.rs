//! Validation of every input before a walk is computed (spec/05-validation-and-feasibility.md
//! §5.1): one message per problem, all of them collected (not only the first), each naming the
//! key and where it was set.
//!
//! Three stages, one file each, each run only when the previous one found nothing (a later
//! stage needs the earlier ones to hold: the periods need v0 > 0, the program needs the
//! periods, the matrices need the legs to reach):
//!
//! 1. [`parameters`]: each key by the sign rule declared with it in the parameter table
//!    ([`crate::config::PARAMS`]), every number within [1e-12, 1e12] (or 0), and the named
//!    relations between keys ([`parameters::RELATIONS`]: J ≥ m c², c ≤ l, s > s_d, footprints
//!    s apart), exactly.
//! 2. [`reach`]: the number of rows against the limit; the hip–ankle distance r of both legs
//!    from the program itself, with a margin of [`REACH_MARGIN`]·(l1 + l2) from both singular
//!    distances: the knee neither straightens nor folds completely.
//! 3. [`conditioning`]: κ₁ of C (Eq. 8), D_c Bᵀ (Eq. 9), M and C_c M⁻¹ C_cᵀ (Eq. 6) along the
//!    walk, against [`MAX_CONDITION`], the κ at which an f64 solve keeps [`MIN_DIGITS`]
//!    digits. The worst κ₁ of each matrix and where it occurs are returned in [`Checks`].

pub mod conditioning;
mod instants;
pub mod parameters;
pub mod reach;

pub use self::conditioning::{
    check_conditioning, CONDITION, CONDITION_GRID, CONDITION_ZOOM, MAX_CONDITION, MIN_DIGITS,
};
/// The rows of a walk by arithmetic, which the row limit is checked against (its home is the
/// sample schedule's, [`crate::walk::SampleTimes`]).
pub use crate::walk::row_count;
pub use instants::{representatives, Grid};
pub use parameters::{
    check_parameters, check_parameters_of, MAX_MAGNITUDE, MIN_MAGNITUDE_RECIPROCAL,
};
pub use reach::{check_reach, Reach, REACH, REACH_GRID, REACH_MARGIN};

pub use crate::analysis::conditioning::{Conditioning, Matrix, WalkConditioning};
pub use crate::program::Instant;

use crate::config::{Config, RowLimit, Section, Sources};
use crate::model::ModelSpec;
use crate::program::{GaitSpec, Timeline};
use crate::scalar::Decimal;

/// What validation measured (for the summary and the feasibility report).
#[derive(Clone, Debug, PartialEq)]
pub struct Checks {
    /// Rows of the output (an upper bound: grid times on a switch are not repeated).
    pub rows: u64,
    /// The reach of the legs along the walk.
    pub reach: Reach,
    /// The worst κ₁ of each matrix along the walk.
    pub conditioning: WalkConditioning,
    /// Instants at which the conditioning was checked.
    pub conditioning_instants: usize,
}

/// What a command reads of the configuration, and so what validation checks: a command is
/// refused only for what it uses, the same way in every command (README "Validation").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// The model alone (`impactless dynamics`, `impactless export`): stage 1 for `[model]`.
    Model,
    /// A walk (`walk`, `drift`, `compare`, `plot`): every stage, for `[model]`, `[gait]`,
    /// `[pose]`, `[output]` and `[foot]`.
    Walk,
    /// A walk and the closed loop (`simulate`, `report`): also `[feedback]` when the gains are
    /// used and `[perturbation]` when the file's perturbation is (no named scenario replaces it).
    ClosedLoop {
        /// `[feedback]` is read.
        feedback: bool,
        /// `[perturbation]` is read.
        perturbation: bool,
    },
}

impl Scope {
    /// Every section (a walk with the closed loop's gains and perturbation).
    pub const ALL: Scope = Scope::ClosedLoop {
        feedback: true,
        perturbation: true,
    };

    /// Whether the command reads `section`.
    pub fn reads(self, section: Section) -> bool {
        match (self, section) {
            (Scope::Model, s) => s == Section::Model,
            (_, Section::Feedback) => matches!(self, Scope::ClosedLoop { feedback: true, .. }),
            (_, Section::Plant) => matches!(self, Scope::ClosedLoop { .. }),
            (_, Section::Perturbation) => matches!(
                self,
                Scope::ClosedLoop {
                    perturbation: true,
                    ..
                }
            ),
            _ => true,
        }
    }
}

/// Validates `config` (all three stages, every section) against a limit of `max_rows` rows
/// (named `max_rows` in messages); on failure, every problem found, one per entry.
pub fn validate(config: &Config, max_rows: u64) -> Result<Checks, Vec<String>> {
    validate_scope(config, RowLimit::new(max_rows), Scope::ALL)
        .map(|checks| checks.expect("a walk scope measures"))
}

/// Validates what `scope` reads of `config`: stage 1 for its sections, and for a walk the
/// other two stages, the rows against `limit`; `Ok(None)` for [`Scope::Model`] (nothing of
/// the walk is measured).
pub fn validate_scope(
    config: &Config,
    limit: RowLimit,
    scope: Scope,
) -> Result<Option<Checks>, Vec<String>> {
    let problems = check_parameters_of(config, scope);
    if !problems.is_empty() {
        return Err(problems);
    }
    if scope == Scope::Model {
        return Ok(None);
    }
    measure_walk(config, limit).map(Some)
}

/// Stages 2 and 3 of a walk's validation (the rows against `limit`, the reach, the
/// conditioning), for a `config` that passed stage 1. They read `[model]`, `[gait]` but its
/// force program (`gait.force`: the program of motion, the timeline and the four matrices do
/// not depend on it), dt and the sources: configurations that differ in `gait.force` alone
/// have the same result (a sweep over `gait.force_program` measures each gait once).
pub fn measure_walk(config: &Config, limit: RowLimit) -> Result<Checks, Vec<String>> {
    let (model, gait, dt) = (&config.model, &config.gait, &config.dt);
    let rows = reach::check_rows(gait, dt, limit, &config.sources)?;
    let timeline = Timeline::new(gait);
    let reach = check_reach(model, gait, &timeline);
    let problems = reach::reach_problems(&reach, model, gait, &config.sources);
    if !problems.is_empty() {
        return Err(problems);
    }
    let (conditioning, instants) = check_conditioning(model, gait, &timeline);
    let problems = self::conditioning::conditioning_problems(&conditioning);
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

/// As [`validate`], for a model, gait and sampling interval given directly (no foot extent).
pub fn validate_spec(
    model: &ModelSpec,
    gait: &GaitSpec,
    dt: &Decimal,
    max_rows: u64,
    sources: &Sources,
) -> Result<Checks, Vec<String>> {
    let config = Config {
        model: model.clone(),
        gait: gait.clone(),
        dt: dt.clone(),
        sources: sources.clone(),
        ..Config::default()
    };
    validate(&config, max_rows)
}
