//! The closed loop at one instant (spec/06-feedback-and-simulation.md §6.5, §6.7): the
//! controller's step τ_a = τ_n + Δτ from the measured state (Eq. 11, all but the exact force
//! loop's K_f λ_b(τ) term), the plant's response to it, and the force loop closed exactly
//! when λ_b is measured at the same instant. The parts that do not change during a run are a
//! [`ClosedLoop`]; what one integrator step holds fixed is its [`StepInputs`]; what comes out
//! is a [`LoopInstant`].

use super::contact::{respond_contact, Sole};
use super::integrator::OdeState;
use super::plant::{respond, trunk_force, Response, Support};
use crate::feedback::{
    force_correction, force_target, motion_correction, program_errors, Gains, Measurement, Tables,
};
use crate::linalg::Lu;
use crate::model::{Coords, Leg, Model, Reaction, Torques};
use crate::program::PhaseKind;
use crate::scalar::Real;
use crate::walk::WalkPlan;
use nalgebra::Matrix3;

/// Plant state of the integrator: y, ẏ and the integral ∫Δλ_b dt of Eq. (11).
#[derive(Clone, Debug)]
pub(crate) struct PlantState<S: Real> {
    pub(crate) y: Coords<S>,
    pub(crate) yd: Coords<S>,
    pub(crate) z: Reaction<S>,
}

impl<S: Real> OdeState<S> for PlantState<S> {
    fn add_scaled(&self, k: &S, d: &Self) -> Self {
        PlantState {
            y: self.y.clone() + d.y.clone() * k.clone(),
            yd: self.yd.clone() + d.yd.clone() * k.clone(),
            z: self.z.clone() + d.z.clone() * k.clone(),
        }
    }
}

/// What the sensors and the surroundings deliver during one integrator step (held over the
/// step's stages): the measurement noise, the reactions measured at the previous sample (the
/// delayed measurement) and whether the push acts.
#[derive(Clone, Debug)]
pub(crate) struct StepInputs<S: Real> {
    pub(crate) noise_y: Coords<S>,
    pub(crate) noise_yd: Coords<S>,
    pub(crate) noise_lambda: Reaction<S>,
    /// The measured reactions of the previous sample (delayed measurement).
    pub(crate) held: [Reaction<S>; 2],
    pub(crate) push_on: bool,
    /// The sampled controller's torque τ of Eq. (11), held over the step (spec/06 §6.14: the
    /// unilateral plant); `None`: τ is the law's at every evaluation (the bilateral plant).
    pub(crate) tau: Option<Torques<S>>,
}

impl<S: Real> StepInputs<S> {
    /// No noise, `held` as the previous measurement, the push `push_on`.
    pub(crate) fn quiet(held: [Reaction<S>; 2], push_on: bool) -> Self {
        StepInputs {
            noise_y: Coords::<S>::zeros(),
            noise_yd: Coords::<S>::zeros(),
            noise_lambda: Reaction::<S>::zeros(),
            held,
            push_on,
            tau: None,
        }
    }
}

/// The closed loop evaluated at one instant: the state's derivative for the integrator and
/// what a row and the summary show.
#[derive(Clone, Debug)]
pub(crate) struct LoopInstant<S: Real> {
    pub(crate) deriv: PlantState<S>,
    pub(crate) ydd: Coords<S>,
    pub(crate) reactions: [Reaction<S>; 2],
    pub(crate) tau: Torques<S>,
    pub(crate) delta_tau: Torques<S>,
    pub(crate) phi_star: S,
    pub(crate) delta_lambda: Reaction<S>,
    /// The reactions as measured (with their noise), held for the next step's delayed loop.
    pub(crate) measured: [Reaction<S>; 2],
    /// max |φ_i| and max |C_i ẏ| of the material constraints.
    pub(crate) drift: (S, S),
}

/// The parts of the closed loop fixed for a run: the controller's nominal walk and gains,
/// the plant, the Baumgarte rate, the push's force and whether the sensors are noisy.
pub(crate) struct ClosedLoop<'a, S: Real> {
    pub(crate) plan: &'a WalkPlan<S>,
    pub(crate) plant: Model<S>,
    pub(crate) gains: Gains<S>,
    pub(crate) feedback: bool,
    pub(crate) alpha: S,
    pub(crate) push: S,
    pub(crate) noisy: bool,
    /// The unilateral plant's sole (`None`: the bilateral plant of §6.7).
    pub(crate) sole: Option<Sole<S>>,
}

/// What [`ClosedLoop::evaluate`] answers for a state or result outside the floating-point
/// range: a numerical blow-up, which ends the run as a computation failure, never as a fall.
pub(crate) const BLOW_UP: &str = "the closed loop's state";

pub(crate) fn amax<S: Real, const R: usize>(v: &nalgebra::SVector<S, R>) -> S {
    v.iter()
        .fold(S::zero(), |m, x| if x.abs() > m { x.abs() } else { m })
}

fn all_finite<'v, S: Real + 'v>(mut v: impl Iterator<Item = &'v S>) -> bool {
    v.all(|x| x.to_f64().is_finite())
}

fn larger<S: Real>(a: S, b: S) -> S {
    if b > a {
        b
    } else {
        a
    }
}

/// Whether the force loop is closed exactly in this phase: feedback on, double support and
/// λ_b measured at the same instant.
fn exact_loop<S: Real>(lp: &ClosedLoop<'_, S>, tab: &Tables<S>) -> bool {
    lp.feedback && tab.kind == PhaseKind::Double && lp.gains.measurement == Measurement::Exact
}

impl<S: Real> ClosedLoop<'_, S> {
    /// The controller's step (spec/06 §6.5): τ_a = τ_n + Δτ from the measured state (the
    /// true one plus the noise), everything but the exact force loop's K_f λ_b(τ) term.
    /// `errors` are φ*, φ̇* of the true state (the measured ones without noise).
    fn command(
        &self,
        tab: &Tables<S>,
        x: &PlantState<S>,
        inputs: &StepInputs<S>,
        errors: &(Coords<S>, Coords<S>),
        target: &Reaction<S>,
    ) -> Torques<S> {
        let mut tau = tab.tau_n.clone();
        if !self.feedback {
            return tau;
        }
        let g = &self.gains;
        tau += if self.noisy {
            let ym = x.y.clone() + inputs.noise_y.clone();
            let ydm = x.yd.clone() + inputs.noise_yd.clone();
            let (pm, dpm) = program_errors(self.plan, tab, &ym, &ydm);
            motion_correction(tab, g, &pm, &dpm)
        } else {
            motion_correction(tab, g, &errors.0, &errors.1)
        };
        if tab.kind == PhaseKind::Double {
            let managed = tab.standing.other().index();
            let measured_part = match g.measurement {
                // λ_meas = λ_b(τ) + n: here the n − λ_bn part, λ_b(τ) in the force loop.
                Measurement::Exact => inputs.noise_lambda.clone() - target.clone(),
                Measurement::Delayed => inputs.held[managed].clone() - target.clone(),
            };
            tau += force_correction(tab, g, &measured_part, &x.z);
        }
        tau
    }

    /// The exact force loop (spec/06 §6.5): τ = τ_a + G_f K_f λ_b and
    /// λ_b = λ_b(τ_a) + (S_b G_f) K_f λ_b, so (I − K_f S_b G_f) λ_b = λ_b(τ_a); moves τ, ÿ and
    /// both reactions of `rep` to the loop's solution.
    fn close_force_loop(
        &self,
        tab: &Tables<S>,
        rep: &mut Response<S, 3>,
        tau: &mut Torques<S>,
    ) -> Result<(), &'static str> {
        let managed = tab.standing.other().index();
        let s_g = &rep.lambda_dirs[managed];
        let lam = Lu::new(Matrix3::<S>::identity() - s_g.clone() * self.gains.k_f.clone())
            .map_err(|_| "the force loop I − K_f S_b G_f is singular")?
            .solve(&rep.lambda[managed]);
        let v = lam * self.gains.k_f.clone();
        *tau += tab.g_f.clone() * v.clone();
        rep.ydd += rep.ydd_dirs.clone() * v.clone();
        for leg in Leg::BOTH {
            rep.lambda[leg.index()] += rep.lambda_dirs[leg.index()].clone() * v.clone();
        }
        Ok(())
    }

    /// The closed loop at one instant: the controller's step, the plant's response (affine in
    /// τ) and the force loop (spec/06 §6.5), then the signals a row shows.
    pub(crate) fn evaluate(
        &self,
        tab: &Tables<S>,
        support: &Support<S>,
        x: &PlantState<S>,
        inputs: &StepInputs<S>,
    ) -> Result<LoopInstant<S>, &'static str> {
        if !all_finite(x.y.iter().chain(x.yd.iter()).chain(x.z.iter())) {
            return Err(BLOW_UP);
        }
        let zero = S::zero();
        let f_ext = if inputs.push_on {
            trunk_force(&self.plant, &x.y, &self.push, &zero)
        } else {
            Coords::<S>::zeros()
        };
        let errors = program_errors(self.plan, tab, &x.y, &x.yd);
        let target = self.target(tab, x, inputs)?;
        // A held torque (the sampled controller, §6.14) is applied as it is: the plant alone.
        let exact = exact_loop(self, tab) && inputs.tau.is_none();
        let mut tau = match &inputs.tau {
            Some(t) => t.clone(),
            None => self.command(tab, x, inputs, &errors, &target),
        };
        let dirs = exact.then_some(&tab.g_f);
        let (plant, alpha) = (&self.plant, &self.alpha);
        let rep = match &self.sole {
            None => respond(plant, support, &x.y, &x.yd, &f_ext, alpha, &tau, dirs),
            Some(sole) => {
                respond_contact(plant, sole, support, &x.y, &x.yd, &f_ext, alpha, &tau, dirs)
            }
        };
        let mut rep = rep.map_err(|_| "the plant's saddle-point matrix is singular")?;
        if exact {
            self.close_force_loop(tab, &mut rep, &mut tau)?;
        }
        self.signals(tab, x, inputs, (rep, tau), &errors.0, &target)
    }

    /// The force loop's target for λ_b (spec/06 §6.16, `feedback::force_target`), from the
    /// measured state (the true one plus the noise).
    fn target(
        &self,
        tab: &Tables<S>,
        x: &PlantState<S>,
        inputs: &StepInputs<S>,
    ) -> Result<Reaction<S>, &'static str> {
        let singular = |_| "C is singular at the measured state (the force target's ÿ*)";
        if self.noisy {
            let ym = x.y.clone() + inputs.noise_y.clone();
            let ydm = x.yd.clone() + inputs.noise_yd.clone();
            force_target(self.plan, tab, &self.gains, &ym, &ydm).map_err(singular)
        } else {
            force_target(self.plan, tab, &self.gains, &x.y, &x.yd).map_err(singular)
        }
    }

    /// What the instant shows, from the plant's response `rep` to the torques `tau` applied:
    /// the measured reactions, the force integral's rate, φ* (of the true state, `phi`), Δλ_b,
    /// Δτ and the drift.
    fn signals(
        &self,
        tab: &Tables<S>,
        x: &PlantState<S>,
        inputs: &StepInputs<S>,
        (rep, tau): (Response<S, 3>, Torques<S>),
        phi: &Coords<S>,
        target: &Reaction<S>,
    ) -> Result<LoopInstant<S>, &'static str> {
        let managed = tab.standing.other().index();
        let ds = tab.kind == PhaseKind::Double;
        let mut measured = rep.lambda.clone();
        measured[managed] += inputs.noise_lambda.clone();
        let dz = if ds && self.feedback {
            match self.gains.measurement {
                Measurement::Exact => measured[managed].clone() - target.clone(),
                Measurement::Delayed => inputs.held[managed].clone() - target.clone(),
            }
        } else {
            Reaction::<S>::zeros()
        };
        let delta_lambda = if ds {
            rep.lambda[managed].clone() - target.clone()
        } else {
            Reaction::<S>::zeros()
        };
        if !all_finite(rep.ydd.iter().chain(tau.iter()).chain(dz.iter())) {
            return Err(BLOW_UP);
        }
        let mut drift = (S::zero(), S::zero());
        for (p, v) in &rep.drift {
            drift.0 = larger(drift.0, amax(p));
            drift.1 = larger(drift.1, amax(v));
        }
        Ok(LoopInstant {
            deriv: PlantState {
                y: x.yd.clone(),
                yd: rep.ydd.clone(),
                z: dz,
            },
            ydd: rep.ydd,
            reactions: rep.lambda,
            delta_tau: tau.clone() - tab.tau_n.clone(),
            tau,
            phi_star: amax(phi),
            delta_lambda,
            measured,
            drift,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feedback::Controller;
    use crate::model::TH_T;
    use crate::simulation::setup::{plant_model, Setup};

    /// A state out of the floating-point range is a blow-up ([`BLOW_UP`]: exit 3, no row),
    /// never a fall or a singular solve; a finite state evaluates (issue 25 item 4).
    #[test]
    fn a_non_finite_state_is_a_blow_up_not_a_fall() {
        let setup = Setup::default();
        let plan = WalkPlan::<f64>::new(&setup.model, &setup.gait).unwrap();
        let lp = ClosedLoop {
            plan: &plan,
            plant: plant_model(&setup).to_model::<f64>(),
            gains: setup.gains.to_gains::<f64>(),
            feedback: true,
            alpha: 20.0,
            push: 0.0,
            noisy: false,
            sole: None,
        };
        let tab = Controller::new(&plan).tables(0, &0.0).unwrap();
        let standing = plan.programs[0].standing;
        let support = Support::single(standing, plan.programs[0].ankles[standing.index()]);
        let inputs = StepInputs::quiet([Reaction::<f64>::zeros(), Reaction::<f64>::zeros()], false);
        let mut x = PlantState {
            y: tab.motion.y,
            yd: Coords::<f64>::zeros(),
            z: Reaction::<f64>::zeros(),
        };
        assert!(lp.evaluate(&tab, &support, &x, &inputs).is_ok());
        for bad in [f64::NAN, f64::INFINITY] {
            x.yd[TH_T] = bad;
            assert_eq!(
                lp.evaluate(&tab, &support, &x, &inputs).unwrap_err(),
                BLOW_UP
            );
        }
        // A finite but huge rate overflows ÿ: also a blow-up.
        x.yd[TH_T] = 1e200;
        assert_eq!(
            lp.evaluate(&tab, &support, &x, &inputs).unwrap_err(),
            BLOW_UP
        );
    }
}
