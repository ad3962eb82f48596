//! The instants the feasibility report evaluates: the walk's own rows ([`SampleTimes`], the
//! one sample schedule) merged, phase by phase, with a fine grid near both ends of every phase
//! and the touchdown probes.

use super::{TOUCHDOWN_PROBES, ZOOM_STEP, ZOOM_WINDOW};
use crate::program::Timeline;
use crate::walk::{SampleTime, SampleTimes};
use rug::Rational;
use std::iter::Peekable;
use std::sync::Arc;

/// An upper bound on the instants [`feasibility`](super::feasibility) evaluates before bisection, for a walk of
/// `rows` output rows and `phases` phases: the rows plus, per phase, the two zoom windows
/// and the probes at both ends (a resource limit, checked against the row limit).
pub fn instant_bound(rows: u64, phases: u64) -> u64 {
    let per_window = (ZOOM_WINDOW * ZOOM_STEP.1 as f64 / ZOOM_STEP.0 as f64).ceil() as u64;
    let per_phase = 2 * per_window + 2 * TOUCHDOWN_PROBES.len() as u64;
    rows.saturating_add(phases.saturating_mul(per_phase))
}

/// The evaluation instants: the walk's sample times at `dt` plus the zoom grids and probes,
/// per phase in increasing local time, without duplicates; generated one at a time (the
/// walk's rows are never all held).
pub(super) struct EvaluationInstants<'a> {
    timeline: &'a Timeline,
    dt: Rational,
    /// The phase being generated.
    phase: usize,
    grid: Peekable<SampleTimes<'a>>,
    /// The zoom and probe instants of the phase, increasing, without duplicates, and the
    /// next one's index.
    extra: (Arc<Vec<Rational>>, usize),
    /// The zoom instants by phase duration (they depend on nothing else): the steady phases
    /// of a walk share a few durations.
    by_duration: Vec<(Rational, Arc<Vec<Rational>>)>,
}

impl<'a> EvaluationInstants<'a> {
    /// The instants of the walk `timeline` sampled at `dt`.
    pub(super) fn new(timeline: &'a Timeline, dt: &Rational) -> Self {
        let mut me = EvaluationInstants {
            timeline,
            dt: dt.clone(),
            phase: 0,
            grid: SampleTimes::phase(timeline, dt, 0).peekable(),
            extra: (Arc::new(Vec::new()), 0),
            by_duration: Vec::new(),
        };
        me.extra = (me.zoom_of(0), 0);
        me
    }

    /// [`zoom_locals`] of phase `p`, computed once per duration.
    fn zoom_of(&mut self, p: usize) -> Arc<Vec<Rational>> {
        let Some(phase) = self.timeline.phases.get(p) else {
            return Arc::new(Vec::new());
        };
        if let Some((_, z)) = self.by_duration.iter().find(|(d, _)| *d == phase.duration) {
            return z.clone();
        }
        let z = Arc::new(zoom_locals(self.timeline, p));
        self.by_duration.push((phase.duration.clone(), z.clone()));
        z
    }
}

/// The zoom grids and probes of phase `p` (local times), increasing, without duplicates.
pub(super) fn zoom_locals(timeline: &Timeline, p: usize) -> Vec<Rational> {
    let Some(phase) = timeline.phases.get(p) else {
        return Vec::new();
    };
    let step = Rational::from(ZOOM_STEP);
    let window = Rational::from_f64(ZOOM_WINDOW).expect("finite");
    let dur = &phase.duration;
    let w = if Rational::from(&window * 2u32) < *dur {
        window.clone()
    } else {
        Rational::from(dur / 2u32)
    };
    // Four increasing runs — the grid after the start, the grid before the end, the probes
    // after the start, the probes before the end — sorted by one stable sort, which merges
    // runs (a few comparisons per instant, not log n: this runs once per phase of every walk).
    let mut grid = Vec::new();
    let mut k = Rational::from(&step);
    while k <= w {
        grid.push(k.clone());
        k += &step;
    }
    let probes: Vec<Rational> = TOUCHDOWN_PROBES
        .iter()
        .map(|&probe| Rational::from_f64(probe).expect("finite"))
        .filter(|q| q < dur)
        .collect();
    let mut locals = Vec::with_capacity(2 * (grid.len() + probes.len()));
    locals.extend(grid.iter().rev().map(|k| Rational::from(dur - k)));
    locals.extend(probes.iter().rev().map(|q| Rational::from(dur - q)));
    locals.extend(grid);
    locals.extend(probes);
    locals.sort();
    locals.dedup();
    locals
}

impl Iterator for EvaluationInstants<'_> {
    /// The instant, and whether it is one of the walk's own rows (a [`SampleTimes`] instant).
    type Item = (SampleTime, bool);

    fn next(&mut self) -> Option<(SampleTime, bool)> {
        loop {
            let phase = self.timeline.phases.get(self.phase)?;
            let extra = self.extra.0.get(self.extra.1);
            let take_grid = match (self.grid.peek(), extra) {
                (None, None) => {
                    self.phase += 1;
                    self.grid = SampleTimes::phase(self.timeline, &self.dt, self.phase).peekable();
                    self.extra = (self.zoom_of(self.phase), 0);
                    continue;
                }
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(g), Some(x)) => match g.local.cmp(x) {
                    std::cmp::Ordering::Less => true,
                    std::cmp::Ordering::Greater => false,
                    std::cmp::Ordering::Equal => {
                        // The same instant: once.
                        self.extra.1 += 1;
                        true
                    }
                },
            };
            if take_grid {
                return self.grid.next().map(|st| (st, true));
            }
            let local = self.extra.0[self.extra.1].clone();
            self.extra.1 += 1;
            let t = Rational::from(&phase.start + &local);
            return Some((
                SampleTime {
                    phase: self.phase,
                    t,
                    local,
                },
                false,
            ));
        }
    }
}
