//! What the feasibility report measures (spec/05-validation-and-feasibility.md §5.2): the
//! foot's extent it is measured against, and per phase and loaded foot the demands, the
//! landing foot after each touchdown, and the excursions of the centre of pressure off the
//! foot with their causes.

use crate::model::{FootSpec, Leg};
use crate::program::{Phase, PhaseKind};
use crate::scalar::Decimal;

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
    /// What the foot `leg` does in `phase`: loaded with a role, or swinging (`None`).
    pub fn of(phase: &Phase, leg: Leg) -> Option<Role> {
        if phase.standing == leg {
            Some(Role::Standing)
        } else if phase.kind == PhaseKind::Double {
            Some(Role::Managed)
        } else {
            None
        }
    }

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

/// The new standing foot right after a touchdown: the landing foot at the probes, and when
/// its CoP settles near the ankle.
#[derive(Clone, Debug, PartialEq)]
pub struct LandingFoot {
    /// The double-support phase that starts at touchdown.
    pub phase: String,
    /// The leg that touches down.
    pub leg: Leg,
    /// Walk time of touchdown, s.
    pub t: f64,
    /// The new standing foot at fixed times after touchdown.
    pub probes: Vec<Probe>,
    /// For each distance of [`WITHIN`](super::WITHIN) (and the toe, if given): how long after touchdown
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

    /// [`Excursion::forced`] of this excursion of a phase that ends at `end`, given the last
    /// instant at which the feet could carry their loads.
    pub(super) fn forced_part(&self, end: f64, last_carried: Option<f64>) -> f64 {
        // One loaded foot carries its wrench exactly when its CoP is on its sole: a
        // single-support excursion is forced throughout.
        if self.cause == Cause::Motion {
            return self.duration();
        }
        if self.end != end {
            return 0.0;
        }
        match last_carried {
            Some(t) if t >= self.end => 0.0,
            Some(t) => self.end - t.max(self.start),
            None => self.duration(),
        }
    }
}

/// The whole report.
#[derive(Clone, Debug, PartialEq)]
pub struct FeasibilityReport {
    /// Every loaded foot in every phase.
    pub feet: Vec<FootPhase>,
    /// The landing foot of every touchdown.
    pub touchdowns: Vec<LandingFoot>,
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
