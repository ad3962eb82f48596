//! The report streamed together: the loaded feet of the phase being streamed take each
//! instant's reactions (their extremes, the open excursion off the foot, the settling of a
//! landing foot's CoP) and hand their results to the report as the phase closes.

use super::bisect::{bisect, point_at, Point};
use super::{
    Cause, Excursion, Extreme, FeasibilityReport, FootExtent, FootPhase, LandingFoot, Probe, Role,
    Side, LOAD_FRACTION, TOUCHDOWN_PROBES, WITHIN,
};
use crate::model::Leg;
use crate::program::PhaseKind;
use crate::scalar::Real;
use crate::walk::{Sample, SampleTime, WalkError, WalkPlan};
use rug::Rational;

/// The report under construction: the closed phases, and the phase being streamed.
pub(super) struct Accumulator<'a, S: Real> {
    plan: &'a WalkPlan<S>,
    foot: FootExtent,
    /// m g, N.
    weight: f64,
    threshold: f64,
    current: Option<PhaseTrack>,
    feet: Vec<FootPhase>,
    excursions: Vec<Excursion>,
    touchdowns: Vec<LandingFoot>,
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

/// A landing foot's settling (the tests' batch `settle_time`, streamed): the last point
/// outside and the one after it.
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
    /// How long after touchdown the CoP is inside for good, over the points seen (`None`:
    /// not by the end of the phase), the last crossing refined by bisection.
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

/// The excursions of one foot (the tests' batch `foot_excursions`, streamed): the previous
/// point and the open excursion.
#[derive(Default)]
struct ExcursionTrack {
    prev: Option<Point>,
    open: Option<OpenExcursion>,
    out: Vec<Excursion>,
}

/// An excursion being followed: its side, start, last point and farthest CoP.
struct OpenExcursion {
    side: Side,
    start: f64,
    last: Point,
    extreme: Extreme,
}

impl<'a, S: Real> Accumulator<'a, S> {
    /// An empty report of `plan`'s walk, against `foot`.
    pub(super) fn new(plan: &'a WalkPlan<S>, foot: FootExtent) -> Self {
        let weight = (plan.model.mass.clone() * plan.model.g.clone()).to_f64();
        Accumulator {
            plan,
            foot,
            weight,
            threshold: LOAD_FRACTION * weight,
            current: None,
            feet: Vec::new(),
            excursions: Vec::new(),
            touchdowns: Vec::new(),
            instants: 0,
        }
    }

    /// The report, once every instant is in.
    pub(super) fn finish(mut self) -> Result<FeasibilityReport, WalkError> {
        self.close_phase()?;
        Ok(FeasibilityReport {
            feet: self.feet,
            touchdowns: self.touchdowns,
            excursions: self.excursions,
            foot: self.foot,
            load_threshold: self.threshold,
            weight: self.weight,
            instants: self.instants,
        })
    }

    /// Takes the reactions of the sample `s` at the instant `st`.
    pub(super) fn add(&mut self, st: &SampleTime, s: &Sample<S>) -> Result<(), WalkError> {
        let reactions = &s.state.reactions;
        if self.current.as_ref().is_some_and(|c| c.p != st.phase) {
            self.close_phase()?;
        }
        if self.current.is_none() {
            self.current = Some(self.open_phase(st.phase));
        }
        self.instants += 1;
        let (plan, foot, threshold) = (self.plan, self.foot, self.threshold);
        let track = self.current.as_mut().expect("opened");
        // The instant's times in f64, once (each foot's point and the carried time take them):
        // the correct roundings of the exact times, which a 53-bit sample already holds (the
        // correct rounding to 53 bits is one number: f64's own, a 53-bit MPFR's), otherwise
        // rounded from the rationals.
        let (local, t) = if S::bits() == f64::MANTISSA_DIGITS {
            (s.t_local.to_f64(), s.t.to_f64())
        } else {
            (f64::from_rational(&st.local), f64::from_rational(&st.t))
        };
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
                track.last_carried = Some(t);
            }
        }
        for (li, slot) in track.feet.iter_mut().enumerate() {
            let Some(ft) = slot else { continue };
            let r = &reactions[li];
            let pt = Point {
                local,
                t,
                fx: r[0].to_f64(),
                fy: r[1].to_f64(),
                m: r[2].to_f64(),
            };
            if ft.leg == plan.timeline.phases[track.p].standing {
                // A probe's exact time q is its f64 `after` exactly, so only an instant that
                // rounds to `after` can be it (the rational comparison only then).
                if let Some(probe) = track
                    .probes
                    .iter_mut()
                    .find(|(after, q, _)| *after == local && *q == st.local)
                {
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
            let role = Role::of(phase, leg)?;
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
                    e.forced = e.forced_part(end, track.last_carried);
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
            self.touchdowns.push(LandingFoot {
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
    /// Takes the next point of the phase.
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
        if let Some(run) = &mut self.open {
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
            self.open = Some(OpenExcursion {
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
        let Some(run) = self.open.take() else {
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
