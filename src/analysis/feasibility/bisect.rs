//! The reaction of one foot at one instant ([`Point`]) and the bisection that refines a
//! boundary between two instants (an excursion's ends, a "within" time) to [`BISECTION_TOL`].

use super::BISECTION_TOL;
use crate::model::Leg;
use crate::scalar::Real;
use crate::walk::{WalkError, WalkPlan};
use rug::Rational;

/// One evaluated instant of one foot.
#[derive(Clone, Copy, Debug)]
pub(super) struct Point {
    /// Time into the phase, s.
    pub(super) local: f64,
    /// Walk time, s.
    pub(super) t: f64,
    /// F_x, N.
    pub(super) fx: f64,
    /// F_y, N.
    pub(super) fy: f64,
    /// M, N·m.
    pub(super) m: f64,
}

impl Point {
    /// F_y above the load threshold.
    pub(super) fn loaded(&self, threshold: f64) -> bool {
        self.fy > threshold
    }
    /// The centre of pressure relative to the ankle, M/F_y, m.
    pub(super) fn cop(&self) -> f64 {
        self.m / self.fy
    }
}

/// Evaluates the reaction of `leg` at `local` seconds into phase `p`.
pub(super) fn point_at<S: Real>(
    plan: &WalkPlan<S>,
    p: usize,
    leg: Leg,
    local: f64,
) -> Result<Point, WalkError> {
    // `local` in S once (a probe's binary fraction has a denominator past 2^63, whose
    // correct rounding goes through MPFR: the state and the walk time share it).
    let x = S::from_rational(&Rational::from_f64(local).unwrap_or_default());
    let state = plan.state(p, &x)?;
    let r = &state.reactions[leg.index()];
    Ok(Point {
        local,
        t: (S::from_rational(&plan.timeline.phases[p].start) + x).to_f64(),
        fx: r[0].to_f64(),
        fy: r[1].to_f64(),
        m: r[2].to_f64(),
    })
}

/// Bisects for the boundary between `a` (where `inside(a)` is `a_in`) and `b` (the opposite),
/// returning the time of the first point of the `b` side, to [`BISECTION_TOL`].
pub(super) fn bisect<S: Real>(
    plan: &WalkPlan<S>,
    p: usize,
    leg: Leg,
    mut a: f64,
    mut b: f64,
    pred: &dyn Fn(&Point) -> bool,
) -> Result<f64, WalkError> {
    let want_a = {
        let pa = point_at(plan, p, leg, a)?;
        pred(&pa)
    };
    for _ in 0..64 {
        if (b - a).abs() <= BISECTION_TOL {
            break;
        }
        let mid = 0.5 * (a + b);
        let pm = point_at(plan, p, leg, mid)?;
        if pred(&pm) == want_a {
            a = mid;
        } else {
            b = mid;
        }
    }
    Ok(b)
}
