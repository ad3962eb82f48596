//! Figures of the computed walk (SVG, drawn with `plotters`): the paper's Fig. 2 (walking
//! pattern, [`walking`]), Fig. 4 (nominal control torques τ_n, Eq. 9) and Fig. 5 (ground
//! reactions, Eqs. 6 and 19; both [`dynamics`]), and four the paper does not have: the
//! swing-ankle program ([`mod@swing`]; spec/02-program-of-motion.md §2.8), the centre of pressure
//! under each loaded foot ([`cop`]; spec/05-validation-and-feasibility.md §5.2), the f64 drift
//! against the MPFR reference ([`mod@drift`]; spec/04-numerics.md §4.4) and the closed loop
//! with and without feedback ([`mod@closed_loop`]; spec/06-feedback-and-simulation.md), and
//! the heat maps of a gait sweep ([`sweep_map`]; spec/05 §5.3).
//!
//! The drawing functions draw the data they are given and compute no dynamics; what they
//! draw is computed in [`walks`] (the 1 ms walk thinned by [`thinning`], the drift against
//! the reference, the two closed-loop runs), or handed over by the certificate, which has
//! computed the same things for its tables. Time plots shade the double-support phases and
//! label every phase with its standing leg; the legend sits beside the plot, never on the
//! data.

mod chart;
pub mod closed_loop;
pub mod cop;
pub mod drift;
pub mod dynamics;
mod error;
pub mod sweep_map;
pub mod swing;
pub mod thinning;
pub mod walking;
pub mod walks;

pub use closed_loop::{closed_loop, LoopTrace, CLOSED_LOOP_SCENARIO};
pub use cop::{centre_of_pressure, force_programs_cop, ProgramWalk};
pub use drift::{drift, DriftPoints};
pub use dynamics::{reactions, torques};
pub use error::PlotError;
pub use swing::swing;
pub use thinning::{Thinning, BUCKETS, MAX_POINTS, QUANTITIES};
pub use walking::{footprints, walk};
pub use walks::{
    all_figures, check_size, closed_loop_figure, closed_loop_runs, drift_points, end_of, fine_walk,
    loop_trace, walk_figures, ClosedLoopRuns, MAX_FIGURE_SAMPLES,
};

use crate::model::Leg;
use crate::program::PhaseKind;
use crate::walk::WalkPlan;
use chart::{TimeAxis, COLOR_L, COLOR_R};
use plotters::style::RGBColor;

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

/// Sampling interval of the figures' walk, s: 1 ms resolves the first milliseconds after a
/// touchdown (the centre of pressure) and makes smooth curves; the drift figure uses the
/// walk's own sampling dt (its reference runs in MPFR).
pub const FIGURE_DT: (i64, i64) = (1, 1000);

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

/// The time axis of `plan`'s walk: every phase a band, labelled with its standing leg.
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

/// The colour of a leg in every figure.
fn leg_color(leg: Leg) -> RGBColor {
    match leg {
        Leg::R => COLOR_R,
        Leg::L => COLOR_L,
    }
}
