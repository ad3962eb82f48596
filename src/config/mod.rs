//! Model, gait and output settings from a TOML file (`impactless walk --config FILE`).
//!
//! Every number is kept as the exact decimal text written in the file: the loader takes the
//! value's source span (via `toml_edit`'s span-preserving parser), so `m1 = 5.3` reaches the
//! model as the decimal `"5.3"` = 53/10 and never passes through the nearest binary double.
//! Errors name the file, the line and the key, and all of them are reported, not only the
//! first.
//!
//! ## Layout
//!
//! | section | keys |
//! |---|---|
//! | `[model]` | `m1 m2 m3 J1 J2 J3 l1 l2 c1 c2 c3 mT JT cT g knee` |
//! | `[gait]` | `s s0 s_d v0 h0 h_A steps` |
//! | `[pose]` | `x_stance0 x_swing0` (optional; derived from the gait when left out) |
//! | `[output]` | `dt` |
//! | `[foot]` | `heel toe` (optional; feasibility diagnostics and the unilateral plant's sole) |
//! | `[ground]` | `mu` (Coulomb friction of sole on ground) |
//! | `[plant]` | `contact` (`unilateral` or `bilateral`; `impactless simulate`, `report`) |
//! | `[feedback]` | `omega K_f K_f0 force_delay force_target` (the gains of Eq. (11) and the force loop's target, `impactless simulate`) |
//! | `[perturbation]` | `hip_offset trunk_offset trunk_mass_scale push_force push_start push_duration noise_y noise_yd noise_lambda` (`impactless simulate`) |
//!
//! Every key is declared once, in the parameter table ([`PARAMS`]): the parser, the
//! accessors, the default file ([`default_toml`]) and the per-key checks of
//! [`crate::validation`] read it. Every key is optional: a key left out keeps its default.
//! Numbers may be TOML integers or floats (underscores allowed); `nan` and `inf` are rejected.
//! `steps` is an integer, `knee` the string `"forward"` or `"backward"`. Physical plausibility
//! (positive masses, reach, …) is checked afterwards by [`crate::validation`].
//!
//! Stages, one file each: [`sources`](Sources) (where a value came from), parsing
//! ([`load`], [`parse`]), the table, and the default file.

mod default_file;
mod parse;
mod sources;
mod table;

pub use default_file::default_toml;
pub use parse::{load, parse, ConfigError, ConfigErrors, MAX_FILE_BYTES};
pub use sources::{Source, Sources};
pub use table::{
    param, Bound, Choice, KeyKind, Param, Rule, Section, Slot, FORCE_PROGRAM_KEYS, PARAMS,
};

use crate::feedback::GainSpec;
use crate::model::FootSpec;
use crate::model::GroundSpec;
use crate::model::ModelSpec;
use crate::model::PlantSpec;
use crate::perturbation::Perturbation;
use crate::program::GaitSpec;
use crate::scalar::Decimal;

mod input;
pub use input::{Precision, RowLimit, WalkInput, MAX_ROWS};

/// The default sampling interval, s.
pub const DEFAULT_DT: &str = "0.01";

/// Everything a walk is computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// `[model]`.
    pub model: ModelSpec,
    /// `[gait]`.
    pub gait: GaitSpec,
    /// Sampling interval, s.
    pub dt: Decimal,
    /// The foot extent, for the feasibility diagnostics only.
    pub foot: FootSpec,
    /// The ground's friction.
    pub ground: GroundSpec,
    /// The simulated plant's contact law (`impactless simulate` and `report` only).
    pub plant: PlantSpec,
    /// The feedback gains (`impactless simulate` only).
    pub feedback: GainSpec,
    /// The plant's and the sensors' perturbation (`impactless simulate` only).
    pub perturbation: Perturbation,
    /// Where each value came from.
    pub sources: Sources,
}

impl Default for Config {
    /// Table 1, the paper's gait, K = 6, dt = 0.01 s, no foot extent.
    fn default() -> Self {
        Config {
            model: ModelSpec::default(),
            gait: GaitSpec::default(),
            dt: DEFAULT_DT.parse().expect("literal"),
            foot: FootSpec::default(),
            ground: GroundSpec::default(),
            plant: PlantSpec::default(),
            feedback: GainSpec::default(),
            perturbation: Perturbation::default(),
            sources: Sources::default(),
        }
    }
}

impl Config {
    /// Sets the number of steps from a command-line flag.
    pub fn set_steps(&mut self, steps: u32, flag: &'static str) {
        self.gait.steps = steps;
        self.sources.set("steps", Source::Flag(flag));
    }

    /// Sets the sampling interval from a command-line flag.
    pub fn set_dt(&mut self, dt: Decimal, flag: &'static str) {
        self.dt = dt;
        self.sources.set("dt", Source::Flag(flag));
    }
}
