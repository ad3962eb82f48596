//! Gait phases and the timeline of a walk (spec/02-program-of-motion.md §2.5), in exact
//! rational time.

use super::gait::GaitSpec;
use super::trajectories::HipMotion;
use crate::model::Leg;
use rug::Rational;
use std::fmt;

/// Single support (constraints (a), (b1), (c)) or double support ((a), (b2), (c)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseKind {
    Single,
    Double,
}

/// One phase of the walk.
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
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

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let tag = match self.kind {
            PhaseKind::Single => "SS",
            PhaseKind::Double => "DS",
        };
        write!(f, "{tag}{}", self.index)
    }
}

/// The phases of a walk, in time order: SS0, DS1, SS1, …, DS<K−1>, SS<K−1>.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    pub phases: Vec<Phase>,
}

impl Timeline {
    /// Lays out a walk of `gait.steps` steps (K ≥ 2; validated by the caller).
    ///
    /// SS_k and DS_k have standing leg L for even k and R for odd k; SS0 and SS<K−1> last T0,
    /// DS T_d, the other SS T_s. Each swing moves the ankle 2s forward.
    pub fn new(gait: &GaitSpec) -> Timeline {
        let p = gait.periods();
        let k_last = gait.steps.max(2) - 1;
        let stride = Rational::from(2 * gait.s.rational());
        let mut ankles = [
            gait.x_swing0.rational().clone(),
            gait.x_stance0.rational().clone(),
        ];
        let mut t = Rational::new();
        let mut hip = Rational::new();
        let v0 = gait.v0.rational();
        let mut phases = Vec::with_capacity(2 * k_last as usize + 1);
        for k in 0..=k_last {
            let standing = if k % 2 == 0 { Leg::L } else { Leg::R };
            if k > 0 {
                let duration = p.t_d.clone();
                phases.push(Phase {
                    kind: PhaseKind::Double,
                    index: k,
                    standing,
                    start: t.clone(),
                    duration: duration.clone(),
                    hip: HipMotion::Steady,
                    hip_start: hip.clone(),
                    ankles: ankles.clone(),
                });
                t += &duration;
                hip += Rational::from(v0 * &duration);
            }
            let (duration, motion) = if k == 0 {
                (p.t0.clone(), HipMotion::First)
            } else if k == k_last {
                (p.t0.clone(), HipMotion::Stop)
            } else {
                (p.t_s.clone(), HipMotion::Steady)
            };
            phases.push(Phase {
                kind: PhaseKind::Single,
                index: k,
                standing,
                start: t.clone(),
                duration: duration.clone(),
                hip: motion,
                hip_start: hip.clone(),
                ankles: ankles.clone(),
            });
            t += &duration;
            hip += match motion {
                HipMotion::First | HipMotion::Stop => gait.s0.rational().clone(),
                HipMotion::Steady => Rational::from(v0 * &duration),
            };
            ankles[standing.other().index()] += &stride;
        }
        Timeline { phases }
    }

    /// End of the walk (exact).
    pub fn end(&self) -> Rational {
        self.phases.last().map(Phase::end).unwrap_or_default()
    }
}
