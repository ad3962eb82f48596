//! The instants the validation checks visit, described by indices (a phase's start, its
//! sample n·dt, its end, the j-th point of a grid of the phase), so that a check can
//! generate them cheaply, evaluate them in parallel and form the exact walk time only for
//! the instant it reports. The local times in f64 come from small integer fractions where
//! they fit: the correct rounding of the same exact value (spec/04-numerics.md §4.2).

use crate::program::{Instant, Timeline};
use crate::scalar::{f64_of_fraction, Real};
use rug::{Integer, Rational};

/// An instant of phase p: its start, its sample n·dt strictly inside it, its end, or the
/// point j/`grid` of it.
#[derive(Clone, Copy, Debug)]
pub(super) enum At {
    Start(usize),
    Sample(usize, u64),
    End(usize),
    Grid(usize, u32),
}

impl At {
    pub(super) fn phase(&self) -> usize {
        match *self {
            At::Start(p) | At::Sample(p, _) | At::End(p) | At::Grid(p, _) => p,
        }
    }
}

/// A numerator and denominator that fit in i128.
type Fraction = (i128, i128);

fn small(q: &Rational) -> Option<Fraction> {
    Some((q.numer().to_i128()?, q.denom().to_i128()?))
}

/// The instants of a timeline for the sampling interval `dt` and a grid of `grid` intervals
/// per phase.
pub(super) struct Instants<'a> {
    timeline: &'a Timeline,
    dt: &'a Rational,
    grid: u32,
    dt_fraction: Option<Fraction>,
    /// Per phase: its start and its duration as small fractions.
    phases: Vec<(Option<Fraction>, Option<Fraction>)>,
}

impl<'a> Instants<'a> {
    pub(super) fn new(timeline: &'a Timeline, dt: &'a Rational, grid: u32) -> Self {
        Instants {
            timeline,
            dt,
            grid,
            dt_fraction: small(dt),
            phases: timeline
                .phases
                .iter()
                .map(|ph| (small(&ph.start), small(&ph.duration)))
                .collect(),
        }
    }

    /// The sample instants, in order: those of `walk::SampleTimes` (each phase's start, the
    /// multiples of dt strictly inside it, its end).
    pub(super) fn samples(&self) -> impl Iterator<Item = At> + '_ {
        let dt = self.dt;
        self.timeline
            .phases
            .iter()
            .enumerate()
            .flat_map(move |(p, phase)| {
                let first = Integer::from(Rational::from(&phase.start / dt).floor_ref()) + 1u32;
                let last = Integer::from(Rational::from(&phase.end() / dt).ceil_ref()) - 1u32;
                let (first, last) = (
                    first.to_u64().unwrap_or(u64::MAX),
                    last.to_u64().unwrap_or(0),
                );
                std::iter::once(At::Start(p))
                    .chain((first..=last).map(move |n| At::Sample(p, n)))
                    .chain(std::iter::once(At::End(p)))
            })
    }

    /// The inner points of every phase's grid, phase by phase.
    pub(super) fn grid(&self) -> impl Iterator<Item = At> {
        let grid = self.grid;
        (0..self.timeline.phases.len()).flat_map(move |p| (1..grid).map(move |j| At::Grid(p, j)))
    }

    /// The exact time of `at` into its phase.
    pub(super) fn local(&self, at: &At) -> Rational {
        let phases = &self.timeline.phases;
        match *at {
            At::Start(_) => Rational::new(),
            At::Sample(p, n) => Rational::from(self.dt * Integer::from(n)) - &phases[p].start,
            At::End(p) => phases[p].duration.clone(),
            At::Grid(p, j) => &phases[p].duration * Rational::from((j, self.grid)),
        }
    }

    /// [`Instants::local`] correctly rounded to f64, without forming a rational where the
    /// fractions are small.
    pub(super) fn local_f64(&self, at: &At) -> f64 {
        let fast = match *at {
            At::Start(_) => Some(0.0),
            At::Sample(p, n) => {
                self.dt_fraction
                    .zip(self.phases[p].0)
                    .and_then(|((a, b), (c, d))| {
                        // n·a/b − c/d = (n·a·d − c·b)/(b·d)
                        let num = i128::from(n)
                            .checked_mul(a)?
                            .checked_mul(d)?
                            .checked_sub(c.checked_mul(b)?)?;
                        f64_of_fraction(num, b.checked_mul(d)?)
                    })
            }
            At::End(_) => None,
            At::Grid(p, j) => self.phases[p].1.and_then(|(a, b)| {
                f64_of_fraction(
                    a.checked_mul(i128::from(j))?,
                    b.checked_mul(i128::from(self.grid))?,
                )
            }),
        };
        fast.unwrap_or_else(|| f64::from_rational(&self.local(at)))
    }

    /// The instant `at`, for reports (phase name and walk time).
    pub(super) fn instant(&self, at: &At) -> Instant {
        let p = at.phase();
        let t = Rational::from(&self.timeline.phases[p].start + &self.local(at));
        self.timeline.instant(p, &t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::GaitSpec;
    use crate::walk::SampleTimes;

    #[test]
    fn the_samples_are_the_walks_sample_times_and_round_as_their_rationals() {
        // The walk's own instants (an independent generator, by rational arithmetic) for
        // steps that divide the phases, that do not, and that exceed them; each f64 local
        // time is the correct rounding of the exact one.
        let timeline = Timeline::new(&GaitSpec::default());
        for dt in [
            (1, 100),
            (7, 10_000),
            (3, 10),
            (1, 3),
            (123_456, 1_000_000),
            (2, 1),
        ] {
            let dt = Rational::from(dt);
            let instants = Instants::new(&timeline, &dt, 1024);
            let ours: Vec<At> = instants.samples().collect();
            let walk: Vec<_> = SampleTimes::new(&timeline, &dt).collect();
            assert_eq!(ours.len(), walk.len(), "dt {dt}");
            for (at, st) in ours.iter().zip(&walk) {
                assert_eq!(at.phase(), st.phase, "dt {dt}");
                assert_eq!(instants.local(at), st.local, "dt {dt}");
                assert_eq!(
                    instants.local_f64(at).to_bits(),
                    f64::from_rational(&st.local).to_bits(),
                    "dt {dt}"
                );
                assert_eq!(instants.instant(at), timeline.instant(st.phase, &st.t));
            }
        }
        // The grid points: j/1024 of each phase, rounded as their rationals.
        let dt = Rational::from((1, 100));
        let instants = Instants::new(&timeline, &dt, 1024);
        let grid: Vec<At> = instants.grid().collect();
        assert_eq!(grid.len(), timeline.phases.len() * 1023);
        for at in grid.iter().step_by(97) {
            let exact = instants.local(at);
            assert_eq!(
                instants.local_f64(at).to_bits(),
                f64::from_rational(&exact).to_bits()
            );
        }
    }
}
