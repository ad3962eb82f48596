//! What a command computes a walk from ([`WalkInput`]), in which arithmetic ([`Precision`]),
//! and the row limit; the front end resolves them (`src/app/input.rs`).

use super::Config;
use crate::model::ModelSpec;
use crate::model::{FootSpec, GroundSpec};
use crate::program::GaitSpec;
use crate::scalar::Decimal;
use std::fmt;

/// Largest number of rows a walk may have before it is refused (a resource limit).
pub const MAX_ROWS: u64 = 5_000_000;

/// The row limit in force and the words that name it in messages: the parameter `max_rows`,
/// or what the front end calls it (the command line's `--max-rows`, given by
/// `src/app/input.rs`, as the flag that set a key is given to [`Config::set_steps`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowLimit {
    /// Largest number of rows accepted.
    pub rows: u64,
    /// What messages call the limit ("raise the limit with …").
    pub named: &'static str,
}

impl RowLimit {
    /// A limit of `rows`, named `max_rows` in messages.
    pub const fn new(rows: u64) -> RowLimit {
        RowLimit {
            rows,
            named: "max_rows",
        }
    }

    /// The same limit, named `named` in messages.
    pub const fn named(self, named: &'static str) -> RowLimit {
        RowLimit { named, ..self }
    }
}

impl Default for RowLimit {
    /// [`MAX_ROWS`].
    fn default() -> RowLimit {
        RowLimit::new(MAX_ROWS)
    }
}

impl From<u64> for RowLimit {
    fn from(rows: u64) -> RowLimit {
        RowLimit::new(rows)
    }
}

/// Arithmetic of a run: f64, or MPFR with a number of bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// IEEE double.
    F64,
    /// MPFR with this many bits.
    Bits(u32),
}

impl std::str::FromStr for Precision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        use crate::reference::{MAX_PRECISION, MIN_PRECISION};
        if s == "f64" {
            return Ok(Precision::F64);
        }
        match s.parse::<u32>() {
            Ok(b) if (MIN_PRECISION..=MAX_PRECISION).contains(&b) => Ok(Precision::Bits(b)),
            _ => Err(format!("expected `f64` or a number of bits from {MIN_PRECISION} to {MAX_PRECISION}, got `{s}`")),
        }
    }
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Precision::F64 => f.write_str("f64"),
            Precision::Bits(b) => write!(f, "{b}"),
        }
    }
}

/// The walk a command computes: model, gait, sampling interval, and the foot extent that
/// only the feasibility diagnostics use.
#[derive(Clone, Debug)]
pub struct WalkInput {
    /// The model's parameters.
    pub model: ModelSpec,
    /// The gait's parameters.
    pub gait: GaitSpec,
    /// Sampling interval, s (exact).
    pub dt: Decimal,
    /// The foot's extent (feasibility diagnostics).
    pub foot: FootSpec,
    /// The ground's friction (`[ground] mu`): what the certificate's gait map and closed-loop
    /// table judge friction against.
    pub ground: GroundSpec,
}

impl Default for WalkInput {
    /// The paper's walk (Table 1, K = 6) sampled every 0.01 s.
    fn default() -> Self {
        let Config {
            model,
            gait,
            dt,
            foot,
            ground,
            ..
        } = Config::default();
        WalkInput {
            model,
            gait,
            dt,
            foot,
            ground,
        }
    }
}

impl WalkInput {
    /// The walk part of a configuration.
    pub fn of(config: &Config) -> WalkInput {
        WalkInput {
            model: config.model.clone(),
            gait: config.gait.clone(),
            dt: config.dt.clone(),
            foot: config.foot.clone(),
            ground: config.ground.clone(),
        }
    }
}
