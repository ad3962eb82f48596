//! The sweep run: the points from `start` on, computed in parallel on every core a chunk at a
//! time and handed to the sink in point order (spec/05 §5.3). At most one chunk of rows
//! is held (memory bounded whatever the number of points); the stop flag is checked between
//! chunks, so a stop leaves the rows before it complete.

use super::grid::{Grid, Value};
use super::point::{sweep_points, Member, PointOptions, SweepRow};
use crate::config::{Config, Param, Section, Source};
use crate::progress::{current, is_cancelled, Progress};
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Points per chunk per core: 6.4–9 ms of CPU each with the diagnostics (notes/README-sweep.md),
/// so a chunk is about 0.3–0.45 s of work, the most a stop waits; the last group of a chunk
/// (two points of one gait along the force-program axis) leaves the other core idle for at
/// most one group (≈ 4 % of the chunk).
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
    let group = group_len(grid);
    let mut next = start;
    while next < n {
        if stop() || is_cancelled(&cancel) {
            progress.finish();
            return Ok(Err(Stopped { next }));
        }
        let end = (next + chunk).min(n);
        let rows = each_on_its_own_core(&groups(next..end, group), threads, &|r| {
            group_rows(base, grid, r, options, every, source)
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

/// Points computed together ([`sweep_points`]): the values of a last axis
/// `gait.force_program` (the one the sweep adds unless told which program), whose points
/// share validation's reach and conditioning and every single-support sample; 1 otherwise.
fn group_len(grid: &Grid) -> u64 {
    grid.axes
        .last()
        .filter(|a| a.param.section == Section::Gait && a.param.key == "force_program")
        .map_or(1, |a| a.count().max(1))
}

/// `range` cut into runs of consecutive points of the same group (index / `len`), in order.
fn groups(range: Range<u64>, len: u64) -> Vec<Range<u64>> {
    let mut out = Vec::new();
    let mut a = range.start;
    while a < range.end {
        let b = ((a / len + 1) * len).min(range.end);
        out.push(a..b);
        a = b;
    }
    out
}

/// `f(r)` for every run `r` of `runs`, each giving one result per point of `r`, all in
/// order, computed on `threads` threads, each run on one thread alone: each thread is the
/// only worker of its own rayon pool, so the parallel loops inside a point (validation's
/// grids) run inline on it instead of splitting a point's instants across the cores that
/// are busy with other points (the points are the parallelism; nested work stealing only
/// adds its overhead).
fn each_on_its_own_core<R: Send>(
    runs: &[Range<u64>],
    threads: usize,
    f: &(dyn Fn(Range<u64>) -> Vec<R> + Sync),
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Vec<R>>>> = runs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .use_current_thread()
                    .build();
                let work = || loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(run) = runs.get(i) else { break };
                    let r = f(run.clone());
                    *slots[i].lock().expect("no panic holds it") = Some(r);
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
        .flat_map(|s| {
            s.into_inner()
                .expect("no panic holds it")
                .expect("every run computed")
        })
        .collect()
}

/// The rows of the points `range` of `grid`, computed together ([`sweep_points`]).
fn group_rows(
    base: &Config,
    grid: &Grid,
    range: Range<u64>,
    options: &PointOptions,
    every: Option<u64>,
    source: &dyn Fn(&'static Param) -> Source,
) -> Vec<SweepRow> {
    let assignments: Vec<Vec<_>> = range.clone().map(|i| assignments(grid, i)).collect();
    let members: Vec<Member> = range
        .zip(&assignments)
        .map(|(i, a)| Member {
            assignments: a,
            point: i,
            with_drift: with_drift(every, i),
        })
        .collect();
    sweep_points(base, &members, source, options)
}

/// Whether point `i` gets the drift (every `every`-th).
fn with_drift(every: Option<u64>, i: u64) -> bool {
    every.is_some_and(|e| e > 0 && i % e == 0)
}

/// Each varied key of point `i` of `grid`, its value and the value's text.
fn assignments(grid: &Grid, i: u64) -> Vec<(&'static Param, Value, String)> {
    grid.axes
        .iter()
        .zip(grid.point(i))
        .map(|(a, v)| {
            let text = a.text(&v);
            (a.param, v, text)
        })
        .collect()
}
