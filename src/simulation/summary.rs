//! What a closed-loop run measured (spec/06-feedback-and-simulation.md §6.12): every touchdown
//! and lift-off, and per step the largest program error, force error, torque correction and
//! tracking error, the smallest vertical reaction and the largest friction ratio; whether the
//! biped fell; the end state against the nominal. Values are f64 (reports only).

use super::closed_loop::{Eval, Setup};
use crate::model::{Coords, Leg};
use crate::program::{PhaseKind, Timeline};
use crate::scalar::Real;
use serde::Serialize;
use std::io::{self, Write};

/// A touchdown: the gap the placement closed and the plastic impact (spec/06 §6.10).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Touchdown {
    /// Walk time, s.
    pub t: f64,
    /// The leg.
    pub leg: &'static str,
    /// Ankle height above the ground just before, m (closed by the placement).
    pub gap_height: f64,
    /// Foot angle θ_i3 − π/2 just before, rad (closed by the placement).
    pub gap_angle: f64,
    /// Largest change of θ_i1, θ_i2 made by the placement, rad.
    pub joint_change: f64,
    /// Where the foot landed relative to the nominal footprint, m.
    pub footprint_shift: f64,
    /// Impulse on the landing foot [Λ_x N·s, Λ_y N·s, Λ_M N·m·s].
    pub impulse: [f64; 3],
    /// Impulse on the other (already standing) foot.
    pub other_impulse: [f64; 3],
    /// max |ẏ⁺ − ẏ⁻|, m/s or rad/s.
    pub velocity_jump: f64,
    /// The landing foot's vertical impulse is < 0: the ground would have to pull it.
    pub ground_pulls: bool,
    /// The other foot's vertical impulse is < 0 (the impact would lift it).
    pub other_pulls: bool,
}

/// A lift-off: the managed leg's reaction just before (the force program wants 0).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Liftoff {
    /// Walk time, s.
    pub t: f64,
    /// The leg.
    pub leg: &'static str,
    /// [F_x N, F_y N, M N·m] at the left limit.
    pub reaction: [f64; 3],
}

/// A touchdown or a lift-off.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// A foot touched down.
    Touchdown(Touchdown),
    /// A foot lifted off.
    Liftoff(Liftoff),
}

/// Why and when the run stopped early.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fall {
    /// Walk time, s.
    pub t: f64,
    /// Why.
    pub reason: String,
}

/// The plant at the end of the walk against the nominal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EndState {
    /// max |y − y_n|, m or rad.
    pub y_error: f64,
    /// max |ẏ − ẏ_n| (after the final touchdown), m/s or rad/s.
    pub yd_error: f64,
    /// x_H − x_Hn, m.
    pub hip_x_error: f64,
}

/// One step: SS_k, its touchdown, and the DS_{k+1} that follows with its lift-off.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    /// Step number, from 0.
    pub step: u32,
    /// Step start, s.
    pub start: f64,
    /// Step end, s.
    pub end: f64,
    /// The step's touchdown, if any.
    pub touchdown: Option<Touchdown>,
    /// The step's lift-off, if any.
    pub liftoff: Option<Liftoff>,
    /// max |φ*| (true state), m or rad. The figures of a step are `None` (JSON `null`, "—" in
    /// Markdown) when the run never reached the step (it fell before).
    pub max_phi_star: Option<f64>,
    /// max |λ_b − λ_bn| (components in N or N·m), in the DS of the step.
    pub max_delta_lambda: Option<f64>,
    /// max |Δτ|, N·m.
    pub max_delta_tau: Option<f64>,
    /// max |y − y_n|, m or rad.
    pub max_y_error: Option<f64>,
    /// min F_y over the feet on the ground, N (< 0: the ground would pull).
    pub min_fy: Option<f64>,
    /// max |F_x| / F_y over the loaded feet (F_y > [`LOAD_SHARE`] · m g); 0 when no foot of a
    /// measured step was loaded.
    pub max_friction: Option<f64>,
}

/// Everything a run measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// Whether the feedback was on.
    pub feedback: bool,
    /// How λ_b was measured.
    pub measurement: &'static str,
    /// Precision, bits.
    pub precision_bits: u32,
    /// Integrator step bound h, s (exact decimal text).
    pub step: String,
    /// Sampling interval dt, s (exact decimal text).
    pub dt: String,
    /// Noise seed.
    pub seed: u64,
    /// Every step.
    pub steps: Vec<StepSummary>,
    /// The fall, if the biped fell.
    pub fell: Option<Fall>,
    /// max |y − y_n| over every sample of the run.
    pub max_y_error: f64,
    /// The peak of |φ*| and when.
    pub phi_peak: f64,
    /// When |φ*| peaked, s.
    pub phi_peak_t: f64,
    /// Time from the peak until |φ*| stays below 1 % of it; `None` if it never does.
    pub decay_time: Option<f64>,
    /// Largest touchdown impulse |Λ_x|, |Λ_y| of the landing foot, N·s.
    pub max_impulse: f64,
    /// Smallest F_y of a loaded foot, N.
    pub min_fy: f64,
    /// Largest |F_x|/F_y of a loaded foot.
    pub max_friction: f64,
    /// Largest material-constraint violation, m or rad, and velocity violation (drift).
    pub drift_position: f64,
    /// Largest velocity violation C_i ẏ, m/s or rad/s.
    pub drift_velocity: f64,
    /// The state at the end.
    pub end: Option<EndState>,
}

/// Collects samples and events while a run proceeds.
pub(crate) struct Recorder {
    out: Outcome,
    /// Step of each phase of the timeline.
    step_of: Vec<usize>,
    last_above: f64,
    last_t: f64,
    /// F_y above which a foot counts as loaded for the friction ratio, N.
    loaded: f64,
}

/// A foot is loaded for the friction ratio when F_y > LOAD_SHARE · m g (spec/06 §6.12): at
/// touchdown and lift-off F_y passes through 0 and |F_x|/F_y is 0/0 in the perturbation.
pub const LOAD_SHARE: f64 = 0.01;

/// `v` with `x` folded in by `f` (`x` itself when nothing was measured yet).
fn fold(v: &mut Option<f64>, x: f64, f: fn(f64, f64) -> f64) {
    *v = Some(v.map_or(x, |m| f(m, x)));
}

fn amax<S: Real>(v: impl Iterator<Item = S>) -> f64 {
    v.map(|x| x.to_f64().abs()).fold(0.0, f64::max)
}

impl Recorder {
    pub(crate) fn new(setup: &Setup, bits: u32, timeline: &Timeline) -> Self {
        let mut steps: Vec<StepSummary> = Vec::new();
        let mut step_of = Vec::new();
        for ph in &timeline.phases {
            let k = match ph.kind {
                PhaseKind::Single => ph.index,
                PhaseKind::Double => ph.index - 1,
            } as usize;
            step_of.push(k);
            let (s, e) = (f64::from_rational(&ph.start), f64::from_rational(&ph.end()));
            if k == steps.len() {
                steps.push(StepSummary {
                    step: k as u32,
                    start: s,
                    end: e,
                    touchdown: None,
                    liftoff: None,
                    max_phi_star: None,
                    max_delta_lambda: None,
                    max_delta_tau: None,
                    max_y_error: None,
                    min_fy: None,
                    max_friction: None,
                });
            } else {
                steps[k].end = e;
            }
        }
        Recorder {
            out: Outcome {
                feedback: setup.feedback,
                measurement: setup.gains.measurement().name(),
                precision_bits: bits,
                step: setup.step.to_string(),
                dt: setup.dt.to_string(),
                seed: setup.seed,
                steps,
                fell: None,
                max_y_error: 0.0,
                phi_peak: 0.0,
                phi_peak_t: 0.0,
                decay_time: None,
                max_impulse: 0.0,
                min_fy: f64::INFINITY,
                max_friction: 0.0,
                drift_position: 0.0,
                drift_velocity: 0.0,
                end: None,
            },
            step_of,
            last_above: 0.0,
            last_t: 0.0,
            loaded: {
                let m = setup.model.to_model::<f64>();
                LOAD_SHARE * m.mass * m.g
            },
        }
    }

    /// One closed-loop evaluation at an integrator step boundary.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn sample<S: Real>(
        &mut self,
        t: f64,
        phase: usize,
        kind: PhaseKind,
        standing: Leg,
        y: &Coords<S>,
        y_n: &Coords<S>,
        ev: &Eval<S>,
    ) {
        let st = &mut self.out.steps[self.step_of[phase]];
        let phi = ev.phi_star.to_f64();
        let y_err = amax((y.clone() - y_n.clone()).iter().cloned());
        fold(&mut st.max_phi_star, phi, f64::max);
        fold(
            &mut st.max_delta_lambda,
            amax(ev.delta_lambda.iter().cloned()),
            f64::max,
        );
        fold(
            &mut st.max_delta_tau,
            amax(ev.delta_tau.iter().cloned()),
            f64::max,
        );
        fold(&mut st.max_y_error, y_err, f64::max);
        fold(&mut st.max_friction, 0.0, f64::max);
        let both = [standing, standing.other()];
        let contact = if kind == PhaseKind::Double {
            &both[..]
        } else {
            &both[..1]
        };
        for &leg in contact {
            let r = &ev.reactions[leg.index()];
            let (fx, fy) = (r[0].to_f64(), r[1].to_f64());
            fold(&mut st.min_fy, fy, f64::min);
            if fy > self.loaded {
                fold(&mut st.max_friction, fx.abs() / fy, f64::max);
            }
        }
        let o = &mut self.out;
        o.max_y_error = o.max_y_error.max(y_err);
        o.drift_position = o.drift_position.max(ev.drift.0.to_f64());
        o.drift_velocity = o.drift_velocity.max(ev.drift.1.to_f64());
        if phi > o.phi_peak {
            o.phi_peak = phi;
            o.phi_peak_t = t;
            self.last_above = t;
        } else if phi >= 0.01 * o.phi_peak {
            self.last_above = t;
        }
        self.last_t = t;
    }

    /// Files an event with its step. The steps are in time order, so the step is found by
    /// bisection (a linear search made a walk of K steps cost K² here): the first step that
    /// ends at or after the event and starts before it, else step 0.
    pub(crate) fn event(&mut self, e: Event) {
        let steps = &self.out.steps;
        match e {
            Event::Touchdown(td) => {
                let i = steps.partition_point(|s| s.end < td.t - 1e-12);
                let k = if steps.get(i).is_some_and(|s| s.start <= td.t) {
                    i
                } else {
                    0
                };
                self.out.max_impulse = self
                    .out
                    .max_impulse
                    .max(td.impulse[0].abs())
                    .max(td.impulse[1].abs());
                self.out.steps[k].touchdown = Some(td);
            }
            Event::Liftoff(lo) => {
                // The step that ends within 1e-12 s of the lift-off.
                let i = steps.partition_point(|s| s.end <= lo.t - 1e-12);
                let k = if steps.get(i).is_some_and(|s| s.end < lo.t + 1e-12) {
                    i
                } else {
                    0
                };
                self.out.steps[k].liftoff = Some(lo);
            }
        }
    }

    pub(crate) fn fall(&mut self, t: f64, reason: String) {
        self.out.fell = Some(Fall { t, reason });
    }

    pub(crate) fn finish<S: Real>(
        &mut self,
        y: &Coords<S>,
        yd: &Coords<S>,
        y_n: &Coords<S>,
        yd_n: &Coords<S>,
    ) {
        self.out.end = Some(EndState {
            y_error: amax((y.clone() - y_n.clone()).iter().cloned()),
            yd_error: amax((yd.clone() - yd_n.clone()).iter().cloned()),
            hip_x_error: (y[0].clone() - y_n[0].clone()).to_f64(),
        });
    }

    pub(crate) fn outcome(mut self) -> Outcome {
        let o = &mut self.out;
        if o.phi_peak > 0.0 && self.last_above < self.last_t && o.fell.is_none() {
            o.decay_time = Some(self.last_above - o.phi_peak_t);
        }
        for s in &o.steps {
            if let Some(fy) = s.min_fy {
                o.min_fy = o.min_fy.min(fy);
            }
            if let Some(r) = s.max_friction {
                o.max_friction = o.max_friction.max(r);
            }
        }
        self.out
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_else(|| "—".into())
}

/// The summary as Markdown: one table row per step, then the run's totals.
pub fn write_markdown(out: &mut dyn Write, title: &str, o: &Outcome) -> io::Result<()> {
    writeln!(out, "# {title}")?;
    writeln!(out)?;
    writeln!(
        out,
        "feedback: {}, measurement: {}, precision: {} bits, step h = {} s, dt = {} s, seed {}",
        if o.feedback { "on" } else { "off (τ_n only)" },
        o.measurement,
        o.precision_bits,
        o.step,
        o.dt,
        o.seed
    )?;
    writeln!(out)?;
    writeln!(out, "| step | span s | touchdown impulse Λx, Λy N·s, ΛM N·m·s | gap height m, angle rad | max \\|φ*\\| | max \\|Δλ_b\\| | λ_b at lift-off N, N, N·m | min F_y N | max \\|F_x\\|/F_y | max \\|y − y_n\\| |")?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|")?;
    for s in &o.steps {
        let td = s
            .touchdown
            .as_ref()
            .map(|t| {
                format!(
                    "{:.3e}, {:.3e}, {:.3e}{}",
                    t.impulse[0],
                    t.impulse[1],
                    t.impulse[2],
                    if t.ground_pulls {
                        " (pulls)"
                    } else if t.other_pulls {
                        " (lifts other)"
                    } else {
                        ""
                    }
                )
            })
            .unwrap_or_else(|| "—".into());
        let gap = s
            .touchdown
            .as_ref()
            .map(|t| format!("{:.3e}, {:.3e}", t.gap_height, t.gap_angle))
            .unwrap_or_else(|| "—".into());
        let lo = s
            .liftoff
            .as_ref()
            .map(|l| {
                format!(
                    "{:.3e}, {:.3e}, {:.3e}",
                    l.reaction[0], l.reaction[1], l.reaction[2]
                )
            })
            .unwrap_or_else(|| "—".into());
        // A figure the run never measured (it fell before the step) prints as "—".
        let fig = |v: Option<f64>, f: fn(f64) -> String| v.map(f).unwrap_or_else(|| "—".into());
        writeln!(
            out,
            "| {} | {}–{} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.step,
            s.start,
            s.end,
            td,
            gap,
            fig(s.max_phi_star, |x| format!("{x:.3e}")),
            fig(s.max_delta_lambda, |x| format!("{x:.3e}")),
            lo,
            fig(s.min_fy, |x| format!("{x:.2}")),
            fig(s.max_friction, |x| format!("{x:.4}")),
            fig(s.max_y_error, |x| format!("{x:.3e}"))
        )?;
    }
    writeln!(out)?;
    match &o.fell {
        Some(f) => writeln!(out, "FELL at t = {} s: {}", f.t, f.reason)?,
        None => writeln!(out, "did not fall")?,
    }
    writeln!(
        out,
        "peak |φ*| {:.3e} at t = {} s; decay to 1 % of the peak: {} s",
        o.phi_peak,
        o.phi_peak_t,
        opt(o.decay_time)
    )?;
    writeln!(
        out,
        "max touchdown impulse {:.3e} N·s; min F_y {:.2} N; max friction ratio {:.4}; max |y − y_n| {:.3e}",
        o.max_impulse, o.min_fy, o.max_friction, o.max_y_error
    )?;
    writeln!(
        out,
        "constraint drift: position {:.3e}, velocity {:.3e}",
        o.drift_position, o.drift_velocity
    )?;
    if let Some(e) = &o.end {
        writeln!(
            out,
            "end state: max |y − y_n| {:.3e}, max |ẏ − ẏ_n| {:.3e}, x_H − x_Hn {:.3e} m",
            e.y_error, e.yd_error, e.hip_x_error
        )?;
    }
    Ok(())
}
