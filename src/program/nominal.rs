//! The nominal motion y_n(t), ẏ_n(t), ÿ_n(t) (Sec. 3, Eq. 8, spec/02-program-of-motion.md §2.4): closed-form
//! two-link inverse kinematics (knee forward by default, or backward), then C ẏ = −∂φ/∂t and C ÿ = −c0
//! on the block structure of C (spec/04-numerics.md §4.6).

use super::constraints::{constraint_jacobian_from, velocity_products_from};
use super::trajectories::ProgramTargets;
use crate::linalg::Lu;
use crate::model::{Coords, KneeBranch, Leg, Model, Trig, N, TH_T, X_H, Y_H};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector, Vector2};
use std::fmt;

/// The program asks a leg for a hip–ankle distance it cannot reach, or C is singular.
#[derive(Clone, Debug, PartialEq)]
pub enum KinematicsError {
    /// |A − H| outside (|l1 − l2|, l1 + l2): no knee position exists (or the knee is straight).
    OutOfReach {
        /// The leg.
        leg: Leg,
        /// Its hip–ankle distance |A − H|, m.
        distance: f64,
        /// l1 + l2, m.
        reach: f64,
    },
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
    /// y_n.
    pub y: Coords<S>,
    /// ẏ_n.
    pub yd: Coords<S>,
    /// ÿ_n.
    pub ydd: Coords<S>,
    /// C(y_n) (9×9, constraint-row order).
    pub c: SMatrix<S, N, N>,
    /// c0 = Ċẏ + ∂²φ/∂t² (all of φ̈ but Cÿ; erratum E9).
    pub c0: SVector<S, N>,
    /// Sines and cosines of y_n, shared with M, h and D_c (spec/04-numerics.md §4.6).
    pub trig: Trig<S>,
}

/// Whether the configuration's trigonometry is formed algebraically from the inverse kinematics
/// ([`configuration_algebraic`]): at the reference precisions, where a transcendental function
/// costs tens of multiplications; f64 keeps the 13 `sin_cos` of [`Trig::new`] (its outputs stay
/// byte-identical, and it is no slower there: README "Performance", spec/04-numerics.md §4.6).
fn algebraic_trig<S: Real>() -> bool {
    S::bits() > f64::MANTISSA_DIGITS
}

/// y_n and its trigonometry from the inverse kinematics by the law of cosines
/// (spec/04-numerics.md §4.6): for each leg, with d = A − H, r² = |d|², P = l1² + r² − l2²,
/// Q = l2² + r² − l1², Δ = √(((l1 + l2)² − r²)(r² − (l1 − l2)²)) (4× the area of the
/// hip–knee–ankle triangle) and Δ_s = ±Δ (+ knee forward, − backward):
/// sin θ1 = (d_x P − d_y Δ_s)/(2 l1 r²), cos θ1 = −(d_y P + d_x Δ_s)/(2 l1 r²),
/// sin θ2 = (d_x Q + d_y Δ_s)/(2 l2 r²), cos θ2 = (d_x Δ_s − d_y Q)/(2 l2 r²),
/// sin(θ2 − θ1) = −Δ_s/(2 l1 l2), cos(θ2 − θ1) = (r² − l1² − l2²)/(2 l1 l2), and the foot's
/// differences by the angle-difference formulas from (sin, cos) of θ3; θ_T = 0. The angles of
/// y_n are atan2(sin θ, cos θ) ([`Real::atan2_fast`]), on the branch of spec/02 §2.5's α ± β, α ∓ γ (chosen by the
/// f64 value of that formula: the two differ by 2π or not at all). One square root and two
/// atan2 per leg (the foot angle's `sin_cos` is the phase's, [`ProgramTargets::foot_sin_cos`]),
/// instead of 2 `acos`, an atan2 and 13 `sin_cos`.
pub fn configuration_algebraic<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<(Coords<S>, Trig<S>), KinematicsError> {
    let mut y = Coords::<S>::zeros();
    y[X_H] = p.hip_x.pos.clone();
    y[Y_H] = p.hip_y.clone();
    y[TH_T] = S::zero();
    let (l1, l2) = (&model.l1, &model.l2);
    let (l1s, l2s) = (l1.sq(), l2.sq());
    let reach = l1.clone() + l2.clone();
    let gap = (l1.clone() - l2.clone()).abs();
    let (reach2, gap2) = (reach.sq(), gap.sq());
    let two = S::from_int(2);
    let foot = p.foot_sin_cos.clone();
    let zero = (S::zero(), S::zero());
    let mut trig = Trig {
        leg: [
            [zero.clone(), zero.clone(), foot.clone()],
            [zero.clone(), zero.clone(), foot.clone()],
        ],
        diff: std::array::from_fn(|_| std::array::from_fn(|_| zero.clone())),
        trunk: (S::zero(), S::one()),
    };
    for leg in Leg::BOTH {
        let a = &p.ankle[leg.index()].pos;
        let (dx, dy) = (a.x.clone() - y[X_H].clone(), a.y.clone() - y[Y_H].clone());
        let r2 = dx.sq() + dy.sq();
        if !(r2 < reach2 && r2 > gap2) {
            return Err(KinematicsError::OutOfReach {
                leg,
                distance: r2.sqrt().to_f64(),
                reach: reach.to_f64(),
            });
        }
        let big_p = l1s.clone() + r2.clone() - l2s.clone();
        let big_q = l2s.clone() + r2.clone() - l1s.clone();
        let area = ((reach2.clone() - r2.clone()) * (r2.clone() - gap2.clone())).sqrt();
        let ds = match model.knee {
            KneeBranch::Forward => area,
            KneeBranch::Backward => -area,
        };
        // By-reference operations (spec/04 §4.1): each product and sum rounded as written.
        let den1 = two.mul_ref(l1).mul_ref(&r2);
        let den2 = two.mul_ref(l2).mul_ref(&r2);
        let ratio = |a: &S, b: &S, c: &S, d: &S, add: bool, den: Option<&S>| {
            // (a·b ± c·d) / den
            let mut v = a.mul_ref(b);
            if add {
                v.add_mul(c, d);
            } else {
                v.sub_mul(c, d);
            }
            if let Some(den) = den {
                v.div_assign_ref(den);
            }
            v
        };
        let s1 = ratio(&dx, &big_p, &dy, &ds, false, Some(&den1));
        let c1 = -ratio(&dy, &big_p, &dx, &ds, true, Some(&den1));
        let s2 = ratio(&dx, &big_q, &dy, &ds, true, Some(&den2));
        let c2 = ratio(&dx, &ds, &dy, &big_q, false, Some(&den2));
        let l12 = two.mul_ref(l1).mul_ref(l2);
        let s21 = -ds / l12.clone();
        let mut c21 = r2.clone() - l1s.clone();
        c21.sub_assign_ref(&l2s);
        c21.div_assign_ref(&l12);
        let (s3, c3) = &foot;
        let s31 = ratio(s3, &c1, c3, &s1, false, None);
        let c31 = ratio(c3, &c1, s3, &s1, true, None);
        let s32 = ratio(s3, &c2, c3, &s2, false, None);
        let c32 = ratio(c3, &c2, s3, &s2, true, None);
        // The branch of α ± β and α ∓ γ, from their f64 values (spec/02 §2.5).
        let (fdx, fdy, fr) = (dx.to_f64(), dy.to_f64(), r2.to_f64().sqrt());
        let alpha = fdx.atan2(-fdy);
        let beta = (big_p.to_f64() / (2.0 * l1.to_f64() * fr))
            .clamp(-1.0, 1.0)
            .acos();
        let gamma = (big_q.to_f64() / (2.0 * l2.to_f64() * fr))
            .clamp(-1.0, 1.0)
            .acos();
        let (b1, b2) = match model.knee {
            KneeBranch::Forward => (alpha + beta, alpha - gamma),
            KneeBranch::Backward => (alpha - beta, alpha + gamma),
        };
        let on_branch = |s: &S, c: &S, approx: f64| {
            let phi = s.atan2_fast(c);
            let turns = ((approx - phi.to_f64()) / std::f64::consts::TAU).round();
            if turns == 0.0 {
                phi
            } else {
                phi + S::from_int(turns as i32) * two.clone() * S::pi()
            }
        };
        let idx = leg.angles();
        y[idx[0]] = on_branch(&s1, &c1, b1);
        y[idx[1]] = on_branch(&s2, &c2, b2);
        y[idx[2]] = p.foot_angle.clone();
        let i = leg.index();
        trig.leg[i][0] = (s1, c1);
        trig.leg[i][1] = (s2, c2);
        trig.diff[i] = [(s21, c21), (s31, c31), (s32, c32)];
    }
    Ok((y, trig))
}

/// y_n and its trigonometry: [`configuration_algebraic`] at the reference precisions, else
/// [`configuration_transcendental`].
pub fn configuration<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<(Coords<S>, Trig<S>), KinematicsError> {
    if algebraic_trig::<S>() {
        configuration_algebraic(model, p)
    } else {
        configuration_transcendental(model, p)
    }
}

/// y_n by the transcendental form of spec/02 §2.5 (α, β, γ), and the trigonometry of
/// [`Trig::new`] (13 `sin_cos`): the definition the algebraic form is certified against.
pub fn configuration_transcendental<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<(Coords<S>, Trig<S>), KinematicsError> {
    let y = nominal_configuration(model, p)?;
    let trig = Trig::new(&y);
    Ok((y, trig))
}

/// y_n: the nine constraints (14), (15) solved in closed form (spec §2.5).
fn nominal_configuration<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<Coords<S>, KinematicsError> {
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
    Ok(y)
}

/// −∂φ/∂t and −∂²φ/∂t²: the program velocities and accelerations (rows a: ẋ_Hn, 0, 0;
/// legs: ankle velocity, 0), in constraint-row order.
fn program_rates<S: Real>(p: &ProgramTargets<S>) -> (SVector<S, N>, SVector<S, N>) {
    (program_velocities(p), program_accelerations(p))
}

/// −∂φ/∂t of Eqs. (14), (15): ẋ_Hn in row 0, each ankle's velocity in its leg's rows (b1),
/// zero elsewhere (spec/02 §2.4).
pub fn program_velocities<S: Real>(p: &ProgramTargets<S>) -> SVector<S, N> {
    let mut rates = SVector::<S, N>::zeros();
    rates[0] = p.hip_x.vel.clone();
    for leg in Leg::BOTH {
        let r = 3 + 3 * leg.index();
        let a = &p.ankle[leg.index()];
        rates[r] = a.vel.x.clone();
        rates[r + 1] = a.vel.y.clone();
    }
    rates
}

/// −∂²φ/∂t² of Eqs. (14), (15): ẍ_Hn in row 0, each ankle's acceleration in its leg's rows
/// (b1), zero elsewhere (spec/02 §2.4).
pub fn program_accelerations<S: Real>(p: &ProgramTargets<S>) -> SVector<S, N> {
    let mut accels = SVector::<S, N>::zeros();
    accels[0] = p.hip_x.acc.clone();
    for leg in Leg::BOTH {
        let r = 3 + 3 * leg.index();
        let a = &p.ankle[leg.index()];
        accels[r] = a.acc.x.clone();
        accels[r + 1] = a.acc.y.clone();
    }
    accels
}

/// One leg's 2×2 block G = [[l1 cos θ1, l2 cos θ2], [l1 sin θ1, l2 sin θ2]] of C (spec §2.4),
/// factored exactly as the 9×9 partial-pivot LU of C factors it (spec/04-numerics.md §4.6).
#[derive(Clone, Debug)]
struct LegBlock<S: Real> {
    /// The pivot is the sine row (|l1 sin θ1| > |l1 cos θ1|, the LU's row swap).
    sine_pivot: bool,
    /// Pivot u11 and its row's other entry u12 (first row of U).
    u11: S,
    u12: S,
    /// Multiplier l21 and the Schur complement u22.
    l21: S,
    u22: S,
}

impl<S: Real> LegBlock<S> {
    fn new(model: &Model<S>, trig: &Trig<S>, leg: Leg) -> Result<Self, KinematicsError> {
        let (s1, c1) = trig.angle(leg, 0);
        let (s2, c2) = trig.angle(leg, 1);
        let (a, b) = (model.l1.clone() * c1.clone(), model.l2.clone() * c2.clone());
        let (p, q) = (model.l1.clone() * s1.clone(), model.l2.clone() * s2.clone());
        // Ties keep the cosine row (the LU takes the first row of largest magnitude).
        let sine_pivot = p.abs() > a.abs();
        let (u11, u12, low, low2) = if sine_pivot {
            (p, q, a, b)
        } else {
            (a, b, p, q)
        };
        if u11.is_zero() {
            return Err(KinematicsError::SingularJacobian);
        }
        let l21 = low * (S::one() / u11.clone());
        let u22 = low2 - l21.clone() * u12.clone();
        if u22.is_zero() {
            return Err(KinematicsError::SingularJacobian);
        }
        Ok(LegBlock {
            sine_pivot,
            u11,
            u12,
            l21,
            u22,
        })
    }

    /// (θ̇1, θ̇2) from the ankle rows' right-hand sides with the hip's contribution removed
    /// ((rx − ẋ_H), (ry − ẏ_H), as the LU's forward substitution forms them).
    fn solve(&self, rx: S, ry: S) -> (S, S) {
        let (z1, z2) = if self.sine_pivot { (ry, rx) } else { (rx, ry) };
        let z2 = z2 - self.l21.clone() * z1.clone();
        let w2 = z2 / self.u22.clone();
        let w1 = (z1 - self.u12.clone() * w2.clone()) / self.u11.clone();
        (w1, w2)
    }
}

/// C x = r on the block structure of C (spec §2.4): the unit rows (a) give x_H, y_H, θ_T, the
/// foot rows θ_i3, and each leg's 2×2 block its (θ_i1, θ_i2).
fn solve_structured<S: Real>(blocks: &[LegBlock<S>; 2], r: &SVector<S, N>) -> Coords<S> {
    // A unit row's unknown is its right-hand side. `+ 0` turns a −0 into +0, as the dense
    // substitution's zero products do, so that printed output keeps its zeros unsigned.
    let unit = |v: &S| v.clone() + S::zero();
    let mut x = Coords::<S>::zeros();
    x[X_H] = unit(&r[0]);
    x[Y_H] = unit(&r[1]);
    x[TH_T] = unit(&r[2]);
    for leg in Leg::BOTH {
        let row = 3 + 3 * leg.index();
        let idx = leg.angles();
        // The forward substitution removes the hip rows' right-hand sides (not yet normalized).
        let rx = r[row].clone() - r[0].clone();
        let ry = r[row + 1].clone() - r[1].clone();
        let (w1, w2) = blocks[leg.index()].solve(rx, ry);
        x[idx[0]] = w1;
        x[idx[1]] = w2;
        x[idx[2]] = unit(&r[row + 2]);
    }
    x
}

/// Solves the nine constraints (14), (15) for y_n and Eq. (8) for ẏ_n, ÿ_n, exploiting the
/// block structure of C: two 2×2 leg blocks instead of a 9×9 LU (spec/04-numerics.md §4.6).
/// [`nominal_motion_dense`] is the general path it is certified against.
pub fn nominal_motion<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<NominalMotion<S>, KinematicsError> {
    let (y, trig) = configuration(model, p)?;
    let blocks = [
        LegBlock::new(model, &trig, Leg::R)?,
        LegBlock::new(model, &trig, Leg::L)?,
    ];
    let (rates, accels) = program_rates(p);
    let yd = solve_structured(&blocks, &rates);
    let c0 = velocity_products_from(model, &trig, &yd) - accels;
    let ydd = solve_structured(&blocks, &(-c0.clone()));
    let c = constraint_jacobian_from(model, &trig);
    Ok(NominalMotion {
        y,
        yd,
        ydd,
        c,
        c0,
        trig,
    })
}

/// As [`nominal_motion`], through the general 9×9 LU of C (Eq. 8 as written): the
/// independent check of the structured solve (tests/certify_structure.rs).
pub fn nominal_motion_dense<S: Real>(
    model: &Model<S>,
    p: &ProgramTargets<S>,
) -> Result<NominalMotion<S>, KinematicsError> {
    // The configuration and its trigonometry as the structured path forms them (this checks
    // the solve; the trigonometry is certified against its definition on its own).
    let (y, trig) = configuration(model, p)?;
    let c = constraint_jacobian_from(model, &trig);
    let lu = Lu::new(c.clone()).map_err(|_| KinematicsError::SingularJacobian)?;
    let (rates, accels) = program_rates(p);
    let yd = lu.solve(&rates);
    let c0 = velocity_products_from(model, &trig, &yd) - accels;
    let ydd = lu.solve(&(-c0.clone()));
    Ok(NominalMotion {
        trig,
        y,
        yd,
        ydd,
        c,
        c0,
    })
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

    /// The algebraic trigonometry (spec/04 §4.6) against its definition — the transcendental
    /// inverse kinematics of spec/02 §2.5 and the 13 `sin_cos` of `Trig::new` — at 256 bits, for
    /// both knee branches, at program instants all along the default walk and at hip–ankle
    /// vectors all around the hip (angles beyond ±π/2, where the branch of α ± β matters).
    /// Both are correctly rounded evaluations of one quantity, through a few tens of
    /// operations of condition ≲ 1e2 (the nearest approach to a singular end is 1 % of the leg):
    /// 1e-70 is ~1e6 roundings of 2^-256 ≈ 8.6e-78 and fails if a formula is off by any term.
    #[test]
    fn algebraic_trigonometry_is_the_transcendental_one_at_256_bits() {
        use crate::model::{KneeBranch, ModelSpec};
        use crate::program::{program_targets, GaitSpec, Timeline};
        use crate::reference::{with_precision, Mp};
        with_precision(256, || {
            let ten70 = rug::Integer::from(rug::Integer::u_pow_u(10, 70));
            let tol = Mp::from_rational(&rug::Rational::from((rug::Integer::from(1), ten70)));
            let close = |a: &Mp, b: &Mp, what: &str| {
                let d = (a.clone() - b.clone()).abs();
                assert!(d < tol.clone(), "{what}: {} vs {}", a.to_f64(), b.to_f64());
            };
            let gait = GaitSpec::default();
            let timeline = Timeline::new(&gait);
            let programs = timeline.programs::<Mp>(&gait);
            for knee in [KneeBranch::Forward, KneeBranch::Backward] {
                let spec = ModelSpec {
                    knee,
                    ..ModelSpec::default()
                };
                let model = spec.to_model::<Mp>();
                let mut targets = Vec::new();
                for prog in &programs {
                    for k in 0..=24 {
                        let t = prog.duration.clone() * Mp::from_int(k) / Mp::from_int(24);
                        targets.push(program_targets(prog, &t));
                    }
                }
                // Ankles all around the hip at 0.3 m and 0.6 m (l1 = 0.3, l2 = 0.35).
                for k in 0..32 {
                    let mut p = program_targets(&programs[2], &Mp::from_int(0));
                    let a = Mp::pi() * Mp::from_int(2 * k + 1) / Mp::from_int(32);
                    let r = Mp::from_int(if k % 2 == 0 { 3 } else { 6 }) / Mp::from_int(10);
                    p.ankle[0].pos.x = p.hip_x.pos.clone() + r.clone() * a.sin();
                    p.ankle[0].pos.y = p.hip_y.clone() - r * a.cos();
                    targets.push(p);
                }
                for p in &targets {
                    let (y, trig) = configuration_algebraic(&model, p).unwrap();
                    let (y0, trig0) = configuration_transcendental(&model, p).unwrap();
                    for i in 0..N {
                        close(&y[i], &y0[i], &format!("{knee:?} y[{i}]"));
                    }
                    let pairs = trig.leg.iter().chain(&trig.diff).flatten();
                    let pairs0 = trig0.leg.iter().chain(&trig0.diff).flatten();
                    for ((s, c), (s0, c0)) in pairs.zip(pairs0) {
                        close(s, s0, "sin");
                        close(c, c0, "cos");
                    }
                    assert_eq!(trig.trunk, trig0.trunk);
                }
            }
        });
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
