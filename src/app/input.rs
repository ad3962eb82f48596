//! Input resolution: from the built-in defaults, a configuration file and the command-line
//! overrides to one validated walk input (README "Configuration file"). This is the front
//! end's business: the library below takes the resolved [`WalkInput`] or [`Config`].

use crate::config::{load, Config, RowLimit, WalkInput, MAX_ROWS};
use crate::failure::BadInput;
use crate::model::ModelSpec;
use crate::scalar::Decimal;
use crate::validation::{validate_scope, Checks, Scope};
use std::path::PathBuf;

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

    /// The row limit in force, named in messages by the flag that sets it.
    pub fn row_limit(&self) -> RowLimit {
        RowLimit::new(self.max_rows()).named("--max-rows")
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
        ground,
        ..
    } = config;
    Ok((
        WalkInput {
            model,
            gait,
            dt,
            foot,
            ground,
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
    let config = load_config(opts)?;
    let checks = validate_scope(&config, opts.row_limit(), scope)
        .map_err(|problems| BadInput(problems.join("\n")))?;
    Ok((config, checks))
}

/// The defaults, then the `config` file, then `steps`/`dt`, not validated (a sweep validates
/// each of its points).
pub fn load_config(opts: &InputOptions) -> Result<Config, BadInput> {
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
    Ok(config)
}
