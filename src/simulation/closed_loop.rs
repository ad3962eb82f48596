//! The closed loop (spec/06-feedback-and-simulation.md §6.8–§6.10): the plant integrated by
//! RK4 with steps that land exactly on every phase switch, output instant and push edge; the
//! controller τ = τ_n + Δτ (Eq. 11) from the measured state, with the force loop solved
//! exactly or one sample delayed (`controller.rs`); touchdown (placement + plastic
//! impact) and lift-off at the nominal times ([`super::events`]). What happens is told to an
//! [`Observer`]; the per-step summary is the one every run records.

use super::controller::{ClosedLoop, LoopInstant, PlantState, StepInputs, BLOW_UP};
use super::events::{fallen, liftoff, start_pose, touchdown, Fall};
use super::integrator::rk4_step;
use super::observer::{Both, Observer, Row, Rows, StepSample, WalkEnd};
use super::plant::Support;
use super::scenario::{NoiseSource, Perturbation};
use super::setup::{plant_model, Setup, SimError};
use super::summary::{Outcome, Recorder};
use super::validate::validate_setup;
use crate::feedback::{Controller, Tables};
use crate::model::{Reaction, N};
use crate::program::PhaseKind;
use crate::progress::Cancel;
use crate::scalar::Real;
use crate::walk::{SampleTimes, WalkError, WalkErrorCause, WalkPlan};
use rug::{Integer, Rational};

/// Runs the closed loop (or the feedforward-only loop) of `setup` in the scalar `S`, handing
/// every output row to `rows` as it is produced, and returns the per-step summary
/// (spec/06 §6.8–§6.12). A fall ends the run early and is reported in the outcome.
pub fn simulate<S: Real>(
    setup: &Setup,
    rows: &mut dyn FnMut(&Row<S>),
) -> Result<Outcome, SimError> {
    observe(setup, &mut Rows(rows))
}

/// [`simulate`], telling `observer` every row, integrator step, touchdown, lift-off, fall and
/// the end of the walk, each once and in time order.
pub fn observe<S: Real>(
    setup: &Setup,
    observer: &mut dyn Observer<S>,
) -> Result<Outcome, SimError> {
    validate_setup(setup)?;
    let plan = WalkPlan::<S>::new(&setup.model, &setup.gait).map_err(SimError::Computation)?;
    let mut recorder = Recorder::new(setup, S::bits(), &plan.timeline);
    Walker::start(setup, &plan)?.walk(&mut Both(&mut recorder, observer))?;
    Ok(recorder.outcome())
}

/// Whether the run goes on after a step, a segment or a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Flow {
    Go,
    Stop,
}

/// The fall at `t` told to `obs`: the run stops.
fn fall<S: Real>(obs: &mut dyn Observer<S>, t: f64, reason: String) -> Flow {
    obs.fall(&Fall { t, reason });
    Flow::Stop
}

/// A time for the reports, rounded to nearest (`Rational::to_f64` truncates).
fn secs(t: &Rational) -> f64 {
    f64::from_rational(t)
}

/// A run in progress: the loop's fixed parts, the plant's state and support, the inputs
/// of the current step and the loop's evaluation at the current time.
struct Walker<'a, S: Real> {
    setup: &'a Setup,
    plan: &'a WalkPlan<S>,
    controller: Controller<'a, S>,
    lp: ClosedLoop<'a, S>,
    push: Option<(Rational, Rational)>,
    noise: NoiseSource,
    cancel: Option<Cancel>,
    t: Rational,
    x: PlantState<S>,
    support: Support<S>,
    inputs: StepInputs<S>,
    tab: Tables<S>,
    now: LoopInstant<S>,
}

impl<'a, S: Real> Walker<'a, S> {
    /// The run at t = 0: the start pose (spec/06 §6.11), the first inputs and evaluation.
    fn start(setup: &'a Setup, plan: &'a WalkPlan<S>) -> Result<Self, SimError> {
        let pert = &setup.perturbation;
        let lp = ClosedLoop {
            plan,
            plant: plant_model(setup).to_model::<S>(),
            gains: setup.gains.to_gains::<S>(),
            feedback: setup.feedback,
            alpha: S::from_decimal(&setup.baumgarte),
            push: S::from_decimal(&pert.push_force),
            noisy: pert.noisy(),
        };
        let controller = Controller::new(plan);
        let failed = |p, t: &Rational, cause| computation(plan, p, secs(t), cause);
        let tab = (controller.tables(0, &S::zero())).map_err(|e| failed(0, &Rational::new(), e))?;
        let standing = plan.programs[0].standing;
        let footprint = plan.programs[0].ankles[standing.index()].clone();
        let x = start_pose(&lp.plant, &tab.motion.y, pert, standing, &footprint)
            .map_err(SimError::invalid)?;
        let support = Support::single(standing, footprint);
        let push = pert.push_window(&plan.timeline.end());
        let mut noise = NoiseSource::new(setup.seed);
        let zero = Reaction::<S>::zeros();
        let on = pushing(&push, &Rational::new());
        let inputs = draw(&mut noise, pert, [zero.clone(), zero], on);
        let now = lp.evaluate(&tab, &support, &x, &inputs).map_err(|why| {
            let cause = if why == BLOW_UP {
                WalkErrorCause::NonFinite(why)
            } else {
                WalkErrorCause::Singular(why)
            };
            computation(plan, 0, 0.0, cause)
        })?;
        Ok(Walker {
            setup,
            plan,
            controller,
            lp,
            push,
            noise,
            cancel: crate::progress::current(),
            t: Rational::new(),
            x,
            support,
            inputs,
            tab,
            now,
        })
    }

    /// Whether the push acts at `t` (its edges are breakpoints: a segment is wholly inside
    /// or outside it).
    fn in_push(&self, t: &Rational) -> bool {
        pushing(&self.push, t)
    }

    /// The inputs of the next step ([`draw`]).
    fn draw(&mut self, held: [Reaction<S>; 2], push_on: bool) -> StepInputs<S> {
        draw(&mut self.noise, &self.setup.perturbation, held, push_on)
    }

    /// The output row of the current state in phase `phase`.
    fn row(&self, phase: usize) -> Row<S> {
        let now = &self.now;
        Row {
            t: S::from_rational(&self.t),
            phase,
            standing: self.tab.standing,
            y: self.x.y.clone(),
            yd: self.x.yd.clone(),
            ydd: now.ydd.clone(),
            tau: now.tau.clone(),
            reactions: now.reactions.clone(),
            phi_star: now.phi_star.clone(),
            delta_lambda: now.delta_lambda.clone(),
            delta_tau: now.delta_tau.clone(),
            y_nominal: self.tab.motion.y.clone(),
        }
    }

    /// Tells `obs` the loop at the current time in phase `phase`.
    fn sample(&self, phase: usize, obs: &mut dyn Observer<S>) {
        obs.step(&StepSample {
            t: secs(&self.t),
            phase,
            kind: self.tab.kind,
            standing: self.tab.standing,
            y: &self.x.y,
            y_nominal: &self.tab.motion.y,
            instant: &self.now,
        });
    }

    /// The whole walk, phase by phase, until its end or a fall.
    fn walk(mut self, obs: &mut dyn Observer<S>) -> Result<(), SimError> {
        self.sample(0, obs);
        obs.row(&self.row(0));
        for p in 0..self.plan.timeline.phases.len() {
            if self.phase(p, obs)? == Flow::Stop {
                break;
            }
        }
        Ok(())
    }

    /// The breakpoints inside phase `p` and its end: the walk's own sample instants
    /// ([`SampleTimes`], without the phase's start) and the push edges, in time order.
    fn marks(&self, p: usize) -> Vec<Rational> {
        let timeline = &self.plan.timeline;
        let (start, end) = (&timeline.phases[p].start, timeline.phases[p].end());
        let dt = self.setup.dt.rational();
        let mut marks: Vec<Rational> = SampleTimes::phase(timeline, dt, p)
            .skip(1)
            .map(|s| s.t)
            .collect();
        if let Some((on, off)) = &self.push {
            marks.extend(
                [on, off]
                    .into_iter()
                    .filter(|e| *e > start && **e < end)
                    .cloned(),
            );
        }
        marks.sort();
        marks.dedup();
        marks
    }

    /// Phase `p`: the segments between its breakpoints, then the switch at its end.
    fn phase(&mut self, p: usize, obs: &mut dyn Observer<S>) -> Result<Flow, SimError> {
        for b in self.marks(p) {
            if self.segment(p, &b, obs)? == Flow::Stop {
                return Ok(Flow::Stop);
            }
        }
        self.switch(p, obs)
    }

    /// From the current time to the breakpoint `b` of phase `p` in ⌈(b − t)/h⌉ equal RK4
    /// steps (exact rationals: the last lands on `b`), a row at `b` when it is an output
    /// instant inside the phase.
    fn segment(
        &mut self,
        p: usize,
        b: &Rational,
        obs: &mut dyn Observer<S>,
    ) -> Result<Flow, SimError> {
        let phase = &self.plan.timeline.phases[p];
        let (start, end) = (phase.start.clone(), phase.end());
        let len = Rational::from(b - &self.t);
        let h_max = self.setup.step.rational();
        let n = Integer::from(Rational::from(&len / h_max).ceil_ref()).max(Integer::from(1));
        let h_q = Rational::from(&len / &n);
        let n = n.to_u64().unwrap_or(u64::MAX);
        // Inputs are right-continuous (spec/06 §6.8): at an output instant inside the phase
        // the push of t itself; at the phase's end the left limit (the segment's), which the
        // left-limit row and the lift-off record show.
        let on = self.in_push(&self.t);
        let grid = *b != end && Rational::from(b / self.setup.dt.rational()).is_integer();
        let mut local = Rational::from(&self.t - &start);
        for j in 0..n {
            if crate::progress::is_cancelled(&self.cancel) {
                return Err(SimError::Computation(WalkError::interrupted()));
            }
            let last = j + 1 == n;
            let push_on = if last && *b != end { None } else { Some(on) };
            if self.step(p, &h_q, &mut local, push_on, obs)? == Flow::Stop {
                return Ok(Flow::Stop);
            }
            if last && grid {
                obs.row(&self.row(p));
            }
        }
        Ok(Flow::Go)
    }

    /// One RK4 step of `h_q` in phase `p` from `local` into the phase (advanced), the next
    /// inputs' push `push_on` (`None`: the push at the step's end).
    fn step(
        &mut self,
        p: usize,
        h_q: &Rational,
        local: &mut Rational,
        push_on: Option<bool>,
        obs: &mut dyn Observer<S>,
    ) -> Result<Flow, SimError> {
        // Stage times from exact rationals.
        let mid = S::from_rational(&(&*local + Rational::from(h_q / 2u32)));
        *local += h_q;
        self.t += h_q;
        let fin = S::from_rational(local);
        let failed = |e| computation(self.plan, p, secs(&self.t), e);
        let tab_mid = self.controller.tables(p, &mid).map_err(failed)?;
        let tab_end = self.controller.tables(p, &fin).map_err(failed)?;
        let (lp, support, inputs) = (&self.lp, &self.support, &self.inputs);
        let h = S::from_rational(h_q);
        let x = rk4_step(&self.x, &h, &self.now.deriv, |stage, xs| {
            let tb = if stage == 4 { &tab_end } else { &tab_mid };
            lp.evaluate(tb, support, xs, inputs).map(|e| e.deriv)
        });
        let tf = secs(&self.t);
        self.x = match self.settle(x, p, tf)? {
            Ok(x) => x,
            Err(why) => return Ok(fall(obs, tf, why)),
        };
        self.tab = tab_end;
        let held = self.now.measured.clone();
        let push_on = push_on.unwrap_or_else(|| self.in_push(&self.t));
        self.inputs = self.draw(held, push_on);
        let now = (self.lp).evaluate(&self.tab, &self.support, &self.x, &self.inputs);
        self.now = match self.settle(now, p, tf)? {
            Ok(now) => now,
            Err(why) => return Ok(fall(obs, tf, why)),
        };
        self.sample(p, obs);
        if let Some(why) = fallen(&self.x) {
            obs.row(&self.row(p));
            return Ok(fall(obs, tf, why.to_string()));
        }
        Ok(Flow::Go)
    }

    /// An evaluation's result at `t` in phase `p`: a blow-up is a computation failure (exit
    /// 3, no further row), anything else (a singular solve) a fall, its reason inside.
    fn settle<X>(
        &self,
        r: Result<X, &'static str>,
        p: usize,
        t: f64,
    ) -> Result<Result<X, String>, SimError> {
        match r {
            Ok(v) => Ok(Ok(v)),
            Err(why) if why == BLOW_UP => Err(computation(
                self.plan,
                p,
                t,
                WalkErrorCause::NonFinite(BLOW_UP),
            )),
            Err(why) => Ok(Err(why.to_string())),
        }
    }

    /// The end of phase `p`: the left-limit row, the lift-off or touchdown, then the end of
    /// the walk or the next phase's right limit at t* = 0.
    fn switch(&mut self, p: usize, obs: &mut dyn Observer<S>) -> Result<Flow, SimError> {
        obs.row(&self.row(p));
        let tf = secs(&self.t);
        let phase = &self.plan.timeline.phases[p];
        let last = p + 1 == self.plan.timeline.phases.len();
        let other = phase.standing.other();
        match phase.kind {
            PhaseKind::Double => {
                let reaction = &self.now.reactions[other.index()];
                obs.liftoff(&liftoff(&mut self.support, other, tf, reaction));
            }
            PhaseKind::Single => {
                let progs = &self.plan.programs;
                let nominal_fp = if last {
                    // The stop step's swing ends at its lift footprint + 2s.
                    progs[p].ankles[other.index()].clone() + progs[p].stride.clone()
                } else {
                    progs[p + 1].ankles[other.index()].clone()
                };
                let (plant, support, x) = (&self.lp.plant, &mut self.support, &mut self.x);
                match touchdown(plant, support, x, (other, tf), &nominal_fp) {
                    Ok(td) => obs.touchdown(&td),
                    Err(why) => return Ok(fall(obs, tf, why)),
                }
            }
        }
        if last {
            let m = &self.tab.motion;
            obs.end(&WalkEnd {
                y: &self.x.y,
                yd: &self.x.yd,
                y_nominal: &m.y,
                yd_nominal: &m.yd,
            });
            return Ok(Flow::Stop);
        }
        self.right_limit(p + 1, obs)
    }

    /// The right limit of the switch into phase `p`: its tables at t* = 0 (the force integral
    /// restarts in double support), the inputs at t itself (right-continuous), a row.
    fn right_limit(&mut self, p: usize, obs: &mut dyn Observer<S>) -> Result<Flow, SimError> {
        let tf = secs(&self.t);
        self.tab = (self.controller.tables(p, &S::zero()))
            .map_err(|e| computation(self.plan, p, tf, e))?;
        if self.tab.kind == PhaseKind::Double {
            self.x.z = Reaction::<S>::zeros();
        }
        self.inputs.push_on = self.in_push(&self.t);
        let now = (self.lp).evaluate(&self.tab, &self.support, &self.x, &self.inputs);
        self.now = match self.settle(now, p, tf)? {
            Ok(now) => now,
            Err(why) => return Ok(fall(obs, tf, why)),
        };
        self.sample(p, obs);
        obs.row(&self.row(p));
        Ok(Flow::Go)
    }
}

/// Whether `t` is in the push's [start, end) (`None`: no push).
fn pushing(push: &Option<(Rational, Rational)>, t: &Rational) -> bool {
    push.as_ref().is_some_and(|(on, off)| t >= on && t < off)
}

/// A computation failure at time `t` (s) of phase `p`.
fn computation<S: Real>(plan: &WalkPlan<S>, p: usize, t: f64, cause: WalkErrorCause) -> SimError {
    SimError::Computation(WalkError {
        phase: plan.timeline.phases[p].name(),
        t,
        cause,
    })
}

/// The inputs of a step: fresh noise of `pert` from `noise` (drawn in f64, lifted exactly)
/// with `held` as the previous measurement, the push `push_on`. Noise on the measured λ_b
/// only; the held value gets it when it is measured.
fn draw<S: Real>(
    noise: &mut NoiseSource,
    pert: &Perturbation,
    held: [Reaction<S>; 2],
    push_on: bool,
) -> StepInputs<S> {
    let mut s = StepInputs::quiet(held, push_on);
    if pert.noisy() {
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
    }
    s
}

/// Lifts an f64 sample exactly into the scalar.
fn lift<S: Real>(x: f64) -> S {
    S::from_rational(&Rational::from_f64(x).unwrap_or_default())
}
