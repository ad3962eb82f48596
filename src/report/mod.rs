//! Output of a walk: the CSV of every sample, the per-phase summary table, what
//! `impactless walk` prints, the walk as typed columns (the Python package), the goldens.

mod columns;
mod csv;
pub mod golden;
mod summary;
mod walk_output;

#[cfg(test)]
pub(crate) use columns::split_csv;
pub use columns::{walk_columns, WalkColumns};
pub use csv::{csv_header, write_csv, write_csv_with, CsvBlock};
pub use summary::{phase_summaries, write_summary, PhaseSummaries, PhaseSummary};
pub use walk_output::{
    precision_label, render_walk, summarize, summarize_programs, TooManyInstants, WalkJob,
    WalkOutput,
};
