//! Output of a walk: the CSV of every sample and the per-phase summary table.

mod csv;
pub mod drift;
pub mod golden;
mod summary;

pub use csv::{csv_header, write_csv, write_csv_with, COORD_NAMES, REACTION_NAMES, TORQUE_NAMES};
pub use summary::{phase_summaries, write_summary, PhaseSummary};
