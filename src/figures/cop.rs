//! The centre of pressure under each loaded foot (spec/05-validation-and-feasibility.md
//! §5.2), of one walk and of both force programs side by side (spec/03 §3.13).

use super::chart::{self, Panel, Series};
use super::{leg_color, time_axis, Figure, FigureError};
use crate::analysis::feasibility::FootExtent;
use crate::model::Leg;
use crate::walk::{Sample, WalkPlan};
use plotters::style::RGBColor;

/// Centre of pressure d = M / F_y relative to the ankle of every loaded foot
/// (spec/05-validation-and-feasibility.md §5.2), on a scale of the foot's size: values beyond it
/// (just after touchdown d starts metres ahead of the ankle) are drawn on the border and the
/// figure says how far they go. With a foot extent the heel and toe are drawn.
pub fn centre_of_pressure(
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    foot: FootExtent,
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
    foot: FootExtent,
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
    foot: FootExtent,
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
