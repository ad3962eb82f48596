//! The nominal motion y_n(t), ẏ_n(t), ÿ_n(t) (Sec. 3, Eq. 8, spec/02-program-of-motion.md §2.4): closed-form
//! two-link inverse kinematics (knee forward by default, or backward), then C ẏ = −∂φ/∂t and C ÿ = −c0.

use super::constraints::{constraint_jacobian, velocity_products};
use super::trajectories::ProgramTargets;
use crate::linalg::Lu;
use crate::model::{Coords, KneeBranch, Leg, Model, N, TH_T, X_H, Y_H};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector, Vector2};
use std::fmt;

/// The program asks a leg for a hip–ankle distance it cannot reach, or C is singular.
#[derive(Clone, Debug, PartialEq)]
pub enum KinematicsError {
    /// |A − H| outside (|l1 − l2|, l1 + l2): no knee position exists (or the knee is straight).
    OutOfReach { leg: Leg, distance: f64, reach: f64 },
    /// C is singular (a straight knee makes the leg's two ankle rows dependent).
    SingularJacobian,
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinematicsError::OutOfReach { leg, distance, reach } => write!(
                f,
                "leg {}: hip–ankle distance {distance:.6} m is outside the reach (|l1 − l2|, l1 + l2 = {reach:.6} m)",
                leg.name()
            ),
            KinematicsError::SingularJacobian => write!(f, "constraint Jacobian C is singular (straight knee)"),
        }
    }
}

impl std::error::Error for KinematicsError {}

/// Leg angles (θ1, θ2) that put the ankle of a leg hung from `hip` at `ankle`
/// (spec/02-program-of-motion.md §2.5): with d = A − H, r = |d|, α = atan2(d_x, −d_y),
/// β = acos((l1² + r² − l2²)/(2 l1 r)), γ = acos((l2² + r² − l1²)/(2 l2 r)),
/// knee forward (θ1 > θ2, the default): θ1 = α + β, θ2 = α − γ;
/// knee backward (`model.knee`, θ1 < θ2): θ1 = α − β, θ2 = α + γ.
pub fn inverse_kinematics<S: Real>(
    model: &Model<S>,
    hip: &Vector2<S>,
    ankle: &Vector2<S>,
    leg: Leg,
) -> Result<(S, S), KinematicsError> {
    let d = ankle.clone() - hip.clone();
    let r2 = d.x.sq() + d.y.sq();
    let r = r2.sqrt();
    let (l1, l2) = (&model.l1, &model.l2);
    let reach = l1.clone() + l2.clone();
    let gap = (l1.clone() - l2.clone()).abs();
    if !(r < reach && r > gap) {
        return Err(KinematicsError::OutOfReach {
            leg,
            distance: r.to_f64(),
            reach: reach.to_f64(),
        });
    }
    let two = S::from_int(2);
    let alpha = d.x.atan2(&(-d.y.clone()));
    let beta = ((l1.sq() + r2.clone() - l2.sq()) / (two.clone() * l1.clone() * r.clone())).acos();
    let gamma = ((l2.sq() + r2 - l1.sq()) / (two * l2.clone() * r)).acos();
    Ok(match model.knee {
        KneeBranch::Forward => (alpha.clone() + beta, alpha - gamma),
        KneeBranch::Backward => (alpha.clone() - beta, alpha + gamma),
    })
}

/// y_n, ẏ_n, ÿ_n at one instant.
#[derive(Clone, Debug)]
pub struct NominalMotion<S: Real> {
    pub y: Coords<S>,
    pub yd: Coords<S>,
    pub ydd: Coords<S>,
    /// C(y_n) (9×9, constraint-row order).
    pub c: SMatrix<S, N, N>,
    /// c0 = Ċẏ + ∂²φ/∂t² (all of φ̈ but Cÿ; erratum E9).
    pub c0: SVector<S, N>,
}

/// Solves the nine constraints (14), (15) for y_n and Eq. (8) for ẏ_n, ÿ_n.
pub fn nominal_motion<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<NominalMotion<S>, KinematicsError> {
    let mut y = Coords::<S>::zeros();
    y[X_H] = p.hip_x.pos.clone();
    y[Y_H] = p.hip_y.clone();
    y[TH_T] = S::zero();
    let hip = Vector2::new(y[X_H].clone(), y[Y_H].clone());
    for leg in Leg::BOTH {
        let idx = leg.angles();
        let (t1, t2) = inverse_kinematics(model, &hip, &p.ankle[leg.index()].pos, leg)?;
        y[idx[0]] = t1;
        y[idx[1]] = t2;
        y[idx[2]] = p.foot_angle.clone();
    }
    let c = constraint_jacobian(model, &y);
    let lu = Lu::new(c.clone()).map_err(|_| KinematicsError::SingularJacobian)?;

    // −∂φ/∂t: the program velocities (rows a: ẋ_Hn, 0, 0; legs: ankle velocity, 0).
    let mut rates = SVector::<S, N>::zeros();
    rates[0] = p.hip_x.vel.clone();
    // −∂²φ/∂t²: the program accelerations, same layout.
    let mut accels = SVector::<S, N>::zeros();
    accels[0] = p.hip_x.acc.clone();
    for leg in Leg::BOTH {
        let r = 3 + 3 * leg.index();
        let a = &p.ankle[leg.index()];
        rates[r] = a.vel.x.clone();
        rates[r + 1] = a.vel.y.clone();
        accels[r] = a.acc.x.clone();
        accels[r + 1] = a.acc.y.clone();
    }
    let yd = lu.solve(&rates);
    let c0 = velocity_products(model, &y, &yd) - accels;
    let ydd = lu.solve(&(-c0.clone()));
    Ok(NominalMotion { y, yd, ydd, c, c0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelSpec;

    fn ik(ankle: (f64, f64)) -> Result<(f64, f64), KinematicsError> {
        let model = ModelSpec::default().to_model::<f64>();
        inverse_kinematics(
            &model,
            &Vector2::new(0.0, 0.55),
            &Vector2::new(ankle.0, ankle.1),
            Leg::R,
        )
    }

    #[test]
    fn inverse_kinematics_reproduces_the_ankle_with_the_knee_forward() {
        let (t1, t2) = ik((0.1, 0.05)).unwrap();
        // Forward kinematics of the two links, l1 = 0.3, l2 = 0.35 (Table 1).
        let x = 0.3 * t1.sin() + 0.35 * t2.sin();
        let y = 0.55 - 0.3 * t1.cos() - 0.35 * t2.cos();
        // A handful of trig evaluations and acos near 0.8: a few ulps.
        assert!(
            (x - 0.1).abs() < 1e-15 && (y - 0.05).abs() < 1e-15,
            "({x}, {y})"
        );
        assert!(t1 > t2, "knee forward");
    }

    #[test]
    fn out_of_reach_ankles_are_errors_naming_the_leg() {
        // Too far: |A − H| = 0.66 > l1 + l2 = 0.65; too close: 0.04 < |l1 − l2| = 0.05.
        for ankle in [(0.0, -0.11), (0.0, 0.51)] {
            let e = ik(ankle).unwrap_err();
            let text = e.to_string();
            assert!(text.starts_with("leg R: hip–ankle distance"), "{text}");
            assert!(text.contains("l1 + l2 = 0.650000 m"), "{text}");
        }
        // Exactly at full extension or full fold (r = l1 + l2 or |l1 − l2| to the last bit) the
        // knee is straight or folded and C singular: errors too, not boundary cases let through.
        let model = ModelSpec::default().to_model::<f64>();
        let hip = Vector2::new(0.0, 0.0);
        for r in [model.l1 + model.l2, (model.l1 - model.l2).abs()] {
            let e = inverse_kinematics(&model, &hip, &Vector2::new(0.0, -r), Leg::L);
            assert!(e.is_err(), "r = {r} accepted");
        }
    }
}
