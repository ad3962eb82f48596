//! The paper's Fig. 4 (nominal control torques τ_n, Eq. 9) and Fig. 5 (ground reactions,
//! Eqs. 6 and 19) against time, drawn from samples of the walk.

use super::chart::{self, Panel, Series};
use super::{leg_color, time_axis, Figure, FigureError};
use crate::model::Leg;
use crate::walk::{Sample, WalkPlan};
use plotters::style::RGBColor;

/// τ index → (column label, colour).
const TORQUES: [(&str, RGBColor); 6] = [
    ("tau_R1 (hip)", RGBColor(214, 39, 40)),
    ("tau_R2 (knee)", RGBColor(255, 127, 14)),
    ("tau_R3 (ankle)", RGBColor(140, 86, 75)),
    ("tau_L1 (hip)", RGBColor(31, 119, 180)),
    ("tau_L2 (knee)", RGBColor(23, 190, 207)),
    ("tau_L3 (ankle)", RGBColor(148, 103, 189)),
];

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
