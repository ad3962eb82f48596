//! The instants the validation checks visit (spec/05-validation-and-feasibility.md §5.1): a grid
//! of the program, the same whatever dt, on one phase of each congruence class.
//!
//! A phase's program is a translate of another's when both have the same kind, standing leg,
//! hip motion and duration and the same ankle positions relative to the hip at their starts
//! (exact rationals): every hip–ankle vector, hence every angle of y_n and every matrix of the
//! walk, is then the same function of the time into the phase (the model has no x-dependence).
//! The steady steps repeat every two steps, so a walk of any length has at most six classes
//! (SS0, the two DS and the two steady SS of each standing leg, the stop step): validation
//! evaluates the first phase of each class, and its cost does not grow with the walk.
//!
//! Each point is j/d of its phase, described by indices so that a check can generate the
//! points cheaply, evaluate them in parallel and form the exact walk time only for the instant
//! it reports. The local times in f64 come from small integer fractions where they fit: the
//! correct rounding of the same exact value (spec/04-numerics.md §4.2).

use crate::model::Leg;
use crate::program::{GaitSpec, HipMotion, Instant, PhaseKind, PhaseProgram, Timeline};
use crate::scalar::{f64_of_fraction, Real};
use rug::Rational;

/// The first phase of each congruence class of the timeline (see the module), in time order.
///
/// A phase's key is its kind, standing leg, hip motion, duration and hip–ankle vectors at its
/// start. The classes are few (at most six), so each phase is compared with the keys seen, in
/// order — linear in the phases — and the vectors a − x_H are compared exactly as fractions
/// in machine integers (i128, by cross-multiplication) where they fit, else as rationals: no
/// rational arithmetic on the usual walk.
pub fn representatives(timeline: &Timeline) -> Vec<usize> {
    let mut seen: Vec<Key> = Vec::new();
    let mut reps = Vec::new();
    for (p, ph) in timeline.phases.iter().enumerate() {
        let key = Key {
            kind: ph.kind,
            standing: ph.standing,
            hip: ph.hip,
            duration: &ph.duration,
            relative: ph
                .ankles
                .each_ref()
                .map(|a| Exact::difference(a, &ph.hip_start)),
        };
        if !seen.iter().any(|k| k.same(&key)) {
            seen.push(key);
            reps.push(p);
        }
    }
    reps
}

/// What makes two phases congruent (see [`representatives`]).
struct Key<'a> {
    kind: PhaseKind,
    standing: Leg,
    hip: HipMotion,
    duration: &'a Rational,
    relative: [Exact; 2],
}

impl Key<'_> {
    fn same(&self, other: &Key<'_>) -> bool {
        (self.kind, self.standing, self.hip) == (other.kind, other.standing, other.hip)
            && self.duration == other.duration
            && self.relative[0].same(&other.relative[0])
            && self.relative[1].same(&other.relative[1])
    }
}

/// An exact rational: n/d in i128 (d > 0, not necessarily in lowest terms) when the
/// operands fit, else a [`Rational`].
enum Exact {
    Small(i128, i128),
    Big(Rational),
}

impl Exact {
    /// a − b, exactly.
    fn difference(a: &Rational, b: &Rational) -> Exact {
        let fits = || {
            let ((an, ad), (bn, bd)) = (small(a)?, small(b)?);
            let n = an.checked_mul(bd)?.checked_sub(bn.checked_mul(ad)?)?;
            Some(Exact::Small(n, ad.checked_mul(bd)?))
        };
        fits().unwrap_or_else(|| Exact::Big(Rational::from(a - b)))
    }

    /// The same value: n/d = m/e ⇔ n·e = m·d (d, e > 0), in i128 when the products fit,
    /// else as rationals.
    fn same(&self, other: &Exact) -> bool {
        if let (Exact::Small(n, d), Exact::Small(m, e)) = (self, other) {
            if let (Some(ne), Some(md)) = (n.checked_mul(*e), m.checked_mul(*d)) {
                return ne == md;
            }
        }
        self.rational() == other.rational()
    }

    fn rational(&self) -> Rational {
        match self {
            Exact::Small(n, d) => Rational::from((*n, *d)),
            Exact::Big(q) => q.clone(),
        }
    }
}

/// A grid of `intervals` equal intervals per phase, with its first and last interval each
/// divided again into `zoom` (the switch neighbourhoods; 1: none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    /// Equal intervals per phase.
    pub intervals: u32,
    /// Subdivisions of the first and last interval.
    pub zoom: u32,
}

impl Grid {
    /// The denominator d of every point j/d of the phase.
    fn den(self) -> u32 {
        self.intervals * self.zoom
    }

    /// The numerators of the points of one phase, in time order: 0 (the start) to d (the end).
    fn numerators(self) -> impl Iterator<Item = u32> + Clone {
        let (z, d) = (self.zoom, self.den());
        let near_start = 0..z;
        let inner = (1..self.intervals).map(move |i| i * z);
        let near_end = (d - z + 1)..=d;
        near_start.chain(inner).chain(near_end)
    }

    /// Points per phase: the grid's n + 1 and 2 (zoom − 1) in the neighbourhoods.
    pub fn points(self) -> usize {
        self.numerators().count()
    }
}

/// The point j/d of the phase with index `rep` among the representatives.
#[derive(Clone, Copy, Debug)]
pub(super) struct At {
    pub(super) rep: usize,
    j: u32,
}

/// A numerator and denominator that fit in i128.
type Fraction = (i128, i128);

fn small(q: &Rational) -> Option<Fraction> {
    Some((q.numer().to_i128()?, q.denom().to_i128()?))
}

/// The instants validation's checks visit: `grid` on the representative phases of a timeline.
pub(super) struct CheckInstants<'a> {
    timeline: &'a Timeline,
    grid: Grid,
    /// The representative phases ([`representatives`]).
    pub(super) reps: Vec<usize>,
    /// Per representative: its duration as a small fraction.
    durations: Vec<Option<Fraction>>,
}

impl<'a> CheckInstants<'a> {
    pub(super) fn new(timeline: &'a Timeline, grid: Grid) -> Self {
        let reps = representatives(timeline);
        let durations = reps
            .iter()
            .map(|&p| small(&timeline.phases[p].duration))
            .collect();
        CheckInstants {
            timeline,
            grid,
            reps,
            durations,
        }
    }

    /// The f64 program of each representative phase (indexed as [`At::rep`]).
    pub(super) fn programs(&self, gait: &GaitSpec) -> Vec<PhaseProgram<f64>> {
        self.reps
            .iter()
            .map(|&p| PhaseProgram::new(&self.timeline.phases[p], gait))
            .collect()
    }

    /// Every point, representative by representative, each in time order.
    pub(super) fn points(&self) -> impl Iterator<Item = At> + '_ {
        (0..self.reps.len()).flat_map(move |rep| self.grid.numerators().map(move |j| At { rep, j }))
    }

    /// The index of `at`'s phase in the timeline.
    pub(super) fn phase(&self, at: &At) -> usize {
        self.reps[at.rep]
    }

    /// The exact time of `at` into its phase.
    pub(super) fn local(&self, at: &At) -> Rational {
        let duration = &self.timeline.phases[self.phase(at)].duration;
        duration * Rational::from((at.j, self.grid.den()))
    }

    /// [`CheckInstants::local`] correctly rounded to f64, without forming a rational where the
    /// fractions are small.
    pub(super) fn local_f64(&self, at: &At) -> f64 {
        self.durations[at.rep]
            .and_then(|(a, b)| {
                f64_of_fraction(
                    a.checked_mul(i128::from(at.j))?,
                    b.checked_mul(i128::from(self.grid.den()))?,
                )
            })
            .unwrap_or_else(|| f64::from_rational(&self.local(at)))
    }

    /// The instant `at`, for reports (phase name and walk time).
    pub(super) fn instant(&self, at: &At) -> Instant {
        let p = self.phase(at);
        let t = Rational::from(&self.timeline.phases[p].start + &self.local(at));
        self.timeline.instant(p, &t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::program_targets;

    #[test]
    fn congruent_phases_have_the_same_program_relative_to_the_hip() {
        // The default walk (K = 6): SS0, DS1, SS1, DS2, SS2, then DS3 ≡ DS1, SS3 ≡ SS1, …, and
        // the stop step SS5; K = 2: all three phases differ; K = 40: still six.
        let gait = |steps| GaitSpec {
            steps,
            ..GaitSpec::default()
        };
        let names = |tl: &Timeline| -> Vec<String> {
            representatives(tl)
                .iter()
                .map(|&p| tl.phases[p].name())
                .collect()
        };
        let tl = Timeline::new(&gait(6));
        assert_eq!(names(&tl), ["SS0", "DS1", "SS1", "DS2", "SS2", "SS5"]);
        assert_eq!(names(&Timeline::new(&gait(2))), ["SS0", "DS1", "SS1"]);
        assert_eq!(representatives(&Timeline::new(&gait(40))).len(), 6);
        // The claim itself, independently of the key: every phase's hip–ankle vectors equal
        // its representative's at the same local times (exactly in MPFR at 256 bits would
        // need Mp; in f64 to the rounding of positions of a few metres, 1e-15 m).
        let reps = representatives(&tl);
        let g = gait(6);
        let programs: Vec<PhaseProgram<f64>> = tl.programs(&g);
        for (p, ph) in tl.phases.iter().enumerate() {
            let rep = *reps
                .iter()
                .find(|&&r| {
                    let q = &tl.phases[r];
                    q.kind == ph.kind && q.standing == ph.standing && q.hip == ph.hip
                })
                .unwrap();
            for k in 0..=16 {
                let t = f64::from(k) / 16.0 * programs[p].duration;
                let (a, b) = (
                    program_targets(&programs[p], &t),
                    program_targets(&programs[rep], &t),
                );
                for leg in Leg::BOTH {
                    let i = leg.index();
                    let da = a.ankle[i].pos.x - a.hip_x.pos;
                    let db = b.ankle[i].pos.x - b.hip_x.pos;
                    assert!(
                        (da - db).abs() < 1e-15,
                        "{} vs {}: {da} {db}",
                        ph.name(),
                        tl.phases[rep].name()
                    );
                    assert_eq!(a.ankle[i].pos.y, b.ankle[i].pos.y);
                }
            }
        }
    }

    #[test]
    fn hip_ankle_differences_compare_by_value() {
        use rug::Integer;
        let q = |n: i128, d: i128| Rational::from((n, d));
        let diff = |a: &Rational, b: &Rational| Exact::difference(a, b);
        // Unreduced fractions of the same value: 3/4 − 1/4 = 1/2 − 0 = 7/6 − 2/3.
        let half = diff(&q(3, 4), &q(1, 4));
        assert!(half.same(&diff(&q(1, 2), &q(0, 1))));
        assert!(half.same(&diff(&q(7, 6), &q(2, 3))));
        assert!(!half.same(&diff(&q(1, 2), &q(1, 1_000_000_007))));
        assert!(!half.same(&diff(&q(-1, 2), &q(0, 1))), "the sign counts");
        // Beyond i128: an operand that does not fit, and cross-products that overflow.
        let huge = Rational::from((Integer::from(1) << 130u32, 3));
        let third = diff(&(&huge + q(1, 3)), &huge);
        assert!(matches!(third, Exact::Big(_)));
        assert!(third.same(&diff(&q(1, 3), &q(0, 1))));
        assert!(diff(&q(1, 3), &q(0, 1)).same(&third));
        let p = (1i128 << 100) + 1;
        let (a, b) = (
            diff(&q(p, 1 << 100), &q(0, 1)),
            diff(&q(p, 1 << 100), &q(0, 1)),
        );
        assert!(matches!(a, Exact::Small(..)) && a.same(&b));
        assert!(!a.same(&diff(&q(p - 2, 1 << 100), &q(0, 1))));
    }

    #[test]
    fn the_grid_points_are_in_time_order_and_round_as_their_rationals() {
        let timeline = Timeline::new(&GaitSpec::default());
        let grid = Grid {
            intervals: 8,
            zoom: 4,
        };
        let instants = CheckInstants::new(&timeline, grid);
        // 0, 1/32, 2/32, 3/32, then 4/32 … 28/32 in steps of 4, then 29/32 … 32/32.
        let js: Vec<u32> = grid.numerators().collect();
        assert_eq!(js, [0, 1, 2, 3, 4, 8, 12, 16, 20, 24, 28, 29, 30, 31, 32]);
        assert_eq!(grid.points(), 15);
        let points: Vec<At> = instants.points().collect();
        assert_eq!(points.len(), instants.reps.len() * 15);
        let mut last: Option<Rational> = None;
        for at in &points {
            let exact = instants.local(at);
            assert_eq!(
                instants.local_f64(at).to_bits(),
                f64::from_rational(&exact).to_bits()
            );
            let t = Rational::from(&timeline.phases[instants.phase(at)].start + &exact);
            if let Some(l) = &last {
                assert!(t >= *l, "{t} after {l}");
            }
            last = Some(t);
        }
        // The first phase's end and the second's start are the same instant (the switch).
        assert_eq!(instants.instant(&points[14]).t, 0.6);
        assert_eq!(instants.instant(&points[15]).t, 0.6);
        assert_eq!(instants.instant(&points[15]).phase, "DS1");
    }
}
