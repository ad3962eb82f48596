//! The swing-ankle program (b1) per step (spec/02-program-of-motion.md §2.8).

use super::chart::{self, Panel, Series};
use super::{leg_color, time_axis, Figure, FigureError};
use crate::model::{ankle, Leg};
use crate::walk::{Sample, WalkPlan};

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
