//! The instants the feasibility report evaluates: the walk's own rows ([`SampleTimes`], the
//! one sample schedule) merged, phase by phase, with a fine grid near both ends of every phase
//! and the touchdown probes.

use super::{TOUCHDOWN_PROBES, ZOOM_STEP, ZOOM_WINDOW};
use crate::program::Timeline;
use crate::walk::{SampleTime, SampleTimes};
use rug::Rational;
use std::iter::Peekable;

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
    /// The zoom and probe instants of the phase, increasing, without duplicates.
    extra: Peekable<std::vec::IntoIter<Rational>>,
}

impl<'a> EvaluationInstants<'a> {
    /// The instants of the walk `timeline` sampled at `dt`.
    pub(super) fn new(timeline: &'a Timeline, dt: &Rational) -> Self {
        EvaluationInstants {
            timeline,
            dt: dt.clone(),
            phase: 0,
            grid: SampleTimes::phase(timeline, dt, 0).peekable(),
            extra: zoom_locals(timeline, 0).into_iter().peekable(),
        }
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
    let mut locals = Vec::new();
    let mut k = Rational::from(&step);
    while k <= w {
        locals.push(k.clone());
        locals.push(Rational::from(dur - &k));
        k += &step;
    }
    for probe in TOUCHDOWN_PROBES {
        let q = Rational::from_f64(probe).expect("finite");
        if q < *dur {
            locals.push(Rational::from(dur - &q));
            locals.push(q);
        }
    }
    locals.sort_unstable();
    locals.dedup();
    locals
}

impl Iterator for EvaluationInstants<'_> {
    /// The instant, and whether it is one of the walk's own rows (a [`SampleTimes`] instant).
    type Item = (SampleTime, bool);

    fn next(&mut self) -> Option<(SampleTime, bool)> {
        loop {
            let phase = self.timeline.phases.get(self.phase)?;
            let take_grid = match (self.grid.peek(), self.extra.peek()) {
                (None, None) => {
                    self.phase += 1;
                    self.grid = SampleTimes::phase(self.timeline, &self.dt, self.phase).peekable();
                    self.extra = zoom_locals(self.timeline, self.phase)
                        .into_iter()
                        .peekable();
                    continue;
                }
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(g), Some(x)) => match g.local.cmp(x) {
                    std::cmp::Ordering::Less => true,
                    std::cmp::Ordering::Greater => false,
                    std::cmp::Ordering::Equal => {
                        // The same instant: once.
                        self.extra.next();
                        true
                    }
                },
            };
            if take_grid {
                return self.grid.next().map(|st| (st, true));
            }
            let local = self.extra.next().expect("peeked");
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
