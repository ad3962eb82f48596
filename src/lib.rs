//! # impactless
//!
//! The numerical reference for the impactless walk of Blajer & Schiehlen, *Walking Without
//! Impacts as a Motion/Force Control Problem* (ASME J. Dyn. Sys. Meas. Control, 1992): the
//! seven-link planar biped of Fig. 1, its program of motion (Eqs. 14–19), the nominal control
//! τ_n (Eq. 9) and ground reactions (Eqs. 6, 19), written once over a scalar type and run in
//! f64 and in MPFR arbitrary precision.
//!
//! The mathematics is in `spec/`; every function cites the equation it implements.
//!
//! | concept | module |
//! |---|---|
//! | scalar abstraction, exact decimals | [`scalar`] |
//! | M(y), h(ẏ, y), B, kinematics (Eq. 1, Appendix) | [`model`] |
//! | constraints, program of motion, nominal motion (Eqs. 2, 8, 14–18) | [`program`] |
//! | τ_n (Eq. 9), λ_c (Eq. 6), λ_bn (Eq. 19), the pipeline at one instant (Eqs. 8 → 9 → 6 → 19) | [`inverse_dynamics`] |
//! | the managed leg's force program: Eq. (19) or the ZMP blend | [`force_program`] |
//! | the whole walk | [`walk`] |
//! | the 39 values of a sample: names, groups, order | [`sample`] |
//! | MPFR reference scalar | [`reference`](mod@reference) |
//! | the one seeded generator (noise, random states) | [`rng`] |
//! | output: CSV, summary, what `walk` prints, goldens | [`report`] |
//! | the certificate of a model | [`certify`] |
//! | model/gait files (TOML, exact decimals), the parameter table | [`config`] |
//! | the one CSV reader of every CSV input, its `FILE:LINE:COLUMN` errors | [`csv_input`] |
//! | opening an input file without blocking on a FIFO that has no writer | [`input_file`] |
//! | validation of every input before computing | [`validation`] |
//! | bad input against a failed computation | [`failure`] |
//! | Markdown tables and the number formats of every report | [`markdown`] |
//! | figures of the walk (Figs. 2, 4, 5 and more), SVG | [`figures`] |
//! | analyses of a walk: drift, compare, κ₁ (Eqs. 1, 6, 8, 9), demands on the ground (F_y ≥ 0, friction, centre of pressure) | [`analysis`] |
//! | feedback law Δτ (Eqs. 10–13): G_p, G_f, φ*, gains | [`feedback`] |
//! | the controller of Eqs. (10)–(13) step by step, for another simulator or a robot | [`control`] |
//! | what a simulated plant differs by from the nominal (`[perturbation]`) | [`perturbation`] |
//! | the closed loop on a simulated, perturbed biped: plant, RK4, impacts, scenarios | [`simulation`] |
//! | gait sweeps: a grid over table keys, each point's verdict and figures | [`sweep`] |
//! | URDF/MJCF export, joint coordinates, M and h for peer tools | [`export`] |
//! | what a long run reports as it goes (`Progress`) and its stop flag (`Cancel`) | [`progress`] |
//! | one file per command: input resolution, progress bars, flag wording, exit status (spec/04 §4.7) | [`app`] |
//! | the command line (parses, calls one command of [`app`]) | [`cli`] |

#![warn(missing_docs)]

pub mod analysis;
pub mod app;
pub mod certify;
pub mod cli;
pub mod config;
pub mod control;
pub mod csv_input;
pub mod export;
pub mod failure;
pub mod feedback;
pub mod figures;
pub mod force_program;
pub mod input_file;
pub mod inverse_dynamics;
pub mod linalg;
pub mod markdown;
pub mod model;
pub mod perturbation;
pub mod program;
pub mod progress;
#[cfg(feature = "python")]
mod python;
pub mod reference;
pub mod report;
pub mod rng;
pub mod sample;
pub mod scalar;
pub mod simulation;
pub mod sweep;
pub mod validation;
pub mod walk;

pub use scalar::{Decimal, Real};
