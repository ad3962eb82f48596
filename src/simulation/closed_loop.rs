//! The closed loop (spec/06-feedback-and-simulation.md §6.8–§6.10): the plant integrated by
//! RK4 with steps that land exactly on every phase switch, output instant and push edge; the
//! controller τ = τ_n + Δτ (Eq. 11) from the measured state, with the force loop solved
//! exactly or one sample delayed; touchdown (placement + plastic impact) and lift-off at the
//! nominal times.

use super::integrator::{rk4_step, OdeState};
use super::plant::{plastic_impact, respond, trunk_force, Support};
use super::scenario::{NoiseSource, Perturbation, ScenarioError};
use super::summary::{Event, Liftoff, Outcome, Recorder, Touchdown};
use crate::config::Sources;
use crate::failure::{BadInput, Failure};
use crate::feedback::{
    force_correction, motion_correction, plain_describe, program_errors, Controller, GainSpec,
    Gains, Measurement, Tables, TablesError,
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
    /// Where each key was set, for messages (`my.toml:3: K_f = -0.99`); `None` for a setup
    /// built in code (keys named `feedback.K_f = -0.99`).
    pub sources: Option<Sources>,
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
            sources: None,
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
        if !all_finite(x.y.iter().chain(x.yd.iter()).chain(x.z.iter())) {
            return Err(BLOW_UP);
        }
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
        if !all_finite(ydd.iter().chain(tau.iter()).chain(dz.iter())) {
            return Err(BLOW_UP);
        }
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

/// What [`Loop::eval`] answers for a state or result outside the floating-point range: a
/// numerical blow-up, which ends the run as a computation failure, never as a fall.
const BLOW_UP: &str = "the closed loop's state";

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

/// The push's [start, end) (start left out: mid-walk, t_end / 2, exact) and whether there is
/// a push at all (a force over a positive duration).
fn push_window(pert: &Perturbation, t_end: &Rational) -> (Rational, Rational, bool) {
    let on = pert
        .push_start
        .as_ref()
        .map(|d| d.rational().clone())
        .unwrap_or_else(|| Rational::from(t_end / 2u32));
    let off = Rational::from(&on + pert.push_duration.rational());
    let pushing = pert.push_force.rational() != &0 && off > on;
    (on, off, pushing)
}

/// The largest step h* the integrator takes (spec/06 §6.8): every interval [a, b] between
/// breakpoints (phase switches, output instants i·dt, push edges) is split into
/// ⌈(b − a)/h⌉ equal steps, so h* is the largest (b − a)/⌈(b − a)/h⌉ over the intervals —
/// found exactly from the few irregular intervals next to the switches and push edges that
/// are not output instants, and the regular interval dt, without enumerating the rows.
pub fn largest_step(setup: &Setup, timeline: &crate::program::Timeline) -> Rational {
    let dt = setup.dt.rational();
    let h = setup.step.rational();
    let step_of = |len: &Rational| {
        let n = Integer::from(Rational::from(len / h).ceil_ref()).max(Integer::from(1));
        Rational::from(len / n)
    };
    let on_grid = |t: &Rational| Rational::from(t / dt).is_integer();
    let grid = |k: Integer| Rational::from(dt * k);
    let (push_on, push_off, pushing) = push_window(&setup.perturbation, &timeline.end());
    let mut largest = Rational::new();
    for phase in &timeline.phases {
        let (start, end) = (phase.start.clone(), phase.end());
        let mut points = vec![start.clone(), end.clone()];
        if pushing {
            points.extend(
                [&push_on, &push_off]
                    .into_iter()
                    .filter(|e| **e > start && **e < end)
                    .cloned(),
            );
        }
        // The output instants on either side of each point (inside the phase).
        let mut neighbours = Vec::new();
        for p in &points {
            let q = Rational::from(p / dt);
            for k in [Integer::from(q.floor_ref()), Integer::from(q.ceil_ref())] {
                let g = grid(k);
                if g > start && g < end {
                    neighbours.push(g);
                }
            }
        }
        points.extend(neighbours);
        points.sort();
        points.dedup();
        for w in points.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            // Two output instants: whole intervals of dt between them. Otherwise no output
            // instant lies strictly between a and b (the neighbours are in the list).
            let len = if on_grid(a) && on_grid(b) {
                dt.clone()
            } else {
                Rational::from(b - a)
            };
            let s = step_of(&len);
            if s > largest {
                largest = s;
            }
        }
    }
    largest
}

/// The fastest rates of the plant's own dynamics, 1/s, with what sets each (spec/06 §6.8):
/// gravity — the pendulum √(m g c/J) of each link about its proximal joint and the inverted
/// pendulum √(g/h0) of the whole biped — and motion — the velocity terms of h(ẏ, y) are
/// quadratic in the angular rates, so their rate is the largest angular rate, about the
/// swing ankle's peak speed 3.75 s/T over the shorter link (spec/02 §2.8; v0 in DS).
pub fn dynamics_rates(setup: &Setup, timeline: &crate::program::Timeline) -> [(f64, String); 2] {
    let m = plant_model(setup).to_model::<f64>();
    let h0 = setup.gait.h0.to_f64();
    let mut gravity = (
        (m.g / h0).sqrt(),
        "the inverted pendulum √(g/h0)".to_string(),
    );
    for (link, mass, c, j) in [
        ("thigh", m.m1, m.c1, m.j1),
        ("shank", m.m2, m.c2, m.j2),
        ("foot", m.m3, m.c3, m.j3),
        ("trunk", m.m_t, m.c_t, m.j_t),
    ] {
        let rate = (mass * m.g * c / j).sqrt();
        if rate > gravity.0 {
            gravity = (rate, format!("the {link}'s pendulum √(m g c/J)"));
        }
    }
    let s = setup.gait.s.to_f64();
    let v0 = setup.gait.v0.to_f64();
    let t_ss = timeline
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::Single)
        .map(|p| f64::from_rational(&p.duration))
        .fold(f64::INFINITY, f64::min);
    let speed = (3.75 * s / t_ss).max(v0);
    let motion = (
        speed / m.l1.min(m.l2),
        format!("the swing ankle's peak speed {speed:.4} m/s over the shorter link"),
    );
    [gravity, motion]
}

/// Checks a setup before any computation (one line per problem, all of them): the step and
/// dt, the Baumgarte rate, the gains (when used) and the perturbation, each rate of the loop
/// against the largest step the integrator takes ([`largest_step`]), and that step against
/// the dynamics' own time scale ([`dynamics_rates`]).
pub fn validate_setup(setup: &Setup) -> Result<(), SimError> {
    let mut problems = Vec::new();
    let describe = |key: &str, value: &Decimal| match &setup.sources {
        Some(sources) => sources.describe(key, value),
        None => {
            let section = crate::config::param(key).map_or("", |p| p.section.name());
            format!("{section}.{key} = {value}")
        }
    };
    let step_ok = *setup.step.rational() > 0 && *setup.step.rational() <= Rational::from((1, 20));
    if !step_ok {
        problems.push(format!("--step {} s must be in (0, 0.05]", setup.step));
    }
    let dt_ok = *setup.dt.rational() > 0;
    if !dt_ok {
        problems.push(format!("--dt {} s must be > 0", setup.dt));
    }
    let alpha = setup.baumgarte.rational();
    if *alpha < 0 {
        problems.push(format!("baumgarte = {} /s must be ≥ 0", setup.baumgarte));
    }
    // The step-dependent bounds need the step that is taken; one message per cause: with a
    // bad step or dt they would only repeat it, so they are not checked. The step count is
    // arithmetic (GaitSpec::end): a walk too long to integrate is refused before its
    // timeline is laid out.
    let walkable = *setup.gait.v0.rational() > 0 && setup.gait.steps >= 2;
    let steps = if step_ok && walkable {
        f64::from_rational(&setup.gait.end()) / setup.step.to_f64()
    } else {
        0.0
    };
    if steps > MAX_STEPS {
        problems.push(format!(
            "--step {} s would take about {steps:.0} integrator steps, over the limit of {MAX_STEPS:.0}",
            setup.step
        ));
    }
    let timeline = (step_ok && dt_ok && walkable && steps <= MAX_STEPS)
        .then(|| crate::program::Timeline::new(&setup.gait));
    let h_star = timeline.as_ref().map(|tl| largest_step(setup, tl));
    let step_text = format!("--step {} s, --dt {} s", setup.step, setup.dt);
    if let (Some(tl), Some(h)) = (&timeline, &h_star) {
        if *alpha >= 0 && Rational::from(alpha * h) > 1 {
            problems.push(format!(
                "baumgarte = {} /s is too fast for the integrator's largest step h = {:.6} s ({step_text}): need baumgarte·h ≤ 1",
                setup.baumgarte,
                f64::from_rational(h)
            ));
        }
        let hf = f64::from_rational(h);
        for (rate, what) in dynamics_rates(setup, tl) {
            // A NaN rate (a model that passed its own checks cannot give one) is refused too.
            if (rate * hf).is_nan() || rate * hf > 1.0 {
                problems.push(format!(
                    "the integrator's largest step h = {hf:.6} s ({step_text}) is too long for \
                     the dynamics' time scale: {what} is a rate of {rate:.4e} /s and RK4 needs \
                     rate·h ≤ 1 (here {:.4e}); lower --step below {:.4e} s, or {} or {}",
                    rate * hf,
                    1.0 / rate,
                    describe("g", &setup.model.g),
                    describe("v0", &setup.gait.v0),
                ));
            }
        }
    }
    // The gains only when they are used (feedback on).
    if setup.feedback {
        let own = setup.gains.problems(&describe, true);
        if own.is_empty() {
            if let Some(h) = &h_star {
                problems.extend(setup.gains.step_problems(h, &step_text, &describe));
            }
        }
        problems.extend(own);
    }
    problems.extend(
        setup
            .perturbation
            .problems(&plain_describe("perturbation"), true),
    );
    if problems.is_empty() {
        Ok(())
    } else {
        Err(SimError::Invalid(problems.join("\n")))
    }
}

/// The cost of one closed-loop RK4 step at `bits` of MPFR, in f64 steps (≈ 9.4 µs of CPU each,
/// spec/06 §6.8): 210 + 670·(bits/1024)^1.6, fitted to the CPU time measured per step of the
/// default walk (K = 2) at 64, 256, 1024 and 4096 bits: 2.2, 3.2, 8.3 and 66 ms (the fit gives
/// 2.0, 2.7, 8.3 and 60 ms). The constant is MPFR's per-operation overhead, the power its
/// multiplication at these sizes.
pub fn mpfr_step_cost(bits: u32) -> f64 {
    210.0 + 670.0 * (f64::from(bits) / 1024.0).powf(1.6)
}

/// [`validate_setup`] and, for a run at `bits` of MPFR (`None`: f64), the estimated work:
/// the number of steps the integrator takes (t_end / [`largest_step`]) times
/// [`mpfr_step_cost`] must stay within [`MAX_STEPS`] f64 steps (about 94 s of CPU; the
/// default walk at 4096 bits is about 6.5·10⁶, at 65536 bits 5·10⁸, over an hour). Refused rather
/// than started: the progress bar shows only on a terminal.
pub fn validate_run(setup: &Setup, bits: Option<u32>) -> Result<(), SimError> {
    validate_setup(setup)?;
    let Some(bits) = bits else { return Ok(()) };
    let timeline = crate::program::Timeline::new(&setup.gait);
    let steps =
        f64::from_rational(&timeline.end()) / f64::from_rational(&largest_step(setup, &timeline));
    let work = steps * mpfr_step_cost(bits);
    if work > MAX_STEPS {
        return Err(SimError::Invalid(format!(
            "--precision {bits}: about {steps:.0} integrator steps at {:.1} ms each would take \
             about {:.0} s of CPU ({work:.2e} f64 steps), over the limit of {MAX_STEPS:.0} f64 \
             steps (about {:.0} s): use fewer bits, fewer --steps or a longer --step",
            mpfr_step_cost(bits) * F64_STEP_SECONDS * 1e3,
            work * F64_STEP_SECONDS,
            MAX_STEPS * F64_STEP_SECONDS,
        )));
    }
    Ok(())
}

/// CPU time of one closed-loop RK4 step in f64, s (spec/06 §6.8).
const F64_STEP_SECONDS: f64 = 9.4e-6;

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
    let (push_on, push_off, pushing) = push_window(pert, &timeline.end());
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
            cause: if why == BLOW_UP {
                WalkErrorCause::NonFinite(why)
            } else {
                WalkErrorCause::Singular(why)
            },
        })
    })?;
    // An evaluation that failed at (phase, t): a blow-up is a computation failure (exit 3, no
    // further row), anything else (a singular solve) a fall.
    let blow_up = |p: usize, t: f64| {
        SimError::Computation(WalkError {
            phase: timeline.phases[p].name(),
            t,
            cause: WalkErrorCause::NonFinite(BLOW_UP),
        })
    };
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

    let cancel = crate::progress::current();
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
                if crate::progress::is_cancelled(&cancel) {
                    return Err(SimError::Computation(WalkError::interrupted()));
                }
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
                    Err(why) if why == BLOW_UP => return Err(blow_up(p, secs(&t))),
                    Err(why) => {
                        rec.fall(secs(&t), why.to_string());
                        break 'phases;
                    }
                };
                x = x_new;
                tab = tab_end;
                let held = ev.measured.clone();
                // Inputs are right-continuous (spec/06 §6.8): at an output instant inside the
                // phase the push of t itself; at the phase's end the left limit (the
                // segment's), which the left-limit row and the lift-off record show.
                sense = draw(held, if last && *b != end { in_push(&t) } else { on });
                ev = match lp.eval(&tab, &support, &x, &sense) {
                    Ok(e) => e,
                    Err(why) if why == BLOW_UP => return Err(blow_up(p, secs(&t))),
                    Err(why) => {
                        rec.fall(secs(&t), why.to_string());
                        break 'phases;
                    }
                };
                let tf = secs(&t);
                rec.sample(tf, p, tab.kind, tab.standing, &x.y, &tab.motion.y, &ev);
                if let Some(why) = fallen(&x) {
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
        // The right limit sees the inputs at t itself (right-continuous).
        sense.push_on = in_push(&t);
        ev = match lp.eval(&tab, &support, &x, &sense) {
            Ok(e) => e,
            Err(why) if why == BLOW_UP => return Err(blow_up(p + 1, tf)),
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

/// Fall criterion of a step's end (spec/06 §6.12): hip below 0.3 m. (A non-finite value is
/// no fall: [`Loop::eval`] refuses it as a blow-up before any row shows it.)
fn fallen<S: Real>(x: &PlantState<S>) -> Option<&'static str> {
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
        // The kinematics error names the leg already ("leg R: hip–ankle distance …").
        .map_err(|e| format!("touchdown: {e}"))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A state out of the floating-point range is a blow-up ([`BLOW_UP`]: exit 3, no row),
    /// never a fall or a singular solve; a finite state evaluates (issue 25 item 4).
    #[test]
    fn a_non_finite_state_is_a_blow_up_not_a_fall() {
        let setup = Setup::default();
        let plan = WalkPlan::<f64>::new(&setup.model, &setup.gait).unwrap();
        let lp = Loop {
            plan: &plan,
            plant: plant_model(&setup).to_model::<f64>(),
            gains: setup.gains.to_gains::<f64>(),
            feedback: true,
            alpha: 20.0,
            push: 0.0,
            noisy: false,
        };
        let tab = Controller::new(&plan).tables(0, &0.0).unwrap();
        let standing = plan.programs[0].standing;
        let support = Support::single(standing, plan.programs[0].ankles[standing.index()]);
        let sense = Sense {
            noise_y: Coords::<f64>::zeros(),
            noise_yd: Coords::<f64>::zeros(),
            noise_lambda: Reaction::<f64>::zeros(),
            held: [Reaction::<f64>::zeros(), Reaction::<f64>::zeros()],
            push_on: false,
        };
        let mut x = PlantState {
            y: tab.motion.y,
            yd: Coords::<f64>::zeros(),
            z: Reaction::<f64>::zeros(),
        };
        assert!(lp.eval(&tab, &support, &x, &sense).is_ok());
        for bad in [f64::NAN, f64::INFINITY] {
            x.yd[TH_T] = bad;
            assert_eq!(lp.eval(&tab, &support, &x, &sense).unwrap_err(), BLOW_UP);
        }
        // A finite but huge rate overflows ÿ: also a blow-up.
        x.yd[TH_T] = 1e200;
        assert_eq!(lp.eval(&tab, &support, &x, &sense).unwrap_err(), BLOW_UP);
    }
}
