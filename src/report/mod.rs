//! Output of a walk: the CSV of every sample, the per-phase summary table, what
//! `impactless walk` prints, the conditioning along the walk, the goldens.

mod csv;
pub mod golden;
mod summary;
mod walk_output;

pub use csv::{csv_header, csv_row, write_csv, write_csv_with};
pub use summary::{phase_summaries, write_summary, PhaseSummaries, PhaseSummary};
pub use walk_output::{render_walk, walk_output, WalkJob, WalkOutput};
