//! The options every command that computes a walk shares (`--steps`, `--dt`, `--config`,
//! `--max-rows`).

use super::values::{max_rows, steps};
use crate::app::input::InputOptions;
use crate::scalar::Decimal;
use clap::Args;
use std::path::PathBuf;

/// Options shared by every command that computes a walk.
#[derive(Args, Debug, Clone)]
pub struct WalkOptions {
    /// Number of steps K (SS phases), at least 2 [default: 6].
    #[arg(long, value_name = "K", allow_negative_numbers = true, value_parser = steps)]
    pub steps: Option<u32>,
    /// Sampling interval in seconds (an exact decimal) [default: 0.01].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<Decimal>,
    /// Read the model, gait and output settings from a TOML file (`impactless config
    /// --default` prints one); --steps and --dt override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Refuse walks (and `compare` files) with more rows than this (a resource limit)
    /// [default: 5000000].
    #[arg(long, value_name = "ROWS", allow_negative_numbers = true, value_parser = max_rows)]
    pub max_rows: Option<u64>,
}

impl WalkOptions {
    /// The application layer's form of these options ([`InputOptions`]).
    pub fn input(&self) -> InputOptions {
        InputOptions {
            config: self.config.clone(),
            steps: self.steps,
            dt: self.dt.clone(),
            max_rows: self.max_rows,
        }
    }
}
