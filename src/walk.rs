//! A whole walk: the timeline, each phase's program in the scalar type, the λ_b0 of every
//! double-support phase (Eq. 6 at the end of the preceding SS phase), and the samples
//! (spec/03-inverse-dynamics.md §3.6; samples: spec/02-program-of-motion.md §2.9).

use crate::force_program::{BlendPhase, ForceProgramKind, ForceProgramSpec, ManagedProgram};
pub use crate::inverse_dynamics::WalkErrorCause;
use crate::inverse_dynamics::{evaluate, InverseDynamics};
use crate::model::{Leg, Model, ModelSpec, Reaction};
use crate::program::{GaitSpec, PhaseKind, PhaseProgram, Timeline};
use crate::scalar::lowest_terms;
use crate::scalar::Real;
use rayon::prelude::*;
use rug::{Integer, Rational};
use std::fmt;

/// Why a walk cannot be computed at some instant.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkError {
    /// Phase name (`SS0`, `DS1`, …).
    pub phase: String,
    /// Time into the walk, s.
    pub t: f64,
    /// What failed.
    pub cause: WalkErrorCause,
}

impl fmt::Display for WalkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.cause == WalkErrorCause::Interrupted {
            return f.write_str("interrupted");
        }
        write!(f, "{} at t = {} s: ", self.phase, self.t)?;
        match &self.cause {
            WalkErrorCause::Kinematics(e) => write!(f, "{e}"),
            WalkErrorCause::Singular(what) => write!(f, "{what} is singular"),
            WalkErrorCause::NonFinite(what) => write!(
                f,
                "{what} left the floating-point range (a numerical blow-up, not a fall)"
            ),
            WalkErrorCause::Interrupted => f.write_str("interrupted"),
            WalkErrorCause::NoZmp(end) => write!(
                f,
                "the ground does not push the whole body up (F_y ≤ 0) at {end}: the zmp-blend \
                 force program needs a zero-moment point there (force_program = \"paper\" needs none)"
            ),
            WalkErrorCause::Contact(what) => write!(f, "contact modes: {what}"),
        }
    }
}

impl std::error::Error for WalkError {}

impl WalkError {
    /// The computation was asked to stop ([`crate::progress::Cancel`]).
    pub fn interrupted() -> WalkError {
        WalkError {
            phase: String::new(),
            t: 0.0,
            cause: WalkErrorCause::Interrupted,
        }
    }
}

/// The walk before sampling: timeline, per-phase programs and force-program amplitudes.
#[derive(Clone, Debug)]
pub struct WalkPlan<S: Real> {
    /// The model, in S.
    pub model: Model<S>,
    /// The phases.
    pub timeline: Timeline,
    /// Each phase's program.
    pub programs: Vec<PhaseProgram<S>>,
    /// λ_b0 of each phase (Some for double support): the managed foot's reaction at touchdown.
    pub lambda_b0: Vec<Option<Reaction<S>>>,
    /// The ZMP blend's constants of each phase (Some for double support under
    /// `force_program = "zmp-blend"`; spec/03 §3.13).
    pub blend: Vec<Option<BlendPhase<S>>>,
}

impl<S: Real> WalkPlan<S> {
    /// Lays out the walk and computes every λ_b0 (Eq. 6 at the end of each SS phase that
    /// precedes a DS phase) and, for the ZMP blend, each DS phase's constants (spec/03
    /// §3.13). The gait must be valid (K ≥ 2, v0 > 0).
    pub fn new(spec: &ModelSpec, gait: &GaitSpec) -> Result<Self, WalkError> {
        let model = spec.to_model::<S>();
        let timeline = Timeline::new(gait);
        let programs = timeline.programs::<S>(gait);
        let n = programs.len();
        let mut plan = WalkPlan {
            model,
            timeline,
            programs,
            lambda_b0: vec![None; n],
            blend: vec![None; n],
        };
        // Each DS phase's constants depend on the preceding SS phase alone: computed in
        // parallel (in the caller's arithmetic context), filed in order, the first error in
        // time order reported (a 20 000-step walk has 19 999 DS phases).
        let double: Vec<usize> = (0..n)
            .filter(|&i| plan.timeline.phases[i].kind == PhaseKind::Double)
            .collect();
        let ctx = S::context();
        let constants: Vec<_> = double
            .par_iter()
            .map(|&i| S::in_context(ctx, || plan.double_support(i, gait)))
            .collect();
        for (i, c) in double.into_iter().zip(constants) {
            let (lambda_b0, blend) = c?;
            plan.lambda_b0[i] = Some(lambda_b0);
            plan.blend[i] = blend;
        }
        Ok(plan)
    }

    /// λ_b0 of DS phase `i` (Eq. 6 at the end of SS phase i − 1) and, for the ZMP blend, the
    /// phase's constants.
    fn double_support(
        &self,
        i: usize,
        gait: &GaitSpec,
    ) -> Result<(Reaction<S>, Option<BlendPhase<S>>), WalkError> {
        let prev = &self.programs[i - 1];
        let end = self.state(i - 1, &prev.duration)?;
        let lambda_b0 = end.reactions[prev.standing.index()].clone();
        let blend = if gait.force.kind == ForceProgramKind::ZmpBlend {
            Some(self.blend_phase(i, &gait.force, &lambda_b0)?)
        } else {
            None
        };
        Ok((lambda_b0, blend))
    }

    /// The ZMP blend's constants of DS phase `i`: the whole-body wrench at touchdown is λ_b0
    /// (the trailing foot carries everything), at lift-off it is Eq. (6) with λ_b = 0.
    fn blend_phase(
        &self,
        i: usize,
        spec: &ForceProgramSpec,
        lambda_b0: &Reaction<S>,
    ) -> Result<BlendPhase<S>, WalkError> {
        let prog = &self.programs[i];
        let (c, b) = (prog.standing, prog.standing.other());
        let liftoff = evaluate(&self.model, prog, ManagedProgram::None, &prog.duration)
            .map_err(|cause| self.error(i, &prog.duration, cause))?;
        let (x_c, x_b) = (
            prog.ankles[c.index()].clone(),
            prog.ankles[b.index()].clone(),
        );
        BlendPhase::new(spec, x_c, x_b, lambda_b0, &liftoff.reactions[c.index()]).map_err(|end| {
            let t = if end == "touchdown" {
                S::zero()
            } else {
                prog.duration.clone()
            };
            self.error(i, &t, WalkErrorCause::NoZmp(end))
        })
    }

    /// The force program of phase `phase` (none in single support).
    pub fn managed(&self, phase: usize) -> ManagedProgram<'_, S> {
        match (
            self.blend.get(phase).and_then(Option::as_ref),
            self.lambda_b0.get(phase).and_then(Option::as_ref),
        ) {
            (Some(b), _) => ManagedProgram::ZmpBlend(b),
            (None, Some(l0)) => ManagedProgram::Paper(l0),
            (None, None) => ManagedProgram::None,
        }
    }

    fn error(&self, phase: usize, t_local: &S, cause: WalkErrorCause) -> WalkError {
        WalkError {
            phase: self.timeline.phases[phase].name(),
            t: (S::from_rational(&self.timeline.phases[phase].start) + t_local.clone()).to_f64(),
            cause,
        }
    }

    /// The leg under constraints (c) in phase `phase`.
    pub fn standing(&self, phase: usize) -> Leg {
        self.programs[phase].standing
    }

    /// The inverse dynamics at time `t_local` into phase `phase` (an index into the timeline).
    pub fn state(&self, phase: usize, t_local: &S) -> Result<InverseDynamics<S>, WalkError> {
        evaluate(
            &self.model,
            &self.programs[phase],
            self.managed(phase),
            t_local,
        )
        .map_err(|cause| self.error(phase, t_local, cause))
    }
}

/// When a sample is taken: exact time, phase and time into the phase.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleTime {
    /// Index of the phase in the timeline.
    pub phase: usize,
    /// t (exact): i·dt for grid rows, the switch instant for switch rows.
    pub t: Rational,
    /// t* = t − phase start (exact).
    pub local: Rational,
}

/// Rows of the output: t = i·dt up to and including the end of the walk, and at every
/// switch two rows with the same t, the left limit (old phase at its end) first, then the
/// right limit (new phase at t* = 0). A grid time on a switch is not repeated.
pub fn sample_times(timeline: &Timeline, dt: &Rational) -> Vec<SampleTime> {
    SampleTimes::new(timeline, dt).collect()
}

/// Calls `f(phase, t, t_local)` for every instant [`sample_times`] produces, in the same
/// order, without holding them all.
pub fn for_each_sample_time(
    timeline: &Timeline,
    dt: &Rational,
    mut f: impl FnMut(usize, &Rational, &Rational),
) {
    for st in SampleTimes::new(timeline, dt) {
        f(st.phase, &st.t, &st.local);
    }
}

/// The instants of [`sample_times`], one at a time (a walk's rows are never all held).
#[derive(Clone, Debug)]
pub struct SampleTimes<'a> {
    timeline: &'a Timeline,
    dt: Rational,
    /// The phase being sampled, and where in it.
    phase: usize,
    stage: Stage,
    /// The next grid index (grid stage).
    next: Integer,
    /// End of the current phase (grid stage).
    end: Rational,
    /// Only this phase (for [`SampleTimes::phase`]).
    only: Option<usize>,
    /// The current phase's grid in machine integers, when its fractions fit (grid stage).
    small: Option<SmallGrid>,
}

/// One phase's grid in machine integers: dt = dn/dd, the phase's start sn/sd and end en/ed
/// (each in lowest terms, as the `Rational`s they come from), and the next grid index k.
/// The grid instant t = k·dn/dd and its local time t − sn/sd are then formed exactly in
/// u64/u128 and reduced by their gcd — the same canonical fractions [`SampleTimes`]' rational
/// arithmetic gives, at a fraction of its cost (no GMP temporaries; a 34 000-row walk spent
/// a sixth of its instructions here).
#[derive(Clone, Copy, Debug)]
struct SmallGrid {
    dn: u64,
    dd: u64,
    sn: u64,
    sd: u64,
    en: u64,
    ed: u64,
    k: u64,
}

impl SmallGrid {
    /// The grid of a phase from `start` to `end` with step `dt` (> 0), from its first index
    /// strictly after the start, k = ⌊start/dt⌋ + 1 = ⌊sn·dd / (sd·dn)⌋ + 1; `None` unless
    /// every fraction and k fit in u64.
    fn new(dt: &Rational, start: &Rational, end: &Rational) -> Option<Self> {
        let parts = |q: &Rational| Some((q.numer().to_u64()?, q.denom().to_u64()?));
        let ((dn, dd), (sn, sd), (en, ed)) = (parts(dt)?, parts(start)?, parts(end)?);
        let wide = u128::from;
        let k = u64::try_from(wide(sn) * wide(dd) / (wide(sd) * wide(dn))).ok()?;
        Some(SmallGrid {
            dn,
            dd,
            sn,
            sd,
            en,
            ed,
            k: k.checked_add(1)?,
        })
    }

    /// The next grid instant (t, t − start) if it lies before the end (`Some(None)` when it
    /// does not); `None` if a product leaves u64 (the caller goes on in rationals).
    fn next(&mut self) -> Option<Option<(Rational, Rational)>> {
        let num = u128::from(self.k.checked_mul(self.dn)?);
        let (dd, sd) = (u128::from(self.dd), u128::from(self.sd));
        // t ≥ end ⇔ num·ed ≥ en·dd (both products exact in u128: num < 2^64).
        if num.checked_mul(u128::from(self.ed))? >= u128::from(self.en) * dd {
            return Some(None);
        }
        // t − start = (num·sd − sn·dd)/(dd·sd) > 0 (the grid starts strictly after start).
        let (a, b) = (num.checked_mul(sd)?, u128::from(self.sn) * dd);
        let (n, d) = (a.checked_sub(b)?, dd.checked_mul(sd)?);
        // Advanced only once nothing can fail: a `None` leaves k at the instant not given.
        self.k = self.k.checked_add(1)?;
        Some(Some((lowest_terms(num, dd), lowest_terms(n, d))))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Start,
    Grid,
    End,
}

impl<'a> SampleTimes<'a> {
    /// Every row of the walk.
    pub fn new(timeline: &'a Timeline, dt: &Rational) -> Self {
        SampleTimes {
            timeline,
            dt: dt.clone(),
            phase: 0,
            stage: Stage::Start,
            next: Integer::new(),
            end: Rational::new(),
            only: None,
            small: None,
        }
    }

    /// The rows of phase `phase` only (the same instants, in the same order).
    pub fn phase(timeline: &'a Timeline, dt: &Rational, phase: usize) -> Self {
        SampleTimes {
            phase,
            only: Some(phase),
            ..Self::new(timeline, dt)
        }
    }
}

impl Iterator for SampleTimes<'_> {
    type Item = SampleTime;

    fn next(&mut self) -> Option<SampleTime> {
        if self.only.is_some_and(|p| p != self.phase) {
            return None;
        }
        let p = self.phase;
        let phase = self.timeline.phases.get(p)?;
        match self.stage {
            Stage::Start => {
                self.stage = Stage::Grid;
                // The phases are contiguous (spec/02 §2.6): a phase ends where the next starts.
                self.end = match self.timeline.phases.get(p + 1) {
                    Some(next) => next.start.clone(),
                    None => phase.end(),
                };
                self.small = SmallGrid::new(&self.dt, &phase.start, &self.end);
                if self.small.is_none() {
                    // First grid index strictly after the start.
                    self.next =
                        Integer::from(Rational::from(&phase.start / &self.dt).floor_ref()) + 1u32;
                }
                Some(SampleTime {
                    phase: p,
                    t: phase.start.clone(),
                    local: Rational::new(),
                })
            }
            Stage::Grid => {
                if let Some(grid) = &mut self.small {
                    match grid.next() {
                        Some(Some((t, local))) => return Some(SampleTime { phase: p, t, local }),
                        Some(None) => {
                            self.stage = Stage::End;
                            return self.next();
                        }
                        // Out of u64: on in rationals from the same index.
                        None => {
                            self.next = Integer::from(grid.k);
                            self.small = None;
                        }
                    }
                }
                let t = Rational::from(&self.dt * &self.next);
                if t >= self.end {
                    self.stage = Stage::End;
                    return self.next();
                }
                self.next += 1u32;
                let local = Rational::from(&t - &phase.start);
                Some(SampleTime { phase: p, t, local })
            }
            Stage::End => {
                self.stage = Stage::Start;
                self.phase += 1;
                Some(SampleTime {
                    phase: p,
                    t: std::mem::take(&mut self.end),
                    local: phase.duration.clone(),
                })
            }
        }
    }
}

/// The rows of [`SampleTimes`] by arithmetic, before any phase is laid out: at most
/// ⌊t_end/dt⌋ + 1 grid rows plus the two rows at the ends of each phase (an upper bound: a
/// grid time on a phase boundary is one of those two), with t_end in closed form
/// ([`GaitSpec::end`]). Validation refuses a walk over the row limit by it.
pub fn row_count(gait: &GaitSpec, dt: &Rational) -> Integer {
    let end = gait.end();
    let grid = Integer::from((end / dt).floor_ref());
    grid + 1u32 + 2 * Integer::from(gait.phase_count())
}

/// A sample: its time and the inverse dynamics there.
#[derive(Clone, Debug)]
pub struct Sample<S: Real> {
    /// Index of the phase in the timeline.
    pub phase: usize,
    /// Walk time, s.
    pub t: S,
    /// Time since the phase start, s.
    pub t_local: S,
    /// The inverse dynamics at this instant.
    pub state: InverseDynamics<S>,
}

/// Computes all samples of the walk, in parallel (samples are independent once each
/// phase's λ_b0 is known); the scalar's context (MPFR precision) is carried into each worker.
pub fn evaluate_all<S: Real>(
    plan: &WalkPlan<S>,
    times: &[SampleTime],
) -> Result<Vec<Sample<S>>, WalkError> {
    evaluate_all_with_progress(plan, times, &|| {})
}

/// As [`evaluate_all`], calling `tick` once per finished sample (progress reporting).
pub fn evaluate_all_with_progress<S: Real>(
    plan: &WalkPlan<S>,
    times: &[SampleTime],
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Sample<S>>, WalkError> {
    let ctx = S::context();
    let cancel = crate::progress::current();
    times
        .par_iter()
        .map(|st| {
            S::in_context(ctx, || {
                if crate::progress::is_cancelled(&cancel) {
                    return Err(WalkError::interrupted());
                }
                let sample = evaluate_one(plan, st)?;
                tick();
                Ok(sample)
            })
        })
        .collect()
}

/// The nominal walk for `spec`, `gait`, sampled every `dt` (plus switch rows), all samples
/// held (tests and small walks; the commands stream with [`stream_samples`]).
pub fn nominal_walk<S: Real>(
    spec: &ModelSpec,
    gait: &GaitSpec,
    dt: &Rational,
) -> Result<(WalkPlan<S>, Vec<Sample<S>>), WalkError> {
    let plan = WalkPlan::<S>::new(spec, gait)?;
    let times = sample_times(&plan.timeline, dt);
    let samples = evaluate_all(&plan, &times)?;
    Ok((plan, samples))
}

/// Most samples evaluated together (one parallel chunk).
pub const CHUNK: usize = 1024;

/// Memory a chunk of samples may take, bytes (high precisions take fewer samples a chunk).
pub const CHUNK_BYTES: usize = 8 << 20;

/// Values held by one [`Sample`] (y, ẏ, ÿ, C, c0, τ, λ, t, t*), for the chunk size.
const SAMPLE_VALUES: usize = 3 * 9 + 81 + 9 + 6 + 6 + 2;

/// Samples per chunk in the arithmetic S: [`CHUNK`], or fewer so that a chunk stays within
/// [`CHUNK_BYTES`] (an MPFR value takes its limbs plus about 32 bytes); at least two per
/// worker thread.
pub fn chunk_len<S: Real>() -> usize {
    chunk_len_for(S::bits(), SAMPLE_VALUES)
}

/// Items per chunk when each holds `values` numbers of `bits` bits (see [`chunk_len`]).
pub fn chunk_len_for(bits: u32, values: usize) -> usize {
    let per_value = bits as usize / 8 + 32;
    let fit = CHUNK_BYTES / (values.max(1) * per_value);
    fit.clamp(2 * rayon::current_num_threads(), CHUNK)
}

/// Evaluates the samples at `times` and hands them to `sink` in order, without holding the
/// walk: chunks of [`chunk_len`] instants are evaluated in parallel, and while `sink` takes
/// one chunk the next is computed (at most two chunks of samples and three of instants are
/// alive). The first error, of the evaluation or of `sink`, stops the stream.
pub fn stream_samples<S, E>(
    plan: &WalkPlan<S>,
    times: impl Iterator<Item = SampleTime> + Send,
    mut sink: impl FnMut(&SampleTime, &Sample<S>) -> Result<(), E> + Send,
) -> Result<(), E>
where
    S: Real,
    E: From<WalkError> + Send,
{
    stream_tagged(plan, times.map(|t| (t, ())), |_| 0, |st, _, s| sink(st, s))
}

/// As [`stream_samples`], with a value carried along with each instant (a row of a CSV
/// being compared) and handed to `sink` with its sample. A chunk also ends when the
/// `weight`s (bytes) of its values reach the chunk's memory budget.
pub fn stream_tagged<S, T, E>(
    plan: &WalkPlan<S>,
    items: impl Iterator<Item = (SampleTime, T)> + Send,
    weight: impl Fn(&T) -> usize + Send,
    mut sink: impl FnMut(&SampleTime, T, &Sample<S>) -> Result<(), E> + Send,
) -> Result<(), E>
where
    S: Real,
    T: Send + Sync,
    E: From<WalkError> + Send,
{
    pipeline::<S, _, _, E>(
        items,
        move |(_, tag): &(SampleTime, T)| weight(tag),
        chunk_len::<S>(),
        |(st, _)| evaluate_one(plan, st),
        |(st, tag), s| match s {
            Ok(s) => sink(&st, tag, &s),
            Err(e) => Err(E::from(e)),
        },
    )
}

/// As [`stream_samples`], with each sample turned into `U` by `render` in the worker that
/// computed it (a CSV line: the formatting runs on every core, not in the writer), and the
/// `U`s handed to `sink` in order.
pub fn stream_rendered<S, U, E>(
    plan: &WalkPlan<S>,
    times: impl Iterator<Item = SampleTime> + Send,
    render: impl Fn(&Sample<S>) -> Result<U, E> + Sync,
    mut sink: impl FnMut(U) -> Result<(), E> + Send,
) -> Result<(), E>
where
    S: Real,
    U: Send,
    E: From<WalkError> + Send,
{
    pipeline::<S, _, _, E>(
        times,
        |_| 0,
        chunk_len::<S>(),
        |st| {
            evaluate_one(plan, st)
                .map_err(E::from)
                .and_then(|s| render(&s))
        },
        |_, r| sink(r?),
    )
}

/// Most samples in one block of [`stream_blocks`].
pub const BLOCK: usize = 64;

/// As [`stream_rendered`], with runs of consecutive samples (up to [`BLOCK`], fewer when a
/// chunk is short of them: at least four blocks a worker thread) rendered into one `U` by
/// the worker that computes them — a block of CSV lines, written at once. `start` makes a
/// block's `U`, `render` adds a sample to it, and `sink` gets each block in order with the
/// number of samples it holds. An error, of an evaluation or of `render`, ends its block:
/// `sink` gets the samples before it, then the stream stops with the error (what
/// [`stream_rendered`] writes before an error).
pub fn stream_blocks<S, U, E>(
    plan: &WalkPlan<S>,
    times: impl Iterator<Item = SampleTime> + Send,
    start: impl Fn() -> U + Sync,
    render: impl Fn(&mut U, &Sample<S>) -> Result<(), E> + Sync,
    mut sink: impl FnMut(U, usize) -> Result<(), E> + Send,
) -> Result<(), E>
where
    S: Real,
    U: Send,
    E: From<WalkError> + Send,
{
    let chunk = chunk_len::<S>();
    let block = (chunk / (4 * rayon::current_num_threads())).clamp(1, BLOCK);
    let mut times = times.fuse();
    let blocks = std::iter::from_fn(move || {
        let b: Vec<SampleTime> = times.by_ref().take(block).collect();
        (!b.is_empty()).then_some(b)
    });
    pipeline::<S, _, _, E>(
        blocks,
        |_| 0,
        chunk.div_ceil(block),
        |b: &Vec<SampleTime>| {
            let mut u = start();
            for (i, st) in b.iter().enumerate() {
                let done = evaluate_one(plan, st)
                    .map_err(E::from)
                    .and_then(|s| render(&mut u, &s));
                if let Err(e) = done {
                    return (u, i, Some(e));
                }
            }
            (u, b.len(), None)
        },
        |_, (u, n, error)| {
            sink(u, n)?;
            error.map_or(Ok(()), Err)
        },
    )
}

/// A chunk of items (instants with their tags, or blocks of instants) and their results.
type Chunk<I, R> = (Vec<I>, Vec<R>);

/// The streaming pipeline: chunks of up to `n` items (fewer when their `weight`s reach
/// [`CHUNK_BYTES`]) are worked on in parallel by `work`, in the caller's arithmetic
/// context, and their results handed to `sink` in order; while `sink` takes one chunk and
/// the chunk after next is gathered, the next is computed (at most two chunks of results
/// and three of items are alive).
fn pipeline<S, I, R, E>(
    items: impl Iterator<Item = I> + Send,
    weight: impl Fn(&I) -> usize + Send,
    n: usize,
    work: impl Fn(&I) -> R + Sync,
    mut sink: impl FnMut(I, R) -> Result<(), E> + Send,
) -> Result<(), E>
where
    S: Real,
    I: Send + Sync,
    R: Send,
    E: From<WalkError> + Send,
{
    let ctx = S::context();
    let cancel = crate::progress::current();
    let mut items = items.fuse();
    // Fills `chunk` (emptied, its allocation reused) with the next items.
    let mut take_chunk = move |mut chunk: Vec<I>| {
        chunk.clear();
        chunk.reserve(n);
        let mut bytes = 0;
        while chunk.len() < n && bytes < CHUNK_BYTES {
            let Some(item) = items.next() else { break };
            bytes += weight(&item);
            chunk.push(item);
        }
        chunk
    };
    let mut next = take_chunk(Vec::new());
    let mut pending: Option<Chunk<I, R>> = None;
    // The results' buffer emptied by the last hand-over, reused by the next computation: two
    // buffers take turns, so a walk allocates (and the kernel zero-fills) two chunks of
    // results, not one per chunk (a 1024-sample f64 chunk is ≈ 1 MB, past malloc's mmap
    // threshold; its page faults and copies were a fifth of a short walk's CPU).
    // (The instants' buffer handed over is likewise refilled with the chunk after next.)
    let mut spare: Vec<R> = Vec::new();
    loop {
        let done = pending.take();
        let mut out = std::mem::take(&mut spare);
        // While the workers compute `next`, one thread hands the previous chunk to `sink`
        // and then gathers the chunk after `next` (the instants' rationals, a CSV's rows).
        let ((sunk, following, emptied), computed) = rayon::join(
            || {
                S::in_context(ctx, || {
                    let (sunk, emptied, emptied_items) = match done {
                        Some((mut items, mut results)) => {
                            let sunk = items
                                .drain(..)
                                .zip(results.drain(..))
                                .try_for_each(|(item, r)| sink(item, r));
                            (sunk, results, items)
                        }
                        None => (Ok(()), Vec::new(), Vec::new()),
                    };
                    let following = if sunk.is_ok() {
                        take_chunk(emptied_items)
                    } else {
                        Vec::new()
                    };
                    (sunk, following, emptied)
                })
            },
            || {
                S::in_context(ctx, || {
                    if next.is_empty() {
                        return None;
                    }
                    // Each worker computes in the caller's context (MPFR precision). An
                    // indexed collect writes each result once, in place (collecting into a
                    // `Result<Vec>` would go through linked lists and copy every sample),
                    // into the reused buffer.
                    next.par_iter()
                        .map(|item| S::in_context(ctx, || work(item)))
                        .collect_into_vec(&mut out);
                    Some(out)
                })
            },
        );
        spare = emptied;
        sunk?;
        if crate::progress::is_cancelled(&cancel) {
            return Err(E::from(WalkError::interrupted()));
        }
        match computed {
            Some(results) => pending = Some((std::mem::replace(&mut next, following), results)),
            None => return Ok(()),
        }
    }
}

/// The sample at one instant (in the calling thread's arithmetic context).
pub(crate) fn evaluate_one<S: Real>(
    plan: &WalkPlan<S>,
    st: &SampleTime,
) -> Result<Sample<S>, WalkError> {
    let t_local = S::from_rational(&st.local);
    let state = plan.state(st.phase, &t_local)?;
    Ok(Sample {
        phase: st.phase,
        t: S::from_rational(&st.t),
        t_local,
        state,
    })
}

#[cfg(test)]
mod tests {
    /// The grid instants in machine integers are those of the rational arithmetic: for grids
    /// that divide the phases, that do not, with large denominators and with a dt whose
    /// products leave u64 (the rational fallback), every grid row is dt·k for consecutive k,
    /// its local time is t − start, both in lowest terms, and the grid rows of each phase are
    /// exactly the k with start < k·dt < end.
    #[test]
    fn machine_integer_grid_is_the_rational_grid() {
        use crate::program::{GaitSpec, Timeline};
        use rug::{Integer, Rational};
        let gait = GaitSpec::default();
        let timeline = Timeline::new(&gait);
        let lowest =
            |q: &Rational| Integer::from(q.numer().gcd_ref(q.denom())) == 1 && *q.denom() > 0;
        // ≈ 0.5 s in fractions beyond u64: the rational path throughout.
        let big = Rational::from((
            Integer::from(Integer::u_pow_u(2, 65)) + 1u32,
            Integer::from(Integer::u_pow_u(2, 66)) + 3u32,
        ));
        for dt in [
            Rational::from((1, 100)),
            Rational::from((7, 10000)),
            Rational::from((1, 3)),
            Rational::from((1, 10000)),
            Rational::from((13, 997)),
            big,
        ] {
            let mut grid_rows = vec![0usize; timeline.phases.len()];
            let mut last: Option<(usize, Integer)> = None;
            for st in super::SampleTimes::new(&timeline, &dt) {
                let phase = &timeline.phases[st.phase];
                if st.t == phase.start || st.t == phase.end() {
                    continue;
                }
                grid_rows[st.phase] += 1;
                let k = Integer::from((Rational::from(&st.t / &dt)).numer());
                assert_eq!(Rational::from(&dt * &k), st.t, "dt {dt}: a grid instant");
                if let Some((p, prev)) = &last {
                    if *p == st.phase {
                        assert_eq!(Integer::from(prev + 1u32), k, "dt {dt}: consecutive");
                    }
                }
                last = Some((st.phase, k));
                assert_eq!(st.local, Rational::from(&st.t - &phase.start), "dt {dt}");
                assert!(lowest(&st.t) && lowest(&st.local), "dt {dt}: lowest terms");
            }
            for (p, phase) in timeline.phases.iter().enumerate() {
                let first = Integer::from(Rational::from(&phase.start / &dt).floor_ref()) + 1u32;
                let end = phase.end();
                let mut k = first;
                let mut expected = 0;
                while Rational::from(&dt * &k) < end {
                    expected += 1;
                    k += 1u32;
                    if expected > 100_000 {
                        break;
                    }
                }
                assert_eq!(grid_rows[p], expected, "dt {dt}, phase {p}");
            }
        }
    }

    use super::*;
    use crate::program::KinematicsError;

    /// Sampling intervals that divide the phases, that do not, and one longer than a phase.
    fn dts() -> [Rational; 6] {
        [
            Rational::from((1, 100)),
            Rational::from((7, 100)),
            Rational::from((3, 1000)),
            Rational::from((1, 3)),
            Rational::from(1),
            Rational::from(1000),
        ]
    }

    #[test]
    fn row_count_bounds_the_rows_and_counts_switches_on_the_grid() {
        for steps in [2, 3, 6] {
            let gait = GaitSpec {
                steps,
                ..GaitSpec::default()
            };
            let timeline = Timeline::new(&gait);
            for dt in dts() {
                let rows = sample_times(&timeline, &dt).len();
                // Every phase boundary (t = 0, each switch, the end) that is a multiple of dt
                // is a grid row already counted in the phase's own start/end rows.
                let mut bounds: Vec<Rational> =
                    timeline.phases.iter().map(|p| p.start.clone()).collect();
                bounds.push(timeline.end());
                let on_grid = bounds
                    .iter()
                    .filter(|b| Rational::from(*b / &dt).denom() == &1u32)
                    .count();
                assert_eq!(
                    row_count(&gait, &dt),
                    Integer::from(rows + on_grid),
                    "K = {steps}, dt = {dt}"
                );
            }
        }
    }

    #[test]
    fn the_schedule_of_each_phase_is_the_walks_in_that_phase() {
        // SampleTimes::phase (the feasibility report's rows) against SampleTimes::new: the
        // same instants, phase by phase, in order; and the rows are t = i·dt and the ends.
        let timeline = Timeline::new(&GaitSpec::default());
        for dt in dts() {
            let all: Vec<SampleTime> = SampleTimes::new(&timeline, &dt).collect();
            let by_phase: Vec<SampleTime> = (0..timeline.phases.len())
                .flat_map(|p| SampleTimes::phase(&timeline, &dt, p))
                .collect();
            assert_eq!(all, by_phase, "dt = {dt}");
            for st in &all {
                let phase = &timeline.phases[st.phase];
                let on_grid = Rational::from(&st.t / &dt).denom() == &1u32;
                let at_end = st.local == 0 || st.local == phase.duration;
                assert!(on_grid || at_end, "dt = {dt}: t = {}", st.t);
                assert_eq!(Rational::from(&phase.start + &st.local), st.t);
            }
        }
    }

    #[test]
    fn an_unreachable_instant_is_an_error_naming_phase_and_time() {
        let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        // SS1 starts at 0.8 s; 10 s into it the hip (v0 = 0.5 m/s) is ~5 m past the standing R
        // foot, far out of reach (validation never lets a walk get there; `state` still says so).
        let e = plan.state(2, &10.0).unwrap_err();
        assert_eq!(e.phase, "SS1");
        assert!((e.t - 10.8).abs() < 1e-12, "t = {}", e.t);
        assert!(matches!(
            e.cause,
            WalkErrorCause::Kinematics(KinematicsError::OutOfReach { .. })
        ));
        assert!(
            e.to_string()
                .starts_with("SS1 at t = 10.8 s: leg R: hip–ankle distance"),
            "{e}"
        );
    }
}
