//! Figures of the computed walk (SVG, drawn with `plotters`): the paper's Fig. 2 (walking
//! pattern), Fig. 4 (nominal control torques τ_n, Eq. 9) and Fig. 5 (ground reactions, Eqs. 6
//! and 19), and three the paper does not have: the swing-ankle program (spec/02-program-of-motion.md
//! §2.8), the centre of pressure under each loaded foot (spec/05-validation-and-feasibility.md
//! §5.2) and the f64 drift against the MPFR reference (spec/04-numerics.md §4.4).
//!
//! Every figure is drawn from samples of a real walk; nothing here computes dynamics. Time
//! plots shade the double-support phases and label every phase with its standing leg; the
//! legend sits beside the plot, never on the data.

mod chart;

use crate::config::WalkInput;
use crate::model::{ankle, knee, Leg, Model};
use crate::program::PhaseKind;
use crate::sample::{Group, COLUMNS};
use crate::walk::{Sample, WalkPlan};
use chart::{Panel, Series, TimeAxis, COLOR_L, COLOR_R};
use plotters::prelude::*;

/// One figure: its file name (`torques.svg`, …) and its SVG text.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File name (`torques.svg`, …).
    pub file: &'static str,
    /// The SVG document.
    pub svg: String,
}

/// Why a figure could not be drawn (a plotting-backend failure; the data are never the cause).
#[derive(Clone, Debug, PartialEq)]
pub struct FigureError(pub String);

impl std::fmt::Display for FigureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot draw the figure: {}", self.0)
    }
}

impl std::error::Error for FigureError {}

/// τ index → (column label, colour).
const TORQUES: [(&str, RGBColor); 6] = [
    ("tau_R1 (hip)", RGBColor(214, 39, 40)),
    ("tau_R2 (knee)", RGBColor(255, 127, 14)),
    ("tau_R3 (ankle)", RGBColor(140, 86, 75)),
    ("tau_L1 (hip)", RGBColor(31, 119, 180)),
    ("tau_L2 (knee)", RGBColor(23, 190, 207)),
    ("tau_L3 (ankle)", RGBColor(148, 103, 189)),
];

fn time_axis(plan: &WalkPlan<f64>) -> TimeAxis {
    let phases = plan
        .timeline
        .phases
        .iter()
        .map(|p| chart::PhaseBand {
            start: crate::scalar::Real::from_rational(&p.start),
            end: crate::scalar::Real::from_rational(&p.end()),
            label: format!("{} {}", p.name(), p.standing.name()),
            double: p.kind == PhaseKind::Double,
        })
        .collect();
    TimeAxis { phases }
}

/// Fig. 4: the six nominal joint torques τ_n(t) (Eq. 9).
pub fn torques(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> Result<Figure, FigureError> {
    let series = TORQUES
        .iter()
        .enumerate()
        .map(|(j, (label, color))| Series {
            label: label.to_string(),
            color: *color,
            points: samples.iter().map(|s| (s.t, s.state.tau[j])).collect(),
        })
        .collect();
    let panel = Panel {
        title: "Nominal control torques τ_n(t), Eq. (9) (paper Fig. 4)".into(),
        y_desc: "torque (N·m)".into(),
        series,
        log: false,
        range: None,
    };
    Ok(Figure {
        file: "torques.svg",
        svg: chart::time_figure(&time_axis(plan), &[panel], 1100, 560)?,
    })
}

/// Fig. 5: F_x, F_y and M of both feet (Eqs. 6, 19): three panels, R and L in each. In double
/// support the managed leg follows the force program (19) down to zero.
pub fn reactions(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> Result<Figure, FigureError> {
    let names = [
        ("F_x", "horizontal force F_x (N)"),
        ("F_y", "vertical force F_y (N)"),
        ("M", "moment on the foot M (N·m)"),
    ];
    let panels = names
        .iter()
        .enumerate()
        .map(|(k, (name, y_desc))| Panel {
            title: if k == 0 {
                format!(
                    "Ground reactions (paper Fig. 5), Eqs. (6), (19): {name}; shaded: double \
                     support, the managed leg on its force program"
                )
            } else {
                format!("Ground reaction {name} on each foot")
            },
            y_desc: y_desc.to_string(),
            series: Leg::BOTH
                .iter()
                .map(|&leg| Series {
                    label: format!("{name} {} foot", leg.name()),
                    color: leg_color(leg),
                    points: samples
                        .iter()
                        .map(|s| (s.t, s.state.reactions[leg.index()][k]))
                        .collect(),
                })
                .collect(),
            log: false,
            range: None,
        })
        .collect::<Vec<_>>();
    Ok(Figure {
        file: "reactions.svg",
        svg: chart::time_figure(&time_axis(plan), &panels, 1100, 900)?,
    })
}

fn leg_color(leg: Leg) -> RGBColor {
    match leg {
        Leg::R => COLOR_R,
        Leg::L => COLOR_L,
    }
}

/// Positions of the joints of one stick figure.
struct Stick {
    trunk: [(f64, f64); 2],
    /// Hip, knee, ankle, foot tip, per leg.
    legs: [[(f64, f64); 4]; 2],
}

/// Length the trunk and the foot are drawn with: Table 1 gives only their centre-of-mass
/// distances c_T and c3, so the figure draws each link to twice that distance.
fn stick(model: &Model<f64>, y: &crate::model::Coords<f64>) -> Stick {
    let hip = (y[0], y[1]);
    let th_t = y[8];
    let trunk_end = (
        hip.0 + 2.0 * model.c_t * th_t.sin(),
        hip.1 + 2.0 * model.c_t * th_t.cos(),
    );
    let legs = Leg::BOTH.map(|leg| {
        let k = knee(model, y, leg);
        let a = ankle(model, y, leg);
        let th3 = y[leg.angles()[2]];
        let tip = (
            a.x + 2.0 * model.c3 * th3.sin(),
            a.y - 2.0 * model.c3 * th3.cos(),
        );
        [hip, (k.x, k.y), (a.x, a.y), tip]
    });
    Stick {
        trunk: [hip, trunk_end],
        legs,
    }
}

/// Where a foot stands on the ground during the walk: at the start of every phase the standing
/// ankle, in double support also the managed one, at the start and the end of the walk both;
/// one entry per footprint.
pub fn footprints(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> Vec<(Leg, f64)> {
    let mut out: Vec<(Leg, f64)> = Vec::new();
    let last = samples.len() - 1;
    let instants = samples
        .iter()
        .enumerate()
        .filter(|(i, s)| s.t_local == 0.0 || *i == last);
    for (i, s) in instants {
        let phase = &plan.timeline.phases[s.phase];
        let mut on_ground = vec![phase.standing];
        if phase.kind == PhaseKind::Double || s.phase == 0 || i == last {
            on_ground.push(phase.standing.other());
        }
        for leg in on_ground {
            let x = ankle(&plan.model, &s.state.motion.y, leg).x;
            if !out.iter().any(|(l, x0)| *l == leg && (x0 - x).abs() < 1e-9) {
                out.push((leg, x));
            }
        }
    }
    out
}

/// Fig. 2: stick figures every `every` seconds (samples whose t is within 1e-9 s of a multiple
/// of it), legs coloured R/L, the hip and ankle paths of the whole walk, the ground line and
/// the footprints.
pub fn walk(
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    every: f64,
) -> Result<Figure, FigureError> {
    let model = &plan.model;
    // A switch instant has two rows (left and right limit, the same configuration): one figure.
    let mut last_t = f64::NEG_INFINITY;
    let sticks: Vec<Stick> = samples
        .iter()
        .filter(|s| {
            let k = (s.t / every).round();
            let take = (s.t - k * every).abs() < 1e-9 && s.t != last_t;
            if take {
                last_t = s.t;
            }
            take
        })
        .map(|s| stick(model, &s.state.motion.y))
        .collect();
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    for s in &sticks {
        for p in s.trunk.iter().chain(s.legs.iter().flatten()) {
            xs.push(p.0);
            ys.push(p.1);
        }
    }
    let (x0, x1) = chart::min_max(&xs);
    let (_, y1) = chart::min_max(&ys);
    let (x0, x1, y0, y1) = (x0 - 0.1, x1 + 0.1, -0.05, y1 + 0.05);
    // Equal scales on both axes: the figure's height follows from its width.
    let width = 1400u32;
    let plot_w = f64::from(width - 90);
    let height = (plot_w * (y1 - y0) / (x1 - x0)) as u32 + 110;
    let hip_path: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (s.state.motion.y[0], s.state.motion.y[1]))
        .collect();
    let ankle_paths: Vec<Vec<(f64, f64)>> = Leg::BOTH
        .iter()
        .map(|&leg| {
            samples
                .iter()
                .map(|s| {
                    let a = ankle(model, &s.state.motion.y, leg);
                    (a.x, a.y)
                })
                .collect()
        })
        .collect();
    let footprints = footprints(plan, samples);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| FigureError(format!("{e:?}"));
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Walking pattern (paper Fig. 2): the biped every {every} s, {} steps; \
                     red R leg, blue L leg; trunk and foot drawn to 2 c_T and 2 c3",
                    plan.timeline.phases.len().div_ceil(2)
                ),
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("horizontal position x (m)")
            .y_desc("height y (m)")
            .light_line_style(WHITE)
            .draw()
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new(
                vec![(x0, 0.0), (x1, 0.0)],
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
        for s in &sticks {
            chart
                .draw_series(LineSeries::new(s.trunk.to_vec(), BLACK.stroke_width(1)))
                .map_err(e)?;
            for leg in Leg::BOTH {
                chart
                    .draw_series(LineSeries::new(
                        s.legs[leg.index()].to_vec(),
                        leg_color(leg).stroke_width(1),
                    ))
                    .map_err(e)?;
            }
        }
        chart
            .draw_series(LineSeries::new(hip_path, BLACK.mix(0.6).stroke_width(2)))
            .map_err(e)?
            .label("hip path");
        for (leg, path) in Leg::BOTH.iter().zip(ankle_paths) {
            chart
                .draw_series(LineSeries::new(
                    path,
                    leg_color(*leg).mix(0.7).stroke_width(2),
                ))
                .map_err(e)?;
        }
        for (leg, x) in &footprints {
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    (*x, 0.0),
                    7,
                    leg_color(*leg).filled(),
                )))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
    }
    Ok(Figure {
        file: "walk.svg",
        svg,
    })
}

/// Swing-ankle program (b1) per step: height and horizontal position of the swing ankle
/// during every single-support phase (spec/02-program-of-motion.md §2.8), R and L.
pub fn swing(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> Result<Figure, FigureError> {
    let swing_points = |leg: Leg, coord: fn(&nalgebra::Vector2<f64>) -> f64| {
        samples
            .iter()
            .map(|s| {
                let phase = &plan.timeline.phases[s.phase];
                let value = (phase.swing() == Some(leg))
                    .then(|| coord(&ankle(&plan.model, &s.state.motion.y, leg)));
                (s.t, value.unwrap_or(f64::NAN))
            })
            .collect::<Vec<_>>()
    };
    let panel = |title: &str, y_desc: &str, coord: fn(&nalgebra::Vector2<f64>) -> f64| Panel {
        title: title.into(),
        y_desc: y_desc.into(),
        series: Leg::BOTH
            .iter()
            .map(|&leg| Series {
                label: format!("{} ankle, swinging", leg.name()),
                color: leg_color(leg),
                points: swing_points(leg, coord),
            })
            .collect(),
        log: false,
        range: None,
    };
    let panels = [
        panel(
            "Swing-ankle height y_A (program b1): lifted to h_A, at rest at lift-off and touchdown",
            "ankle height y_A (m)",
            |a| a.y,
        ),
        panel(
            "Swing-ankle horizontal position x_A: from one footprint to the next",
            "ankle position x_A (m)",
            |a| a.x,
        ),
    ];
    Ok(Figure {
        file: "swing.svg",
        svg: chart::time_figure(&time_axis(plan), &panels, 1100, 720)?,
    })
}

/// Centre of pressure d = M / F_y relative to the ankle of every loaded foot
/// (spec/05-validation-and-feasibility.md §5.2), on a scale of the foot's size: values beyond it
/// (just after touchdown d starts metres ahead of the ankle) are drawn on the border and the
/// figure says how far they go. With a foot extent the heel and toe are drawn.
pub fn centre_of_pressure(
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    foot: crate::analysis::feasibility::FootExtent,
) -> Result<Figure, FigureError> {
    let (panel, lo, hi) = cop_panel(plan, samples, foot, "");
    Ok(Figure {
        file: "cop.svg",
        svg: chart::time_figure_with_range(&time_axis(plan), &[panel], 1100, 560, Some((lo, hi)))?,
    })
}

/// A force program's name, its walk plan and its samples ([`force_programs_cop`]).
pub type ProgramWalk<'a> = (&'a str, &'a WalkPlan<f64>, &'a [Sample<f64>]);

/// The centre of pressure of both force programs (spec/03 §3.13) one above the other, on the
/// scale of [`centre_of_pressure`]: `walks` holds each program's name, plan and samples (the
/// same timeline).
pub fn force_programs_cop(
    walks: &[ProgramWalk<'_>],
    foot: crate::analysis::feasibility::FootExtent,
) -> Result<Figure, FigureError> {
    let mut panels = Vec::new();
    let mut range = (0.0, 0.0);
    for (name, plan, samples) in walks {
        let (panel, lo, hi) = cop_panel(plan, samples, foot, &format!("{name}: "));
        panels.push(panel);
        range = (lo, hi);
    }
    let axis = time_axis(walks.first().ok_or(FigureError("no walk".into()))?.1);
    Ok(Figure {
        file: "cop_programs.svg",
        svg: chart::time_figure_with_range(&axis, &panels, 1100, 900, Some(range))?,
    })
}

/// The CoP panel of one walk, and its clipped range.
fn cop_panel(
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    foot: crate::analysis::feasibility::FootExtent,
    prefix: &str,
) -> (Panel, f64, f64) {
    let threshold = crate::analysis::feasibility::LOAD_FRACTION * plan.model.mass * plan.model.g;
    let lo = -foot.heel.unwrap_or(0.15) - 0.15;
    let hi = foot.toe.unwrap_or(0.15) + 0.15;
    let mut off_scale = (0.0f64, 0.0f64);
    let mut series: Vec<Series> = Leg::BOTH
        .iter()
        .map(|&leg| Series {
            label: format!("CoP under the {} foot (loaded)", leg.name()),
            color: leg_color(leg),
            points: samples
                .iter()
                .map(|s| {
                    let r = &s.state.reactions[leg.index()];
                    if r[1] > threshold {
                        let d = r[2] / r[1];
                        off_scale = (off_scale.0.min(d), off_scale.1.max(d));
                        (s.t, d.clamp(lo, hi))
                    } else {
                        (s.t, f64::NAN)
                    }
                })
                .collect(),
        })
        .collect();
    for (edge, label) in [(foot.toe, "toe"), (foot.heel.map(|h| -h), "heel")] {
        if let Some(x) = edge {
            let (t0, t1) = (samples[0].t, samples[samples.len() - 1].t);
            series.push(Series {
                label: format!("{label} ({x} m)"),
                color: RGBColor(90, 90, 90),
                points: vec![(t0, x), (t1, x)],
            });
        }
    }
    let title = if prefix.is_empty() {
        format!(
            "CoP d = M / F_y ahead of the ankle, clipped to [{lo:.2}, {hi:.2}] m; \
             it spans {:.2} … {:.2} m (far ahead just after touchdown)",
            off_scale.0, off_scale.1
        )
    } else {
        format!(
            "{prefix}CoP ahead of the ankle, clipped to [{lo:.2}, {hi:.2}] m; spans {:.2} … {:.2} m",
            off_scale.0, off_scale.1
        )
    };
    let panel = Panel {
        title,
        y_desc: "CoP ahead of the ankle d (m)".into(),
        series,
        log: false,
        range: None,
    };
    (panel, lo, hi)
}

/// |f64 − reference| per column group against time, relative to each column's peak, log scale
/// (the per-row view of `impactless drift`). An exactly equal row is drawn at the floor.
/// `rows` holds, per drawn point, its t and the |f64 − reference| of every column (the
/// largest of the rows the point stands for, [`DriftPoints`]); `peaks` the reference's peak
/// |value| of every column over the walk.
pub fn drift(
    plan: &WalkPlan<f64>,
    rows: &[(f64, Vec<f64>)],
    peaks: &[f64],
    reference_bits: u32,
) -> Result<Figure, FigureError> {
    let groups = [
        (Group::Y, "y", RGBColor(31, 119, 180)),
        (Group::Yd, "ẏ", RGBColor(44, 160, 44)),
        (Group::Ydd, "ÿ", RGBColor(255, 127, 14)),
        (Group::Tau, "τ", RGBColor(214, 39, 40)),
        (Group::Lambda, "λ", RGBColor(148, 103, 189)),
    ];
    let mut all = Vec::new();
    let raw: Vec<Vec<f64>> = groups
        .iter()
        .map(|(g, _, _)| {
            rows.iter()
                .map(|(_, diffs)| {
                    g.columns()
                        .filter(|&c| peaks[c] > 0.0)
                        .map(|c| diffs[c] / peaks[c])
                        .fold(0.0, f64::max)
                })
                .inspect(|&v| all.push(v))
                .collect()
        })
        .collect();
    let nonzero: Vec<f64> = all.iter().copied().filter(|v| *v > 0.0).collect();
    let (min, max) = if nonzero.is_empty() {
        (1e-17, 1e-15)
    } else {
        chart::min_max(&nonzero)
    };
    let floor = min / 2.0;
    let series = groups
        .iter()
        .zip(raw)
        .map(|((_, label, color), v)| Series {
            label: format!("{label} (worst column of the group)"),
            color: *color,
            points: rows
                .iter()
                .zip(v)
                .map(|((t, _), v)| (*t, v.max(floor)))
                .collect(),
        })
        .collect();
    let panel = Panel {
        title: format!(
            "f64 against the {reference_bits}-bit MPFR reference: |difference| / column peak \
             (rows equal to the last bit drawn at {floor:.1e})"
        ),
        y_desc: "relative difference".into(),
        series,
        log: true,
        range: None,
    };
    Ok(Figure {
        file: "drift.svg",
        svg: chart::time_figure_with_range(
            &time_axis(plan),
            &[panel],
            1100,
            560,
            Some((floor, max * 2.0)),
        )?,
    })
}

/// One closed-loop run for the closed-loop figure: the |φ*| of every row and the outcome.
pub struct LoopTrace {
    /// (t, max |φ*|) per output row, s and m or rad.
    pub phi: Vec<(f64, f64)>,
    /// The run's measured outcome.
    pub outcome: crate::simulation::summary::Outcome,
}

/// Runs `setup` in f64 and keeps what the closed-loop figure shows.
pub fn loop_trace(setup: &crate::simulation::Setup) -> Result<LoopTrace, crate::failure::Failure> {
    let mut phi = Vec::new();
    let outcome =
        crate::simulation::simulate::<f64>(setup, &mut |row| phi.push((row.t, row.phi_star)))
            .map_err(|e| crate::failure::Failure::Drawing(e.to_string()))?;
    Ok(LoopTrace { phi, outcome })
}

/// The closed loop (spec/06-feedback-and-simulation.md): |φ*| against time with and without
/// the feedback of Eq. (11), log scale, and the vertical impulse of every touchdown. `scenario`
/// names the perturbation both runs share.
pub fn closed_loop(
    plan: &WalkPlan<f64>,
    scenario: &str,
    with: &LoopTrace,
    without: &LoopTrace,
) -> Result<Figure, FigureError> {
    let runs = [
        ("feedback", COLOR_L, with),
        ("no feedback", COLOR_R, without),
    ];
    // Zero φ* (exactly on the program) would be −∞ on the log scale: drawn at the floor.
    let positive: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.2.phi.iter().map(|p| p.1))
        .filter(|v| *v > 0.0 && v.is_finite())
        .collect();
    let (lo, hi) = chart::min_max(&positive);
    let floor = lo / 2.0;
    let phi_panel = Panel {
        title: format!(
            "Closed loop, scenario `{scenario}`: program error |φ*| (Eq. 10), with and without \
             the feedback of Eq. (11)"
        ),
        y_desc: "max |φ*| (m or rad)".into(),
        series: runs
            .iter()
            .map(|(label, color, r)| Series {
                label: format!("|φ*|, {label}{}", fell(&r.outcome)),
                color: *color,
                points: r.phi.iter().map(|(t, v)| (*t, v.max(floor))).collect(),
            })
            .collect(),
        log: true,
        range: Some((floor, hi * 2.0)),
    };
    let impulses: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| {
            r.2.outcome
                .steps
                .iter()
                .filter_map(|s| s.touchdown.as_ref())
                .map(|td| (td.t, td.impulse[1].abs()))
                .collect()
        })
        .collect();
    let all: Vec<f64> = impulses
        .iter()
        .flatten()
        .map(|p| p.1)
        .filter(|v| *v > 0.0)
        .collect();
    let (ilo, ihi) = chart::min_max(&all);
    let impulse_panel = Panel {
        title: "Vertical impulse |Λ_y| of each touchdown (plastic impact; 0 = impactless)".into(),
        y_desc: "touchdown impulse |Λ_y| (N·s)".into(),
        series: runs
            .iter()
            .zip(impulses)
            .map(|((label, color, _), points)| Series {
                label: format!("|Λ_y|, {label}"),
                color: *color,
                points,
            })
            .collect(),
        log: true,
        range: Some((ilo / 2.0, ihi * 2.0)),
    };
    Ok(Figure {
        file: "closed_loop.svg",
        svg: chart::time_figure(&time_axis(plan), &[phi_panel, impulse_panel], 1100, 800)?,
    })
}

fn fell(o: &crate::simulation::summary::Outcome) -> String {
    o.fell
        .as_ref()
        .map_or(String::new(), |f| format!(", falls {:.2} s", f.t))
}

/// Sampling interval of the figures' walk, s: 1 ms resolves the first milliseconds after a
/// touchdown (the centre of pressure) and makes smooth curves; the drift figure uses the
/// caller's sampling (its reference runs in MPFR).
pub const FIGURE_DT: (i64, i64) = (1, 1000);

/// The scenario of the closed-loop figure: the offset start (hip 1 cm, trunk 2°), whose decay
/// the feedback is for.
pub const CLOSED_LOOP_SCENARIO: crate::simulation::Scenario = crate::simulation::Scenario::Offset;

/// Largest number of samples of the figures' 1 ms walk (a resource limit: every figure holds
/// its walk's samples; 200 000 is a walk of 200 s, 100 steps, and figures far wider than a
/// screen).
pub const MAX_FIGURE_SAMPLES: u64 = 200_000;

/// Refuses a walk too long to draw: its 1 ms sampling must stay within [`MAX_FIGURE_SAMPLES`].
pub fn check_size(input: &WalkInput) -> Result<(), crate::failure::BadInput> {
    let rows = crate::validation::row_count(&input.gait, &rug::Rational::from(FIGURE_DT));
    if rows > MAX_FIGURE_SAMPLES {
        return Err(crate::failure::BadInput(format!(
            "the figures sample the walk every 1 ms: {rows} samples ({} steps), over the limit of \
             {MAX_FIGURE_SAMPLES}; draw a walk of fewer steps",
            input.gait.steps
        )));
    }
    Ok(())
}

/// Interval between the stick figures of Fig. 2, s.
pub const STICK_EVERY: f64 = 0.1;

/// The files of `impactless plot`, in the order [`all_figures`] draws them.
pub const FILES: [&str; 7] = [
    "torques.svg",
    "reactions.svg",
    "walk.svg",
    "swing.svg",
    "cop.svg",
    "drift.svg",
    "closed_loop.svg",
];

/// Walks of at most this many samples are drawn with every sample; longer ones are thinned
/// ([`Thinning`], [`DriftPoints`]) to a fixed number of time buckets, so that what the
/// figures hold does not grow with the walk or with `--dt` (a resource bound: README
/// "impactless plot"). 4096 points are about four per pixel of a figure 1100 px wide.
pub const MAX_POINTS: u64 = 4096;

/// Time buckets of a thinned walk: each keeps its samples with the first, last, smallest
/// and largest value of every plotted quantity ([`QUANTITIES`]), so every extreme is drawn.
pub const BUCKETS: usize = 1024;

/// Plotted quantities of a sample the thinning keeps the extremes of: τ (6), the reactions
/// (6), the hip (2), both ankles (4), the centre of pressure under each foot (2).
pub const QUANTITIES: usize = 20;

/// The bucket of time `t` on the axis `[t0, t1]`.
fn bucket(t: f64, (t0, t1): (f64, f64)) -> usize {
    let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    ((u * BUCKETS as f64) as usize).min(BUCKETS - 1)
}

/// The samples of the figures' 1 ms walk that are drawn, taken one at a time: all of them
/// for a walk of at most [`MAX_POINTS`] samples; otherwise, in every one of [`BUCKETS`]
/// time buckets, the samples holding the first, last, smallest and largest value of each of
/// the [`QUANTITIES`], and always every phase's first and last sample and every stick-figure
/// instant (Fig. 2, the footprints and the phase bands need them). At most
/// (2 + 2·[`QUANTITIES`])·[`BUCKETS`] samples plus the phases' and the stick figures'.
pub struct Thinning<'a> {
    plan: &'a WalkPlan<f64>,
    /// The time axis when thinning, `None` to keep every sample.
    axis: Option<(f64, f64)>,
    /// Threshold of a loaded foot for the centre of pressure, N.
    loaded: f64,
    kept: Vec<Sample<f64>>,
    /// The current bucket and its candidates: (sequence number, sample) forced in, and per
    /// slot (first, last, min and max of each quantity) the sequence number, value, sample.
    current: usize,
    forced: Vec<(u64, Sample<f64>)>,
    slots: Vec<Option<(u64, f64, Sample<f64>)>>,
    seq: u64,
}

impl<'a> Thinning<'a> {
    /// For the walk of `plan` sampled into at most `samples` samples.
    pub fn new(plan: &'a WalkPlan<f64>, samples: u64) -> Thinning<'a> {
        let end = plan.timeline.phases.last().map_or(0.0, |p| {
            <f64 as crate::scalar::Real>::from_rational(&p.end())
        });
        Thinning {
            plan,
            axis: (samples > MAX_POINTS).then_some((0.0, end)),
            loaded: crate::analysis::feasibility::LOAD_FRACTION * plan.model.mass * plan.model.g,
            kept: Vec::new(),
            current: 0,
            forced: Vec::new(),
            slots: vec![None; 2 + 2 * QUANTITIES],
            seq: 0,
        }
    }

    /// The plotted quantities of `s` (NaN: not drawn, e.g. the CoP of an unloaded foot).
    fn quantities(&self, s: &Sample<f64>) -> [f64; QUANTITIES] {
        let mut q = [f64::NAN; QUANTITIES];
        let st = &s.state;
        q[..6].copy_from_slice(st.tau.as_slice());
        for leg in Leg::BOTH {
            let r = &st.reactions[leg.index()];
            let i = leg.index();
            q[6 + 3 * i..9 + 3 * i].copy_from_slice(r.as_slice());
            let a = ankle(&self.plan.model, &st.motion.y, leg);
            q[14 + 2 * i] = a.x;
            q[15 + 2 * i] = a.y;
            if r[1] > self.loaded {
                q[18 + i] = r[2] / r[1];
            }
        }
        q[12] = st.motion.y[0];
        q[13] = st.motion.y[1];
        q
    }

    /// Takes the next sample of the walk (in time order).
    pub fn add(&mut self, s: &Sample<f64>) {
        let Some(axis) = self.axis else {
            self.kept.push(s.clone());
            return;
        };
        let b = bucket(s.t, axis);
        if b != self.current {
            self.flush();
            self.current = b;
        }
        let seq = self.seq;
        self.seq += 1;
        let phase = &self.plan.timeline.phases[s.phase];
        let end = <f64 as crate::scalar::Real>::from_rational(&phase.duration);
        let k = (s.t / STICK_EVERY).round();
        if s.t_local == 0.0 || s.t_local == end || (s.t - k * STICK_EVERY).abs() < 1e-9 {
            self.forced.push((seq, s.clone()));
        }
        let q = self.quantities(s);
        let mut offer = |slot: usize, v: f64, better: fn(f64, f64) -> bool| {
            let take = match &self.slots[slot] {
                None => true,
                Some((_, old, _)) => better(v, *old),
            };
            if take {
                self.slots[slot] = Some((seq, v, s.clone()));
            }
        };
        // First (never replaced) and last (always replaced).
        offer(0, 0.0, |_, _| false);
        offer(1, 0.0, |_, _| true);
        for (i, v) in q.iter().enumerate().filter(|(_, v)| !v.is_nan()) {
            offer(2 + 2 * i, *v, |v, old| v < old);
            offer(3 + 2 * i, *v, |v, old| v > old);
        }
    }

    /// Moves the current bucket's candidates, in time order, to the kept samples.
    fn flush(&mut self) {
        let mut bucket: Vec<(u64, Sample<f64>)> = std::mem::take(&mut self.forced);
        bucket.extend(
            self.slots
                .iter_mut()
                .filter_map(|s| s.take().map(|(n, _, s)| (n, s))),
        );
        bucket.sort_by_key(|(n, _)| *n);
        bucket.dedup_by_key(|(n, _)| *n);
        self.kept.extend(bucket.into_iter().map(|(_, s)| s));
    }

    /// The samples to draw.
    pub fn finish(mut self) -> Vec<Sample<f64>> {
        self.flush();
        self.kept
    }
}

/// The drift figure's rows, taken one at a time: per row its t and |f64 − reference| of every
/// column, all rows of a walk of at most [`MAX_POINTS`] rows, otherwise per time bucket the
/// largest difference of each column over its rows (at the bucket's first t; the figure
/// divides by the column's peak, which commutes with the maximum); and the reference's peak
/// |value| of every column.
pub struct DriftPoints {
    axis: Option<(f64, f64)>,
    /// The bucket of the last row (thinned walks).
    current: Option<usize>,
    /// Per drawn point: t and the largest |f64 − reference| of every column.
    pub rows: Vec<(f64, Vec<f64>)>,
    /// The reference's peak |value| of every column.
    pub peaks: Vec<f64>,
}

impl DriftPoints {
    /// For a walk of at most `rows` rows ending at `end` s.
    pub fn new(rows: u64, end: f64) -> DriftPoints {
        DriftPoints {
            axis: (rows > MAX_POINTS).then_some((0.0, end)),
            current: None,
            rows: Vec::new(),
            peaks: vec![0.0; COLUMNS],
        }
    }

    /// Takes the next row: its t, the reference's values and the differences, per column.
    pub fn add(&mut self, t: f64, reference: &[f64], diffs: Vec<f64>) {
        for (p, r) in self.peaks.iter_mut().zip(reference) {
            *p = p.max(r.abs());
        }
        let b = self.axis.map(|axis| bucket(t, axis));
        match self.rows.last_mut() {
            Some((_, last)) if b.is_some() && b == self.current => {
                for (m, d) in last.iter_mut().zip(&diffs) {
                    *m = m.max(*d);
                }
            }
            _ => self.rows.push((t, diffs)),
        }
        self.current = b;
    }
}

/// The walk a plot or a report draws, resolved and validated once: the walk input and the
/// gains of its `[feedback]` section (the closed-loop figure's, as the report's table's).
pub struct FigureInput {
    /// The walk.
    pub walk: WalkInput,
    /// The `[feedback]` gains.
    pub gains: crate::feedback::GainSpec,
}

/// Resolves and validates `opts` (as every walk command does) and refuses a walk too long to
/// draw ([`check_size`]): everything `plot` and `report` check before computing.
pub fn prepare(
    opts: &crate::app::input::InputOptions,
) -> Result<FigureInput, crate::failure::BadInput> {
    // The figures draw the walk and the closed loop with the file's gains (not its
    // perturbation: the closed-loop figure runs a named scenario).
    let scope = crate::validation::Scope::ClosedLoop {
        feedback: true,
        perturbation: false,
    };
    let (config, _) = crate::app::input::resolve_walk(opts, scope)?;
    let walk = WalkInput {
        model: config.model,
        gait: config.gait,
        dt: config.dt,
        foot: config.foot,
    };
    check_size(&walk)?;
    Ok(FigureInput {
        walk,
        gains: config.feedback,
    })
}

/// Every figure of the walk `input` (which must have passed validation), the closed loop with
/// `gains`; the drift figure at the input's sampling against the MPFR reference at
/// `reference_bits`. Both walks are streamed ([`Thinning`], [`DriftPoints`]): the memory
/// does not grow with the walk or with `--dt`.
pub fn all_figures(
    input: &WalkInput,
    gains: &crate::feedback::GainSpec,
    reference_bits: u32,
) -> Result<Vec<Figure>, PlotError> {
    use crate::reference::{with_precision, Mp};
    use crate::scalar::Real;
    use crate::walk::{stream_samples, SampleTimes};
    let (model, gait, dt) = (&input.model, &input.gait, input.dt.rational());
    let fine = rug::Rational::from(FIGURE_DT);
    let plan = WalkPlan::<f64>::new(model, gait)?;
    let bound = |dt: &rug::Rational| {
        crate::validation::row_count(gait, dt)
            .to_u64()
            .unwrap_or(u64::MAX)
    };
    let mut thinning = Thinning::new(&plan, bound(&fine));
    stream_samples(&plan, SampleTimes::new(&plan.timeline, &fine), |_, s| {
        thinning.add(s);
        Ok::<(), PlotError>(())
    })?;
    let samples = thinning.finish();
    let foot = crate::analysis::feasibility::FootExtent::of(&input.foot);
    let mut figures = vec![
        torques(&plan, &samples)?,
        reactions(&plan, &samples)?,
        walk(&plan, &samples, STICK_EVERY)?,
        swing(&plan, &samples)?,
        centre_of_pressure(&plan, &samples, foot)?,
    ];
    drop(samples);
    let end = plan
        .timeline
        .phases
        .last()
        .map_or(0.0, |p| f64::from_rational(&p.end()));
    let mut points = DriftPoints::new(bound(dt), end);
    with_precision(reference_bits, || {
        let reference = WalkPlan::<Mp>::new(model, gait)?;
        stream_samples(&reference, SampleTimes::new(&plan.timeline, dt), |st, r| {
            let local = f64::from_rational(&st.local);
            let s = plan.state(st.phase, &local).map_err(PlotError::Walk)?;
            let exact: Vec<f64> = crate::sample::values(&r.state)
                .map(|v| v.to_f64())
                .collect();
            let diffs = crate::sample::values(&s)
                .zip(crate::sample::values(&r.state))
                .map(|(a, b)| {
                    let a = rug::Float::with_val(reference_bits, *a);
                    rug::Float::with_val(reference_bits, &a - &b.0)
                        .abs()
                        .to_f64()
                })
                .collect();
            points.add(r.t.to_f64(), &exact, diffs);
            Ok::<(), PlotError>(())
        })
    })?;
    figures.push(drift(&plan, &points.rows, &points.peaks, reference_bits)?);
    let setup = crate::simulation::Setup {
        model: model.clone(),
        gait: gait.clone(),
        gains: gains.clone(),
        perturbation: CLOSED_LOOP_SCENARIO.perturbation(),
        ..Default::default()
    };
    let with = loop_trace(&setup).map_err(|e| FigureError(e.to_string()))?;
    let without = loop_trace(&crate::simulation::Setup {
        feedback: false,
        ..setup
    })
    .map_err(|e| FigureError(e.to_string()))?;
    figures.push(closed_loop(
        &plan,
        CLOSED_LOOP_SCENARIO.name(),
        &with,
        &without,
    )?);
    Ok(figures)
}

/// Why the figures could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum PlotError {
    /// The walk failed.
    Walk(crate::walk::WalkError),
    /// The figure could not be drawn.
    Figure(FigureError),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Walk(e) => write!(f, "{e}"),
            PlotError::Figure(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl From<crate::walk::WalkError> for PlotError {
    fn from(e: crate::walk::WalkError) -> Self {
        PlotError::Walk(e)
    }
}

impl From<PlotError> for crate::failure::Failure {
    fn from(e: PlotError) -> Self {
        match e {
            PlotError::Walk(e) => crate::failure::Failure::Computation(e),
            PlotError::Figure(e) => crate::failure::Failure::Drawing(e.0),
        }
    }
}

impl From<FigureError> for PlotError {
    fn from(e: FigureError) -> Self {
        PlotError::Figure(e)
    }
}

/// Draws every figure of `input` ([`prepare`]) against the 256-bit reference.
pub fn plot_of(input: &FigureInput) -> Result<Vec<Figure>, crate::failure::Failure> {
    all_figures(
        &input.walk,
        &input.gains,
        crate::reference::DEFAULT_PRECISION,
    )
    .map_err(Into::into)
}
