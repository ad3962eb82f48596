//! The paper's Fig. 2, the walking pattern: stick figures of the biped at fixed intervals,
//! the hip and ankle paths and the footprints, on equal scales.

use super::chart;
use super::{leg_color, Figure, FigureError};
use crate::model::{ankle, knee, Leg, Model};
use crate::program::PhaseKind;
use crate::walk::{Sample, WalkPlan};
use plotters::prelude::*;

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
    let sticks = sticks_every(model, samples, every);
    let (x0, x1, y0, y1) = frame(&sticks);
    // Equal scales on both axes: the figure's height follows from its width.
    let width = 1400u32;
    let plot_w = f64::from(width - 90);
    let height = (plot_w * (y1 - y0) / (x1 - x0)) as u32 + 110;
    let (hip_path, ankle_paths) = paths(model, samples);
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

/// The stick figures of the samples whose t is within 1e-9 s of a multiple of `every`.
fn sticks_every(model: &Model<f64>, samples: &[Sample<f64>], every: f64) -> Vec<Stick> {
    // A switch instant has two rows (left and right limit, the same configuration): one figure.
    let mut last_t = f64::NEG_INFINITY;
    samples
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
        .collect()
}

/// The drawn area (x0, x1, y0, y1), m: every joint of `sticks` with a margin, from just
/// below the ground.
fn frame(sticks: &[Stick]) -> (f64, f64, f64, f64) {
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    for s in sticks {
        for p in s.trunk.iter().chain(s.legs.iter().flatten()) {
            xs.push(p.0);
            ys.push(p.1);
        }
    }
    let (x0, x1) = chart::min_max(&xs);
    let (_, y1) = chart::min_max(&ys);
    (x0 - 0.1, x1 + 0.1, -0.05, y1 + 0.05)
}

/// The path of the hip and of each ankle over the whole walk.
type Paths = (Vec<(f64, f64)>, Vec<Vec<(f64, f64)>>);

fn paths(model: &Model<f64>, samples: &[Sample<f64>]) -> Paths {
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
    (hip_path, ankle_paths)
}
