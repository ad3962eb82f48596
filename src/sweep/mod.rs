//! Gait sweeps (`impactless sweep`, spec/05-validation-and-feasibility.md §5.3): a grid over
//! keys of the parameter table, and per point the validation verdict and the figures of the
//! walk's summary, feasibility report and drift report.
//!
//! The parts, one file each: the axes and the grid (`grid.rs`), one point's figures
//! (`point.rs`), the columns of a row (`columns.rs`) and the parallel run in point order
//! (`run.rs`). Nothing here computes a figure of its own but the positive work (`work.rs`,
//! which no other report has): every other figure is read off the same functions
//! `walk --summary`, `walk --feasibility` and `drift` print
//! ([`crate::report::summarize_programs`], the serial form of `summarize`;
//! [`crate::validation::validate_scope`]'s two parts; [`crate::analysis::drift::drift_report`]).
//! The points of one gait along a `gait.force_program` axis are computed together
//! ([`sweep_points`], spec/05 §5.3 "Both programs at once").

mod columns;
mod grid;
mod point;
mod run;
#[cfg(test)]
mod tests;
mod work;

pub use columns::{cells, columns, csv_header, csv_line, json_line, Cell, Column};
pub use grid::{
    parse_axis, parse_value, value_text, Axis, AxisError, Grid, Value, MAX_COUNT, MAX_POINTS,
};
pub use point::{
    sweep_point, sweep_points, Figures, Member, Outcome, PointOptions, Steady, SweepRow,
};
pub use run::{run_sweep, Stopped};
pub use work::PositiveWork;
