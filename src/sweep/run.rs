//! The sweep run: the points from `start` on, computed in parallel on every core a chunk at a
//! time and handed to the sink in point order (spec/05 §5.3). At most one chunk of rows
//! is held (memory bounded whatever the number of points); the stop flag is checked between
//! chunks, so a stop leaves the rows before it complete.

use super::grid::Grid;
use super::point::{sweep_point, PointOptions, SweepRow};
use crate::config::{Config, Param, Source};
use crate::progress::{current, is_cancelled, Progress};
use rayon::prelude::*;

/// Points per chunk per core: ≈ 2 ms each with the diagnostics, so a chunk is about 0.1 s
/// of work, the most a stop waits.
const CHUNK_PER_CORE: u64 = 48;

/// The run was stopped (the stop flag) before its last point; the rows before `next` were
/// handed over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stopped {
    /// The first point not handed over.
    pub next: u64,
}

/// Computes points `start..grid.len()` of `grid` over `base` and hands each row to `sink` in
/// point order; the drift at every `every`-th point (point % every == 0) when
/// `options.drift_bits` is set. `source(key)` says where a varied key was set, for the
/// messages. Stops between chunks when `stop()` (or the thread's [`crate::progress::Cancel`])
/// says so.
#[allow(clippy::too_many_arguments)]
pub fn run_sweep<E>(
    base: &Config,
    grid: &Grid,
    start: u64,
    options: &PointOptions,
    every: Option<u64>,
    source: &(dyn Fn(&'static Param) -> Source + Sync),
    progress: &dyn Progress,
    stop: &(dyn Fn() -> bool + Sync),
    mut sink: impl FnMut(&SweepRow) -> Result<(), E>,
) -> Result<Result<(), Stopped>, E> {
    let n = grid.len();
    let cancel = current();
    progress.stage("sweep", Some(n.saturating_sub(start)), "points");
    let chunk = CHUNK_PER_CORE * rayon::current_num_threads() as u64;
    let mut next = start;
    while next < n {
        if stop() || is_cancelled(&cancel) {
            progress.finish();
            return Ok(Err(Stopped { next }));
        }
        let end = (next + chunk).min(n);
        let rows: Vec<SweepRow> = (next..end)
            .into_par_iter()
            .map(|i| point_row(base, grid, i, options, every, source))
            .collect();
        for r in &rows {
            sink(r)?;
            progress.advance(1);
        }
        next = end;
    }
    progress.finish();
    Ok(Ok(()))
}

/// The row of point `i` of `grid`.
pub(super) fn point_row(
    base: &Config,
    grid: &Grid,
    i: u64,
    options: &PointOptions,
    every: Option<u64>,
    source: &dyn Fn(&'static Param) -> Source,
) -> SweepRow {
    let values = grid.point(i);
    let assignments: Vec<_> = grid
        .axes
        .iter()
        .zip(values)
        .map(|(a, v)| {
            let text = a.text(&v);
            (a.param, v, text)
        })
        .collect();
    let with_drift = every.is_some_and(|e| e > 0 && i % e == 0);
    sweep_point(base, &assignments, source, i, options, with_drift)
}
