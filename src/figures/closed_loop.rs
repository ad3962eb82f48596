//! The closed-loop figure (spec/06-feedback-and-simulation.md): |φ*| and the touchdown
//! impulses of two runs of one scenario, with and without feedback. It draws the runs it is
//! given ([`LoopTrace`]); [`super::walks::loop_trace`] makes one.

use super::chart::{self, Panel, Series, COLOR_L, COLOR_R};
use super::{time_axis, Figure, FigureError};
use crate::walk::WalkPlan;

/// One closed-loop run for the closed-loop figure: the |φ*| of every row and the outcome.
pub struct LoopTrace {
    /// (t, max |φ*|) per output row, s and m or rad.
    pub phi: Vec<(f64, f64)>,
    /// The run's measured outcome.
    pub outcome: crate::simulation::summary::Outcome,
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

/// The scenario of the closed-loop figure: the offset start (hip 1 cm, trunk 2°), whose decay
/// the feedback is for.
pub const CLOSED_LOOP_SCENARIO: crate::simulation::Scenario = crate::simulation::Scenario::Offset;
