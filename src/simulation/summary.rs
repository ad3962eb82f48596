//! What a closed-loop run measured (spec/06-feedback-and-simulation.md §6.12): every touchdown
//! and lift-off, and per step the largest program error, force error, torque correction and
//! tracking error, the smallest vertical reaction and the largest friction ratio; whether the
//! biped fell; the end state against the nominal. Values are f64 (reports only).

use super::contact::ContactEvent;
use super::events::{Fall, Liftoff, TouchdownRecord};
use super::observer::{Observer, StepSample, WalkEnd};
use super::setup::{sole, Setup};
use crate::markdown::{fixed, scientific, sig4, Table, MISSING};
use crate::program::{PhaseKind, Timeline};
use crate::scalar::Real;
use serde::Serialize;
use std::io::{self, Write};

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
    pub touchdown: Option<TouchdownRecord>,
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
    /// The unilateral plant's contact (spec/06 §6.14); absent for the bilateral plant (whose
    /// JSON is as before).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactReport>,
    /// The glued plant's loads against a real ground (spec/06 §6.12); absent for the
    /// unilateral plant, whose feet are real.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub glued_feet: Option<GluedFeet>,
}

/// What the bilateral (glued) plant's feet were given, against what a real ground can give
/// (spec/06 §6.12): a glued foot holds any load, so a run that did not fall walks on real
/// ground only if no foot was pulled and no friction ratio exceeded μ; even then the centre
/// of pressure is not checked (the unilateral plant, `[plant] contact`, checks it).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GluedFeet {
    /// Coulomb μ of `[ground]`.
    pub mu: f64,
    /// Some loaded foot had F_y < 0: the ground pulled it.
    pub pulled: bool,
    /// Some loaded foot needed |F_x|/F_y > μ: a real foot would slip.
    pub beyond_friction: bool,
}

/// What the unilateral plant's feet did (spec/06 §6.14).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactReport {
    /// `"unilateral"`.
    pub law: &'static str,
    /// The sole: ankle to heel, ankle to toe, m; the friction coefficient.
    pub heel: f64,
    /// Ankle to toe, m.
    pub toe: f64,
    /// Coulomb μ.
    pub mu: f64,
    /// Every contact event, in time order.
    pub events: Vec<ContactEvent>,
    /// How many of them the program did not plan.
    pub unplanned: usize,
    /// No fall and no unplanned contact event: the biped walks as programmed on real feet.
    pub walks: bool,
}

/// The per-step summary, recorded as an [`Observer`] while a run proceeds.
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
                glued_feet: sole::<f64>(setup).is_none().then(|| GluedFeet {
                    mu: <f64 as Real>::from_decimal(&setup.ground.mu),
                    pulled: false,
                    beyond_friction: false,
                }),
                contact: sole::<f64>(setup).map(|s| ContactReport {
                    law: "unilateral",
                    heel: s.heel,
                    toe: s.toe,
                    mu: s.mu,
                    events: Vec::new(),
                    unplanned: 0,
                    walks: false,
                }),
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

    pub(crate) fn outcome(mut self) -> Outcome {
        let o = &mut self.out;
        if o.phi_peak > 0.0 && self.last_above < self.last_t && o.fell.is_none() {
            o.decay_time = Some(self.last_above - o.phi_peak_t);
        }
        if let Some(c) = &mut o.contact {
            c.unplanned = c.events.iter().filter(|e| !e.planned).count();
            c.walks = c.unplanned == 0 && o.fell.is_none();
        }
        for s in &o.steps {
            if let Some(fy) = s.min_fy {
                o.min_fy = o.min_fy.min(fy);
            }
            if let Some(r) = s.max_friction {
                o.max_friction = o.max_friction.max(r);
            }
        }
        if let Some(g) = &mut o.glued_feet {
            g.pulled = o.min_fy < 0.0;
            g.beyond_friction = o.max_friction > g.mu;
        }
        self.out
    }
}

/// The step of `t` among `steps` (in time order, so by bisection: a linear search made a walk
/// of K steps cost K² here): the first step that ends at or after `t` and starts before it,
/// else step 0.
fn step_at(steps: &[StepSummary], t: f64) -> usize {
    let i = steps.partition_point(|s| s.end < t - 1e-12);
    if steps.get(i).is_some_and(|s| s.start <= t) {
        i
    } else {
        0
    }
}

impl<S: Real> Observer<S> for Recorder {
    fn step(&mut self, sample: &StepSample<'_, S>) {
        let st = &mut self.out.steps[self.step_of[sample.phase]];
        let phi = sample.phi_star().to_f64();
        let y_err = amax(
            (sample.y.clone() - sample.y_nominal.clone())
                .iter()
                .cloned(),
        );
        fold(&mut st.max_phi_star, phi, f64::max);
        let delta_lambda = amax(sample.delta_lambda().iter().cloned());
        fold(&mut st.max_delta_lambda, delta_lambda, f64::max);
        let delta_tau = amax(sample.delta_tau().iter().cloned());
        fold(&mut st.max_delta_tau, delta_tau, f64::max);
        fold(&mut st.max_y_error, y_err, f64::max);
        fold(&mut st.max_friction, 0.0, f64::max);
        let both = [sample.standing, sample.standing.other()];
        let contact = if sample.kind == PhaseKind::Double {
            &both[..]
        } else {
            &both[..1]
        };
        for &leg in contact {
            let r = &sample.reactions()[leg.index()];
            let (fx, fy) = (r[0].to_f64(), r[1].to_f64());
            fold(&mut st.min_fy, fy, f64::min);
            if fy > self.loaded {
                fold(&mut st.max_friction, fx.abs() / fy, f64::max);
            }
        }
        let o = &mut self.out;
        o.max_y_error = o.max_y_error.max(y_err);
        let (position, velocity) = sample.drift();
        o.drift_position = o.drift_position.max(position.to_f64());
        o.drift_velocity = o.drift_velocity.max(velocity.to_f64());
        let t = sample.t;
        if phi > o.phi_peak {
            o.phi_peak = phi;
            o.phi_peak_t = t;
            self.last_above = t;
        } else if phi >= 0.01 * o.phi_peak {
            self.last_above = t;
        }
        self.last_t = t;
    }

    fn touchdown(&mut self, td: &TouchdownRecord) {
        let k = step_at(&self.out.steps, td.t);
        self.out.max_impulse = self
            .out
            .max_impulse
            .max(td.impulse[0].abs())
            .max(td.impulse[1].abs());
        self.out.steps[k].touchdown = Some(td.clone());
    }

    fn liftoff(&mut self, lo: &Liftoff) {
        // The step that ends within 1e-12 s of the lift-off.
        let steps = &self.out.steps;
        let i = steps.partition_point(|s| s.end <= lo.t - 1e-12);
        let k = if steps.get(i).is_some_and(|s| s.end < lo.t + 1e-12) {
            i
        } else {
            0
        };
        self.out.steps[k].liftoff = Some(lo.clone());
    }

    fn contact(&mut self, event: &ContactEvent) {
        if let Some(c) = &mut self.out.contact {
            c.events.push(event.clone());
        }
    }

    fn fall(&mut self, fall: &Fall) {
        self.out.fell = Some(fall.clone());
    }

    fn end(&mut self, end: &WalkEnd<'_, S>) {
        let (y, y_n) = (end.y, end.y_nominal);
        self.out.end = Some(EndState {
            y_error: amax((y.clone() - y_n.clone()).iter().cloned()),
            yd_error: amax((end.yd.clone() - end.yd_nominal.clone()).iter().cloned()),
            hip_x_error: (y[0].clone() - y_n[0].clone()).to_f64(),
        });
    }
}

/// A figure the run never measured (it fell before the step) as "—".
fn or_missing(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| MISSING.into())
}

/// Three values in scientific notation, comma-separated.
fn three(v: &[f64; 3]) -> String {
    format!(
        "{}, {}, {}",
        scientific(v[0]),
        scientific(v[1]),
        scientific(v[2])
    )
}

/// The per-step table: one row per step.
fn step_table(o: &Outcome) -> String {
    let mut table = Table::new([
        "step",
        "span s",
        "touchdown impulse Λx, Λy N·s, ΛM N·m·s",
        "gap height m, angle rad",
        "max \\|φ*\\|",
        "max \\|Δλ_b\\|",
        "λ_b at lift-off N, N, N·m",
        "min F_y N",
        "max \\|F_x\\|/F_y",
        "max \\|y − y_n\\|",
    ]);
    for s in &o.steps {
        let td = s.touchdown.as_ref().map_or_else(
            || MISSING.into(),
            |t| {
                let pulls = if t.ground_pulls {
                    " (pulls)"
                } else if t.other_pulls {
                    " (lifts other)"
                } else {
                    ""
                };
                format!("{}{pulls}", three(&t.impulse))
            },
        );
        let gap = s.touchdown.as_ref().map_or_else(
            || MISSING.into(),
            |t| format!("{}, {}", scientific(t.gap_height), scientific(t.gap_angle)),
        );
        let lo = s
            .liftoff
            .as_ref()
            .map_or_else(|| MISSING.into(), |l| three(&l.reaction));
        table.row([
            s.step.to_string(),
            format!("{}–{}", s.start, s.end),
            td,
            gap,
            or_missing(s.max_phi_star, scientific),
            or_missing(s.max_delta_lambda, scientific),
            lo,
            or_missing(s.min_fy, |x| fixed(x, 2)),
            or_missing(s.max_friction, |x| fixed(x, 4)),
            or_missing(s.max_y_error, scientific),
        ]);
    }
    table.finish()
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
    out.write_all(step_table(o).as_bytes())?;
    writeln!(out)?;
    match (&o.fell, &o.contact) {
        (Some(f), _) => writeln!(out, "FELL at t = {} s: {}", f.t, f.reason)?,
        (None, None) => match o.glued_feet.as_ref() {
            Some(g) if g.pulled || g.beyond_friction => {
                let mut why = Vec::new();
                if g.pulled {
                    why.push(format!("the ground pulled a foot (min F_y {} N)", sig4(o.min_fy)));
                }
                if g.beyond_friction {
                    why.push(format!(
                        "a foot needed a friction ratio {} above mu = {}",
                        fixed(o.max_friction, 4),
                        g.mu
                    ));
                }
                writeln!(
                    out,
                    "did not fall on glued feet, but does not walk on real ground: {}",
                    why.join("; ")
                )?
            }
            _ => writeln!(
                out,
                "did not fall on glued feet; the ground never pulled and friction stayed within mu (the centre of pressure is not checked: [plant] contact = \"unilateral\" checks it)"
            )?,
        },
        (None, Some(c)) if c.walks => writeln!(
            out,
            "walks: did not fall, no foot pulled, no unplanned contact event"
        )?,
        (None, Some(c)) => writeln!(
            out,
            "did not fall, but does not walk as programmed: {} unplanned contact events (below)",
            c.unplanned
        )?,
    }
    writeln!(
        out,
        "peak |φ*| {} at t = {} s; decay to 1 % of the peak: {} s",
        scientific(o.phi_peak),
        o.phi_peak_t,
        or_missing(o.decay_time, |x| fixed(x, 4))
    )?;
    writeln!(
        out,
        "max touchdown impulse {} N·s; min F_y {} N; max friction ratio {}; max |y − y_n| {}",
        scientific(o.max_impulse),
        fixed(o.min_fy, 2),
        fixed(o.max_friction, 4),
        scientific(o.max_y_error)
    )?;
    writeln!(
        out,
        "constraint drift: position {}, velocity {}",
        scientific(o.drift_position),
        scientific(o.drift_velocity)
    )?;
    if let Some(c) = &o.contact {
        contact_table(out, c)?;
    }
    if let Some(e) = &o.end {
        writeln!(
            out,
            "end state: max |y − y_n| {}, max |ẏ − ẏ_n| {}, x_H − x_Hn {} m",
            scientific(e.y_error),
            scientific(e.yd_error),
            scientific(e.hip_x_error)
        )?;
    }
    Ok(())
}

/// The unilateral plant's contact events (spec/06 §6.14), one row each.
fn contact_table(out: &mut dyn Write, c: &ContactReport) -> io::Result<()> {
    writeln!(
        out,
        "contact: unilateral, sole heel {} m, toe {} m, mu {}; {} events, {} unplanned",
        c.heel,
        c.toe,
        c.mu,
        c.events.len(),
        c.unplanned
    )?;
    if c.events.is_empty() {
        return Ok(());
    }
    writeln!(out)?;
    let mut table = Table::new([
        "t s",
        "leg",
        "event",
        "from",
        "to",
        "planned",
        "impulse Λx, Λy N·s, ΛM N·m·s",
        "energy lost J",
        "slid m",
    ]);
    for e in &c.events {
        table.row([
            format!("{:.12}", e.t),
            e.leg.to_string(),
            e.event.clone(),
            e.from.clone(),
            e.to.clone(),
            if e.planned { "yes" } else { "no" }.to_string(),
            e.impulse.as_ref().map_or_else(|| MISSING.into(), three),
            or_missing(e.energy_lost, scientific),
            or_missing(e.slid, scientific),
        ]);
    }
    out.write_all(table.finish().as_bytes())?;
    writeln!(out)
}
