//! The closed loop (spec/06-feedback-and-simulation.md §6.8–§6.10): the plant integrated by
//! RK4 with steps that land exactly on every phase switch, output instant and push edge; the
//! controller τ = τ_n + Δτ (Eq. 11) from the measured state, with the force loop solved
//! exactly or one sample delayed; touchdown (placement + plastic impact) and lift-off at the
//! nominal times.

use super::integrator::{rk4_step, OdeState};
use super::plant::{plastic_impact, respond, trunk_force, Support};
use super::scenario::{NoiseSource, Perturbation, ScenarioError};
use super::summary::{Event, Liftoff, Outcome, Recorder, Touchdown};
use crate::failure::{BadInput, Failure};
use crate::feedback::{
    force_correction, motion_correction, program_errors, Controller, GainSpec, Gains, Measurement,
    Tables, TablesError,
};
use crate::linalg::Lu;
use crate::model::{ankle, Coords, Leg, Model, ModelSpec, Reaction, Torques, N, TH_T, X_H, Y_H};
use crate::program::{inverse_kinematics, GaitSpec, PhaseKind};
use crate::scalar::{dec, Decimal, Real};
use crate::walk::{WalkError, WalkErrorCause, WalkPlan};
use nalgebra::{Matrix3, Vector2};
use rug::{Integer, Rational};
use std::fmt;

/// Everything a closed-loop run needs (spec/06 §6.8).
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// The controller's model (its nominal walk and tables); the plant starts from it and
    /// applies `perturbation`.
    pub model: ModelSpec,
    /// The gait.
    pub gait: GaitSpec,
    /// The feedback gains.
    pub gains: GainSpec,
    /// `false`: feedforward τ_n only.
    pub feedback: bool,
    /// The perturbation of the scenario.
    pub perturbation: Perturbation,
    /// Output interval (rows at t = i·dt), s.
    pub dt: Decimal,
    /// Largest integrator step h, s (each interval between breakpoints is split into equal steps ≤ h).
    pub step: Decimal,
    /// Seed of the measurement noise.
    pub seed: u64,
    /// Baumgarte rate α of the material constraints, 1/s.
    pub baumgarte: Decimal,
}

impl Default for Setup {
    /// The default walk, default gains, feedback on, no perturbation, dt = 0.01 s,
    /// step bound h ≤ 0.004 s (three steps of 1/300 s per output interval), α = 20 /s, seed 1
    /// (spec/06 §6.6, §6.8).
    fn default() -> Self {
        Setup {
            model: ModelSpec::default(),
            gait: GaitSpec::default(),
            gains: GainSpec::default(),
            feedback: true,
            perturbation: Perturbation::default(),
            dt: dec("0.01"),
            step: dec("0.004"),
            seed: 1,
            baumgarte: dec("20"),
        }
    }
}

/// Why a run could not start (falls are not errors: they are in the [`Outcome`]).
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// The setup is wrong (one line per problem): the user's to fix.
    Invalid(String),
    /// The controller's nominal walk or tables, or the first evaluation, failed on a setup
    /// that passed validation.
    Computation(WalkError),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Invalid(why) => f.write_str(why),
            SimError::Computation(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ScenarioError> for SimError {
    fn from(e: ScenarioError) -> Self {
        SimError::Invalid(e.0)
    }
}

impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Invalid(why) => Failure::BadInput(BadInput(why)),
            SimError::Computation(e) => Failure::Computation(e),
        }
    }
}

/// One output row: the plant's state, the torques applied and the feedback signals.
#[derive(Clone, Debug)]
pub struct Row<S: Real> {
    /// Walk time, s.
    pub t: S,
    /// Index of the phase in the timeline.
    pub phase: usize,
    /// The standing leg.
    pub standing: Leg,
    /// y.
    pub y: Coords<S>,
    /// ẏ.
    pub yd: Coords<S>,
    /// ÿ.
    pub ydd: Coords<S>,
    /// τ applied = τ_n + Δτ.
    pub tau: Torques<S>,
    /// Plant reactions λ_R, λ_L (zero on a free foot).
    pub reactions: [Reaction<S>; 2],
    /// max_i |φ*_i| of the true state, m or rad.
    pub phi_star: S,
    /// λ_b − λ_bn of the true plant reaction (zero in SS).
    pub delta_lambda: Reaction<S>,
    /// Δτ of the feedback law, N·m.
    pub delta_tau: Torques<S>,
    /// The nominal y_n at t (for the tracking error).
    pub y_nominal: Coords<S>,
}

/// Plant state of the integrator: y, ẏ and the integral ∫Δλ_b dt of Eq. (11).
#[derive(Clone, Debug)]
struct PlantState<S: Real> {
    y: Coords<S>,
    yd: Coords<S>,
    z: Reaction<S>,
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

/// What the sensors deliver during one step (held over the step's stages).
#[derive(Clone, Debug)]
struct Sense<S: Real> {
    noise_y: Coords<S>,
    noise_yd: Coords<S>,
    noise_lambda: Reaction<S>,
    /// The measured reactions of the previous sample (delayed measurement).
    held: [Reaction<S>; 2],
    push_on: bool,
}

/// One closed-loop evaluation.
#[derive(Clone, Debug)]
pub(crate) struct Eval<S: Real> {
    deriv: PlantState<S>,
    pub(crate) ydd: Coords<S>,
    pub(crate) reactions: [Reaction<S>; 2],
    pub(crate) tau: Torques<S>,
    pub(crate) delta_tau: Torques<S>,
    pub(crate) phi_star: S,
    pub(crate) delta_lambda: Reaction<S>,
    measured: [Reaction<S>; 2],
    /// max |φ_i| and max |C_i ẏ| of the material constraints.
    pub(crate) drift: (S, S),
}

struct Loop<'a, S: Real> {
    plan: &'a WalkPlan<S>,
    plant: Model<S>,
    gains: Gains<S>,
    feedback: bool,
    alpha: S,
    push: S,
    noisy: bool,
}

fn amax<S: Real, const R: usize>(v: &nalgebra::SVector<S, R>) -> S {
    v.iter()
        .fold(S::zero(), |m, x| if x.abs() > m { x.abs() } else { m })
}

impl<S: Real> Loop<'_, S> {
    /// The closed loop at one instant: plant response (affine in τ), controller, and the
    /// fixed point of the force loop (spec/06 §6.5).
    fn eval(
        &self,
        tab: &Tables<S>,
        support: &Support<S>,
        x: &PlantState<S>,
        sense: &Sense<S>,
    ) -> Result<Eval<S>, &'static str> {
        let zero = S::zero();
        let f_ext = if sense.push_on {
            trunk_force(&self.plant, &x.y, &self.push, &zero)
        } else {
            Coords::<S>::zeros()
        };
        let (phi, dphi) = program_errors(self.plan, tab, &x.y, &x.yd);
        let managed = tab.standing.other();
        let ds = tab.kind == PhaseKind::Double;
        let tau_n = &tab.tau_n;
        let g = &self.gains;
        // τ_a: everything but the exact loop's K_f λ_b(τ) term (spec/06 §6.5).
        let mut tau = tau_n.clone();
        let exact_loop = self.feedback && ds && g.measurement == Measurement::Exact;
        if self.feedback {
            tau += if self.noisy {
                let ym = x.y.clone() + sense.noise_y.clone();
                let ydm = x.yd.clone() + sense.noise_yd.clone();
                let (pm, dpm) = program_errors(self.plan, tab, &ym, &ydm);
                motion_correction(tab, g, &pm, &dpm)
            } else {
                motion_correction(tab, g, &phi, &dphi)
            };
            if ds {
                let measured_part = match g.measurement {
                    // λ_meas = λ_b(τ) + n: here the n − λ_bn part, λ_b(τ) below.
                    Measurement::Exact => sense.noise_lambda.clone() - tab.lambda_bn.clone(),
                    Measurement::Delayed => {
                        sense.held[managed.index()].clone() - tab.lambda_bn.clone()
                    }
                };
                tau += force_correction(tab, g, &measured_part, &x.z);
            }
        }
        let rep = respond(
            &self.plant,
            support,
            &x.y,
            &x.yd,
            &f_ext,
            &self.alpha,
            &tau,
            exact_loop.then_some(&tab.g_f),
        )
        .map_err(|_| "the plant's saddle-point matrix is singular")?;
        let (mut ydd, mut reactions) = (rep.ydd.clone(), rep.lambda.clone());
        if exact_loop {
            // τ = τ_a + G_f K_f λ_b, λ_b = λ_b(τ_a) + (S_b G_f) K_f λ_b:
            // (I − K_f S_b G_f) λ_b = λ_b(τ_a).
            let s_g = &rep.lambda_dirs[managed.index()];
            let lam = Lu::new(Matrix3::<S>::identity() - s_g.clone() * g.k_f.clone())
                .map_err(|_| "the force loop I − K_f S_b G_f is singular")?
                .solve(&rep.lambda[managed.index()]);
            let v = lam * g.k_f.clone();
            tau += tab.g_f.clone() * v.clone();
            ydd += rep.ydd_dirs.clone() * v.clone();
            for leg in Leg::BOTH {
                reactions[leg.index()] += rep.lambda_dirs[leg.index()].clone() * v.clone();
            }
        }
        let mut measured = reactions.clone();
        measured[managed.index()] += sense.noise_lambda.clone();
        let dz = if ds && self.feedback {
            match g.measurement {
                Measurement::Exact => measured[managed.index()].clone() - tab.lambda_bn.clone(),
                Measurement::Delayed => sense.held[managed.index()].clone() - tab.lambda_bn.clone(),
            }
        } else {
            Reaction::<S>::zeros()
        };
        let delta_lambda = if ds {
            reactions[managed.index()].clone() - tab.lambda_bn.clone()
        } else {
            Reaction::<S>::zeros()
        };
        let mut drift = (S::zero(), S::zero());
        for (p, v) in &rep.drift {
            drift.0 = larger(drift.0, amax(p));
            drift.1 = larger(drift.1, amax(v));
        }
        Ok(Eval {
            deriv: PlantState {
                y: x.yd.clone(),
                yd: ydd.clone(),
                z: dz,
            },
            ydd,
            reactions,
            delta_tau: tau.clone() - tau_n.clone(),
            tau,
            phi_star: amax(&phi),
            delta_lambda,
            measured,
            drift,
        })
    }
}

fn larger<S: Real>(a: S, b: S) -> S {
    if b > a {
        b
    } else {
        a
    }
}

/// Lifts an f64 sample exactly into the scalar.
fn lift<S: Real>(x: f64) -> S {
    S::from_rational(&Rational::from_f64(x).unwrap_or_default())
}

/// The plant's parameters: the controller's with the perturbation's trunk mass.
pub fn plant_model(setup: &Setup) -> ModelSpec {
    let mut m = setup.model.clone();
    let scale = setup.perturbation.trunk_mass_scale.rational();
    m.m_t = Decimal::from_rational(Rational::from(m.m_t.rational() * scale));
    m
}

/// Largest number of integrator steps a run may take (a resource limit: ~1 minute in f64).
pub const MAX_STEPS: f64 = 1e7;

/// Checks a setup before any computation (one line per problem).
pub fn validate_setup(setup: &Setup) -> Result<(), SimError> {
    let mut problems = Vec::new();
    let mut step = setup.step.to_f64();
    if !(step > 0.0 && step <= 0.05) {
        problems.push(format!("--step {} s must be in (0, 0.05]", setup.step));
        // One message per cause: the checks of step-dependent bounds below would only repeat
        // this one, so they see no step at all.
        step = 0.0;
    }
    let dt = setup.dt.to_f64();
    if dt.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        problems.push(format!("--dt {} s must be > 0", setup.dt));
    }
    if !(setup.baumgarte.to_f64() >= 0.0 && setup.baumgarte.to_f64() * step <= 1.0) {
        problems.push(format!(
            "baumgarte = {} /s must be ≥ 0 with baumgarte·h ≤ 1",
            setup.baumgarte
        ));
    }
    if step > 0.0 && *setup.gait.v0.rational() > 0 && setup.gait.steps >= 2 {
        let steps = f64::from_rational(&crate::program::Timeline::new(&setup.gait).end()) / step;
        if steps > MAX_STEPS {
            problems.push(format!(
                "--step {} s would take about {steps:.0} integrator steps, over the limit of {MAX_STEPS:.0}",
                setup.step
            ));
        }
    }
    if let Err(e) = setup.gains.validate(step) {
        problems.push(e.0);
    }
    if let Err(e) = setup.perturbation.validate() {
        problems.push(e.0);
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(SimError::Invalid(problems.join("\n")))
    }
}

/// Runs the closed loop (or the feedforward-only loop) of `setup` in the scalar `S`, handing
/// every output row to `sink` as it is produced, and returns the per-step summary
/// (spec/06 §6.8–§6.12). A fall ends the run early and is reported in the outcome.
pub fn simulate<S: Real>(
    setup: &Setup,
    sink: &mut dyn FnMut(&Row<S>),
) -> Result<Outcome, SimError> {
    validate_setup(setup)?;
    let plan = WalkPlan::<S>::new(&setup.model, &setup.gait).map_err(SimError::Computation)?;
    let pert = &setup.perturbation;
    let lp = Loop {
        plan: &plan,
        plant: plant_model(setup).to_model::<S>(),
        gains: setup.gains.to_gains::<S>(),
        feedback: setup.feedback,
        alpha: S::from_decimal(&setup.baumgarte),
        push: S::from_decimal(&pert.push_force),
        noisy: pert.noisy(),
    };
    let timeline = &plan.timeline;
    let t_end = timeline.end();
    let push_on = pert
        .push_start
        .as_ref()
        .map(|d| d.rational().clone())
        .unwrap_or_else(|| Rational::from(&t_end / 2u32));
    let push_off = Rational::from(&push_on + pert.push_duration.rational());
    let pushing = pert.push_force.rational() != &0 && push_off > push_on;
    let dt = setup.dt.rational().clone();
    let h_max = setup.step.rational().clone();
    let mut rec = Recorder::new(setup, S::bits(), &plan.timeline);
    // A failure of the controller's tables at (phase, t): a computation failure.
    let ctl = |p: usize, t: &Rational, e: TablesError| {
        let cause = match e {
            TablesError::Kinematics(k) => WalkErrorCause::Kinematics(k),
            TablesError::Singular(what) => WalkErrorCause::Singular(what),
        };
        SimError::Computation(WalkError {
            phase: timeline.phases[p].name(),
            t: secs(t),
            cause,
        })
    };

    // Start pose: the nominal y_n(0) with the offsets, standing leg re-solved onto its
    // footprint with the plant's own kinematics, at rest (spec/06 §6.11).
    let controller = Controller::new(&plan);
    let tab0 = controller
        .tables(0, &S::zero())
        .map_err(|e| ctl(0, &Rational::new(), e))?;
    let standing0 = plan.programs[0].standing;
    let mut y = tab0.motion.y.clone();
    y[X_H] += S::from_decimal(&pert.hip_offset);
    y[TH_T] += S::from_decimal(&pert.trunk_offset_deg) * S::pi() / S::from_int(180);
    let fp0 = plan.programs[0].ankles[standing0.index()].clone();
    let hip = Vector2::new(y[X_H].clone(), y[Y_H].clone());
    let (t1, t2) = inverse_kinematics(
        &lp.plant,
        &hip,
        &Vector2::new(fp0.clone(), S::zero()),
        standing0,
    )
    .map_err(|e| SimError::Invalid(format!("the start pose of the perturbation: {e}")))?;
    let idx = standing0.angles();
    y[idx[0]] = t1;
    y[idx[1]] = t2;
    let mut x = PlantState {
        y,
        yd: Coords::<S>::zeros(),
        z: Reaction::<S>::zeros(),
    };
    let mut support = Support::single(standing0, fp0);
    let mut noise = NoiseSource::new(setup.seed);
    let zero3 = Reaction::<S>::zeros();
    let mut draw = |held: [Reaction<S>; 2], on: bool| -> Sense<S> {
        let mut s = Sense {
            noise_y: Coords::<S>::zeros(),
            noise_yd: Coords::<S>::zeros(),
            noise_lambda: Reaction::<S>::zeros(),
            held,
            push_on: on,
        };
        if lp.noisy {
            let (sy, syd, sl) = (
                pert.noise_y.to_f64(),
                pert.noise_yd.to_f64(),
                pert.noise_lambda.to_f64(),
            );
            for i in 0..N {
                s.noise_y[i] = lift(sy * noise.gaussian());
            }
            for i in 0..N {
                s.noise_yd[i] = lift(syd * noise.gaussian());
            }
            for i in 0..3 {
                s.noise_lambda[i] = lift(sl * noise.gaussian());
            }
            // Noise on the measured λ_b only; the held value gets it when it is measured.
        }
        s
    };
    let in_push = |t: &Rational| pushing && *t >= push_on && *t < push_off;
    let mut sense = draw([zero3.clone(), zero3.clone()], in_push(&Rational::new()));
    let mut tab = tab0;
    let mut ev = lp.eval(&tab, &support, &x, &sense).map_err(|why| {
        SimError::Computation(WalkError {
            phase: timeline.phases[0].name(),
            t: 0.0,
            cause: WalkErrorCause::Singular(why),
        })
    })?;
    let mut t = Rational::new();
    let emit = |sink: &mut dyn FnMut(&Row<S>),
                t: &Rational,
                phase: usize,
                x: &PlantState<S>,
                tab: &Tables<S>,
                ev: &Eval<S>| {
        sink(&Row {
            t: S::from_rational(t),
            phase,
            standing: tab.standing,
            y: x.y.clone(),
            yd: x.yd.clone(),
            ydd: ev.ydd.clone(),
            tau: ev.tau.clone(),
            reactions: ev.reactions.clone(),
            phi_star: ev.phi_star.clone(),
            delta_lambda: ev.delta_lambda.clone(),
            delta_tau: ev.delta_tau.clone(),
            y_nominal: tab.motion.y.clone(),
        })
    };
    rec.sample(0.0, 0, tab.kind, tab.standing, &x.y, &tab.motion.y, &ev);
    emit(sink, &t, 0, &x, &tab, &ev);

    'phases: for (p, phase) in timeline.phases.iter().enumerate() {
        let start = phase.start.clone();
        let end = phase.end();
        // Breakpoints inside the phase: output instants and push edges, then the end.
        let mut marks: Vec<Rational> = Vec::new();
        let mut i = Integer::from(Rational::from(&start / &dt).floor_ref()) + 1u32;
        loop {
            let g = Rational::from(&dt * &i);
            if g >= end {
                break;
            }
            marks.push(g);
            i += 1u32;
        }
        if pushing {
            for e in [&push_on, &push_off] {
                if *e > start && *e < end {
                    marks.push(e.clone());
                }
            }
        }
        marks.sort();
        marks.dedup();
        marks.push(end.clone());
        for b in &marks {
            let len = Rational::from(b - &t);
            let n = Integer::from(Rational::from(&len / &h_max).ceil_ref()).max(Integer::from(1));
            let h_q = Rational::from(&len / &n);
            let half = Rational::from(&h_q / 2u32);
            let h = S::from_rational(&h_q);
            let n = n.to_u64().unwrap_or(u64::MAX);
            // The push edges are breakpoints: a segment is wholly inside or outside the push.
            let on = in_push(&t);
            let grid = *b != end && Rational::from(b / &dt).is_integer();
            let mut local = Rational::from(&t - &start);
            for j in 0..n {
                // Stage times from exact rationals (n·h_q = len: the last step lands on b).
                let mid = S::from_rational(&Rational::from(&local + &half));
                local += &h_q;
                t += &h_q;
                let last = j + 1 == n;
                let fin = S::from_rational(&local);
                let tab_mid = controller.tables(p, &mid).map_err(|e| ctl(p, &t, e))?;
                let tab_end = controller.tables(p, &fin).map_err(|e| ctl(p, &t, e))?;
                let step = rk4_step(&x, &h, &ev.deriv, |stage, xs| {
                    let tb = if stage == 4 { &tab_end } else { &tab_mid };
                    lp.eval(tb, &support, xs, &sense).map(|e| e.deriv)
                });
                let x_new = match step {
                    Ok(v) => v,
                    Err(why) => {
                        rec.fall(secs(&t), why.to_string());
                        break 'phases;
                    }
                };
                x = x_new;
                tab = tab_end;
                let held = ev.measured.clone();
                sense = draw(held, if last { in_push(&t) } else { on });
                ev = match lp.eval(&tab, &support, &x, &sense) {
                    Ok(e) => e,
                    Err(why) => {
                        rec.fall(secs(&t), why.to_string());
                        break 'phases;
                    }
                };
                let tf = secs(&t);
                rec.sample(tf, p, tab.kind, tab.standing, &x.y, &tab.motion.y, &ev);
                if let Some(why) = fallen(&x, &ev) {
                    emit(sink, &t, p, &x, &tab, &ev);
                    rec.fall(tf, why.to_string());
                    break 'phases;
                }
                if last && grid {
                    emit(sink, &t, p, &x, &tab, &ev);
                }
            }
        }
        // Left limit at the switch (or the end of the walk).
        emit(sink, &t, p, &x, &tab, &ev);
        let tf = secs(&t);
        let last = p + 1 == timeline.phases.len();
        match phase.kind {
            PhaseKind::Double => {
                let leg = phase.standing.other();
                rec.event(Event::Liftoff(Liftoff {
                    t: tf,
                    leg: leg.name(),
                    reaction: f3(&ev.reactions[leg.index()]),
                }));
                support.feet[leg.index()] = None;
            }
            PhaseKind::Single => {
                let w = phase.standing.other();
                let nominal_fp = if last {
                    // The stop step's swing ends at its lift footprint + 2s.
                    plan.programs[p].ankles[w.index()].clone() + plan.programs[p].stride.clone()
                } else {
                    plan.programs[p + 1].ankles[w.index()].clone()
                };
                match touchdown(&lp.plant, &mut support, &mut x, w, &nominal_fp) {
                    Ok(td) => rec.event(Event::Touchdown(Touchdown { t: tf, ..td })),
                    Err(why) => {
                        rec.fall(tf, why);
                        break 'phases;
                    }
                }
            }
        }
        if last {
            rec.finish(&x.y, &x.yd, &tab.motion.y, &tab.motion.yd);
            break;
        }
        // Right limit: the new phase at t* = 0.
        tab = controller
            .tables(p + 1, &S::zero())
            .map_err(|e| ctl(p + 1, &t, e))?;
        if tab.kind == PhaseKind::Double {
            x.z = Reaction::<S>::zeros();
        }
        ev = match lp.eval(&tab, &support, &x, &sense) {
            Ok(e) => e,
            Err(why) => {
                rec.fall(tf, why.to_string());
                break;
            }
        };
        rec.sample(tf, p + 1, tab.kind, tab.standing, &x.y, &tab.motion.y, &ev);
        emit(sink, &t, p + 1, &x, &tab, &ev);
    }
    Ok(rec.outcome())
}

/// A time for the reports, rounded to nearest (`Rational::to_f64` truncates).
fn secs(t: &Rational) -> f64 {
    f64::from_rational(t)
}

fn f3<S: Real>(v: &Reaction<S>) -> [f64; 3] {
    [v[0].to_f64(), v[1].to_f64(), v[2].to_f64()]
}

/// Fall criteria (spec/06 §6.12): hip below 0.3 m, or a non-finite value.
fn fallen<S: Real>(x: &PlantState<S>, ev: &Eval<S>) -> Option<&'static str> {
    let finite =
        x.y.iter()
            .chain(x.yd.iter())
            .chain(ev.ydd.iter())
            .chain(ev.tau.iter())
            .all(|v| v.to_f64().is_finite());
    if !finite {
        return Some("a value left the floating-point range");
    }
    (x.y[Y_H].to_f64() < 0.3).then_some("the hip fell below 0.3 m")
}

/// Touchdown of leg `w` (spec/06 §6.10): place the foot on the ground where it is (ankle
/// height → 0, foot flat, hip kept; the leg re-solved by the plant's inverse kinematics),
/// then the plastic impact with both feet fixed.
fn touchdown<S: Real>(
    plant: &Model<S>,
    support: &mut Support<S>,
    x: &mut PlantState<S>,
    w: Leg,
    nominal_fp: &S,
) -> Result<Touchdown, String> {
    let a = ankle(plant, &x.y, w);
    let idx = w.angles();
    let half_pi = S::pi() / S::from_int(2);
    let gap_angle = x.y[idx[2]].clone() - half_pi.clone();
    let hip = Vector2::new(x.y[X_H].clone(), x.y[Y_H].clone());
    let (t1, t2) = inverse_kinematics(plant, &hip, &Vector2::new(a.x.clone(), S::zero()), w)
        .map_err(|e| format!("touchdown of leg {}: {e}", w.name()))?;
    let moved = (t1.clone() - x.y[idx[0]].clone())
        .abs()
        .to_f64()
        .max((t2.clone() - x.y[idx[1]].clone()).abs().to_f64());
    x.y[idx[0]] = t1;
    x.y[idx[1]] = t2;
    x.y[idx[2]] = half_pi;
    support.feet[w.index()] = Some(a.x.clone());
    let (yd, imp) = plastic_impact(plant, support, &x.y, &x.yd)
        .map_err(|_| "touchdown: the impact matrix is singular".to_string())?;
    let dv = amax(&(yd.clone() - x.yd.clone())).to_f64();
    x.yd = yd;
    let other = w.other();
    Ok(Touchdown {
        t: 0.0,
        leg: w.name(),
        gap_height: a.y.to_f64(),
        gap_angle: gap_angle.to_f64(),
        joint_change: moved,
        footprint_shift: (a.x.clone() - nominal_fp.clone()).to_f64(),
        impulse: f3(&imp[w.index()]),
        other_impulse: f3(&imp[other.index()]),
        velocity_jump: dv,
        ground_pulls: imp[w.index()][1].to_f64() < 0.0,
        other_pulls: imp[other.index()][1].to_f64() < 0.0,
    })
}
