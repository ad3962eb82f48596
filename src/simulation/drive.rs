//! A driver of the unilateral plant without the walk (spec/06-feedback-and-simulation.md
//! §6.15): a state (y, ẏ), a support with its contact modes, a law giving the torques τ and an
//! external generalized force at each instant, and the plant of §6.14 integrated by RK4 with
//! its events — a guard's sign change located by bisection of the step in exact rationals to
//! [`contact::event_tolerance`], an impact by `contact::select_impact`, the modes
//! re-selected by exact enumeration (`contact::candidate_supports`,
//! `contact::admissible`, `contact::one_outcome`). It reuses the contact law's own
//! functions and adds none: the tests of the contact laws (`tests/certify_contact_laws.rs`)
//! drive the plant with their own torques and initial states through it. Generic over
//! [`Real`].

use super::contact::{self, Guard, Sole};
use super::integrator::{rk4_step, OdeState};
use super::plant::{FootMode, Support};
use crate::linalg::{Lu, Singular};
use crate::model::{input_matrix, Coords, Leg, Model, Reaction, Torques, K};
use crate::scalar::Real;
use nalgebra::SMatrix;
use rug::Rational;

/// The plant: the biped's parameters, its sole and ground, the Baumgarte rate α (1/s) of the
/// closed contact rows (spec/06 §6.7).
#[derive(Clone, Debug)]
pub struct Plant<S: Real> {
    /// The biped.
    pub model: Model<S>,
    /// Sole and friction.
    pub sole: Sole<S>,
    /// Baumgarte rate α, 1/s.
    pub alpha: S,
}

/// What acts on the plant at an instant besides gravity and the ground: the joint torques τ
/// and an external generalized force (spec/06 §6.7: h + f_ext + Bᵀτ).
#[derive(Clone, Debug)]
pub struct Inputs<S: Real> {
    /// Joint torques τ, N·m.
    pub tau: Torques<S>,
    /// External generalized force.
    pub f_ext: Coords<S>,
}

/// The law of the inputs: (plant, the support whose response is asked, t, y, ẏ) → inputs.
/// It is asked for every candidate support of a mode selection, so a law may depend on the
/// mode (a joint lock, [`hold_joints`]).
pub type Law<'a, S> = dyn FnMut(&Plant<S>, &Support<S>, &S, &Coords<S>, &Coords<S>) -> Result<Inputs<S>, Singular>
    + 'a;

/// What a run tells after every step: (t, state, support, the evaluation there).
pub type OnStep<'a, S> = dyn FnMut(&Rational, &State<S>, &Support<S>, &Instant<S>) + 'a;

/// The integrator's state: y, ẏ.
#[derive(Clone, Debug)]
pub struct State<S: Real> {
    /// Coordinates y.
    pub y: Coords<S>,
    /// Velocities ẏ.
    pub yd: Coords<S>,
}

impl<S: Real> OdeState<S> for State<S> {
    fn add_scaled(&self, k: &S, d: &Self) -> Self {
        State {
            y: self.y.clone() + d.y.clone() * k.clone(),
            yd: self.yd.clone() + d.yd.clone() * k.clone(),
        }
    }
}

/// The plant at one instant: its inputs, ÿ and the ankle wrench [F_x, F_y, M] of each standing
/// foot (§6.14; zero for a free foot).
#[derive(Clone, Debug)]
pub struct Instant<S: Real> {
    /// The law's inputs.
    pub inputs: Inputs<S>,
    /// ÿ.
    pub ydd: Coords<S>,
    /// Ankle wrench per leg.
    pub reactions: [Reaction<S>; 2],
}

impl<S: Real> Instant<S> {
    fn deriv(&self, x: &State<S>) -> State<S> {
        State {
            y: x.yd.clone(),
            yd: self.ydd.clone(),
        }
    }
}

/// The plant's response at (t, x) under `support` (spec/06 §6.14, `respond_contact`).
pub fn evaluate<S: Real>(
    plant: &Plant<S>,
    law: &mut Law<'_, S>,
    support: &Support<S>,
    t: &S,
    x: &State<S>,
) -> Result<Instant<S>, Singular> {
    let inputs = law(plant, support, t, &x.y, &x.yd)?;
    let r = contact::respond_contact(
        &plant.model,
        &plant.sole,
        support,
        &x.y,
        &x.yd,
        &inputs.f_ext,
        &plant.alpha,
        &inputs.tau,
        None,
    )?;
    Ok(Instant {
        inputs,
        ydd: r.ydd,
        reactions: r.lambda,
    })
}

/// The torques that give the relative joint accelerations B ÿ = `target` under `support` with
/// the external force `f_ext` (ÿ is affine in τ: the response at τ = 0 and along the six
/// joints, two solves of three directions): with target = −K_p(B y − q₀) − K_d B ẏ the joints
/// are held at q₀, and the biped moves as one rigid body (a locked-joint model).
pub fn hold_joints<S: Real>(
    plant: &Plant<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    f_ext: &Coords<S>,
    target: &Torques<S>,
) -> Result<Torques<S>, Singular> {
    let b = input_matrix::<S>();
    let zero = Torques::<S>::zeros();
    let mut a = SMatrix::<S, K, K>::zeros();
    let mut free = Coords::<S>::zeros();
    for half in 0..2 {
        let g = SMatrix::<S, K, 3>::from_fn(|r, c| {
            if r == 3 * half + c {
                S::one()
            } else {
                S::zero()
            }
        });
        let (m, s) = (&plant.model, &plant.sole);
        let r =
            contact::respond_contact(m, s, support, y, yd, f_ext, &plant.alpha, &zero, Some(&g))?;
        a.fixed_view_mut::<K, 3>(0, 3 * half)
            .copy_from(&(b.clone() * r.ydd_dirs));
        free = r.ydd;
    }
    let rhs = target.clone() - b * free;
    Ok(Lu::new(a)?.solve(&rhs))
}

/// One RK4 step of `h` from (t, x) under `support` (`k1`: the evaluation at its start), and
/// the evaluation at its end.
pub fn step<S: Real>(
    plant: &Plant<S>,
    law: &mut Law<'_, S>,
    support: &Support<S>,
    (t, x, k1): (&Rational, &State<S>, &Instant<S>),
    h: &Rational,
) -> Result<(State<S>, Instant<S>), Singular> {
    let mid = S::from_rational(&(t + Rational::from(h / 2u32)));
    let end = S::from_rational(&Rational::from(t + h));
    let x1 = rk4_step(x, &S::from_rational(h), &k1.deriv(x), |stage, xs| {
        let ts = if stage == 4 { &end } else { &mid };
        evaluate(plant, law, support, ts, xs).map(|e| e.deriv(xs))
    })?;
    let now = evaluate(plant, law, support, &end, &x1)?;
    Ok((x1, now))
}

/// What happened to the contacts during a run.
#[derive(Clone, Debug)]
pub enum Event<S: Real> {
    /// A foot changed mode at a guard's event (or at the start): `guard` is the one that
    /// fired (`None` at the start or after an impact).
    Mode {
        /// Time, s.
        t: Rational,
        /// The foot.
        leg: Leg,
        /// Its mode before.
        from: FootMode<S>,
        /// Its mode after.
        to: FootMode<S>,
        /// The guard that fired.
        guard: Option<Guard>,
    },
    /// A point landed: the plastic impact with friction (§6.14).
    Impact {
        /// Time, s.
        t: Rational,
        /// The configuration.
        y: Coords<S>,
        /// ẏ before.
        yd_minus: Coords<S>,
        /// ẏ after.
        yd_plus: Coords<S>,
        /// The ankle-wrench impulse per leg [Λ_x, Λ_y, Λ_M].
        impulse: [Reaction<S>; 2],
        /// The support before.
        before: Support<S>,
        /// The support after.
        after: Support<S>,
    },
}

impl<S: Real> Event<S> {
    /// Its time.
    pub fn t(&self) -> &Rational {
        match self {
            Event::Mode { t, .. } | Event::Impact { t, .. } => t,
        }
    }
}

/// The end of a run: its time, state, support, the last evaluation and every event.
#[derive(Clone, Debug)]
pub struct Run<S: Real> {
    /// Time, s.
    pub t: Rational,
    /// State.
    pub x: State<S>,
    /// Support.
    pub support: Support<S>,
    /// The evaluation at `t`.
    pub now: Instant<S>,
    /// The contact events, in time order.
    pub events: Vec<Event<S>>,
}

/// A run that stopped before its end: why, when, and the events until then.
#[derive(Clone, Debug)]
pub struct Stop<S: Real> {
    /// The reason (a singular solve, no or several admissible modes, too many events).
    pub why: String,
    /// Time, s.
    pub t: Rational,
    /// The contact events before the stop, in time order.
    pub events: Vec<Event<S>>,
}

/// At most this many located events in a run: more is a Zeno-like chatter, reported, not
/// followed.
const MAX_EVENTS: usize = 1000;

/// Runs the plant from (0, `x0`) with `support0` to `t_end` in steps of at most `h_max`
/// (exact rationals; after an event the step restarts there). `events = false`: the
/// support's rows are kept whatever their forces (the bilateral plant, when every foot is
/// flat); `true`: the unilateral plant of §6.14. `on_step` sees the state after every step
/// (and at the start and after each event). A [`Stop`] with the events so far: a singular
/// solve, no or several admissible modes (the contact law's message), more than 1000 located
/// events.
#[allow(clippy::too_many_arguments)]
pub fn run<S: Real>(
    plant: &Plant<S>,
    law: &mut Law<'_, S>,
    x0: State<S>,
    support0: Support<S>,
    t_end: &Rational,
    h_max: &Rational,
    events: bool,
    on_step: &mut OnStep<'_, S>,
) -> Result<Run<S>, Box<Stop<S>>> {
    let now = evaluate(plant, law, &support0, &S::zero(), &x0).map_err(|e| {
        Box::new(Stop {
            why: format!("singular plant solve: {e}"),
            t: Rational::new(),
            events: Vec::new(),
        })
    })?;
    let mut r = Run {
        t: Rational::new(),
        x: x0,
        support: support0,
        now,
        events: Vec::new(),
    };
    let stop = |r: &mut Run<S>, why: String| {
        Box::new(Stop {
            why,
            t: r.t.clone(),
            events: std::mem::take(&mut r.events),
        })
    };
    match go(plant, law, &mut r, t_end, h_max, events, on_step) {
        Ok(()) => Ok(r),
        Err(why) => Err(stop(&mut r, why)),
    }
}

/// The body of [`run`]: `r` from its start to `t_end`.
fn go<S: Real>(
    plant: &Plant<S>,
    law: &mut Law<'_, S>,
    r: &mut Run<S>,
    t_end: &Rational,
    h_max: &Rational,
    events: bool,
    on_step: &mut OnStep<'_, S>,
) -> Result<(), String> {
    let sing = |e: Singular| format!("singular plant solve: {e}");
    if let Some(g) = if events { violated(plant, r) } else { None } {
        select(plant, law, r, Some(g))?;
    }
    on_step(&r.t, &r.x, &r.support, &r.now);
    let tol = contact::event_tolerance(S::bits());
    let mut located = 0usize;
    while r.t < *t_end {
        let rest = Rational::from(t_end - &r.t);
        let h = if rest < *h_max { rest } else { h_max.clone() };
        let (x, now) = step(plant, law, &r.support, (&r.t, &r.x, &r.now), &h).map_err(sing)?;
        let mut trial = Run {
            t: Rational::from(&r.t + &h),
            x,
            now,
            support: r.support.clone(),
            events: Vec::new(),
        };
        let Some(mut guard) = (if events {
            violated(plant, &trial)
        } else {
            None
        }) else {
            (r.t, r.x, r.now) = (trial.t, trial.x, trial.now);
            on_step(&r.t, &r.x, &r.support, &r.now);
            continue;
        };
        // Bisection of the step's length: `hi` always has the guard negative.
        let (mut lo, mut hi) = (Rational::new(), h);
        while Rational::from(&hi - &lo) > tol {
            let mid = Rational::from(&lo + &hi) / 2u32;
            let (x, now) =
                step(plant, law, &r.support, (&r.t, &r.x, &r.now), &mid).map_err(sing)?;
            let at = Run {
                t: Rational::from(&r.t + &mid),
                x,
                now,
                support: r.support.clone(),
                events: Vec::new(),
            };
            match violated(plant, &at) {
                Some(g) => {
                    (hi, guard) = (mid, g);
                    trial = at;
                }
                None => lo = mid,
            }
        }
        (r.t, r.x, r.now) = (trial.t, trial.x, trial.now);
        if let Guard::Gap(_) = guard {
            let (m, s) = (&plant.model, &plant.sole);
            let (post, yd_plus, impulse) =
                contact::select_impact(m, s, &r.support, &r.x.y, &r.x.yd)?;
            r.events.push(Event::Impact {
                t: r.t.clone(),
                y: r.x.y.clone(),
                yd_minus: r.x.yd.clone(),
                yd_plus: yd_plus.clone(),
                impulse,
                before: r.support.clone(),
                after: post.clone(),
            });
            r.x.yd = yd_plus;
            r.support = post;
            let ts = S::from_rational(&r.t);
            r.now = evaluate(plant, law, &r.support, &ts, &r.x).map_err(sing)?;
            select(plant, law, r, None)?;
        } else {
            select(plant, law, r, Some(guard))?;
        }
        // Counted per located event, changed mode or not: a selection that keeps a mode whose
        // guard stays negative would otherwise restart the step 2⁻⁴⁰ s later forever.
        located += 1;
        if located > MAX_EVENTS {
            return Err(format!(
                "more than {MAX_EVENTS} located contact events by t = {}",
                r.t.to_f64()
            ));
        }
        on_step(&r.t, &r.x, &r.support, &r.now);
    }
    Ok(())
}

/// The first negative guard of the run's support at its state (`contact::violated`).
fn violated<S: Real>(plant: &Plant<S>, r: &Run<S>) -> Option<Guard> {
    let (m, s, x) = (&plant.model, &plant.sole, &r.x);
    contact::violated(m, s, &r.support, &x.y, &x.yd, &r.now.reactions).map(|(_, g)| g)
}

/// The mode selection of §6.14 at the run's state, with the law: every candidate support
/// evaluated, the admissible ones one outcome; the changed feet recorded as events.
fn select<S: Real>(
    plant: &Plant<S>,
    law: &mut Law<'_, S>,
    r: &mut Run<S>,
    guard: Option<Guard>,
) -> Result<(), String> {
    let (m, s, x) = (&plant.model, &plant.sole, &r.x);
    let ts = S::from_rational(&r.t);
    let mut fits = Vec::new();
    let cands = contact::candidate_supports(m, s, &r.support, &x.y, &x.yd, true);
    for cand in &cands {
        if let Ok(now) = evaluate(plant, law, cand, &ts, x) {
            if contact::admissible(m, s, cand, &x.y, &x.yd, &now.ydd, &now.reactions) {
                fits.push((cand.clone(), now));
            }
        }
    }
    let acc: Vec<&Coords<S>> = fits.iter().map(|f| &f.1.ydd).collect();
    let Some(best) = contact::one_outcome(fits.iter().map(|f| &f.0), &acc) else {
        return Err(format!(
            "t = {}: {} of {} candidate modes are admissible{}",
            r.t.to_f64(),
            fits.len(),
            cands.len(),
            contact::describe_fits(fits.iter().map(|f| &f.0))
        ));
    };
    let (cand, now) = fits.swap_remove(best);
    for leg in Leg::BOTH {
        let i = leg.index();
        let (from, to) = (&r.support.modes[i], &cand.modes[i]);
        let moved = from.closed() != to.closed() || from.sigma() != to.sigma();
        if r.support.feet[i].is_some() && moved {
            r.events.push(Event::Mode {
                t: r.t.clone(),
                leg,
                from: from.clone(),
                to: to.clone(),
                guard,
            });
        }
    }
    r.support = cand;
    r.now = now;
    Ok(())
}
