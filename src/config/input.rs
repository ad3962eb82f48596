//! Input resolution: from the built-in defaults, a configuration file and the command-line
//! overrides to one validated walk input (README "Configuration file").

use super::{load, Config};
use crate::analysis::feasibility::FootSpec;
use crate::failure::BadInput;
use crate::model::ModelSpec;
use crate::program::GaitSpec;
use crate::scalar::Decimal;
use crate::validation::{validate_scope, Checks, Scope};
use std::fmt;
use std::path::PathBuf;

/// Largest number of rows a walk may have before it is refused (a resource limit).
pub const MAX_ROWS: u64 = 5_000_000;

/// Where a walk's input comes from: an optional file and the overrides given on top of it.
#[derive(Clone, Debug, Default)]
pub struct InputOptions {
    /// The TOML file (`impactless config --default` prints one); `None` for the defaults.
    pub config: Option<PathBuf>,
    /// Overrides the number of steps K.
    pub steps: Option<u32>,
    /// Overrides the sampling interval, s.
    pub dt: Option<Decimal>,
    /// Overrides [`MAX_ROWS`].
    pub max_rows: Option<u64>,
}

impl InputOptions {
    /// The row limit in force.
    pub fn max_rows(&self) -> u64 {
        self.max_rows.unwrap_or(MAX_ROWS)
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
}

impl Default for WalkInput {
    /// The paper's walk (Table 1, K = 6) sampled every 0.01 s.
    fn default() -> Self {
        let Config {
            model,
            gait,
            dt,
            foot,
            ..
        } = Config::default();
        WalkInput {
            model,
            gait,
            dt,
            foot,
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
        }
    }
}

/// Resolves the options to a validated walk input: the defaults, then the `config` file,
/// then `steps`/`dt`; then every check of [`crate::validation`] (all problems, one line
/// each).
pub fn walk_input(opts: &InputOptions) -> Result<WalkInput, BadInput> {
    walk_input_checked(opts).map(|(input, _)| input)
}

/// As [`walk_input`], also returning what validation measured (reach, conditioning).
pub fn walk_input_checked(opts: &InputOptions) -> Result<(WalkInput, Checks), BadInput> {
    let (config, checks) = resolve_walk(opts, Scope::Walk)?;
    let Config {
        model,
        gait,
        dt,
        foot,
        ..
    } = config;
    Ok((
        WalkInput {
            model,
            gait,
            dt,
            foot,
        },
        checks,
    ))
}

/// The whole validated configuration (also the `[feedback]` and `[perturbation]` sections
/// `impactless simulate` reads): the defaults, then the `config` file, then `steps`/`dt`; then
/// every check of [`crate::validation`].
pub fn resolve_config(opts: &InputOptions) -> Result<(Config, Checks), BadInput> {
    resolve_walk(opts, Scope::ALL)
}

/// As [`resolve_config`], checking what `scope` reads (a walk scope, not [`Scope::Model`]).
pub fn resolve_walk(opts: &InputOptions, scope: Scope) -> Result<(Config, Checks), BadInput> {
    let (config, checks) = resolve_scope(opts, scope)?;
    Ok((config, checks.expect("a walk scope measures the walk")))
}

/// The model of the resolved input, with only the model's own checks (stage 1 of `[model]`):
/// what `impactless dynamics` and `impactless export` read.
pub fn model_input(opts: &InputOptions) -> Result<ModelSpec, BadInput> {
    resolve_scope(opts, Scope::Model).map(|(config, _)| config.model)
}

/// The defaults, then the `config` file, then `steps`/`dt`; then the checks of
/// [`crate::validation`] for what `scope` reads.
fn resolve_scope(opts: &InputOptions, scope: Scope) -> Result<(Config, Option<Checks>), BadInput> {
    let mut config = match &opts.config {
        Some(path) => load(path).map_err(|e| BadInput(e.to_string()))?,
        None => Config::default(),
    };
    if let Some(k) = opts.steps {
        config.set_steps(k, "--steps");
    }
    if let Some(dt) = &opts.dt {
        config.set_dt(dt.clone(), "--dt");
    }
    let checks = validate_scope(&config, opts.max_rows(), scope)
        .map_err(|problems| BadInput(problems.join("\n")))?;
    Ok((config, checks))
}
