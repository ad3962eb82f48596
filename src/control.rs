//! The feedback controller of the paper's Sec. 3 (Eqs. 10–13) as an object another simulator
//! or a robot calls step by step (spec/07-interoperability.md §7.7): given the time, the
//! measured state and the measured reaction of the managed leg, it returns the torques
//! τ = τ_n + Δτ of Eq. (11), with Δτ, φ* and the phase. The same tables and corrections as the
//! crate's own closed loop (`crate::feedback`); what differs is that the force integral
//! ∫Δλ_b dt is kept here, from the samples it is given, and that the reaction is whatever
//! the caller measured (no algebraic loop is solved: a sampled controller sees its
//! measurement, spec/06 §6.5).
//!
//! **Coordinates.** [`Coordinates::Absolute`]: the paper's y, ẏ (spec/01 §1.1) and the
//! reaction λ = [F_x, F_y, M] (N, N, N·m; force on the foot at the ankle, M counter-clockwise).
//! [`Coordinates::Joint`]: the exported model's joint coordinates q, v (spec/07 §7.3,
//! q = P y, v = P ẏ) and the ankle wrench [f_x, f_z, m_y] at `i_ankle_frame`, world-aligned
//! (spec/07 §7.5: f_x = F_x, f_z = F_y, m_y = −M). τ is the same six numbers in both: the
//! torques of the hinges `R_hip, R_knee, R_ankle, L_hip, L_knee, L_ankle` (τ_q = P⁻ᵀBᵀτ =
//! [0, 0, 0, τ], spec/07 §7.5), N·m.
//!
//! **Time and phases.** `t` is the walk's time, s, from 0 (rest) to the end of the walk. The
//! phase of `t` is right-continuous: a call at a phase switch, t = start of phase p, is in
//! phase p at t* = 0 (the command holds over the coming sample interval, which lies in the
//! new phase); t = the end of the walk is the last phase at its end. Times outside
//! [0, t_end] are refused ([`ControlError`]).
//!
//! **Force integral.** In double support, with feedback and a measured reaction, z = ∫Δλ_b dt
//! over the current DS phase is held by the controller: it restarts at 0 at the first call in
//! a DS phase, and each later call in the same phase adds (t − t_prev)·Δλ_b(t_prev) (the
//! previous sample's error held over the interval: forward Euler, causal). Calls must not go
//! back in time ([`StepController::reset`] starts over). Without a measured reaction
//! (`None`) the force term of Eq. (11) is left out (Δλ_b taken as 0, z not advanced).

use crate::export::{from_joint, Coordinates};
use crate::feedback::{
    correction, dbt_inverses, program_errors, Controller, GainSpec, Gains, Tables,
};
use crate::inverse_dynamics::InverseDynamics;
use crate::model::{Coords, Leg, ModelSpec, Reaction, Torques, K};
use crate::program::{GaitSpec, PhaseKind};
use crate::scalar::Real;
use crate::walk::{WalkError, WalkPlan};
use nalgebra::SMatrix;
use std::fmt;

/// Why a call cannot be answered.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    /// `t` is not in [0, t_end] (or not a number).
    OutsideWalk {
        /// The time asked, s.
        t: f64,
        /// The end of the walk, s.
        end: f64,
    },
    /// `t` is before the previous call's time (the force integral cannot run backwards).
    BackInTime {
        /// The time asked, s.
        t: f64,
        /// The previous call's time, s.
        previous: f64,
    },
    /// A measured value is not finite.
    NotFinite(&'static str),
    /// The nominal walk's tables could not be formed at `t` (a computation failure).
    Walk(WalkError),
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::OutsideWalk { t, end } => write!(
                f,
                "t = {t} s is outside the walk: the controller is defined for 0 ≤ t ≤ {end} s"
            ),
            ControlError::BackInTime { t, previous } => write!(
                f,
                "t = {t} s is before the previous call's t = {previous} s: the force integral \
                 cannot run backwards (reset the controller to start over)"
            ),
            ControlError::NotFinite(what) => write!(f, "{what} is not finite"),
            ControlError::Walk(e) => write!(f, "computation failed: {e}"),
        }
    }
}

impl std::error::Error for ControlError {}

/// The phase of an instant (right-continuous at a switch, see the module's doc).
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseAt<S: Real> {
    /// Index of the phase in the timeline (0 = SS0).
    pub index: usize,
    /// `SS<k>` or `DS<k>`.
    pub name: String,
    /// Single or double support.
    pub kind: PhaseKind,
    /// The standing leg (constraints (c)).
    pub standing: Leg,
    /// Time into the phase t* = t − start, s.
    pub t_local: S,
    /// The phase's start and end, s.
    pub start: f64,
    /// The phase's end, s.
    pub end: f64,
}

impl<S: Real> PhaseAt<S> {
    /// The managed leg (b2) in double support, the swing leg (b1) in single support.
    pub fn other_leg(&self) -> Leg {
        self.standing.other()
    }
}

/// What one call returns (Eq. 11 and its parts).
#[derive(Clone, Debug)]
pub struct Command<S: Real> {
    /// τ = τ_n + Δτ, N·m, the hinges R_hip … L_ankle.
    pub tau: Torques<S>,
    /// Δτ of Eq. (11), N·m (zero without feedback).
    pub delta_tau: Torques<S>,
    /// τ_n(t) of Eq. (9), N·m.
    pub tau_n: Torques<S>,
    /// φ* of the measured state (spec/06 §6.3), in the rows of φ (Eqs. 14, 15): m or rad,
    /// the rows that are not motion program constraints zero.
    pub phi_star: Coords<S>,
    /// φ̇*, m/s or rad/s.
    pub dphi_star: Coords<S>,
    /// max |φ*_i|.
    pub phi_star_max: S,
    /// Δλ_b = λ_b,measured − λ_bn [N, N, N·m] in DS with a measured reaction, else zero.
    pub delta_lambda: Reaction<S>,
    /// λ_bn(t) of the managed leg [N, N, N·m] (zero in SS).
    pub lambda_bn: Reaction<S>,
    /// The force integral z = ∫Δλ_b dt used, [N·s, N·s, N·m·s].
    pub integral: Reaction<S>,
    /// The phase of t.
    pub phase: PhaseAt<S>,
}

/// The controller of Eqs. (10)–(13) for step-by-step use: it owns the controller's nominal
/// walk (its model and gait), the gains, and the force integral.
#[derive(Clone, Debug)]
pub struct StepController<S: Real> {
    plan: WalkPlan<S>,
    inv_dbt: [SMatrix<S, K, K>; 2],
    gains: Gains<S>,
    feedback: bool,
    coordinates: Coordinates,
    starts: Vec<S>,
    end: S,
    /// The previous call: its phase, time and Δλ_b (for the integral).
    last: Option<(usize, S, Reaction<S>)>,
    integral: Reaction<S>,
}

impl<S: Real> StepController<S> {
    /// The controller of the nominal walk of `model` and `gait` with `gains` (`feedback`
    /// false: τ = τ_n only), reading and answering in `coordinates`. The inputs must be
    /// valid (as the command line validates them); the nominal walk's failure is an error.
    pub fn new(
        model: &ModelSpec,
        gait: &GaitSpec,
        gains: &GainSpec,
        feedback: bool,
        coordinates: Coordinates,
    ) -> Result<Self, WalkError> {
        let plan = WalkPlan::<S>::new(model, gait)?;
        let inv_dbt = dbt_inverses(&plan);
        let starts = plan
            .timeline
            .phases
            .iter()
            .map(|p| S::from_rational(&p.start))
            .collect();
        let end = S::from_rational(&plan.timeline.end());
        Ok(StepController {
            plan,
            inv_dbt,
            gains: gains.to_gains::<S>(),
            feedback,
            coordinates,
            starts,
            end,
            last: None,
            integral: Reaction::<S>::zeros(),
        })
    }

    /// The controller's nominal walk.
    pub fn plan(&self) -> &WalkPlan<S> {
        &self.plan
    }

    /// The end of the walk, s.
    pub fn end(&self) -> &S {
        &self.end
    }

    /// Whether Δτ is applied.
    pub fn feedback(&self) -> bool {
        self.feedback
    }

    /// The coordinates of the inputs.
    pub fn coordinates(&self) -> Coordinates {
        self.coordinates
    }

    /// Forgets the previous call and the force integral.
    pub fn reset(&mut self) {
        self.last = None;
        self.integral = Reaction::<S>::zeros();
    }

    /// The phase of `t` (right-continuous at a switch; the end of the walk is in the last
    /// phase).
    pub fn phase(&self, t: &S) -> Result<PhaseAt<S>, ControlError> {
        let tf = t.to_f64();
        if !(tf.is_finite() && *t >= S::zero() && *t <= self.end) {
            return Err(ControlError::OutsideWalk {
                t: tf,
                end: self.end.to_f64(),
            });
        }
        // The last phase whose start is ≤ t.
        let index = self.starts.partition_point(|s| s <= t).max(1) - 1;
        let p = &self.plan.timeline.phases[index];
        Ok(PhaseAt {
            index,
            name: p.name(),
            kind: p.kind,
            standing: p.standing,
            t_local: t.clone() - self.starts[index].clone(),
            start: f64::from_rational(&p.start),
            end: f64::from_rational(&p.end()),
        })
    }

    /// The nominal walk at `t` (Eqs. 8, 9, 6, 19): y_n, ẏ_n, ÿ_n, τ_n and both feet's
    /// reactions, in the paper's coordinates, with its phase.
    pub fn nominal(&self, t: &S) -> Result<(InverseDynamics<S>, PhaseAt<S>), ControlError> {
        let phase = self.phase(t)?;
        let st = (self.plan)
            .state(phase.index, &phase.t_local)
            .map_err(ControlError::Walk)?;
        Ok((st, phase))
    }

    /// The tables of Eqs. (9), (12), (13), (19) at a phase's local time.
    fn tables(&self, phase: &PhaseAt<S>) -> Result<Tables<S>, ControlError> {
        Controller::with_inverses(&self.plan, &self.inv_dbt)
            .tables(phase.index, &phase.t_local)
            .map_err(|cause| {
                ControlError::Walk(WalkError {
                    phase: phase.name.clone(),
                    t: phase.start + phase.t_local.to_f64(),
                    cause,
                })
            })
    }

    /// One control step: τ = τ_n + Δτ (Eq. 11) at `t` from the measured state `x`, `xd`
    /// (y, ẏ or q, v, as [`StepController::coordinates`]) and the managed leg's measured
    /// reaction `reaction` ([F_x, F_y, M], or the ankle wrench [f_x, f_z, m_y] in joint
    /// coordinates; read in DS only, `None`: no force feedback). Advances the force integral.
    pub fn command(
        &mut self,
        t: &S,
        x: &Coords<S>,
        xd: &Coords<S>,
        reaction: Option<&Reaction<S>>,
    ) -> Result<Command<S>, ControlError> {
        let finite = |v: &[S]| v.iter().all(|s| s.to_f64().is_finite());
        if !finite(x.as_slice()) || !finite(xd.as_slice()) {
            return Err(ControlError::NotFinite("the measured state"));
        }
        if reaction.is_some_and(|r| !finite(r.as_slice())) {
            return Err(ControlError::NotFinite("the measured reaction"));
        }
        let phase = self.phase(t)?;
        if let Some((_, prev, _)) = &self.last {
            if t < prev {
                return Err(ControlError::BackInTime {
                    t: t.to_f64(),
                    previous: prev.to_f64(),
                });
            }
        }
        let (y, yd) = match self.coordinates {
            Coordinates::Absolute => (x.clone(), xd.clone()),
            Coordinates::Joint => (from_joint(x), from_joint(xd)),
        };
        let lambda = reaction.map(|r| match self.coordinates {
            Coordinates::Absolute => r.clone(),
            // [f_x, f_z, m_y] = [F_x, F_y, −M] (spec/07 §7.5).
            Coordinates::Joint => {
                Reaction::<S>::new(r[0].clone(), r[1].clone(), S::zero() - r[2].clone())
            }
        });
        let tab = self.tables(&phase)?;
        let (phi, dphi) = program_errors(&self.plan, &tab, &y, &yd);
        let ds = tab.kind == PhaseKind::Double;
        // The integral: restarted in a new DS phase, else the previous sample held.
        match &self.last {
            Some((p, prev, dl)) if *p == phase.index => {
                self.integral += dl.clone() * (t.clone() - prev.clone());
            }
            _ => self.integral = Reaction::<S>::zeros(),
        }
        let delta_lambda = match (&lambda, ds) {
            (Some(l), true) => l.clone() - tab.lambda_bn.clone(),
            _ => Reaction::<S>::zeros(),
        };
        let force = ds && self.feedback && lambda.is_some();
        let delta_tau = if !self.feedback {
            Torques::<S>::zeros()
        } else if force {
            correction(
                &tab,
                &self.gains,
                &phi,
                &dphi,
                &delta_lambda,
                &self.integral,
            )
        } else {
            crate::feedback::motion_correction(&tab, &self.gains, &phi, &dphi)
        };
        self.last = Some((phase.index, t.clone(), delta_lambda.clone()));
        let phi_star_max = phi
            .iter()
            .fold(S::zero(), |m, v| if v.abs() > m { v.abs() } else { m });
        Ok(Command {
            tau: tab.tau_n.clone() + delta_tau.clone(),
            delta_tau,
            tau_n: tab.tau_n,
            phi_star: phi,
            dphi_star: dphi,
            phi_star_max,
            delta_lambda,
            lambda_bn: tab.lambda_bn,
            integral: self.integral.clone(),
            phase,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::to_joint;
    use crate::feedback::motion_correction;

    fn controller(coordinates: Coordinates) -> StepController<f64> {
        StepController::new(
            &ModelSpec::default(),
            &GaitSpec::default(),
            &GainSpec::default(),
            true,
            coordinates,
        )
        .unwrap()
    }

    /// A switch is right-continuous: its start is in the new phase at t* = 0; the end of the
    /// walk is the last phase's end; outside [0, t_end] is refused (both sides).
    #[test]
    fn phases_are_right_continuous_and_bounded() {
        let c = controller(Coordinates::Absolute);
        let p1 = &c.plan().timeline.phases[1];
        let s1 = f64::from_rational(&p1.start);
        let at = c.phase(&s1).unwrap();
        assert_eq!((at.index, at.t_local), (1, 0.0));
        let before = c.phase(&(s1 - 1e-9)).unwrap();
        assert_eq!(before.index, 0);
        let end = *c.end();
        let last = c.phase(&end).unwrap();
        assert_eq!(last.index, c.plan().timeline.phases.len() - 1);
        assert!(c.phase(&(end + 1e-9)).is_err() && c.phase(&-1e-12).is_err());
        assert!(c.phase(&0.0).is_ok() && c.phase(&f64::NAN).is_err());
    }

    /// On the nominal state the correction is exactly zero (φ* = 0 there up to rounding,
    /// and Δλ_b = 0 with the nominal reaction); joint and absolute inputs give the same τ.
    #[test]
    fn on_the_nominal_walk_tau_is_tau_n_in_both_coordinates() {
        let mut a = controller(Coordinates::Absolute);
        let mut j = controller(Coordinates::Joint);
        for t in [0.0, 0.3, 0.65, 0.7, 1.0, 3.3] {
            let (st, phase) = a.nominal(&t).unwrap();
            let managed = phase.other_leg().index();
            let lam = st.reactions[managed];
            let ca = a
                .command(&t, &st.motion.y, &st.motion.yd, Some(&lam))
                .unwrap();
            let w = crate::export::ankle_wrench(&lam);
            let wj = Reaction::<f64>::new(w[0], w[1], w[2]);
            let cj = (j.command(
                &t,
                &to_joint(&st.motion.y),
                &to_joint(&st.motion.yd),
                Some(&wj),
            ))
            .unwrap();
            let peak = st.tau.amax();
            // φ* of the nominal state is the residual of the nominal kinematics (≈ 1e-16 m);
            // times G_p K_p (≈ 400 · 30 kg m) it is ≈ 1e-12 N·m: 1e-9 of the peak is ample
            // and a real error (1 mm, 0.1 N) is ≥ 1e-3 of it.
            assert!((ca.tau - st.tau).amax() <= 1e-9 * peak, "t = {t}");
            assert!((ca.tau - cj.tau).amax() <= 1e-12 * peak, "t = {t}");
        }
    }

    /// The motion term is the crate's Eq. (11) (the same functions as the closed loop) and
    /// the integral is forward Euler of the previous sample, restarted in each DS phase.
    #[test]
    fn integral_holds_the_previous_sample_and_restarts_each_double_support() {
        let mut c = controller(Coordinates::Absolute);
        let ds = &c.plan().timeline.phases[1];
        let s = f64::from_rational(&ds.start);
        let (st, _) = c.nominal(&s).unwrap();
        let off = Reaction::<f64>::new(1.0, 2.0, 0.5);
        let (y, yd) = (st.motion.y, st.motion.yd);
        let lam = |t: f64, c: &StepController<f64>| {
            let (st, p) = c.nominal(&t).unwrap();
            st.reactions[p.other_leg().index()] + off
        };
        let first = c.command(&s, &y, &yd, Some(&lam(s, &c))).unwrap();
        assert_eq!(first.integral, Reaction::<f64>::zeros());
        let l2 = lam(s + 0.01, &c);
        let second = c.command(&(s + 0.01), &y, &yd, Some(&l2)).unwrap();
        // z = 0.01 s · Δλ_b of the first sample (= off, up to the rounding of λ − λ_bn).
        assert!((second.integral - off * 0.01).amax() < 1e-12);
        let back = c.command(&s, &y, &yd, None);
        assert!(matches!(back, Err(ControlError::BackInTime { .. })));
        // Without a measured reaction: motion term only, integral not advanced.
        let mut d = controller(Coordinates::Absolute);
        let cmd = d.command(&(s + 0.01), &y, &yd, None).unwrap();
        let tab = Controller::new(d.plan())
            .tables(1, &cmd.phase.t_local)
            .unwrap();
        let (phi, dphi) = program_errors(d.plan(), &tab, &y, &yd);
        let motion = motion_correction(&tab, &d.gains, &phi, &dphi);
        assert_eq!(cmd.delta_tau, motion);
        assert_eq!(cmd.tau, tab.tau_n + motion);
    }

    /// The same object in MPFR (256 bits): the f64 answer off a perturbed nominal state agrees
    /// to rounding (f64's τ carries ≈ 1e-14 relative from the tables' solves; 1e-10 of the peak
    /// is ample, while the 1 mm offset of the state moves τ by ~10 % of it).
    #[test]
    fn the_generic_object_runs_in_mpfr_and_agrees_with_f64() {
        use crate::reference::{with_precision, Mp};
        let mut f = controller(Coordinates::Absolute);
        let t = 0.7; // DS1: the force term and the integral too
        let (st, p) = f.nominal(&t).unwrap();
        let mut y = st.motion.y;
        y[1] += 1e-3;
        let lam = st.reactions[p.other_leg().index()] + Reaction::<f64>::new(1.0, -2.0, 0.3);
        let cf = f.command(&t, &y, &st.motion.yd, Some(&lam)).unwrap();
        let peak = cf.tau.amax();
        with_precision(256, || {
            let mut m = StepController::<Mp>::new(
                &ModelSpec::default(),
                &GaitSpec::default(),
                &GainSpec::default(),
                true,
                Coordinates::Absolute,
            )
            .unwrap();
            let lift = |v: f64| Mp::from_rational(&rug::Rational::from_f64(v).unwrap());
            let ym = y.map(lift);
            let ydm = st.motion.yd.map(lift);
            let lm = lam.map(lift);
            let cm = m.command(&lift(t), &ym, &ydm, Some(&lm)).unwrap();
            let diff = (0..6)
                .map(|i| (cm.tau[i].to_f64() - cf.tau[i]).abs())
                .fold(0.0, f64::max);
            assert!(diff <= 1e-10 * peak, "{diff}");
            assert_eq!(cm.phase.index, 1);
        });
    }
}
