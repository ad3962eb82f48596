//! The samples of a long walk that the figures draw: every extreme of every plotted
//! quantity in each of a fixed number of time buckets, so that what a figure holds does not
//! grow with the walk (README "impactless plot").

use super::STICK_EVERY;
use crate::model::{ankle, Leg};
use crate::walk::{Sample, WalkPlan};

/// Walks of at most this many samples are drawn with every sample; longer ones are thinned
/// ([`Thinning`], [`DriftPoints`](super::DriftPoints)) to a fixed number of time buckets, so that what the
/// figures hold does not grow with the walk or with its dt (a resource bound: README
/// "impactless plot"). 4096 points are about four per pixel of a figure 1100 px wide.
pub const MAX_POINTS: u64 = 4096;

/// Time buckets of a thinned walk: each keeps its samples with the first, last, smallest
/// and largest value of every plotted quantity ([`QUANTITIES`]), so every extreme is drawn.
pub const BUCKETS: usize = 1024;

/// Plotted quantities of a sample the thinning keeps the extremes of: τ (6), the reactions
/// (6), the hip (2), both ankles (4), the centre of pressure under each foot (2).
pub const QUANTITIES: usize = 20;

/// The bucket of time `t` on the axis `[t0, t1]`.
pub(super) fn bucket(t: f64, (t0, t1): (f64, f64)) -> usize {
    let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    ((u * BUCKETS as f64) as usize).min(BUCKETS - 1)
}

/// The samples of the figures' 1 ms walk that are drawn, taken one at a time: all of them
/// for a walk of at most [`MAX_POINTS`] samples; otherwise, in every one of [`BUCKETS`]
/// time buckets, the samples holding the first, last, smallest and largest value of each of
/// the [`QUANTITIES`], and always every phase's first and last sample and every stick-figure
/// instant (Fig. 2, the footprints and the phase bands need them). At most
/// (2 + 2·[`QUANTITIES`])·[`BUCKETS`] samples plus the phases' and the stick figures'.
pub struct Thinning<'a> {
    plan: &'a WalkPlan<f64>,
    /// The time axis when thinning, `None` to keep every sample.
    axis: Option<(f64, f64)>,
    /// Threshold of a loaded foot for the centre of pressure, N.
    loaded: f64,
    kept: Vec<Sample<f64>>,
    /// The current bucket and its candidates: (sequence number, sample) forced in, and per
    /// slot (first, last, min and max of each quantity) the sequence number, value, sample.
    current: usize,
    forced: Vec<(u64, Sample<f64>)>,
    slots: Vec<Option<(u64, f64, Sample<f64>)>>,
    seq: u64,
}

impl<'a> Thinning<'a> {
    /// For the walk of `plan` sampled into at most `samples` samples.
    pub fn new(plan: &'a WalkPlan<f64>, samples: u64) -> Thinning<'a> {
        let end = plan.timeline.phases.last().map_or(0.0, |p| {
            <f64 as crate::scalar::Real>::from_rational(&p.end())
        });
        Thinning {
            plan,
            axis: (samples > MAX_POINTS).then_some((0.0, end)),
            loaded: crate::analysis::feasibility::LOAD_FRACTION * plan.model.mass * plan.model.g,
            kept: Vec::new(),
            current: 0,
            forced: Vec::new(),
            slots: vec![None; 2 + 2 * QUANTITIES],
            seq: 0,
        }
    }

    /// The plotted quantities of `s` (NaN: not drawn, e.g. the CoP of an unloaded foot).
    fn quantities(&self, s: &Sample<f64>) -> [f64; QUANTITIES] {
        let mut q = [f64::NAN; QUANTITIES];
        let st = &s.state;
        q[..6].copy_from_slice(st.tau.as_slice());
        for leg in Leg::BOTH {
            let r = &st.reactions[leg.index()];
            let i = leg.index();
            q[6 + 3 * i..9 + 3 * i].copy_from_slice(r.as_slice());
            let a = ankle(&self.plan.model, &st.motion.y, leg);
            q[14 + 2 * i] = a.x;
            q[15 + 2 * i] = a.y;
            if r[1] > self.loaded {
                q[18 + i] = r[2] / r[1];
            }
        }
        q[12] = st.motion.y[0];
        q[13] = st.motion.y[1];
        q
    }

    /// Takes the next sample of the walk (in time order).
    pub fn add(&mut self, s: &Sample<f64>) {
        let Some(axis) = self.axis else {
            self.kept.push(s.clone());
            return;
        };
        let b = bucket(s.t, axis);
        if b != self.current {
            self.flush();
            self.current = b;
        }
        let seq = self.seq;
        self.seq += 1;
        let phase = &self.plan.timeline.phases[s.phase];
        let end = <f64 as crate::scalar::Real>::from_rational(&phase.duration);
        let k = (s.t / STICK_EVERY).round();
        if s.t_local == 0.0 || s.t_local == end || (s.t - k * STICK_EVERY).abs() < 1e-9 {
            self.forced.push((seq, s.clone()));
        }
        let q = self.quantities(s);
        let mut offer = |slot: usize, v: f64, better: fn(f64, f64) -> bool| {
            let take = match &self.slots[slot] {
                None => true,
                Some((_, old, _)) => better(v, *old),
            };
            if take {
                self.slots[slot] = Some((seq, v, s.clone()));
            }
        };
        // First (never replaced) and last (always replaced).
        offer(0, 0.0, |_, _| false);
        offer(1, 0.0, |_, _| true);
        for (i, v) in q.iter().enumerate().filter(|(_, v)| !v.is_nan()) {
            offer(2 + 2 * i, *v, |v, old| v < old);
            offer(3 + 2 * i, *v, |v, old| v > old);
        }
    }

    /// Moves the current bucket's candidates, in time order, to the kept samples.
    fn flush(&mut self) {
        let mut bucket: Vec<(u64, Sample<f64>)> = std::mem::take(&mut self.forced);
        bucket.extend(
            self.slots
                .iter_mut()
                .filter_map(|s| s.take().map(|(n, _, s)| (n, s))),
        );
        bucket.sort_by_key(|(n, _)| *n);
        bucket.dedup_by_key(|(n, _)| *n);
        self.kept.extend(bucket.into_iter().map(|(_, s)| s));
    }

    /// The samples to draw.
    pub fn finish(mut self) -> Vec<Sample<f64>> {
        self.flush();
        self.kept
    }
}
