//! Checks of a [`Setup`] before any computation (spec/06-feedback-and-simulation.md §6.6,
//! §6.8): the step and the output interval, the Baumgarte rate, the gains and the
//! perturbation, every rate of the loop against the largest step the integrator takes, and
//! the work of a run at high precision. Each problem names the run parameters it is about
//! ([`RunParam`]); the caller words them.

use super::contact::MIN_SOLE;
use super::setup::{plant_model, Part, Problem, RunParam, Setup, SimError};
use crate::config::{Config, Section};
use crate::feedback::ForceTarget;
use crate::force_program::ForceProgramKind;
use crate::model::{ContactLaw, DEFAULT_SOLE};
use crate::program::{PhaseKind, Timeline};
use crate::scalar::{Decimal, Real};
use crate::validation::parameters::section_problems;
use rug::{Integer, Rational};
use std::fmt;

/// Largest number of integrator steps a run may take (a resource limit: ~1 minute in f64).
pub const MAX_STEPS: f64 = 1e7;

/// CPU time of one closed-loop RK4 step in f64, s (spec/06 §6.8).
const F64_STEP_SECONDS: f64 = 9.4e-6;

/// The largest step h* the integrator takes (spec/06 §6.8): every interval [a, b] between
/// breakpoints (phase switches, output instants i·dt, push edges) is split into
/// ⌈(b − a)/h⌉ equal steps, so h* is the largest (b − a)/⌈(b − a)/h⌉ over the intervals —
/// found exactly from the few irregular intervals next to the switches and push edges that
/// are not output instants, and the regular interval dt, without enumerating the rows.
pub fn largest_step(setup: &Setup, timeline: &Timeline) -> Rational {
    let dt = setup.dt.rational();
    let h = setup.step.rational();
    let step_of = |len: &Rational| {
        let n = Integer::from(Rational::from(len / h).ceil_ref()).max(Integer::from(1));
        Rational::from(len / n)
    };
    let on_grid = |t: &Rational| Rational::from(t / dt).is_integer();
    let push = setup.perturbation.push_window(&timeline.end());
    let mut largest = Rational::new();
    for phase in &timeline.phases {
        let (start, end) = (phase.start.clone(), phase.end());
        let mut points = vec![start.clone(), end.clone()];
        if let Some((on, off)) = &push {
            points.extend(
                [on, off]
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
                let g = Rational::from(dt * k);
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
            largest = largest.max(step_of(&len));
        }
    }
    largest
}

/// The fastest rates of the plant's own dynamics, 1/s, with what sets each (spec/06 §6.8):
/// gravity — the pendulum √(m g c/J) of each link about its proximal joint and the inverted
/// pendulum √(g/h0) of the whole biped — and motion — the velocity terms of h(ẏ, y) are
/// quadratic in the angular rates, so their rate is the largest angular rate, about the
/// swing ankle's peak speed 3.75 s/T over the shorter link (spec/02 §2.8; v0 in DS).
pub fn dynamics_rates(setup: &Setup, timeline: &Timeline) -> [(f64, String); 2] {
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

fn text(s: String) -> Part {
    Part::Text(s)
}

/// "step 0.004 s, dt 0.01 s": where the integrator's largest step comes from.
fn step_source(setup: &Setup) -> Vec<Part> {
    vec![
        Part::Param(RunParam::Step),
        text(format!(" {} s, ", setup.step)),
        Part::Param(RunParam::Dt),
        text(format!(" {} s", setup.dt)),
    ]
}

/// A message with the step's source between `before` and `after`.
fn around_step(setup: &Setup, before: String, after: String) -> Problem {
    let mut parts = vec![text(before)];
    parts.extend(step_source(setup));
    parts.push(text(after));
    Problem(parts)
}

/// The problems of the step, dt and Baumgarte rate on their own, and the largest step taken
/// with its timeline when they allow one (a bad step or dt would only repeat its message).
fn step_problems(setup: &Setup, problems: &mut Vec<Problem>) -> Option<(Timeline, Rational)> {
    let step_ok = *setup.step.rational() > 0 && *setup.step.rational() <= Rational::from((1, 20));
    if !step_ok {
        problems.push(Problem(vec![
            Part::Param(RunParam::Step),
            text(format!(" {} s must be in (0, 0.05]", setup.step)),
        ]));
    }
    let dt_ok = *setup.dt.rational() > 0;
    if !dt_ok {
        problems.push(Problem(vec![
            Part::Param(RunParam::Dt),
            text(format!(" {} s must be > 0", setup.dt)),
        ]));
    }
    if *setup.baumgarte.rational() < 0 {
        problems.push(Problem::text(format!(
            "baumgarte = {} /s must be ≥ 0",
            setup.baumgarte
        )));
    }
    // The step count is arithmetic (GaitSpec::end): a walk too long to integrate is refused
    // before its timeline is laid out.
    let walkable = *setup.gait.v0.rational() > 0 && setup.gait.steps >= 2;
    let steps = if step_ok && walkable {
        f64::from_rational(&setup.gait.end()) / setup.step.to_f64()
    } else {
        0.0
    };
    if steps > MAX_STEPS {
        problems.push(Problem(vec![
            Part::Param(RunParam::Step),
            text(format!(
                " {} s would take about {steps:.0} integrator steps, over the limit of {MAX_STEPS:.0}",
                setup.step
            )),
        ]));
    }
    (step_ok && dt_ok && walkable && steps <= MAX_STEPS).then(|| {
        let timeline = Timeline::new(&setup.gait);
        let h = largest_step(setup, &timeline);
        (timeline, h)
    })
}

/// The Baumgarte rate and the dynamics' own rates against the largest step `h`.
fn rate_problems(setup: &Setup, timeline: &Timeline, h: &Rational) -> Vec<Problem> {
    let mut problems = Vec::new();
    let describe = describer(setup);
    let alpha = setup.baumgarte.rational();
    let hf = f64::from_rational(h);
    if *alpha >= 0 && Rational::from(alpha * h) > 1 {
        problems.push(around_step(
            setup,
            format!(
                "baumgarte = {} /s is too fast for the integrator's largest step h = {hf:.6} s (",
                setup.baumgarte
            ),
            "): need baumgarte·h ≤ 1".into(),
        ));
    }
    for (rate, what) in dynamics_rates(setup, timeline) {
        // A NaN rate (a model that passed its own checks cannot give one) is refused too.
        if (rate * hf).is_nan() || rate * hf > 1.0 {
            let mut p = around_step(
                setup,
                format!("the integrator's largest step h = {hf:.6} s ("),
                format!(
                    ") is too long for the dynamics' time scale: {what} is a rate of \
                     {rate:.4e} /s and RK4 needs rate·h ≤ 1 (here {:.4e}); lower ",
                    rate * hf
                ),
            );
            p.0.push(Part::Param(RunParam::Step));
            p.0.push(text(format!(
                " below {:.4e} s, or {} or {}",
                1.0 / rate,
                describe("g", &setup.model.g),
                describe("v0", &setup.gait.v0),
            )));
            problems.push(p);
        }
    }
    problems
}

/// Names a key where it was set (`my.toml:3: K_f = -0.99`), or `feedback.K_f = -0.99` for a
/// setup built in code.
fn describer(setup: &Setup) -> impl Fn(&str, &dyn fmt::Display) -> String + '_ {
    move |key, value| match &setup.sources {
        Some(sources) => sources.describe(key, value),
        None => {
            let section = crate::config::param(key).map_or("", |p| p.section.name());
            format!("{section}.{key} = {value}")
        }
    }
}

/// The unilateral plant's sole (spec/06 §6.14): heel + toe > 0 (a point foot cannot stand on
/// a ground that only pushes) and at least [`MIN_SOLE`] (the event tolerance must resolve its
/// tilt); each side left out of `[foot]` takes [`DEFAULT_SOLE`]'s value.
fn sole_problems(
    setup: &Setup,
    describe: &dyn Fn(&str, &dyn fmt::Display) -> String,
) -> Vec<String> {
    if setup.contact != ContactLaw::Unilateral {
        return Vec::new();
    }
    let side =
        |v: &Option<Decimal>, d: &str| v.clone().unwrap_or_else(|| d.parse().expect("literal"));
    let heel = side(&setup.foot.heel, DEFAULT_SOLE.0);
    let toe = side(&setup.foot.toe, DEFAULT_SOLE.1);
    let len = Rational::from(heel.rational() + toe.rational());
    let min: Decimal = MIN_SOLE.parse().expect("literal");
    let both = format!("{} and {}", describe("heel", &heel), describe("toe", &toe));
    if len == 0 {
        vec![format!(
            "{both}: the unilateral plant ([plant] contact = \"unilateral\") needs a sole, heel + toe > 0 m (a point foot cannot stand on a ground that only pushes)"
        )]
    } else if len < *min.rational() {
        vec![format!(
            "{both}: the sole heel + toe must be at least {MIN_SOLE} m for the unilateral plant (its contact tolerance is 1e-6 m, spec/06 6.14)"
        )]
    } else {
        Vec::new()
    }
}

/// Checks a setup before any computation (one problem per line, all of them): the step and
/// dt, the Baumgarte rate, the gains (when used) and the perturbation, each rate of the loop
/// against the largest step the integrator takes ([`largest_step`]), and that step against
/// the dynamics' own time scale ([`dynamics_rates`]).
pub fn validate_setup(setup: &Setup) -> Result<(), SimError> {
    let mut problems = Vec::new();
    let taken = step_problems(setup, &mut problems);
    if let Some((timeline, h)) = &taken {
        problems.extend(rate_problems(setup, timeline, h));
    }
    let describe = describer(setup);
    // The keys' ranges are the parameter table's, checked here on values set in code.
    let values = Config {
        feedback: setup.gains.clone(),
        perturbation: setup.perturbation.clone(),
        ..Config::default()
    };
    // The gains only when they are used (feedback on).
    if setup.feedback {
        let mut own = section_problems(&values, Section::Feedback, &describe);
        own.extend(setup.gains.problems(&|k: &str, v: &Decimal| describe(k, v)));
        if own.is_empty() {
            if let Some((_, h)) = &taken {
                let gains = &setup.gains;
                problems.extend(
                    (gains.step_problems(h, &|k: &str, v: &Decimal| describe(k, v)))
                        .into_iter()
                        .map(|a| around_step(setup, a.before, a.after)),
                );
            }
        }
        problems.extend(own.into_iter().map(Problem::text));
        if setup.gains.force_target == ForceTarget::Wrench
            && setup.gait.force.kind != ForceProgramKind::ZmpBlend
        {
            problems.push(Problem::text(format!(
                "{}: the wrench target is the ZMP blend's share of the whole-body wrench, it needs \
                 [gait] force_program = \"zmp-blend\", not {} (spec/06 6.16)",
                describe("force_target", &"\"wrench\""),
                describe("force_program", &format!("\"{}\"", setup.gait.force.kind.name())),
            )));
        }
    }
    let perturbation = section_problems(&values, Section::Perturbation, &describe);
    problems.extend(perturbation.into_iter().map(Problem::text));
    problems.extend(
        sole_problems(setup, &describe)
            .into_iter()
            .map(Problem::text),
    );
    if problems.is_empty() {
        Ok(())
    } else {
        Err(SimError::Invalid(problems))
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
    let timeline = Timeline::new(&setup.gait);
    let steps =
        f64::from_rational(&timeline.end()) / f64::from_rational(&largest_step(setup, &timeline));
    let work = steps * mpfr_step_cost(bits);
    if work > MAX_STEPS {
        return Err(SimError::Invalid(vec![Problem(vec![
            Part::Param(RunParam::Precision),
            text(format!(
                " {bits}: about {steps:.0} integrator steps at {:.1} ms each would take \
                 about {:.0} s of CPU ({work:.2e} f64 steps), over the limit of {MAX_STEPS:.0} f64 \
                 steps (about {:.0} s): use fewer bits, fewer ",
                mpfr_step_cost(bits) * F64_STEP_SECONDS * 1e3,
                work * F64_STEP_SECONDS,
                MAX_STEPS * F64_STEP_SECONDS,
            )),
            Part::Param(RunParam::Steps),
            text(" or a longer ".into()),
            Part::Param(RunParam::Step),
        ])]));
    }
    Ok(())
}
