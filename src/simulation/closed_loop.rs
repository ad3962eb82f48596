//! The closed loop (spec/06-feedback-and-simulation.md §6.8–§6.10): the plant integrated by
//! RK4 with steps that land exactly on every phase switch, output instant and push edge; the
//! controller τ = τ_n + Δτ (Eq. 11) from the measured state, with the force loop solved
//! exactly or one sample delayed (`controller.rs`); touchdown (placement + plastic
//! impact) and lift-off at the nominal times ([`super::events`]). What happens is told to an
//! [`Observer`]; the per-step summary is the one every run records.

use super::contact::{self, ContactEvent, FootMode};
use super::controller::{ClosedLoop, LoopInstant, PlantState, StepInputs, BLOW_UP};
use super::events::{fallen, liftoff, start_pose, touchdown, Fall};
use super::integrator::rk4_step;
use super::observer::{Both, Observer, Row, Rows, StepSample, WalkEnd};
use super::plant::Support;
use super::scenario::{NoiseSource, Perturbation};
use super::setup::{plant_model, sole, Setup, SimError};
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
    /// The modes are to be re-selected at the next switch's right limit: a touchdown without
    /// impact left the landing foot open (spec/06 §6.14).
    reselect: bool,
    /// The unilateral plant's controller is sampled: τ held over each step (§6.14).
    sampled: bool,
    /// Contact events located so far (bounded by [`MAX_EVENTS`]).
    located: usize,
    /// The current phase's breakpoints ([`Walker::marks`]): the sampled controller's next
    /// step length is read from them (§6.14, the midpoint rule).
    upcoming: Vec<Rational>,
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
            sole: sole(setup),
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
        let mut inputs = inputs;
        let now = lp.evaluate(&tab, &support, &x, &inputs).map_err(|why| {
            let cause = if why == BLOW_UP {
                WalkErrorCause::NonFinite(why)
            } else {
                WalkErrorCause::Singular(why)
            };
            computation(plan, 0, 0.0, cause)
        })?;
        let sampled = setup.sampled.unwrap_or(lp.sole.is_some());
        if sampled {
            // The unilateral plant's controller is sampled (§6.14): the first sample.
            inputs.tau = Some(now.tau.clone());
        }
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
            reselect: false,
            sampled,
            located: 0,
            upcoming: Vec::new(),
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
        self.upcoming = self.marks(0);
        let start = if self.sampled {
            // The first sample, under the midpoint rule (§6.14).
            self.resample(0, obs)?
        } else {
            self.ensure_admissible(0, obs)?
        };
        if start.is_some() {
            return Ok(());
        }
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
        for b in self.upcoming.clone() {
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
        let h_max = self.setup.step.rational().clone();
        // Inputs are right-continuous (spec/06 §6.8): at an output instant inside the phase
        // the push of t itself; at the phase's end the left limit (the segment's), which the
        // left-limit row and the lift-off record show.
        let on = self.in_push(&self.t);
        let grid = *b != end && Rational::from(b / self.setup.dt.rational()).is_integer();
        let mut local = Rational::from(&self.t - &start);
        // ⌈(b − t)/h⌉ equal steps of what is left: the same steps as one split of the whole
        // interval (exact rationals), and after a contact event (§6.14) a fresh split of the
        // rest.
        while self.t < *b {
            if crate::progress::is_cancelled(&self.cancel) {
                return Err(SimError::Computation(WalkError::interrupted()));
            }
            let (n, h_q) = equal_steps(&Rational::from(b - &self.t), &h_max);
            let last = n == 1;
            let push_on = if last && *b != end { None } else { Some(on) };
            if self.step(p, &h_q, &mut local, push_on, obs)? == Flow::Stop {
                return Ok(Flow::Stop);
            }
            if self.t == *b && grid {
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
        let start = self.lp.sole.as_ref().map(|_| {
            let (x, k1) = (self.x.clone(), self.now.deriv.clone());
            (x, k1, local.clone(), self.t.clone(), self.inputs.clone())
        });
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
        // The sampled controller's torque acts until the step's end (§6.14).
        let acting = self.inputs.tau.take();
        self.inputs = self.draw(held, push_on);
        self.inputs.tau = acting;
        let now = (self.lp).evaluate(&self.tab, &self.support, &self.x, &self.inputs);
        self.now = match self.settle(now, p, tf)? {
            Ok(now) => now,
            Err(why) => return Ok(fall(obs, tf, why)),
        };
        if let Some(start) = start {
            if let Some(flow) = self.contact_step(p, h_q, start, local, obs)? {
                return Ok(flow);
            }
        }
        if self.sampled {
            if let Some(flow) = self.resample(p, obs)? {
                return Ok(flow);
            }
        }
        self.sample(p, obs);
        if let Some(why) = fallen(&self.x) {
            obs.row(&self.row(p));
            return Ok(fall(obs, tf, why.to_string()));
        }
        Ok(Flow::Go)
    }

    /// The unilateral plant after a step (spec/06 §6.14): when a guard of the feet's modes
    /// went negative, the event is located by bisection on the step's length (exact
    /// rationals, to [`contact::event_tolerance`]), the state moved there, an impact applied
    /// when a point landed, and the modes re-selected; a tipped foot or a lost support is a
    /// fall. `start`: the step's initial state, k1, local time, time and inputs.
    fn contact_step(
        &mut self,
        p: usize,
        h_q: &Rational,
        start: StepStart<S>,
        local: &mut Rational,
        obs: &mut dyn Observer<S>,
    ) -> Result<Option<Flow>, SimError> {
        let sole = self.lp.sole.clone().expect("a unilateral plant");
        let plant = &self.lp.plant;
        let hit = |x: &PlantState<S>, r: &[Reaction<S>; 2], sup: &Support<S>| {
            contact::violated(plant, &sole, sup, &x.y, &x.yd, r)
        };
        let Some((_, mut guard)) = hit(&self.x, &self.now.reactions, &self.support) else {
            return Ok(self.contact_fall(p, obs));
        };
        let (x0, k1, local0, t0, inputs0) = start;
        self.located += 1;
        if self.located > MAX_EVENTS {
            let why = format!(
                "more than {MAX_EVENTS} contact events: the modes chatter (a Zeno sequence)"
            );
            let tf = secs(&self.t);
            return Err(computation(self.plan, p, tf, WalkErrorCause::Contact(why)));
        }
        let tol = contact::event_tolerance(S::bits());
        let (mut lo, mut hi) = (Rational::new(), h_q.clone());
        while Rational::from(&hi - &lo) > tol {
            let mid = Rational::from(&lo + &hi) / 2u32;
            let trial = self.trial(p, (&x0, &k1, &local0, &inputs0), &mid);
            match trial {
                Ok((x, tab, now)) => match hit(&x, &now.reactions, &self.support) {
                    Some(g) => {
                        hi = mid;
                        guard = g.1;
                        (self.x, self.tab, self.now) = (x, tab, now);
                        let _ = g;
                    }
                    None => lo = mid,
                },
                // A failed evaluation inside the step (a fall there): the bracket keeps the
                // step's end, whose state is the one held.
                Err(_) => lo = mid,
            }
            let _ = &guard;
        }
        *local = Rational::from(&local0 + &hi);
        self.t = Rational::from(&t0 + &hi);
        let tf = secs(&self.t);
        if let contact::Guard::Gap(_) = guard {
            if let Err(why) = self.land(p, obs) {
                return Err(computation(self.plan, p, tf, WalkErrorCause::Contact(why)));
            }
        }
        if let Some(flow) = self.select(p, obs)? {
            return Ok(Some(flow));
        }
        Ok(self.contact_fall(p, obs))
    }

    /// The sampled controller's sample at the current time (spec/06 §6.14): τ of the law
    /// (Eq. 11, the exact force loop solved with the modes in force), held over the next
    /// step; when the new torque makes a guard negative, the modes are re-selected with it
    /// held. `Some(flow)` when the run stops.
    fn resample(&mut self, p: usize, obs: &mut dyn Observer<S>) -> Result<Option<Flow>, SimError> {
        let tf = secs(&self.t);
        self.inputs.tau = None;
        // The midpoint rule (§6.14): the feedforward τ_n of the step's midpoint t + h/2, the
        // feedback of the state measured at t against the program at t.
        let h = self.next_step();
        let local = Rational::from(&self.t - &self.plan.timeline.phases[p].start);
        let mid = S::from_rational(&(local + Rational::from(&h / 2u32)));
        let tau_mid = (self.controller.tables(p, &mid))
            .map_err(|e| computation(self.plan, p, tf, e))?
            .tau_n;
        let tau_now = std::mem::replace(&mut self.tab.tau_n, tau_mid);
        let now = (self.lp).evaluate(&self.tab, &self.support, &self.x, &self.inputs);
        self.tab.tau_n = tau_now;
        self.now = match self.settle(now, p, tf)? {
            Ok(now) => now,
            Err(why) => return Ok(Some(fall(obs, tf, why))),
        };
        self.now.delta_tau = self.now.tau.clone() - self.tab.tau_n.clone();
        self.inputs.tau = Some(self.now.tau.clone());
        self.ensure_admissible(p, obs)
    }

    /// The length of the step that starts now: [`Walker::segment`]'s equal split of what is
    /// left to the next breakpoint (at the phase's end, the bound h: the switch samples again).
    fn next_step(&self) -> Rational {
        let h_max = self.setup.step.rational();
        match self.upcoming.iter().find(|b| **b > self.t) {
            Some(b) => equal_steps(&Rational::from(b - &self.t), h_max).1,
            None => h_max.clone(),
        }
    }

    /// An RK4 step of `h` from a step's start (state, k1, local time, inputs), ending with the
    /// loop's evaluation there under the current support and inputs.
    #[allow(clippy::type_complexity)]
    fn trial(
        &self,
        p: usize,
        (x0, k1, local0, inputs0): (&PlantState<S>, &PlantState<S>, &Rational, &StepInputs<S>),
        h_q: &Rational,
    ) -> Result<(PlantState<S>, Tables<S>, LoopInstant<S>), &'static str> {
        let mid = S::from_rational(&(local0 + Rational::from(h_q / 2u32)));
        let fin = S::from_rational(&Rational::from(local0 + h_q));
        let tab_mid = self.controller.tables(p, &mid).map_err(|_| "tables")?;
        let tab_end = self.controller.tables(p, &fin).map_err(|_| "tables")?;
        let (lp, support) = (&self.lp, &self.support);
        let h = S::from_rational(h_q);
        let x = rk4_step(x0, &h, k1, |stage, xs| {
            let tb = if stage == 4 { &tab_end } else { &tab_mid };
            lp.evaluate(tb, support, xs, inputs0).map(|e| e.deriv)
        })?;
        let now = lp.evaluate(&tab_end, support, &x, &self.inputs)?;
        Ok((x, tab_end, now))
    }

    /// A point of a standing foot reached the ground (spec/06 §6.14): the plastic impact with
    /// friction into the unique admissible support, told as contact events with the impulse
    /// and the kinetic energy lost.
    fn land(&mut self, _p: usize, obs: &mut dyn Observer<S>) -> Result<(), String> {
        let sole = self.lp.sole.clone().expect("a unilateral plant");
        let plant = &self.lp.plant;
        let (post, yd, imp) =
            contact::select_impact(plant, &sole, &self.support, &self.x.y, &self.x.yd)?;
        let lost = (contact::kinetic_energy(plant, &self.x.y, &self.x.yd)
            - contact::kinetic_energy(plant, &self.x.y, &yd))
        .to_f64();
        let before = self.support.clone();
        self.x.yd = yd;
        self.support = post;
        self.tell_changes(&before, Some((&imp, lost)), false, obs);
        Ok(())
    }

    /// Re-selects the standing feet's modes at the current state (spec/06 §6.14): every
    /// candidate support evaluated with the loop, exactly one admissible; none or several is a
    /// computation failure naming the candidates. `Some(flow)` when the run stops.
    fn select(&mut self, p: usize, obs: &mut dyn Observer<S>) -> Result<Option<Flow>, SimError> {
        let sole = self.lp.sole.clone().expect("a unilateral plant");
        let tf = secs(&self.t);
        // A point on the ground that still approaches needs its impact first (§6.14).
        let x = &self.x;
        if contact::approaching(&self.lp.plant, &sole, &self.support, &x.y, &x.yd) {
            if let Err(why) = self.land(p, obs) {
                return Err(computation(self.plan, p, tf, WalkErrorCause::Contact(why)));
            }
        }
        let plant = &self.lp.plant;
        let mut fits = Vec::new();
        let mut tried = Vec::new();
        for cand in
            contact::candidate_supports(plant, &sole, &self.support, &self.x.y, &self.x.yd, true)
        {
            tried.push(cand.clone());
            if let Ok(now) = self.lp.evaluate(&self.tab, &cand, &self.x, &self.inputs) {
                if contact::admissible(
                    plant,
                    &sole,
                    &cand,
                    &self.x.y,
                    &self.x.yd,
                    &now.ydd,
                    &now.reactions,
                ) {
                    fits.push((cand, now));
                }
            }
        }
        let accelerations: Vec<&crate::model::Coords<S>> = fits.iter().map(|f| &f.1.ydd).collect();
        let best = {
            // Accelerations that differ by less than ε_v/h change no velocity by more than
            // the velocity tolerance within a step: one outcome (spec/06 §6.14).
            let tol = contact::vel_tol::<S>() / S::from_rational(self.setup.step.rational());
            let mass = crate::model::mass_matrix(plant, &self.x.y);
            contact::one_outcome_within(fits.iter().map(|f| &f.0), &accelerations, &mass, &tol)
        };
        let Some(best) = best else {
            let why = format!(
                "{} of {} candidate modes satisfy the complementarity conditions{}; the candidates{}",
                fits.len(),
                tried.len(),
                contact::describe_fits(fits.iter().map(|f| &f.0)),
                contact::describe_fits(tried.iter())
            );
            return Err(computation(self.plan, p, tf, WalkErrorCause::Contact(why)));
        };
        let (cand, now) = fits.swap_remove(best);
        let before = std::mem::replace(&mut self.support, cand);
        self.now = now;
        self.tell_changes(&before, None, false, obs);
        Ok(None)
    }

    /// Tells `obs` every standing foot whose mode changed from `before` to the current
    /// support (an impact's impulse and energy lost attached to the feet it landed).
    fn tell_changes(
        &self,
        before: &Support<S>,
        impact: Option<(&[Reaction<S>; 2], f64)>,
        planned: bool,
        obs: &mut dyn Observer<S>,
    ) {
        let sole = self.lp.sole.as_ref().expect("a unilateral plant");
        let kin = contact::kinematics(
            &self.lp.plant,
            sole,
            before,
            &crate::model::Trig::new(&self.x.y),
            &self.x.y,
            &self.x.yd,
        );
        for leg in crate::model::Leg::BOTH {
            let i = leg.index();
            if before.feet[i].is_none() || self.support.feet[i].is_none() {
                continue;
            }
            let (from, to) = (&before.modes[i], &self.support.modes[i]);
            if std::mem::discriminant(from) == std::mem::discriminant(to)
                && from.closed() == to.closed()
                && same_kind(from, to)
            {
                continue;
            }
            let slid = kin[i]
                .as_ref()
                .and_then(|k| contact::slide_distance(from, k));
            let slid = if matches!(to, FootMode::FlatSlide { .. } | FootMode::PivotSlide { .. }) {
                None
            } else {
                slid
            };
            obs.contact(&ContactEvent {
                t: secs(&self.t),
                leg: leg.name(),
                event: contact::event_name(from, to),
                from: from.describe(),
                to: to.describe(),
                planned,
                impulse: impact.map(|(imp, _)| super::events::f3(&imp[i])),
                energy_lost: impact.map(|(_, e)| e),
                slid,
            });
        }
    }

    /// The unilateral plant's falls (spec/06 §6.14): every standing foot open (the biped has
    /// lost its support), or a standing foot tilted more than 45° (it tipped over).
    fn contact_fall(&mut self, p: usize, obs: &mut dyn Observer<S>) -> Option<Flow> {
        let sole = self.lp.sole.as_ref()?;
        let tf = secs(&self.t);
        let standing: Vec<usize> = (0..2).filter(|i| self.support.feet[*i].is_some()).collect();
        // Every standing foot flat and sticking: held flat on the ground, neither fall can be.
        if self.support.all_flat() {
            return None;
        }
        let kin = contact::kinematics(
            &self.lp.plant,
            sole,
            &self.support,
            &crate::model::Trig::new(&self.x.y),
            &self.x.y,
            &self.x.yd,
        );
        // Airborne: every standing foot open and more than 1 cm up (a hop of an impact lands
        // again within microseconds and micrometres; the gait has no flight phase).
        let high = S::one() / S::from_int(100);
        let airborne = standing.iter().all(|i| {
            self.support.modes[*i] == FootMode::Open
                && kin[*i]
                    .as_ref()
                    .is_some_and(|k| k.points.iter().all(|pk| pk.gap > high))
        });
        if !standing.is_empty() && airborne {
            self.sample(p, obs);
            obs.row(&self.row(p));
            return Some(fall(
                obs,
                tf,
                "support lost: every standing foot is more than 1 cm above the ground".into(),
            ));
        }
        let quarter = S::pi() / S::from_int(4);
        for leg in crate::model::Leg::BOTH {
            if let Some(k) = &kin[leg.index()] {
                if k.tilt().abs() > quarter {
                    self.sample(p, obs);
                    obs.row(&self.row(p));
                    return Some(fall(
                        obs,
                        tf,
                        format!("the {} foot tipped over (tilted more than 45°)", leg.name()),
                    ));
                }
            }
        }
        None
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
                let mode = self.support.modes[other.index()].clone();
                obs.liftoff(&liftoff(&mut self.support, other, tf, reaction));
                if self.lp.sole.is_some() {
                    self.support.modes[other.index()] = FootMode::Flat;
                    obs.contact(&ContactEvent {
                        t: tf,
                        leg: other.name(),
                        event: "lifts off".into(),
                        from: mode.describe(),
                        to: FootMode::<S>::Open.describe(),
                        planned: true,
                        impulse: None,
                        energy_lost: None,
                        slid: None,
                    });
                }
            }
            PhaseKind::Single => {
                let progs = &self.plan.programs;
                let nominal_fp = if last {
                    // The stop step's swing ends at its lift footprint + 2s.
                    progs[p].ankles[other.index()].clone() + progs[p].stride.clone()
                } else {
                    progs[p + 1].ankles[other.index()].clone()
                };
                let before = self.support.clone();
                // The energy the impact takes is measured at the placed configuration.
                let ke = self.lp.sole.as_ref().map(|_| self.x.yd.clone());
                let (plant, support, x) = (&self.lp.plant, &mut self.support, &mut self.x);
                let sole = self.lp.sole.as_ref();
                match touchdown(plant, support, x, (other, tf), &nominal_fp, sole) {
                    Ok(td) => {
                        self.reselect = self.lp.sole.is_some()
                            && self.support.modes[other.index()] == FootMode::Open;
                        obs.touchdown(&td);
                        if let Some(yd) = ke {
                            let ke = contact::kinetic_energy(&self.lp.plant, &self.x.y, &yd);
                            self.tell_touchdown(&before, &td, ke.to_f64(), obs);
                        }
                    }
                    Err(why) if self.lp.sole.is_some() && why.contains("candidate impacts") => {
                        let cause = WalkErrorCause::Contact(why);
                        return Err(computation(self.plan, p, tf, cause));
                    }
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
        self.upcoming = self.marks(p);
        if self.sampled {
            // A switch is a control sample of the sampled controller (§6.14).
            if let Some(flow) = self.resample(p, obs)? {
                return Ok(flow);
            }
        } else {
            let now = (self.lp).evaluate(&self.tab, &self.support, &self.x, &self.inputs);
            self.now = match self.settle(now, p, tf)? {
                Ok(now) => now,
                Err(why) => return Ok(fall(obs, tf, why)),
            };
            if let Some(flow) = self.ensure_admissible(p, obs)? {
                return Ok(flow);
            }
        }
        self.sample(p, obs);
        obs.row(&self.row(p));
        Ok(Flow::Go)
    }

    /// The unilateral plant at a switch or the start (spec/06 §6.14): when the modes in force
    /// violate a guard at this very instant (the new phase's program asks what the feet
    /// cannot give), they are re-selected here.
    fn ensure_admissible(
        &mut self,
        p: usize,
        obs: &mut dyn Observer<S>,
    ) -> Result<Option<Flow>, SimError> {
        let Some(sole) = self.lp.sole.clone() else {
            return Ok(None);
        };
        let (x, r) = (&self.x, &self.now.reactions);
        let reselect = std::mem::take(&mut self.reselect);
        if !reselect
            && contact::violated(&self.lp.plant, &sole, &self.support, &x.y, &x.yd, r).is_none()
        {
            return Ok(None);
        }
        if let Some(flow) = self.select(p, obs)? {
            return Ok(Some(flow));
        }
        Ok(self.contact_fall(p, obs))
    }

    /// The touchdown's contact events (spec/06 §6.14): the landing foot (planned when it
    /// lands flat and sticking) with the impulse and the kinetic energy the impact took
    /// (`ke` before it), and any other foot the impact moved to another mode.
    fn tell_touchdown(
        &self,
        before: &Support<S>,
        td: &super::events::TouchdownRecord,
        ke: f64,
        obs: &mut dyn Observer<S>,
    ) {
        let lost = ke - contact::kinetic_energy(&self.lp.plant, &self.x.y, &self.x.yd).to_f64();
        let w = crate::model::Leg::BOTH
            .into_iter()
            .find(|l| l.name() == td.leg)
            .expect("the landing leg");
        let mode = &self.support.modes[w.index()];
        obs.contact(&ContactEvent {
            t: td.t,
            leg: td.leg,
            event: "touches down".into(),
            from: FootMode::<S>::Open.describe(),
            to: mode.describe(),
            planned: *mode == FootMode::Flat,
            impulse: Some(td.impulse),
            energy_lost: Some(lost),
            slid: None,
        });
        self.tell_changes(before, None, false, obs);
    }
}

/// The most contact events a run locates (spec/06 §6.14): beyond, the modes chatter — an
/// accumulation of events (Zeno) the event-driven plant cannot pass — and the run fails as a
/// computation (exit 3) instead of creeping on by 2⁻⁴⁰ s. The nominal walks take ≤ 150.
const MAX_EVENTS: usize = 5000;

/// A step's start: its state, k1, local time, time and inputs.
type StepStart<S> = (
    PlantState<S>,
    PlantState<S>,
    Rational,
    Rational,
    StepInputs<S>,
);

/// Whether two modes are the same kind (the same closed points, the same slide direction).
fn same_kind<S: Real>(a: &FootMode<S>, b: &FootMode<S>) -> bool {
    match (a, b) {
        (FootMode::FlatSlide { sigma: s, .. }, FootMode::FlatSlide { sigma: t, .. }) => s == t,
        (FootMode::PivotSlide { sigma: s, .. }, FootMode::PivotSlide { sigma: t, .. }) => s == t,
        _ => true,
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

/// The split of an interval of `len` into n = max(1, ⌈len/h_max⌉) equal steps, and their
/// length (spec/06 §6.8): the steps `Walker::segment` takes, and the step the sampled
/// controller's midpoint rule looks ahead by (§6.14).
fn equal_steps(len: &Rational, h_max: &Rational) -> (Integer, Rational) {
    let n = Integer::from(Rational::from(len / h_max).ceil_ref()).max(Integer::from(1));
    let h = Rational::from(len / &n);
    (n, h)
}
