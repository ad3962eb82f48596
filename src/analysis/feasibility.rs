//! Physical feasibility of the walk's demands on the ground, which the paper does not check
//! (`impactless walk --feasibility`, and a section of `--summary`).
//!
//! For every loaded foot — the standing foot, and in double support also the managed
//! (trailing) foot — with its ground reaction λ = [F_x, F_y, M] (force on the foot at the
//! ankle A, moment on the foot counter-clockwise positive, Fig. 3):
//!
//! * **unilateral contact**: the ground can push but not pull, F_y ≥ 0;
//! * **friction ratio** |F_x| / F_y: the Coulomb friction coefficient the contact needs;
//! * **centre of pressure** (CoP): the point P of the sole line through which the resultant
//!   ground force acts. The ankle is at the sole level (y_A = 0, as in the model), so
//!   P = (x_A + d, 0), and the force F at P has the moment (P − A) × F = d F_y − 0·F_x about A;
//!   it equals the wrench (F at A, M) iff d F_y = M:
//!
//!   **d = x_P − x_A = M / F_y** (positive: ahead of the ankle, in the walking direction).
//!
//!   Standing still at t = 0 this puts the CoP under the whole-body centre of mass
//!   (tests/feasibility.rs checks it), which fixes the sign.
//!
//! A foot is *loaded* at an instant when F_y > [`LOAD_FRACTION`] · m g; below that (a foot
//! at the very instant of touchdown, or of lift-off, where F_y is zero up to rounding) the
//! ratios are 0/0 and are not evaluated; such instants are counted as unloaded.
//!
//! **Touchdown.** At the start of each double-support phase the new standing foot takes over
//! continuously from zero load (λ is continuous), but its moment M grows linearly in t* while
//! F_y starts with a small slope, so M/F_y starts metres ahead of the ankle and falls back
//! only over the first tens of milliseconds. [`Touchdown`] quantifies this with probes at
//! fixed times after touchdown and the time until the CoP comes (and stays) within a given
//! distance of the ankle. With a foot extent (`heel`, `toe`), [`Excursion`]s say where and for
//! how long the CoP leaves the foot.
//!
//! Sampling: the walk's own instants (t = i·dt and both ends of every phase) plus, near both
//! ends of every phase, a fine grid of [`ZOOM_STEP`] over [`ZOOM_WINDOW`] and the probes;
//! excursion boundaries and "within" times are refined by bisection to [`BISECTION_TOL`].

use crate::markdown::{sig4, time_column};
use crate::model::FootSpec;
use crate::model::Leg;
use crate::model::Reaction;
use crate::program::PhaseKind;
use crate::program::Timeline;
use crate::scalar::{Decimal, Real};
use crate::walk::{stream_tagged, Sample, SampleTime, SampleTimes, WalkError, WalkPlan};
use rug::Rational;
use std::fmt;
use std::io::{self, Write};
use std::iter::Peekable;

/// A foot is loaded when F_y exceeds this fraction of the body weight m g. 1e-9 m g is
/// ~3e-7 N for Table 1: a thousand times the rounding noise of F_y at the instant of
/// touchdown (~1e-12 N), and reached within ~0.1 µs after it.
pub const LOAD_FRACTION: f64 = 1e-9;

/// Width of the finely sampled windows at both ends of every phase, s.
pub const ZOOM_WINDOW: f64 = 0.02;

/// Step of the fine grid in those windows, s (exact 1/10000 s).
pub const ZOOM_STEP: (i64, i64) = (1, 10_000);

/// Times after touchdown at which the new standing foot is probed, s.
pub const TOUCHDOWN_PROBES: [f64; 11] = [
    1e-6, 1e-5, 1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1,
];

/// Distances from the ankle for which the time until the CoP comes within them is reported, m.
pub const WITHIN: [f64; 3] = [1.0, 0.5, 0.25];

/// Resolution of the bisection of boundary times, s.
pub const BISECTION_TOL: f64 = 1e-7;

/// The foot extent from the ankle, m (each side optional).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FootExtent {
    /// Ankle to heel (the foot reaches x_A − heel).
    pub heel: Option<f64>,
    /// Ankle to toe (the foot reaches x_A + toe).
    pub toe: Option<f64>,
}

impl FootExtent {
    /// From the `[foot]` section.
    pub fn of(spec: &FootSpec) -> FootExtent {
        FootExtent {
            heel: spec.heel.as_ref().map(Decimal::to_f64),
            toe: spec.toe.as_ref().map(Decimal::to_f64),
        }
    }
    /// Whether any side is given.
    pub fn is_given(&self) -> bool {
        self.heel.is_some() || self.toe.is_some()
    }
    /// Whether feet with these loads (F_y, M at each ankle) can carry their sum: each F_y ≥ 0
    /// and Σ M within [−heel, toe] · Σ F_y (some CoP on every sole gives the same wrench;
    /// spec/05 §5.2). A side not given is unbounded.
    pub fn carries(&self, loads: &[(f64, f64)]) -> bool {
        let fy: f64 = loads.iter().map(|l| l.0).sum();
        let m: f64 = loads.iter().map(|l| l.1).sum();
        loads.iter().all(|l| l.0 >= 0.0)
            && self.heel.is_none_or(|h| m >= -h * fy)
            && self.toe.is_none_or(|t| m <= t * fy)
    }

    /// The side of the foot the CoP `d` (relative to the ankle) has left, if any.
    pub fn outside(&self, d: f64) -> Option<Side> {
        if self.toe.is_some_and(|toe| d > toe) {
            Some(Side::AheadOfToe)
        } else if self.heel.is_some_and(|heel| d < -heel) {
            Some(Side::BehindHeel)
        } else {
            None
        }
    }
}

/// Why a foot is loaded in a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Under constraints (c): its reaction is λ_c of Eq. (6).
    Standing,
    /// Under (b2) in double support: its reaction is the force program λ_bn of Eq. (19).
    Managed,
}

impl Role {
    /// The role's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Role::Standing => "standing",
            Role::Managed => "managed",
        }
    }
}

/// A value and the walk time at which it occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// Walk time, s.
    pub t: f64,
}

/// The demands on one loaded foot over one phase.
#[derive(Clone, Debug, PartialEq)]
pub struct FootPhase {
    /// Phase name and index into the timeline.
    pub phase: String,
    /// Index of the phase in the timeline.
    pub phase_index: usize,
    /// The foot's leg.
    pub leg: Leg,
    /// Standing or managed.
    pub role: Role,
    /// Phase start, s.
    pub start: f64,
    /// Phase end, s.
    pub end: f64,
    /// Smallest F_y over all instants of the phase, N.
    pub min_fy: Extreme,
    /// Largest |F_x|/F_y over the loaded instants (`None` if never loaded).
    pub max_friction: Option<Extreme>,
    /// Smallest and largest CoP relative to the ankle over the loaded instants, m.
    pub cop_min: Option<Extreme>,
    /// Largest CoP relative to the ankle, m (with `cop_min`).
    pub cop_max: Option<Extreme>,
    /// The CoP at the first and at the last loaded instant of the phase, m (a landing foot's
    /// first CoP after touchdown; a trailing foot's last before lift-off; a standing foot's at
    /// lift-off, which is the whole-body ZMP there).
    pub first_loaded: Option<Extreme>,
    /// The CoP at the last loaded instant of the phase, m.
    pub last_loaded: Option<Extreme>,
    /// Instants evaluated, and how many of them were unloaded (F_y ≤ the load threshold).
    pub instants: usize,
    /// How many of `instants` were unloaded.
    pub unloaded: usize,
}

/// The new standing foot right after a touchdown.
#[derive(Clone, Debug, PartialEq)]
pub struct Touchdown {
    /// The double-support phase that starts at touchdown.
    pub phase: String,
    /// The leg that touches down.
    pub leg: Leg,
    /// Walk time of touchdown, s.
    pub t: f64,
    /// The new standing foot at fixed times after touchdown.
    pub probes: Vec<Probe>,
    /// For each distance of [`WITHIN`] (and the toe, if given): how long after touchdown
    /// the CoP comes within it (behind the toe) and stays there for the rest of the phase,
    /// s (`None`: not by the end of the phase).
    pub within: Vec<(String, Option<f64>)>,
}

/// The reaction of a foot at an instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// Time after the phase start, s.
    pub after: f64,
    /// F_x, N.
    pub fx: f64,
    /// F_y, N.
    pub fy: f64,
    /// M, N·m.
    pub m: f64,
    /// M/F_y, m (`None` if unloaded).
    pub cop: Option<f64>,
    /// |F_x|/F_y (`None` if unloaded).
    pub friction: Option<f64>,
}

/// Which edge of the foot the CoP is beyond.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// In front of the toe.
    AheadOfToe,
    /// Behind the heel.
    BehindHeel,
}

impl Side {
    /// The side's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Side::AheadOfToe => "ahead of the toe",
            Side::BehindHeel => "behind the heel",
        }
    }
}

/// An interval during which the CoP of a loaded foot is outside the foot, within one phase
/// (an excursion that runs through a switch appears once in each phase, split at the switch).
#[derive(Clone, Debug, PartialEq)]
pub struct Excursion {
    /// Phase name.
    pub phase: String,
    /// The foot's leg.
    pub leg: Leg,
    /// Standing or managed.
    pub role: Role,
    /// Which end of the foot.
    pub side: Side,
    /// Walk times, s (refined by bisection unless at a phase end or next to an unloaded
    /// instant).
    pub start: f64,
    /// Walk time where it ends, s.
    pub end: f64,
    /// The farthest CoP of the interval, relative to the ankle, m.
    pub extreme: Extreme,
    /// What puts the CoP there.
    pub cause: Cause,
    /// The final part of the interval during which the feet together cannot carry the ground
    /// wrench with the loads they are given (the sum of the moments at the ankles is outside
    /// [−heel, toe] times the total F_y, spec/05 §5.2), s: the whole interval in single
    /// support; at lift-off the time the ZMP forces the CoP off the foot; 0 otherwise. To the
    /// sampling of the report (0.1 ms near the switches).
    pub forced: f64,
}

/// Why a CoP is outside its foot (spec/05-validation-and-feasibility.md §5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// Single support: the one foot carries everything, its CoP is the whole-body ZMP, which
    /// the motion alone fixes.
    Motion,
    /// The standing foot of a double support up to lift-off: there it carries everything and
    /// its CoP must reach the ZMP, which is outside the foot whatever the force program (how
    /// long before lift-off it leaves the foot is the program's: [`Excursion::forced`]).
    LiftoffZmp,
    /// Double support otherwise: how the force program shares the load between the feet.
    ForceProgram,
}

impl Cause {
    /// Every cause, in report order.
    pub const ALL: [Cause; 3] = [Cause::ForceProgram, Cause::LiftoffZmp, Cause::Motion];

    /// The cause of an excursion of a foot with `role` in a phase of `kind`, which runs to the
    /// phase's end (`to_end`) or not.
    pub fn of(kind: PhaseKind, role: Role, to_end: bool) -> Cause {
        match (kind, role, to_end) {
            (PhaseKind::Single, ..) => Cause::Motion,
            (PhaseKind::Double, Role::Standing, true) => Cause::LiftoffZmp,
            _ => Cause::ForceProgram,
        }
    }

    /// A few words for the report.
    pub fn name(self) -> &'static str {
        match self {
            Cause::Motion => "single support: the CoP is the ZMP (the motion's)",
            Cause::LiftoffZmp => "up to lift-off, where the landing foot's CoP must reach the ZMP",
            Cause::ForceProgram => "double support, at touchdown or while the load moves",
        }
    }
}

impl Excursion {
    /// Length of the interval, s.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// The whole report.
#[derive(Clone, Debug, PartialEq)]
pub struct FeasibilityReport {
    /// Every loaded foot in every phase.
    pub feet: Vec<FootPhase>,
    /// Every touchdown.
    pub touchdowns: Vec<Touchdown>,
    /// Every centre-of-pressure excursion off the foot.
    pub excursions: Vec<Excursion>,
    /// The foot's extent.
    pub foot: FootExtent,
    /// The load threshold LOAD_FRACTION · m g, N.
    pub load_threshold: f64,
    /// m g, N.
    pub weight: f64,
    /// Instants evaluated (before bisection).
    pub instants: usize,
}

impl FeasibilityReport {
    /// Loaded feet whose F_y falls below −threshold somewhere (the ground would have to pull).
    pub fn pulling(&self) -> Vec<&FootPhase> {
        self.feet
            .iter()
            .filter(|f| f.min_fy.value < -self.load_threshold)
            .collect()
    }
    /// Time with a CoP off its foot, s, by [`Cause`] in the order of [`Cause::ALL`]: the force
    /// program's (double support, less what the lift-off ZMP forces), the lift-off ZMP's
    /// ([`Excursion::forced`] in double support), the motion's (single support).
    pub fn time_outside_by_cause(&self) -> [f64; 3] {
        let mut out = [0.0; 3];
        for e in &self.excursions {
            match e.cause {
                Cause::Motion => out[2] += e.duration(),
                _ => {
                    out[0] += e.duration() - e.forced;
                    out[1] += e.forced;
                }
            }
        }
        out
    }

    /// The largest friction ratio over the walk.
    pub fn max_friction(&self) -> Option<(&FootPhase, Extreme)> {
        self.feet
            .iter()
            .filter_map(|f| f.max_friction.map(|e| (f, e)))
            .max_by(|a, b| a.1.value.total_cmp(&b.1.value))
    }
}

/// What the foot `leg` does in phase `p`: loaded with a role, or swinging (`None`).
fn role_of<S: Real>(plan: &WalkPlan<S>, p: usize, leg: Leg) -> Option<Role> {
    let phase = &plan.timeline.phases[p];
    if phase.standing == leg {
        Some(Role::Standing)
    } else if phase.kind == PhaseKind::Double {
        Some(Role::Managed)
    } else {
        None
    }
}

/// An upper bound on the instants [`feasibility`] evaluates before bisection, for a walk of
/// `rows` output rows and `phases` phases: the rows plus, per phase, the two zoom windows
/// and the probes at both ends (a resource limit; see `--max-rows`).
pub fn instant_bound(rows: u64, phases: u64) -> u64 {
    let per_window = (ZOOM_WINDOW * ZOOM_STEP.1 as f64 / ZOOM_STEP.0 as f64).ceil() as u64;
    let per_phase = 2 * per_window + 2 * TOUCHDOWN_PROBES.len() as u64;
    rows.saturating_add(phases.saturating_mul(per_phase))
}

/// The evaluation instants: the walk's sample times at `dt` plus the zoom grids and probes,
/// per phase in increasing local time, without duplicates; generated one at a time (the
/// walk's rows are never all held).
struct Instants<'a> {
    timeline: &'a Timeline,
    dt: Rational,
    /// The phase being generated.
    phase: usize,
    grid: Peekable<SampleTimes<'a>>,
    /// The zoom and probe instants of the phase, increasing, without duplicates.
    extra: Peekable<std::vec::IntoIter<Rational>>,
}

impl<'a> Instants<'a> {
    fn new(timeline: &'a Timeline, dt: &Rational) -> Self {
        Instants {
            timeline,
            dt: dt.clone(),
            phase: 0,
            grid: SampleTimes::phase(timeline, dt, 0).peekable(),
            extra: zoom_locals(timeline, 0).into_iter().peekable(),
        }
    }
}

/// The zoom grids and probes of phase `p` (local times), increasing, without duplicates.
fn zoom_locals(timeline: &Timeline, p: usize) -> Vec<Rational> {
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

impl Iterator for Instants<'_> {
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

/// One evaluated instant of one foot.
#[derive(Clone, Copy, Debug)]
struct Point {
    local: f64,
    t: f64,
    fx: f64,
    fy: f64,
    m: f64,
}

impl Point {
    fn loaded(&self, threshold: f64) -> bool {
        self.fy > threshold
    }
    fn cop(&self) -> f64 {
        self.m / self.fy
    }
}

/// [`Excursion::forced`] of an excursion of a phase that ends at `end`, given the last instant
/// at which the feet could carry their loads.
fn forced_part(e: &Excursion, end: f64, last_carried: Option<f64>) -> f64 {
    // One loaded foot carries its wrench exactly when its CoP is on its sole: a single-support
    // excursion is forced throughout.
    if e.cause == Cause::Motion {
        return e.duration();
    }
    if e.end != end {
        return 0.0;
    }
    match last_carried {
        Some(t) if t >= e.end => 0.0,
        Some(t) => e.end - t.max(e.start),
        None => e.duration(),
    }
}

/// Evaluates the reaction of `leg` at `local` seconds into phase `p`.
fn point_at<S: Real>(
    plan: &WalkPlan<S>,
    p: usize,
    leg: Leg,
    local: f64,
) -> Result<Point, WalkError> {
    let q = Rational::from_f64(local).unwrap_or_default();
    let state = plan.state(p, &S::from_rational(&q))?;
    let r = &state.reactions[leg.index()];
    Ok(Point {
        local,
        t: (S::from_rational(&plan.timeline.phases[p].start) + S::from_rational(&q)).to_f64(),
        fx: r[0].to_f64(),
        fy: r[1].to_f64(),
        m: r[2].to_f64(),
    })
}

/// Bisects for the boundary between `a` (where `inside(a)` is `a_in`) and `b` (the opposite),
/// returning the time of the first point of the `b` side, to [`BISECTION_TOL`].
fn bisect<S: Real>(
    plan: &WalkPlan<S>,
    p: usize,
    leg: Leg,
    mut a: f64,
    mut b: f64,
    pred: &dyn Fn(&Point) -> bool,
) -> Result<f64, WalkError> {
    let want_a = {
        let pa = point_at(plan, p, leg, a)?;
        pred(&pa)
    };
    for _ in 0..64 {
        if (b - a).abs() <= BISECTION_TOL {
            break;
        }
        let mid = 0.5 * (a + b);
        let pm = point_at(plan, p, leg, mid)?;
        if pred(&pm) == want_a {
            a = mid;
        } else {
            b = mid;
        }
    }
    Ok(b)
}

/// The feasibility report of `plan`, sampled at the walk's instants for `dt` plus the fine
/// windows near every switch (see the module documentation). The instants stream through
/// one phase at a time: memory does not grow with the number of rows.
pub fn feasibility<S: Real>(
    plan: &WalkPlan<S>,
    dt: &Rational,
    foot: FootExtent,
) -> Result<FeasibilityReport, WalkError> {
    feasibility_with_rows(plan, dt, foot, |_, _| Ok(()))
}

/// [`feasibility`], handing each of the walk's own samples (its rows at `dt`, in order) to
/// `row` as it streams by: a caller that needs both the rows and the report (the summary)
/// evaluates every instant once.
pub fn feasibility_with_rows<S, E>(
    plan: &WalkPlan<S>,
    dt: &Rational,
    foot: FootExtent,
    mut row: impl FnMut(&SampleTime, &Sample<S>) -> Result<(), E> + Send,
) -> Result<FeasibilityReport, E>
where
    S: Real,
    E: From<WalkError> + Send,
{
    let weight = (plan.model.mass.clone() * plan.model.g.clone()).to_f64();
    let threshold = LOAD_FRACTION * weight;
    let mut acc = Accumulator {
        plan,
        foot,
        threshold,
        current: None,
        feet: Vec::new(),
        excursions: Vec::new(),
        touchdowns: Vec::new(),
        instants: 0,
    };
    stream_tagged(
        plan,
        Instants::new(&plan.timeline, dt),
        |_| 0,
        |st, is_row, s| -> Result<(), E> {
            if is_row {
                row(st, s)?;
            }
            Ok(acc.add(st, &s.state.reactions)?)
        },
    )?;
    acc.close_phase()?;
    Ok(FeasibilityReport {
        feet: acc.feet,
        touchdowns: acc.touchdowns,
        excursions: acc.excursions,
        foot,
        load_threshold: threshold,
        weight,
        instants: acc.instants,
    })
}

/// The report under construction: the closed phases, and the phase being streamed.
struct Accumulator<'a, S: Real> {
    plan: &'a WalkPlan<S>,
    foot: FootExtent,
    threshold: f64,
    current: Option<PhaseTrack>,
    feet: Vec<FootPhase>,
    excursions: Vec<Excursion>,
    touchdowns: Vec<Touchdown>,
    instants: usize,
}

/// The loaded feet of the phase being streamed (by leg index).
struct PhaseTrack {
    p: usize,
    feet: [Option<FootTrack>; 2],
    /// In double support, the touchdown probes inside the phase (the filter of the zoom
    /// grid, which streams them): each probe time, its exact instant, and the standing
    /// foot's point once seen.
    probes: Vec<(f64, Rational, Option<Point>)>,
    /// The walk time of the last instant at which the loaded feet could carry the ground
    /// wrench with their loads (see [`Excursion::forced`]).
    last_carried: Option<f64>,
}

/// One loaded foot of one phase, as its points stream by.
struct FootTrack {
    leg: Leg,
    role: Role,
    fp: FootPhase,
    excursions: ExcursionTrack,
    /// The "within" criteria of a touchdown (the standing foot of a DS phase).
    within: Vec<(String, Settle)>,
}

/// Where the CoP must be for a [`Settle`] criterion.
#[derive(Clone, Copy)]
enum Inside {
    /// |CoP| ≤ d.
    Within(f64),
    /// CoP ≤ toe.
    BehindToe(f64),
}

impl Inside {
    fn holds(self, pt: &Point, threshold: f64) -> bool {
        pt.loaded(threshold)
            && match self {
                Inside::Within(d) => pt.cop().abs() <= d,
                Inside::BehindToe(toe) => pt.cop() <= toe,
            }
    }
}

/// The streaming form of [`settle_time`]: the last point outside and the one after it.
struct Settle {
    inside: Inside,
    last_out: Option<f64>,
    after: Option<f64>,
}

impl Settle {
    fn new(inside: Inside) -> Self {
        Settle {
            inside,
            last_out: None,
            after: None,
        }
    }
    fn add(&mut self, pt: &Point, threshold: f64) {
        if !self.inside.holds(pt, threshold) {
            self.last_out = Some(pt.local);
            self.after = None;
        } else if self.last_out.is_some() && self.after.is_none() {
            self.after = Some(pt.local);
        }
    }
    /// As [`settle_time`] over the points seen.
    fn finish<S: Real>(
        &self,
        plan: &WalkPlan<S>,
        p: usize,
        leg: Leg,
        threshold: f64,
    ) -> Result<Option<f64>, WalkError> {
        let inside = self.inside;
        match (self.last_out, self.after) {
            (None, _) => Ok(Some(0.0)),
            (Some(_), None) => Ok(None),
            (Some(a), Some(b)) => Ok(Some(bisect(plan, p, leg, a, b, &|pt| {
                inside.holds(pt, threshold)
            })?)),
        }
    }
}

/// The streaming form of [`foot_excursions`]: the previous point and the open excursion.
#[derive(Default)]
struct ExcursionTrack {
    prev: Option<Point>,
    run: Option<Run>,
    out: Vec<Excursion>,
}

/// An excursion being followed: its side, start, last point and farthest CoP.
struct Run {
    side: Side,
    start: f64,
    last: Point,
    extreme: Extreme,
}

impl<S: Real> Accumulator<'_, S> {
    /// Takes the reactions at one instant.
    fn add(&mut self, st: &SampleTime, reactions: &[Reaction<S>; 2]) -> Result<(), WalkError> {
        if self.current.as_ref().is_some_and(|c| c.p != st.phase) {
            self.close_phase()?;
        }
        if self.current.is_none() {
            self.current = Some(self.open_phase(st.phase));
        }
        self.instants += 1;
        let (plan, foot, threshold) = (self.plan, self.foot, self.threshold);
        let track = self.current.as_mut().expect("opened");
        if foot.is_given() {
            // (F_y, M) of the loaded feet, without allocating per instant.
            let mut loads = [(0.0, 0.0); 2];
            let mut n = 0;
            for (_, r) in track
                .feet
                .iter()
                .zip(reactions)
                .filter(|(ft, _)| ft.is_some())
            {
                loads[n] = (r[1].to_f64(), r[2].to_f64());
                n += 1;
            }
            if foot.carries(&loads[..n]) {
                track.last_carried = Some(f64::from_rational(&st.t));
            }
        }
        for (li, slot) in track.feet.iter_mut().enumerate() {
            let Some(ft) = slot else { continue };
            let r = &reactions[li];
            let pt = Point {
                local: f64::from_rational(&st.local),
                t: f64::from_rational(&st.t),
                fx: r[0].to_f64(),
                fy: r[1].to_f64(),
                m: r[2].to_f64(),
            };
            if ft.leg == plan.timeline.phases[track.p].standing {
                if let Some(probe) = track.probes.iter_mut().find(|(_, q, _)| *q == st.local) {
                    probe.2 = Some(pt);
                }
            }
            ft.add(plan, track.p, &pt, foot, threshold)?;
        }
        Ok(())
    }

    fn open_phase(&self, p: usize) -> PhaseTrack {
        let phase = &self.plan.timeline.phases[p];
        let feet = Leg::BOTH.map(|leg| {
            let role = role_of(self.plan, p, leg)?;
            let mut within = Vec::new();
            if phase.kind == PhaseKind::Double && leg == phase.standing {
                for d in WITHIN {
                    within.push((format!("abs(CoP) <= {d} m"), Settle::new(Inside::Within(d))));
                }
                if let Some(toe) = self.foot.toe {
                    within.push((
                        format!("CoP behind the toe (<= {toe} m)"),
                        Settle::new(Inside::BehindToe(toe)),
                    ));
                }
            }
            Some(FootTrack {
                leg,
                role,
                fp: FootPhase {
                    phase: phase.name(),
                    phase_index: p,
                    leg,
                    role,
                    start: f64::from_rational(&phase.start),
                    end: f64::from_rational(&phase.end()),
                    min_fy: Extreme {
                        value: f64::INFINITY,
                        t: 0.0,
                    },
                    max_friction: None,
                    cop_min: None,
                    cop_max: None,
                    first_loaded: None,
                    last_loaded: None,
                    instants: 0,
                    unloaded: 0,
                },
                excursions: ExcursionTrack::default(),
                within,
            })
        });
        let mut probes = Vec::new();
        if phase.kind == PhaseKind::Double {
            for after in TOUCHDOWN_PROBES {
                let q = Rational::from_f64(after).expect("finite");
                if q < phase.duration {
                    probes.push((after, q, None));
                }
            }
        }
        PhaseTrack {
            p,
            feet,
            probes,
            last_carried: None,
        }
    }

    /// Ends the phase being streamed: its feet, excursions and touchdown go to the report.
    fn close_phase(&mut self) -> Result<(), WalkError> {
        let Some(track) = self.current.take() else {
            return Ok(());
        };
        let (plan, p) = (self.plan, track.p);
        let phase = &plan.timeline.phases[p];
        let mut within = Vec::new();
        for ft in track.feet.into_iter().flatten() {
            let FootTrack {
                leg,
                role,
                fp,
                mut excursions,
                within: settles,
            } = ft;
            let end = fp.end;
            self.feet.push(fp);
            if self.foot.is_given() {
                excursions.close(plan, p, leg, role, None, self.foot, self.threshold)?;
                for e in &mut excursions.out {
                    e.forced = forced_part(e, end, track.last_carried);
                }
                self.excursions.extend(excursions.out);
            }
            for (name, settle) in settles {
                within.push((name, settle.finish(plan, p, leg, self.threshold)?));
            }
        }
        if phase.kind == PhaseKind::Double {
            let leg = phase.standing;
            let mut probes = Vec::new();
            for &(after, _, seen) in &track.probes {
                // The zoom grid streams every probe inside the phase (the same instant, so
                // the same point); one it did not would be evaluated here.
                let pt = match seen {
                    Some(pt) => pt,
                    None => point_at(plan, p, leg, after)?,
                };
                let loaded = pt.loaded(self.threshold);
                probes.push(Probe {
                    after,
                    fx: pt.fx,
                    fy: pt.fy,
                    m: pt.m,
                    cop: loaded.then(|| pt.cop()),
                    friction: loaded.then(|| pt.fx.abs() / pt.fy),
                });
            }
            self.touchdowns.push(Touchdown {
                phase: phase.name(),
                leg,
                t: f64::from_rational(&phase.start),
                probes,
                within,
            });
        }
        Ok(())
    }
}

impl FootTrack {
    fn add<S: Real>(
        &mut self,
        plan: &WalkPlan<S>,
        p: usize,
        pt: &Point,
        foot: FootExtent,
        threshold: f64,
    ) -> Result<(), WalkError> {
        let fp = &mut self.fp;
        fp.instants += 1;
        for (_, settle) in &mut self.within {
            settle.add(pt, threshold);
        }
        if foot.is_given() {
            self.excursions
                .add(plan, p, self.leg, self.role, pt, foot, threshold)?;
        }
        if pt.fy < fp.min_fy.value {
            fp.min_fy = Extreme {
                value: pt.fy,
                t: pt.t,
            };
        }
        if !pt.loaded(threshold) {
            fp.unloaded += 1;
            return Ok(());
        }
        let fr = pt.fx.abs() / pt.fy;
        let cop = pt.cop();
        let e = |value| Some(Extreme { value, t: pt.t });
        if fp.max_friction.is_none_or(|x| fr > x.value) {
            fp.max_friction = e(fr);
        }
        if fp.cop_min.is_none_or(|x| cop < x.value) {
            fp.cop_min = e(cop);
        }
        if fp.cop_max.is_none_or(|x| cop > x.value) {
            fp.cop_max = e(cop);
        }
        if fp.first_loaded.is_none() {
            fp.first_loaded = e(cop);
        }
        fp.last_loaded = e(cop);
        Ok(())
    }
}

impl ExcursionTrack {
    /// Takes the next point of the phase (as the loop of [`foot_excursions`] does).
    #[allow(clippy::too_many_arguments)]
    fn add<S: Real>(
        &mut self,
        plan: &WalkPlan<S>,
        p: usize,
        leg: Leg,
        role: Role,
        pt: &Point,
        foot: FootExtent,
        threshold: f64,
    ) -> Result<(), WalkError> {
        let side = if pt.loaded(threshold) {
            foot.outside(pt.cop())
        } else {
            None
        };
        if let Some(run) = &mut self.run {
            if side == Some(run.side) {
                let c = pt.cop();
                let farther = match run.side {
                    Side::AheadOfToe => c > run.extreme.value,
                    Side::BehindHeel => c < run.extreme.value,
                };
                if farther {
                    run.extreme = Extreme { value: c, t: pt.t };
                }
                run.last = *pt;
                self.prev = Some(*pt);
                return Ok(());
            }
            self.close(plan, p, leg, role, Some(pt), foot, threshold)?;
        }
        if let Some(side) = side {
            let start = f64::from_rational(&plan.timeline.phases[p].start);
            let out_side =
                move |q: &Point| q.loaded(threshold) && foot.outside(q.cop()) == Some(side);
            // The previous point inside: bisect; unloaded: the excursion starts with the
            // load, at that point; none: at this one.
            let t0 = match self.prev {
                Some(prev) if prev.loaded(threshold) => {
                    start + bisect(plan, p, leg, prev.local, pt.local, &out_side)?
                }
                Some(prev) => prev.t,
                None => pt.t,
            };
            self.run = Some(Run {
                side,
                start: t0,
                last: *pt,
                extreme: Extreme {
                    value: pt.cop(),
                    t: pt.t,
                },
            });
        }
        self.prev = Some(*pt);
        Ok(())
    }

    /// Ends the open excursion, if any, before `next` (`None`: at the phase end).
    #[allow(clippy::too_many_arguments)]
    fn close<S: Real>(
        &mut self,
        plan: &WalkPlan<S>,
        p: usize,
        leg: Leg,
        role: Role,
        next: Option<&Point>,
        foot: FootExtent,
        threshold: f64,
    ) -> Result<(), WalkError> {
        let Some(run) = self.run.take() else {
            return Ok(());
        };
        let start = f64::from_rational(&plan.timeline.phases[p].start);
        let side = run.side;
        let out_side = move |q: &Point| q.loaded(threshold) && foot.outside(q.cop()) == Some(side);
        let t1 = match next {
            Some(nx) if nx.loaded(threshold) => {
                start + bisect(plan, p, leg, nx.local, run.last.local, &out_side)?
            }
            Some(nx) => nx.t,
            None => run.last.t,
        };
        self.out.push(Excursion {
            phase: plan.timeline.phases[p].name(),
            leg,
            role,
            side,
            start: run.start,
            end: t1,
            extreme: run.extreme,
            cause: Cause::of(plan.timeline.phases[p].kind, role, next.is_none()),
            forced: 0.0,
        });
        Ok(())
    }
}

fn opt(e: &Option<Extreme>) -> (String, String) {
    match e {
        Some(e) => (sig4(e.value), time_column(e.t)),
        None => ("-".into(), "-".into()),
    }
}

/// The per-phase table (also the `--summary` section).
pub fn write_table(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    writeln!(
        out,
        "| phase | foot | role | min F_y N | at t s | max abs(F_x)/F_y | at t s | CoP min m | at t s | CoP max m | at t s | unloaded instants |"
    )?;
    writeln!(out, "|{}", "---|".repeat(12))?;
    for f in &r.feet {
        let (fr, frt) = opt(&f.max_friction);
        let (cmin, cmint) = opt(&f.cop_min);
        let (cmax, cmaxt) = opt(&f.cop_max);
        writeln!(
            out,
            "| {} | {} | {} | {} | {} | {fr} | {frt} | {cmin} | {cmint} | {cmax} | {cmaxt} | {} of {} |",
            f.phase,
            f.leg.name(),
            f.role.name(),
            sig4(f.min_fy.value),
            time_column(f.min_fy.t),
            f.unloaded,
            f.instants
        )?;
    }
    Ok(())
}

/// A few lines that state the verdicts.
pub fn write_verdicts(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    let pulling = r.pulling();
    if pulling.is_empty() {
        writeln!(
            out,
            "- F_y >= 0 on every loaded foot (to the load threshold {} N).",
            sig4(r.load_threshold)
        )?;
    } else {
        for f in pulling {
            writeln!(
                out,
                "- F_y < 0 on foot {} in {}: {} N at t = {} s (the ground would have to pull).",
                f.leg.name(),
                f.phase,
                sig4(f.min_fy.value),
                time_column(f.min_fy.t)
            )?;
        }
    }
    if let Some((f, e)) = r.max_friction() {
        writeln!(
            out,
            "- Largest friction ratio abs(F_x)/F_y = {} (foot {}, {}, t = {} s): the friction coefficient the ground must offer.",
            sig4(e.value),
            f.leg.name(),
            f.phase,
            time_column(e.t)
        )?;
    }
    if let Some(td) = r.touchdowns.first() {
        let at = |a: f64| td.probes.iter().find(|p| p.after == a).and_then(|p| p.cop);
        if let (Some(c1), Some(c2)) = (at(1e-6), at(1e-3)) {
            writeln!(
                out,
                "- Touchdown: the new standing foot's CoP is {} m ahead of the ankle 1 µs after touchdown, {} m after 1 ms (F_y = {} N of m g = {} N); see the touchdown table.",
                sig4(c1),
                sig4(c2),
                sig4(td.probes.iter().find(|p| p.after == 1e-3).map_or(f64::NAN, |p| p.fy)),
                sig4(r.weight)
            )?;
        }
    }
    if r.foot.is_given() {
        let total: f64 = r.excursions.iter().map(Excursion::duration).sum();
        writeln!(
            out,
            "- The CoP leaves the foot (heel {}, toe {}) {} times, {} ms in all.",
            r.foot.heel.map_or("-".into(), |h| format!("{h} m")),
            r.foot.toe.map_or("-".into(), |t| format!("{t} m")),
            r.excursions.len(),
            sig4(total * 1e3)
        )?;
        if !r.excursions.is_empty() {
            let [program, liftoff, motion] = r.time_outside_by_cause();
            writeln!(
                out,
                "- Why: {} ms in {}; {} ms in double support with loads that no sharing of the moments between the feet could carry (before lift-off: the ZMP is off the landing foot and the trailing foot too lightly loaded to help; the motion's, lengthened by a slow unloading); {} ms in double support that another sharing of the moments could avoid (the force program's).",
                sig4(motion * 1e3),
                Cause::Motion.name(),
                sig4(liftoff * 1e3),
                sig4(program * 1e3),
            )?;
        }
    }
    Ok(())
}

/// The load transfer of every double support: where each foot's CoP is as it takes or gives
/// up the load, and the whole-body ZMP at lift-off (the standing foot's CoP there).
pub fn write_transfers(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    writeln!(
        out,
        "| phase | landing foot | first loaded after touchdown ms | its CoP m | trailing foot | last loaded before lift-off ms | its CoP m | ZMP at lift-off from the landing ankle m |"
    )?;
    writeln!(out, "|{}", "---|".repeat(8))?;
    let ms = |x: f64| format!("{:.3}", x * 1e3);
    for landing in r.feet.iter().filter(|f| f.role == Role::Standing) {
        let Some(trailing) = r
            .feet
            .iter()
            .find(|f| f.phase_index == landing.phase_index && f.role == Role::Managed)
        else {
            continue;
        };
        let (first, first_cop) = landing.first_loaded.map_or(("-".into(), "-".into()), |e| {
            (ms(e.t - landing.start), sig4(e.value))
        });
        let (last, last_cop) = trailing.last_loaded.map_or(("-".into(), "-".into()), |e| {
            (ms(trailing.end - e.t), sig4(e.value))
        });
        let zmp = landing
            .last_loaded
            .filter(|e| e.t == landing.end)
            .map_or("-".into(), |e| sig4(e.value));
        writeln!(
            out,
            "| {} | {} | {first} | {first_cop} | {} | {last} | {last_cop} | {zmp} |",
            landing.phase,
            landing.leg.name(),
            trailing.leg.name(),
        )?;
    }
    Ok(())
}

/// The full report of `impactless walk --feasibility` (Markdown).
pub fn write_report(out: &mut dyn Write, r: &FeasibilityReport) -> io::Result<()> {
    writeln!(out, "# Feasibility of the ground reactions")?;
    writeln!(out)?;
    writeln!(
        out,
        "Loaded feet: the standing foot, and in double support also the managed (trailing) foot. \
         F at the ankle, M on the foot counter-clockwise; CoP = M/F_y relative to the ankle \
         (positive ahead). Ratios only where F_y > {} N ({:e} m g); {} instants evaluated.",
        sig4(r.load_threshold),
        LOAD_FRACTION,
        r.instants
    )?;
    writeln!(out)?;
    write_verdicts(out, r)?;
    writeln!(out)?;
    writeln!(out, "## Per phase and loaded foot")?;
    writeln!(out)?;
    write_table(out, r)?;
    writeln!(out)?;
    writeln!(out, "## Touchdown: the new standing foot")?;
    writeln!(out)?;
    writeln!(
        out,
        "| phase | foot | touchdown t s | after s | F_x N | F_y N | M N m | CoP m | abs(F_x)/F_y |"
    )?;
    writeln!(out, "|{}", "---|".repeat(9))?;
    for td in &r.touchdowns {
        for p in &td.probes {
            writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                td.phase,
                td.leg.name(),
                time_column(td.t),
                p.after,
                sig4(p.fx),
                sig4(p.fy),
                sig4(p.m),
                p.cop.map_or("-".into(), sig4),
                p.friction.map_or("-".into(), sig4)
            )?;
        }
    }
    writeln!(out)?;
    writeln!(
        out,
        "| phase | foot | condition | from (after touchdown) ms |"
    )?;
    writeln!(out, "|---|---|---|---|")?;
    for td in &r.touchdowns {
        for (name, t) in &td.within {
            writeln!(
                out,
                "| {} | {} | {name} | {} |",
                td.phase,
                td.leg.name(),
                t.map_or("not within the phase".into(), |t| sig4(t * 1e3))
            )?;
        }
    }
    writeln!(out)?;
    writeln!(out, "## Load transfer in double support")?;
    writeln!(out)?;
    write_transfers(out, r)?;
    if r.foot.is_given() {
        writeln!(out)?;
        writeln!(out, "## Centre of pressure outside the foot")?;
        writeln!(out)?;
        if r.excursions.is_empty() {
            writeln!(out, "The CoP stays on the foot at every loaded instant.")?;
        } else {
            writeln!(
                out,
                "| phase | foot | role | side | from t s | to t s | duration ms | farthest CoP m | at t s |"
            )?;
            writeln!(out, "|{}", "---|".repeat(9))?;
            for e in &r.excursions {
                writeln!(
                    out,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    e.phase,
                    e.leg.name(),
                    e.role.name(),
                    e.side.name(),
                    time_column(e.start),
                    time_column(e.end),
                    sig4(e.duration() * 1e3),
                    sig4(e.extreme.value),
                    time_column(e.extreme.t)
                )?;
            }
        }
    }
    Ok(())
}

impl fmt::Display for FeasibilityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut buf = Vec::new();
        write_report(&mut buf, self).map_err(|_| fmt::Error)?;
        f.write_str(&String::from_utf8_lossy(&buf))
    }
}

#[cfg(test)]
mod tests {
    //! The streaming report against the batch computation it replaced (all instants
    //! evaluated first, then each foot's points walked through as slices): the same
    //! report, field for field.
    use super::*;
    use crate::walk::{evaluate_all, sample_times};
    use std::collections::BTreeMap;

    /// The evaluation instants: the walk's sample times at `dt` plus the zoom grids and probes,
    /// per phase in increasing local time, without duplicates.
    fn batch_instants<S: Real>(plan: &WalkPlan<S>, dt: &Rational) -> Vec<SampleTime> {
        let mut per_phase: Vec<BTreeMap<Rational, Rational>> =
            vec![BTreeMap::new(); plan.timeline.phases.len()];
        for st in sample_times(&plan.timeline, dt) {
            per_phase[st.phase].insert(st.local, st.t);
        }
        // The same zoom grids and probes as the streamed report: what this test certifies
        // is the streaming (order, merging, per-phase state), not the choice of instants.
        for (p, phase) in plan.timeline.phases.iter().enumerate() {
            let locals = zoom_locals(&plan.timeline, p);
            for local in locals {
                let t = Rational::from(&phase.start + &local);
                per_phase[p].insert(local, t);
            }
        }
        per_phase
            .into_iter()
            .enumerate()
            .flat_map(|(phase, m)| {
                m.into_iter()
                    .map(move |(local, t)| SampleTime { phase, t, local })
            })
            .collect()
    }

    /// The feasibility report of `plan`, sampled at the walk's instants for `dt` plus the fine
    /// windows near every switch (see the module documentation).
    fn batch_feasibility<S: Real>(
        plan: &WalkPlan<S>,
        dt: &Rational,
        foot: FootExtent,
    ) -> Result<FeasibilityReport, WalkError> {
        let times = batch_instants(plan, dt);
        let samples = evaluate_all(plan, &times)?;
        let weight = (plan.model.mass.clone() * plan.model.g.clone()).to_f64();
        let threshold = LOAD_FRACTION * weight;
        let phase_start: Vec<f64> = plan
            .timeline
            .phases
            .iter()
            .map(|p| f64::from_rational(&p.start))
            .collect();

        // Points per (phase, leg), in time order.
        let mut series: BTreeMap<(usize, usize), Vec<Point>> = BTreeMap::new();
        for (st, s) in times.iter().zip(&samples) {
            for leg in Leg::BOTH {
                if role_of(plan, st.phase, leg).is_none() {
                    continue;
                }
                let r = &s.state.reactions[leg.index()];
                series
                    .entry((st.phase, leg.index()))
                    .or_default()
                    .push(Point {
                        local: f64::from_rational(&st.local),
                        t: f64::from_rational(&st.t),
                        fx: r[0].to_f64(),
                        fy: r[1].to_f64(),
                        m: r[2].to_f64(),
                    });
            }
        }

        let mut feet = Vec::new();
        let mut excursions = Vec::new();
        for (&(p, li), pts) in &series {
            let leg = Leg::BOTH[li];
            let role = role_of(plan, p, leg).expect("loaded");
            let phase = &plan.timeline.phases[p];
            let mut fp = FootPhase {
                phase: phase.name(),
                phase_index: p,
                leg,
                role,
                start: phase_start[p],
                end: f64::from_rational(&phase.end()),
                min_fy: Extreme {
                    value: f64::INFINITY,
                    t: 0.0,
                },
                max_friction: None,
                cop_min: None,
                cop_max: None,
                first_loaded: None,
                last_loaded: None,
                instants: pts.len(),
                unloaded: 0,
            };
            for pt in pts {
                if pt.fy < fp.min_fy.value {
                    fp.min_fy = Extreme {
                        value: pt.fy,
                        t: pt.t,
                    };
                }
                if !pt.loaded(threshold) {
                    fp.unloaded += 1;
                    continue;
                }
                let fr = pt.fx.abs() / pt.fy;
                let cop = pt.cop();
                let e = |value| Some(Extreme { value, t: pt.t });
                if fp.max_friction.is_none_or(|x| fr > x.value) {
                    fp.max_friction = e(fr);
                }
                if fp.cop_min.is_none_or(|x| cop < x.value) {
                    fp.cop_min = e(cop);
                }
                if fp.cop_max.is_none_or(|x| cop > x.value) {
                    fp.cop_max = e(cop);
                }
            }
            let loaded = || pts.iter().filter(|pt| pt.loaded(threshold));
            let at = |pt: &Point| Extreme {
                value: pt.cop(),
                t: pt.t,
            };
            fp.first_loaded = loaded().next().map(at);
            fp.last_loaded = loaded().next_back().map(at);
            let end = fp.end;
            feet.push(fp);
            if foot.is_given() {
                // The last instant of the phase at which its loaded feet carry their loads.
                let carried = |i: usize| {
                    let loads: Vec<(f64, f64)> = Leg::BOTH
                        .iter()
                        .filter_map(|l| series.get(&(p, l.index())))
                        .map(|q| (q[i].fy, q[i].m))
                        .collect();
                    foot.carries(&loads)
                };
                let last_carried = (0..pts.len()).rev().find(|&i| carried(i)).map(|i| pts[i].t);
                for mut e in foot_excursions(plan, p, leg, role, pts, foot, threshold)? {
                    e.forced = forced_part(&e, end, last_carried);
                    excursions.push(e);
                }
            }
        }

        let mut touchdowns = Vec::new();
        for (p, phase) in plan.timeline.phases.iter().enumerate() {
            if phase.kind != PhaseKind::Double {
                continue;
            }
            let leg = phase.standing;
            let dur = f64::from_rational(&phase.duration);
            let mut probes = Vec::new();
            for after in TOUCHDOWN_PROBES.into_iter().filter(|&a| a < dur) {
                let pt = point_at(plan, p, leg, after)?;
                let loaded = pt.loaded(threshold);
                probes.push(Probe {
                    after,
                    fx: pt.fx,
                    fy: pt.fy,
                    m: pt.m,
                    cop: loaded.then(|| pt.cop()),
                    friction: loaded.then(|| pt.fx.abs() / pt.fy),
                });
            }
            let pts = &series[&(p, leg.index())];
            let mut within = Vec::new();
            for d in WITHIN {
                let name = format!("abs(CoP) <= {d} m");
                let inside = move |pt: &Point| pt.loaded(threshold) && pt.cop().abs() <= d;
                within.push((name, settle_time(plan, p, leg, pts, &inside)?));
            }
            if let Some(toe) = foot.toe {
                let inside = move |pt: &Point| pt.loaded(threshold) && pt.cop() <= toe;
                let name = format!("CoP behind the toe (<= {toe} m)");
                within.push((name, settle_time(plan, p, leg, pts, &inside)?));
            }
            touchdowns.push(Touchdown {
                phase: phase.name(),
                leg,
                t: phase_start[p],
                probes,
                within,
            });
        }

        Ok(FeasibilityReport {
            feet,
            touchdowns,
            excursions,
            foot,
            load_threshold: threshold,
            weight,
            instants: times.len(),
        })
    }

    /// Time after the phase start from which `inside` holds at every later sample of the phase
    /// (refined by bisection at the last crossing); `None` if it does not hold at the phase end.
    fn settle_time<S: Real>(
        plan: &WalkPlan<S>,
        p: usize,
        leg: Leg,
        pts: &[Point],
        inside: &dyn Fn(&Point) -> bool,
    ) -> Result<Option<f64>, WalkError> {
        let Some(last_out) = pts.iter().rposition(|pt| !inside(pt)) else {
            return Ok(Some(0.0));
        };
        if last_out + 1 == pts.len() {
            return Ok(None);
        }
        let (a, b) = (pts[last_out].local, pts[last_out + 1].local);
        Ok(Some(bisect(plan, p, leg, a, b, inside)?))
    }

    /// The intervals of the phase during which the CoP of a loaded `leg` is outside the foot.
    fn foot_excursions<S: Real>(
        plan: &WalkPlan<S>,
        p: usize,
        leg: Leg,
        role: Role,
        pts: &[Point],
        foot: FootExtent,
        threshold: f64,
    ) -> Result<Vec<Excursion>, WalkError> {
        let start = f64::from_rational(&plan.timeline.phases[p].start);
        let side_of = |pt: &Point| {
            if pt.loaded(threshold) {
                foot.outside(pt.cop())
            } else {
                None
            }
        };
        let mut out = Vec::new();
        let mut i = 0;
        while i < pts.len() {
            let Some(side) = side_of(&pts[i]) else {
                i += 1;
                continue;
            };
            let mut j = i;
            let mut extreme = Extreme {
                value: pts[i].cop(),
                t: pts[i].t,
            };
            while j + 1 < pts.len() && side_of(&pts[j + 1]) == Some(side) {
                j += 1;
                let c = pts[j].cop();
                let farther = match side {
                    Side::AheadOfToe => c > extreme.value,
                    Side::BehindHeel => c < extreme.value,
                };
                if farther {
                    extreme = Extreme {
                        value: c,
                        t: pts[j].t,
                    };
                }
            }
            let out_side =
                move |pt: &Point| pt.loaded(threshold) && foot.outside(pt.cop()) == Some(side);
            // Start: the previous sample is inside (bisect) or unloaded/none (the excursion starts
            // as soon as the foot is loaded, i.e. at that sample).
            let t0 = if i > 0 && pts[i - 1].loaded(threshold) {
                start + bisect(plan, p, leg, pts[i - 1].local, pts[i].local, &out_side)?
            } else if i > 0 {
                pts[i - 1].t
            } else {
                pts[i].t
            };
            let t1 = if j + 1 < pts.len() && pts[j + 1].loaded(threshold) {
                start + bisect(plan, p, leg, pts[j + 1].local, pts[j].local, &out_side)?
            } else if j + 1 < pts.len() {
                pts[j + 1].t
            } else {
                pts[j].t
            };
            out.push(Excursion {
                phase: plan.timeline.phases[p].name(),
                leg,
                role,
                side,
                start: t0,
                end: t1,
                extreme,
                cause: Cause::of(plan.timeline.phases[p].kind, role, j + 1 == pts.len()),
                forced: 0.0,
            });
            i = j + 1;
        }
        Ok(out)
    }

    fn both(dt: &str, foot: FootExtent, steps: u32) {
        let gait = crate::program::GaitSpec {
            steps,
            ..Default::default()
        };
        let plan = WalkPlan::<f64>::new(&crate::model::ModelSpec::default(), &gait).unwrap();
        let dt: Rational = dt.parse::<Decimal>().unwrap().rational().clone();
        let streamed = feasibility(&plan, &dt, foot).unwrap();
        let batch = batch_feasibility(&plan, &dt, foot).unwrap();
        assert_eq!(streamed, batch);
        assert!(!streamed.feet.is_empty() && !streamed.touchdowns.is_empty());
        if foot.is_given() {
            assert!(
                !streamed.excursions.is_empty(),
                "the foot case has excursions"
            );
        }
    }

    #[test]
    fn streaming_report_equals_the_batch_report() {
        let foot = FootExtent {
            heel: Some(0.05),
            toe: Some(0.15),
        };
        both("0.01", FootExtent::default(), 6);
        both("0.01", foot, 6);
        // Rows across several chunks, the zoom grids merged with a grid that hits them.
        both("0.0005", foot, 3);
        both("0.0037", foot, 2);
        // A heel only and a toe only: excursions on one side.
        both(
            "0.01",
            FootExtent {
                heel: Some(0.02),
                toe: None,
            },
            3,
        );
        both(
            "0.01",
            FootExtent {
                heel: None,
                toe: Some(0.05),
            },
            3,
        );
    }
}
