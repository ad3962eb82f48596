//! The instants the feasibility report evaluates: the walk's own rows ([`SampleTimes`], the
//! one sample schedule) merged, phase by phase, with a fine grid near both ends of every phase
//! and the touchdown probes.

use super::{TOUCHDOWN_PROBES, ZOOM_STEP, ZOOM_WINDOW};
use crate::program::Timeline;
use crate::scalar::fraction::{canonical, gcd};
use crate::walk::{SampleTime, SampleTimes};
use rug::Rational;
use std::cmp::Ordering;
use std::iter::Peekable;
use std::sync::Arc;

/// A fraction n/d in lowest terms in machine integers (d > 0).
type Small = (u64, u64);

/// `q` as a [`Small`] when its numerator and denominator fit (`q` ≥ 0).
fn small(q: &Rational) -> Option<Small> {
    Some((q.numer().to_u64()?, q.denom().to_u64()?))
}

/// A zoom or probe instant of a phase: its exact local time, and the same fraction in
/// machine integers when it fits (the grid's k/10000 s and their distances from the phase
/// end; the probes, binary fractions of 2^-50 s and finer, do not).
pub(super) type Local = (Rational, Option<Small>);

/// a/b + c/d, exact, in lowest terms, formed in u128 (`None` if a sum leaves u128): the
/// canonical fraction `Rational` addition gives, without its GMP temporaries (they were a
/// twentieth of a sweep point's instructions).
fn add_small((a, b): Small, (c, d): Small) -> Option<Rational> {
    let (a, b, c, d) = (u128::from(a), u128::from(b), u128::from(c), u128::from(d));
    let n = (a * d).checked_add(c * b)?;
    let m = b * d;
    let g = gcd(n, m);
    Some(canonical(n / g, m / g))
}

/// a/b against `x`, by cross-multiplication in u128 when `a/b` and `x` are small (the
/// products of two u64 are exact in u128), otherwise as rationals.
fn cmp_local(a: &Rational, x: &Local) -> Ordering {
    match (small(a), x.1) {
        (Some((an, ad)), Some((xn, xd))) => {
            (u128::from(an) * u128::from(xd)).cmp(&(u128::from(xn) * u128::from(ad)))
        }
        _ => a.cmp(&x.0),
    }
}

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
    extra: (Arc<Vec<Local>>, usize),
    /// The phase's start as a small fraction, when it is one.
    start: Option<Small>,
    /// The zoom instants by phase duration (they depend on nothing else): the steady phases
    /// of a walk share a few durations.
    by_duration: Vec<(Rational, Arc<Vec<Local>>)>,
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
            start: None,
            by_duration: Vec::new(),
        };
        me.enter(0);
        me
    }

    /// Starts the zoom instants of phase `p`.
    fn enter(&mut self, p: usize) {
        self.extra = (self.zoom_of(p), 0);
        self.start = self.timeline.phases.get(p).and_then(|ph| small(&ph.start));
    }

    /// [`zoom_instants`] of phase `p`, computed once per duration.
    fn zoom_of(&mut self, p: usize) -> Arc<Vec<Local>> {
        let Some(phase) = self.timeline.phases.get(p) else {
            return Arc::new(Vec::new());
        };
        if let Some((_, z)) = self.by_duration.iter().find(|(d, _)| *d == phase.duration) {
            return z.clone();
        }
        let z = Arc::new(zoom_instants(self.timeline, p));
        self.by_duration.push((phase.duration.clone(), z.clone()));
        z
    }
}

/// The zoom grids and probes of phase `p` (local times, each with its small fraction where
/// it has one), increasing, without duplicates: the grid k·[`ZOOM_STEP`] ≤ w after the start
/// and the same distances before the end, w = min([`ZOOM_WINDOW`], duration / 2), and the
/// [`TOUCHDOWN_PROBES`] inside the phase after the start and before the end (the tests
/// compare them with their construction in rationals). The grid's fractions are formed in
/// u128 when the duration's fit in u64 (in rationals they were a twentieth of a point).
pub(super) fn zoom_instants(timeline: &Timeline, p: usize) -> Vec<Local> {
    let Some(phase) = timeline.phases.get(p) else {
        return Vec::new();
    };
    let local = |q: Rational| {
        let s = small(&q);
        (q, s)
    };
    let step = Rational::from(ZOOM_STEP);
    let window = Rational::from_f64(ZOOM_WINDOW).expect("finite");
    let dur = &phase.duration;
    let w = if Rational::from(&window * 2u32) < *dur {
        window
    } else {
        Rational::from(dur / 2u32)
    };
    // The grid's last index, ⌊w / step⌋.
    let last = rug::Integer::from(Rational::from(&w / &step).floor_ref());
    let (sn, sd) = (ZOOM_STEP.0 as u64, ZOOM_STEP.1 as u64);
    // k·step and duration − k·step, each in lowest terms (the u128 path when they fit).
    let grid_at = |k: u64| -> (Local, Local) {
        let fast = small(dur).zip(k.checked_mul(sn)).map(|((a, b), n)| {
            let (a, b, n, d) = (u128::from(a), u128::from(b), u128::from(n), u128::from(sd));
            let g = gcd(n, d);
            let after = canonical(n / g, d / g);
            // a/b − n/d = (a d − n b)/(b d) > 0: k·step ≤ w < duration.
            let (m, e) = (a * d - n * b, b * d);
            let g = gcd(m, e);
            let before = canonical(m / g, e / g);
            (after, before)
        });
        let (after, before) = fast.unwrap_or_else(|| {
            let after = Rational::from(&step * k);
            let before = Rational::from(dur - &after);
            (after, before)
        });
        (local(after), local(before))
    };
    let count = last.to_u64().expect("at most w / step: a few hundred");
    let (mut grid, mut before_end): (Vec<Local>, Vec<Local>) = (1..=count).map(grid_at).unzip();
    let probes = probes_inside(dur);
    // Four increasing runs — the grid before the end, the probes before the end, the grid
    // after the start, the probes after the start — sorted by one stable sort, which merges
    // runs (a few comparisons per instant, not log n).
    let mut locals = Vec::with_capacity(2 * (grid.len() + probes.len()));
    before_end.reverse();
    locals.append(&mut before_end);
    locals.extend(probes.iter().rev().map(|q| local(Rational::from(dur - q))));
    locals.append(&mut grid);
    locals.extend(probes.into_iter().map(local));
    locals.sort_by(cmp_locals);
    locals.dedup_by(|a, b| cmp_locals(a, b) == Ordering::Equal);
    locals
}

/// The [`TOUCHDOWN_PROBES`] shorter than `duration`, exact, increasing.
pub(super) fn probes_inside(duration: &Rational) -> Vec<Rational> {
    TOUCHDOWN_PROBES
        .iter()
        .map(|&probe| Rational::from_f64(probe).expect("finite"))
        .filter(|q| q < duration)
        .collect()
}

/// Two local times in order: by cross-multiplication in u128 when both are small, otherwise
/// as rationals.
fn cmp_locals(x: &Local, y: &Local) -> Ordering {
    match (x.1, y.1) {
        (Some((xn, xd)), Some((yn, yd))) => {
            (u128::from(xn) * u128::from(yd)).cmp(&(u128::from(yn) * u128::from(xd)))
        }
        _ => x.0.cmp(&y.0),
    }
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
                    self.enter(self.phase);
                    continue;
                }
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(g), Some(x)) => match cmp_local(&g.local, x) {
                    Ordering::Less => true,
                    Ordering::Greater => false,
                    Ordering::Equal => {
                        // The same instant: once.
                        self.extra.1 += 1;
                        true
                    }
                },
            };
            if take_grid {
                return self.grid.next().map(|st| (st, true));
            }
            let x = &self.extra.0[self.extra.1];
            self.extra.1 += 1;
            let t = match (self.start, x.1) {
                (Some(s), Some(l)) => add_small(s, l),
                _ => None,
            }
            .unwrap_or_else(|| Rational::from(&phase.start + &x.0));
            let local = x.0.clone();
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
