//! Gait phases and the timeline of a walk (spec/02-program-of-motion.md §2.6), in exact
//! rational time.

use super::gait::GaitSpec;
use super::trajectories::{GaitConstants, HipMotion, PhaseProgram};
use crate::model::Leg;
use crate::scalar::{lowest, Real};
use rug::Rational;
use std::cell::RefCell;
use std::fmt;
use std::sync::Arc;

/// Single support (constraints (a), (b1), (c)) or double support ((a), (b2), (c)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseKind {
    /// Single support (SS).
    Single,
    /// Double support (DS).
    Double,
}

/// One phase of the walk.
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    /// Single or double support.
    pub kind: PhaseKind,
    /// k of SS_k / DS_k.
    pub index: u32,
    /// The leg under constraints (c): its reactions are not controlled (Eq. 6).
    pub standing: Leg,
    /// Start time, s (exact).
    pub start: Rational,
    /// Duration, s (exact).
    pub duration: Rational,
    /// Which hip program x_Hn(t) governs the phase.
    pub hip: HipMotion,
    /// x_H at the phase start (exact).
    pub hip_start: Rational,
    /// Ankle x of R and L at the phase start (exact).
    pub ankles: [Rational; 2],
}

impl Phase {
    /// `SS<k>` or `DS<k>`.
    pub fn name(&self) -> String {
        self.to_string()
    }
    /// End time (exact).
    pub fn end(&self) -> Rational {
        Rational::from(&self.start + &self.duration)
    }
    /// The swinging leg (b1) of a single-support phase.
    pub fn swing(&self) -> Option<Leg> {
        (self.kind == PhaseKind::Single).then(|| self.standing.other())
    }
    /// The managed leg (b2) of a double-support phase.
    pub fn managed(&self) -> Option<Leg> {
        (self.kind == PhaseKind::Double).then(|| self.standing.other())
    }
}

impl Phase {
    /// `SS` or `DS`.
    fn tag(&self) -> &'static str {
        match self.kind {
            PhaseKind::Single => "SS",
            PhaseKind::Double => "DS",
        }
    }

    /// Appends the name ([`Phase::name`]) to `out` (the CSV's rows: no formatter).
    pub fn push_name(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(self.tag().as_bytes());
        out.extend_from_slice(itoa::Buffer::new().format(self.index).as_bytes());
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.tag(), self.index)
    }
}

/// The phases of a walk, in time order: SS0, DS1, SS1, …, DS<K−1>, SS<K−1>.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    /// Every phase, in order (shared: a clone of the timeline copies no phase).
    pub phases: Phases,
}

/// A timeline's phases, shared and immutable (a slice of [`Phase`]s).
#[derive(Clone, Debug, PartialEq)]
pub struct Phases(Arc<[Phase]>);

impl std::ops::Deref for Phases {
    type Target = [Phase];
    fn deref(&self) -> &[Phase] {
        &self.0
    }
}

impl<'a> IntoIterator for &'a Phases {
    type Item = &'a Phase;
    type IntoIter = std::slice::Iter<'a, Phase>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

thread_local! {
    /// The last timeline this thread laid out, with its gait: validation and the walk lay
    /// out the same gait one after the other, and the second takes the first's phases.
    static LAST: RefCell<Option<(GaitSpec, Phases)>> = const { RefCell::new(None) };
}

impl Timeline {
    /// The timeline of a walk of `gait.steps` steps (K ≥ 2; validated by the caller): the
    /// phases of [`Layout`], collected — laid out once per gait and thread: the thread's
    /// last layout is kept and shared when the same gait is laid out again (validation's
    /// timeline is the walk's; a 20 000-step walk has 39 999 phases).
    pub fn new(gait: &GaitSpec) -> Timeline {
        let cached = LAST.with(|last| {
            last.borrow()
                .as_ref()
                .filter(|(g, _)| g == gait)
                .map(|(_, phases)| phases.clone())
        });
        let phases = cached.unwrap_or_else(|| {
            let phases = Phases(Layout::new(gait).collect());
            LAST.with(|last| *last.borrow_mut() = Some((gait.clone(), phases.clone())));
            phases
        });
        Timeline { phases }
    }

    /// End of the walk (exact), 2 T0 + (K − 1) T_d + (K − 2) T_s (spec/02 §2.6).
    pub fn end(&self) -> Rational {
        self.phases.last().map(Phase::end).unwrap_or_default()
    }

    /// Each phase's program constants in the scalar type, in timeline order.
    pub fn programs<S: Real>(&self, gait: &GaitSpec) -> Vec<PhaseProgram<S>> {
        let constants = GaitConstants::new(gait);
        self.phases
            .iter()
            .map(|p| PhaseProgram::with_gait(p, &constants))
            .collect()
    }

    /// The instant `t` of phase `phase` (an index into the timeline), for messages.
    pub fn instant(&self, phase: usize, t: &Rational) -> Instant {
        Instant {
            phase: self.phases[phase].name(),
            t: f64::from_rational(t),
        }
    }
}

/// An instant of the walk, for reports and messages: the phase and the walk time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Instant {
    /// Phase name (`SS0`, `DS1`, …).
    pub phase: String,
    /// Walk time, s.
    pub t: f64,
}

impl fmt::Display for Instant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t = {} s ({})", self.t, self.phase)
    }
}

/// The phases of a walk one at a time, in time order (spec/02-program-of-motion.md §2.6): the
/// one place the timeline is laid out, which [`Timeline::new`] collects. (The walk's length
/// and row count are arithmetic, [`GaitSpec::end`]: nothing is laid out to refuse a walk.)
///
/// SS_k and DS_k have standing leg L for even k and R for odd k; SS0 and SS<K−1> last T0,
/// DS T_d, the other SS T_s. Each swing moves the ankle 2s forward (spec/02 §2.7).
#[derive(Clone, Debug)]
pub struct Layout {
    periods: super::Periods,
    k: u32,
    k_last: u32,
    /// The DS phase of step k is next (before SS_k).
    double_next: bool,
    stride: Rational,
    /// The hip's advance v0·T in a steady phase of each kind (DS, SS): exact, formed once.
    steady: [Rational; 2],
    s0: Rational,
    ankles: [Rational; 2],
    t: Rational,
    hip: Rational,
    /// The same sums in machine integers while they fit (then `t`, `hip` and `ankles` are
    /// unused).
    small: Option<Sums>,
}

/// The layout's running sums (time, hip, ankles) as integer numerators over denominators
/// fixed for the walk (the lcm of their steps'), so that laying out a phase adds integers
/// and forms its rationals by one gcd each — the same canonical values the rational sums
/// give, without GMP arithmetic.
#[derive(Clone, Debug)]
struct Sums {
    /// Time t·td, and the periods T0, T_d, T_s over td.
    t: i128,
    td: u128,
    periods: [i128; 3],
    /// Hip x·hd, and its advances s0, v0·T_d, v0·T_s over hd.
    hip: i128,
    hd: u128,
    advances: [i128; 3],
    /// Ankle x (R, L)·ad, and the stride 2s over ad.
    ankles: [i128; 2],
    ad: u128,
    stride: i128,
}

/// A period or advance: first (T0, s0), steady double (T_d, v0·T_d), steady single.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    End,
    Double,
    Single,
}

impl Sums {
    /// The sums from zero time and hip and the start pose; `None` unless every value, its
    /// common denominator and the sums of a walk of `phases` phases fit in i128.
    fn new(
        periods: [&Rational; 3],
        advances: [&Rational; 3],
        ankles: [&Rational; 2],
        stride: &Rational,
        phases: u64,
    ) -> Option<Sums> {
        fn den(q: &Rational) -> Option<u128> {
            q.denom().to_u128()
        }
        fn lcm(qs: &[&Rational]) -> Option<u128> {
            qs.iter().try_fold(1u128, |l, q| {
                let d = den(q)?;
                (l / crate::scalar::gcd(l, d)).checked_mul(d)
            })
        }
        // q·d for a d that q's denominator divides.
        fn over(q: &Rational, d: u128) -> Option<i128> {
            let scale = i128::try_from(d / den(q)?).ok()?;
            q.numer().to_i128()?.checked_mul(scale)
        }
        fn all_over(qs: [&Rational; 3], d: u128) -> Option<[i128; 3]> {
            Some([over(qs[0], d)?, over(qs[1], d)?, over(qs[2], d)?])
        }
        let td = lcm(&periods)?;
        let hd = lcm(&advances)?;
        let ad = lcm(&[ankles[0], ankles[1], stride])?;
        let sums = Sums {
            t: 0,
            td,
            periods: all_over(periods, td)?,
            hip: 0,
            hd,
            advances: all_over(advances, hd)?,
            ankles: [over(ankles[0], ad)?, over(ankles[1], ad)?],
            ad,
            stride: over(stride, ad)?,
        };
        // Every sum of the walk is bounded by its start and its phases times the largest
        // step: checked once, so that no addition below can overflow.
        let n = u128::from(phases) + 1;
        let bound = |steps: &[i128], start: u128| -> Option<()> {
            let big = steps.iter().map(|s| s.unsigned_abs()).max()?;
            let total = n.checked_mul(big)?.checked_add(start)?;
            (total <= i128::MAX.unsigned_abs()).then_some(())
        };
        bound(&sums.periods, 0)?;
        bound(&sums.advances, 0)?;
        let start = sums.ankles.map(i128::unsigned_abs);
        bound(&[sums.stride], start[0].max(start[1]))?;
        Some(sums)
    }

    /// Start, hip and ankles of the phase about to be laid out.
    fn values(&self) -> (Rational, Rational, [Rational; 2]) {
        (
            lowest(self.t, self.td),
            lowest(self.hip, self.hd),
            self.ankles.map(|a| lowest(a, self.ad)),
        )
    }

    /// Past a phase of period and hip advance `step`, whose swing leg (if any) is `swing`.
    fn advance(&mut self, step: Step, swing: Option<Leg>) {
        let i = step as usize;
        self.t += self.periods[i];
        self.hip += self.advances[i];
        if let Some(leg) = swing {
            self.ankles[leg.index()] += self.stride;
        }
    }
}

#[cfg(test)]
thread_local! {
    /// Phases laid out by this thread (tests: a refusal lays out none).
    pub(crate) static LAID_OUT: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

impl Layout {
    /// The layout of `gait` (K < 2 is laid out as K = 2).
    pub fn new(gait: &GaitSpec) -> Layout {
        let pose = gait.pose();
        let periods = gait.periods();
        let v0 = gait.v0.rational();
        let mut layout = Layout {
            steady: [
                Rational::from(v0 * &periods.t_d),
                Rational::from(v0 * &periods.t_s),
            ],
            periods,
            k: 0,
            k_last: gait.steps.max(2) - 1,
            double_next: false,
            stride: Rational::from(2 * gait.s.rational()),
            s0: gait.s0.rational().clone(),
            ankles: [
                pose.swing.rational().clone(),
                pose.stance.rational().clone(),
            ],
            t: Rational::new(),
            hip: Rational::new(),
            small: None,
        };
        let p = &layout.periods;
        layout.small = Sums::new(
            [&p.t0, &p.t_d, &p.t_s],
            [&layout.s0, &layout.steady[0], &layout.steady[1]],
            [&layout.ankles[0], &layout.ankles[1]],
            &layout.stride,
            2 * u64::from(layout.k_last) + 1,
        );
        layout
    }
}

impl Iterator for Layout {
    type Item = Phase;

    fn next(&mut self) -> Option<Phase> {
        let k = self.k;
        if k > self.k_last {
            return None;
        }
        #[cfg(test)]
        LAID_OUT.with(|n| n.set(n.get() + 1));
        let standing = if k % 2 == 0 { Leg::L } else { Leg::R };
        let (kind, duration, hip) = if self.double_next {
            (
                PhaseKind::Double,
                self.periods.t_d.clone(),
                HipMotion::Steady,
            )
        } else if k == 0 {
            (PhaseKind::Single, self.periods.t0.clone(), HipMotion::First)
        } else if k == self.k_last {
            (PhaseKind::Single, self.periods.t0.clone(), HipMotion::Stop)
        } else {
            (
                PhaseKind::Single,
                self.periods.t_s.clone(),
                HipMotion::Steady,
            )
        };
        let (start, hip_start, ankles) = match &self.small {
            Some(sums) => sums.values(),
            None => (self.t.clone(), self.hip.clone(), self.ankles.clone()),
        };
        let phase = Phase {
            kind,
            index: k,
            standing,
            start,
            duration,
            hip,
            hip_start,
            ankles,
        };
        let swing = phase.swing();
        if let Some(sums) = &mut self.small {
            // A steady phase is a DS (T_d) or an inner SS (T_s).
            let step = match (hip, kind) {
                (HipMotion::First | HipMotion::Stop, _) => Step::End,
                (HipMotion::Steady, PhaseKind::Double) => Step::Double,
                (HipMotion::Steady, PhaseKind::Single) => Step::Single,
            };
            sums.advance(step, swing);
        } else {
            self.t += &phase.duration;
            match hip {
                HipMotion::First | HipMotion::Stop => self.hip += &self.s0,
                HipMotion::Steady => {
                    self.hip += &self.steady[usize::from(kind == PhaseKind::Single)]
                }
            }
            if let Some(leg) = swing {
                self.ankles[leg.index()] += &self.stride;
            }
        }
        if kind == PhaseKind::Single {
            self.k += 1;
            self.double_next = true;
        } else {
            self.double_next = false;
        }
        Some(phase)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::dec;

    /// The phases laid out in machine integers are those of the rational sums, for the
    /// default gait, a long walk, decimals with awkward denominators, a negative pose, and a
    /// gait whose sums do not fit (the rational path from the start).
    #[test]
    fn machine_integer_layout_is_the_rational_layout() {
        let base = GaitSpec::default();
        let gaits = [
            base.clone(),
            GaitSpec {
                steps: 501,
                ..base.clone()
            },
            GaitSpec {
                v0: dec("0.37"),
                s: dec("0.3131"),
                s_d: dec("0.0707"),
                s0: dec("0.173"),
                steps: 9,
                ..base.clone()
            },
            GaitSpec {
                x_swing0: Some(dec("-0.4321")),
                steps: 5,
                ..base.clone()
            },
            GaitSpec {
                v0: dec("0.0000000000000000000000000000000000000007"),
                s: dec("0.2500000000000000000000000000000000000001"),
                steps: 4,
                ..base
            },
        ];
        for (i, gait) in gaits.iter().enumerate() {
            let machine: Vec<Phase> = Layout::new(gait).collect();
            let mut rational = Layout::new(gait);
            assert_eq!(rational.small.is_some(), i < 4, "gait {i}: which path");
            rational.small = None;
            let rational: Vec<Phase> = rational.collect();
            assert_eq!(machine, rational, "gait {i}");
            assert_eq!(machine.len() as u64, gait.phase_count());
            assert_eq!(machine.last().unwrap().end(), gait.end(), "gait {i}");
        }
    }
}
