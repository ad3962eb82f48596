//! The sweep run: the points from `start` on, computed in parallel on every core a chunk at a
//! time and handed to the sink in point order (spec/05 §5.3). At most one chunk of rows
//! is held (memory bounded whatever the number of points); the stop flag is checked between
//! chunks, so a stop leaves the rows before it complete.

use super::grid::Grid;
use super::point::{sweep_point, PointOptions, SweepRow};
use crate::config::{Config, Param, Source};
use crate::progress::{current, is_cancelled, Progress};
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Points per chunk per core: ≈ 14 ms of CPU each with the diagnostics (notes/README-sweep.md),
/// so a chunk is about 0.7 s of work, the most a stop waits; the last point of a chunk leaves
/// the other core idle for at most one point (≈ 2 % of the chunk).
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
    let threads = rayon::current_num_threads();
    let chunk = CHUNK_PER_CORE * threads as u64;
    let mut next = start;
    while next < n {
        if stop() || is_cancelled(&cancel) {
            progress.finish();
            return Ok(Err(Stopped { next }));
        }
        let end = (next + chunk).min(n);
        let rows = each_on_its_own_core(next..end, threads, &|i| {
            point_row(base, grid, i, options, every, source)
        });
        for r in &rows {
            sink(r)?;
            progress.advance(1);
        }
        next = end;
    }
    progress.finish();
    Ok(Ok(()))
}

/// `f(i)` for every `i` of `range`, in order, computed on `threads` threads, each point on
/// one thread alone: each thread is the only worker of its own rayon pool, so the parallel
/// loops inside a point (the walk's stream, validation's grids) run inline on it instead of
/// splitting a point's instants across the cores that are busy with other points (the
/// points are the parallelism; nested work stealing only adds its overhead).
fn each_on_its_own_core<R: Send>(
    range: Range<u64>,
    threads: usize,
    f: &(dyn Fn(u64) -> R + Sync),
) -> Vec<R> {
    let (start, end) = (range.start, range.end);
    let next = AtomicU64::new(start);
    let slots: Vec<Mutex<Option<R>>> = range.map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .use_current_thread()
                    .build();
                let work = || loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= end {
                        break;
                    }
                    let r = f(i);
                    *slots[(i - start) as usize]
                        .lock()
                        .expect("no panic holds it") = Some(r);
                };
                match pool {
                    Ok(pool) => pool.install(work),
                    // No pool (cannot happen short of running out of threads): the inner
                    // loops go to the global pool, as from any thread.
                    Err(_) => work(),
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .expect("no panic holds it")
                .expect("every point computed")
        })
        .collect()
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
