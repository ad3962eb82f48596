//! The closed loop of the paper's Sec. 3 on a simulated biped (spec/06-feedback-and-simulation.md):
//! the plant (forward dynamics under the material constraints, with its own parameters), a
//! fixed-step RK4 integrator whose steps land exactly on the phase switches, touchdown and
//! lift-off, the controller τ = τ_n + Δτ of Eq. (11), scenarios, and the per-step summary.
//!
//! Its systems, each in a file: [`setup`] (what a run is given, why it cannot run),
//! [`validate`] (the checks before a run), `controller` (the controller's step, the plant's
//! response and the force loop at one instant), [`events`] (start pose, touchdown, lift-off,
//! fall), [`observer`] (what a run tells its recorders), [`closed_loop`] (the stepping),
//! [`summary`] (the per-step summary, an observer) and [`output`] (the CSV and the scenario
//! table); [`drive`] runs the unilateral plant without the walk (its tests, §6.15).

pub mod closed_loop;
pub mod contact;
pub(crate) mod controller;
pub mod drive;
pub mod events;
pub mod integrator;
pub mod observer;
pub mod output;
pub mod plant;
pub mod scenario;
pub mod setup;
pub mod summary;
pub mod validate;

pub use closed_loop::{observe, simulate};
pub use events::{Fall, Liftoff, TouchdownRecord};
pub use observer::{Observer, PhiTrace, Row, StepSample, WalkEnd};
pub use scenario::{NoiseSource, Perturbation, Scenario, ScenarioError};
pub use setup::{plant_model, Problem, RunParam, Setup, SimError};
pub use summary::{write_markdown, EndState, Outcome, StepSummary};
pub use validate::{validate_run, validate_setup};
