//! Output of a walk: the CSV of every sample, the per-phase summary table, what
//! `impactless walk` prints, the conditioning along the walk, the goldens.

mod csv;
pub mod golden;
mod summary;
mod walk_output;

pub use csv::{csv_header, write_csv, write_csv_with};
pub use summary::{phase_summaries, write_summary, PhaseSummary};
pub use walk_output::{render_walk, walk_output, WalkOutput};
