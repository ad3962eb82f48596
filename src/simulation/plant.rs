//! The plant: the biped of Eq. (1) under the material constraints of its current support
//! (spec/06-feedback-and-simulation.md §6.7), with its own parameters, driven by τ and an
//! optional external force. Forward dynamics from the saddle-point system of spec/03 §3.9,
//! with Baumgarte stabilisation of the material constraints; the plastic impact of a
//! landing foot (§6.10). Generic over [`Real`].

use crate::linalg::{Lu, Singular};
use crate::model::{forces_from, mass_matrix_from, Trig};
use crate::model::{
    input_matrix, mass_matrix, Coords, Leg, Model, Reaction, Torques, K, N, TH_T, X_H, Y_H,
};
use crate::program::{constraint_jacobian_from, leg_rows, velocity_products_from, ROWS_A};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// Which feet are standing, and where (the ground is y = 0; a fixed foot is flat,
/// θ_i3 = π/2): `feet[leg.index()]` is the footprint x of the ankle. In the bilateral plant
/// every standing foot is fixed there (§6.7); in the unilateral plant `modes` says how each
/// standing foot meets the ground (§6.14; [`FootMode::Flat`], today's fixed foot, at the
/// footprint).
#[derive(Clone, Debug, PartialEq)]
pub struct Support<S: Real> {
    /// Footprint x of each standing ankle, m (`None` for a free, swinging foot).
    pub feet: [Option<S>; 2],
    /// The contact mode of each standing foot (always [`FootMode::Flat`] when bilateral).
    pub modes: [FootMode<S>; 2],
}

impl<S: Real> Support<S> {
    /// Only `leg` on the ground at `x`, flat.
    pub fn single(leg: Leg, x: S) -> Self {
        let mut feet = [None, None];
        feet[leg.index()] = Some(x);
        Support {
            feet,
            modes: [FootMode::Flat, FootMode::Flat],
        }
    }
    /// Whether every standing foot is flat and sticking (the bilateral plant's constraints).
    pub fn all_flat(&self) -> bool {
        Leg::BOTH
            .iter()
            .all(|l| self.feet[l.index()].is_none() || self.modes[l.index()] == FootMode::Flat)
    }
    /// Whether `leg` is fixed.
    pub fn holds(&self, leg: Leg) -> bool {
        self.feet[leg.index()].is_some()
    }
}

/// A contact point of the sole.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Point {
    /// `heel` behind the ankle.
    Heel,
    /// `toe` ahead of the ankle.
    Toe,
}

impl Point {
    /// Heel, toe.
    pub const BOTH: [Point; 2] = [Point::Heel, Point::Toe];
    /// `heel` or `toe`.
    pub fn name(self) -> &'static str {
        match self {
            Point::Heel => "heel",
            Point::Toe => "toe",
        }
    }
    /// The other end of the sole.
    pub fn other(self) -> Point {
        match self {
            Point::Heel => Point::Toe,
            Point::Toe => Point::Heel,
        }
    }
    pub(crate) fn index(self) -> usize {
        match self {
            Point::Heel => 0,
            Point::Toe => 1,
        }
    }
}

/// How a standing foot meets the ground (spec/06 §6.14). σ = ±1 is the direction of the slip
/// velocity (+x forward); the friction force is −σ μ F_n.
#[derive(Clone, Debug, PartialEq)]
pub enum FootMode<S: Real> {
    /// Heel and toe closed and sticking: φ = [A_x − x_fp, A_y, θ_3 − π/2] (§6.7).
    Flat,
    /// Heel and toe closed, the foot sliding flat; `from`: the ankle x where the slide began.
    FlatSlide {
        /// Slip direction.
        sigma: i8,
        /// Ankle x at the slide's start, m.
        from: S,
    },
    /// Only `point` closed, sticking at ground x = `x`: the foot rotates about it.
    Pivot {
        /// The closed point.
        point: Point,
        /// Where it sticks, m.
        x: S,
    },
    /// Only `point` closed, sliding; `from`: its x where the slide began.
    PivotSlide {
        /// The closed point.
        point: Point,
        /// Slip direction.
        sigma: i8,
        /// The point's x at the slide's start, m.
        from: S,
    },
    /// No point closed.
    Open,
}

impl<S: Real> FootMode<S> {
    /// A short description: `flat`, `on its toe`, `sliding flat (+x)`, `open`, …
    pub fn describe(&self) -> String {
        let dir = |s: &i8| if *s > 0 { "+x" } else { "−x" };
        match self {
            FootMode::Flat => "flat".into(),
            FootMode::FlatSlide { sigma, .. } => format!("sliding flat ({})", dir(sigma)),
            FootMode::Pivot { point, .. } => format!("on its {}", point.name()),
            FootMode::PivotSlide { point, sigma, .. } => {
                format!("sliding on its {} ({})", point.name(), dir(sigma))
            }
            FootMode::Open => "open".into(),
        }
    }
    /// Which points (heel, toe) are closed.
    pub fn closed(&self) -> [bool; 2] {
        match self {
            FootMode::Flat | FootMode::FlatSlide { .. } => [true, true],
            FootMode::Pivot { point, .. } | FootMode::PivotSlide { point, .. } => {
                let mut c = [false, false];
                c[point.index()] = true;
                c
            }
            FootMode::Open => [false, false],
        }
    }
    pub(crate) fn sigma(&self) -> Option<i8> {
        match self {
            FootMode::FlatSlide { sigma, .. } | FootMode::PivotSlide { sigma, .. } => Some(*sigma),
            _ => None,
        }
    }
}

/// The material constraint of a fixed foot (spec/06 §6.7): φ_i = [A_x − x_fp, A_y, θ_i3 − π/2]
/// with its Jacobian C_i (the leg rows of Eq. (16)/(18)) and velocity products c_i0.
#[derive(Clone, Debug)]
pub struct FootConstraint<S: Real> {
    /// The foot's leg.
    pub leg: Leg,
    /// φ_i.
    pub phi: SVector<S, 3>,
    /// C_i = ∂φ_i/∂y (3×9).
    pub c: SMatrix<S, 3, N>,
    /// c_i0, the velocity products of φ̈_i.
    pub c0: SVector<S, 3>,
}

/// The constraints of every fixed foot at (y, ẏ), per leg (`None` for a free foot; an array,
/// so the per-sample f64 path allocates nothing).
pub fn foot_constraints<S: Real>(
    model: &Model<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> [Option<FootConstraint<S>>; 2] {
    foot_constraints_from(model, support, &Trig::new(y), y, yd)
}

/// [`foot_constraints`] with the configuration's trigonometry given.
pub(crate) fn foot_constraints_from<S: Real>(
    model: &Model<S>,
    support: &Support<S>,
    trig: &Trig<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> [Option<FootConstraint<S>>; 2] {
    let c = constraint_jacobian_from(model, trig);
    let v = velocity_products_from(model, trig, yd);
    let half_pi = S::pi() / S::from_int(2);
    Leg::BOTH.map(|leg| {
        let x = support.feet[leg.index()].as_ref()?;
        // The ankle (as `model::ankle`, same operations) from the shared trigonometry.
        let (s1, c1) = trig.angle(leg, 0).clone();
        let (s2, c2) = trig.angle(leg, 1).clone();
        let a = nalgebra::Vector2::new(
            y[X_H].clone() + model.l1.clone() * s1 + model.l2.clone() * s2,
            y[Y_H].clone() - model.l1.clone() * c1 - model.l2.clone() * c2,
        );
        let r = ROWS_A + 3 * leg.index();
        Some(FootConstraint {
            leg,
            phi: SVector::<S, 3>::new(
                a.x.clone() - x.clone(),
                a.y.clone(),
                y[leg.angles()[2]].clone() - half_pi.clone(),
            ),
            c: leg_rows(&c, leg),
            c0: v.fixed_rows::<3>(r).into_owned(),
        })
    })
}

/// The plant's response at one state (spec/06 §6.5, §6.7): ÿ and the reactions λ_i of every
/// fixed foot (zero for a free foot) for the torques τ applied, and their derivatives along
/// D torque directions G (τ + G v): ∂ÿ/∂v = Y G, ∂λ_i/∂v = S_i G, with Y = ∂ÿ/∂τ and
/// S_i = ∂λ_i/∂τ. [`forward_dynamics`] gives it at τ = 0 along every joint (G = I, D = 6:
/// the affine map in τ); the closed loop ([`respond`]) at its own τ along the force loop's
/// G_f (D = 3).
#[derive(Clone, Debug)]
pub struct Response<S: Real, const D: usize> {
    /// ÿ for τ.
    pub ydd: Coords<S>,
    /// λ_i for τ.
    pub lambda: [Reaction<S>; 2],
    /// ∂ÿ/∂v (9×D).
    pub ydd_dirs: SMatrix<S, N, D>,
    /// ∂λ_i/∂v (3×D); S_b G for the managed leg b.
    pub lambda_dirs: [SMatrix<S, 3, D>; 2],
    /// The material-constraint residuals φ_i, C_i ẏ (for the drift report), per leg.
    pub drift: [(SVector<S, 3>, SVector<S, 3>); 2],
}

impl<S: Real, const D: usize> Response<S, D> {
    /// ÿ and both reactions for the torques τ + G v.
    pub fn at(&self, v: &SVector<S, D>) -> (Coords<S>, [Reaction<S>; 2]) {
        let ydd = self.ydd.clone() + self.ydd_dirs.clone() * v.clone();
        let lam = |i: usize| self.lambda[i].clone() + self.lambda_dirs[i].clone() * v.clone();
        (ydd, [lam(0), lam(1)])
    }

    pub(crate) fn zeros() -> Self {
        let z3 = SVector::<S, 3>::zeros();
        Response {
            ydd: Coords::<S>::zeros(),
            lambda: [Reaction::<S>::zeros(), Reaction::<S>::zeros()],
            ydd_dirs: SMatrix::<S, N, D>::zeros(),
            lambda_dirs: [SMatrix::<S, 3, D>::zeros(), SMatrix::<S, 3, D>::zeros()],
            drift: [(z3.clone(), z3.clone()), (z3.clone(), z3)],
        }
    }
}

/// Solves the saddle-point system of spec/03 §3.9 for D = 9 + 3·(fixed feet) unknowns and
/// R right-hand sides (spec/06 §6.7): column 0 is the state's own
/// [M −C_iᵀ…; C_i 0 …] [ÿ; λ_i…] = [f; −c_i0 − 2α C_i ẏ − α² φ_i …], the others are
/// directions [g_j; 0] (sensitivities).
fn saddle<S: Real, const D: usize, const R: usize>(
    mass: &SMatrix<S, N, N>,
    top: &SMatrix<S, N, R>,
    rows: &[Option<FootConstraint<S>>; 2],
    yd: &Coords<S>,
    alpha: &S,
) -> Result<SMatrix<S, D, R>, Singular> {
    let mut a = SMatrix::<S, D, D>::zeros();
    let mut b = SMatrix::<S, D, R>::zeros();
    a.fixed_view_mut::<N, N>(0, 0).copy_from(mass);
    b.fixed_view_mut::<N, R>(0, 0).copy_from(top);
    let two_alpha = S::from_int(2) * alpha.clone();
    let alpha2 = alpha.sq();
    for (j, fc) in rows.iter().flatten().enumerate() {
        let r = N + 3 * j;
        a.fixed_view_mut::<N, 3>(0, r)
            .copy_from(&(-fc.c.transpose()));
        a.fixed_view_mut::<3, N>(r, 0).copy_from(&fc.c);
        let v = fc.c.clone() * yd.clone();
        let rhs = -(fc.c0.clone() + v * two_alpha.clone() + fc.phi.clone() * alpha2.clone());
        b.fixed_view_mut::<3, 1>(r, 0).copy_from(&rhs);
    }
    Ok(Lu::new(a)?.solve(&b))
}

/// Forward dynamics of the plant at (y, ẏ) with support `support`, external generalized
/// force `f_ext` and Baumgarte rate α (1/s) on the material constraints (spec/06 §6.7): the
/// [`Response`] at τ = 0 along every joint, so `at(τ)` is ÿ, λ for any τ.
pub fn forward_dynamics<S: Real>(
    model: &Model<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    f_ext: &Coords<S>,
    alpha: &S,
) -> Result<Response<S, K>, Singular> {
    let trig = Trig::new(y);
    let force = forces_from(model, &trig, yd) + f_ext.clone();
    let dirs = input_matrix::<S>().transpose();
    solve_response::<S, K, 7>(model, support, &trig, (y, yd), force, Some(dirs), alpha)
}

/// The plant's [`Response`] to given torques τ and, optionally, along three torque
/// directions G = `dirs` (6×3: the force loop's G_f; the derivatives are zero when `dirs` is
/// `None`). A cheaper [`forward_dynamics`] (4 or 1 right-hand sides instead of 7) for the
/// closed loop.
#[allow(clippy::too_many_arguments)]
pub fn respond<S: Real>(
    model: &Model<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    f_ext: &Coords<S>,
    alpha: &S,
    tau: &Torques<S>,
    dirs: Option<&SMatrix<S, K, 3>>,
) -> Result<Response<S, 3>, Singular> {
    let trig = Trig::new(y);
    let (force, b_t) = applied_force(model, &trig, yd, f_ext, tau);
    let dirs = dirs.map(|g| b_t * g.clone());
    solve_response::<S, 3, 4>(model, support, &trig, (y, yd), force, dirs, alpha)
}

/// Everything but the constraint forces on the right of Eq. (1), h + f_ext + Bᵀτ (spec/06
/// §6.7), and Bᵀ (for the force loop's directions): the one assembly of both plants.
pub(crate) fn applied_force<S: Real>(
    model: &Model<S>,
    trig: &Trig<S>,
    yd: &Coords<S>,
    f_ext: &Coords<S>,
    tau: &Torques<S>,
) -> (Coords<S>, SMatrix<S, N, K>) {
    let b_t = input_matrix::<S>().transpose();
    let force = forces_from(model, trig, yd) + f_ext.clone() + b_t.clone() * tau.clone();
    (force, b_t)
}

/// The saddle-point solve behind [`Response`]: the generalized force `force` (everything but
/// the constraint forces) and, when given, the D generalized directions `dirs` (Bᵀ G), with
/// R = D + 1 right-hand sides.
fn solve_response<S: Real, const D: usize, const R: usize>(
    model: &Model<S>,
    support: &Support<S>,
    trig: &Trig<S>,
    (y, yd): (&Coords<S>, &Coords<S>),
    force: Coords<S>,
    dirs: Option<SMatrix<S, N, D>>,
    alpha: &S,
) -> Result<Response<S, D>, Singular> {
    debug_assert_eq!(
        R,
        D + 1,
        "one right-hand side per direction and the state's own"
    );
    let mass = mass_matrix_from(model, trig);
    let rows = foot_constraints_from(model, support, trig, y, yd);
    let mut out = Response::<S, D>::zeros();
    macro_rules! unpack {
        ($x:expr, $dirs:expr) => {{
            let x = $x;
            out.ydd = x.fixed_view::<N, 1>(0, 0).into_owned();
            if $dirs {
                out.ydd_dirs = x.fixed_view::<N, D>(0, 1).into_owned();
            }
            for (j, fc) in rows.iter().flatten().enumerate() {
                let i = fc.leg.index();
                out.lambda[i] = x.fixed_view::<3, 1>(N + 3 * j, 0).into_owned();
                if $dirs {
                    out.lambda_dirs[i] = x.fixed_view::<3, D>(N + 3 * j, 1).into_owned();
                }
            }
        }};
    }
    let feet = rows.iter().flatten().count();
    match dirs {
        Some(g) => {
            let mut top = SMatrix::<S, N, R>::zeros();
            top.set_column(0, &force);
            top.fixed_view_mut::<N, D>(0, 1).copy_from(&g);
            match feet {
                0 => unpack!(saddle::<S, 9, R>(&mass, &top, &rows, yd, alpha)?, true),
                1 => unpack!(saddle::<S, 12, R>(&mass, &top, &rows, yd, alpha)?, true),
                _ => unpack!(saddle::<S, 15, R>(&mass, &top, &rows, yd, alpha)?, true),
            }
        }
        None => match feet {
            0 => unpack!(saddle::<S, 9, 1>(&mass, &force, &rows, yd, alpha)?, false),
            1 => unpack!(saddle::<S, 12, 1>(&mass, &force, &rows, yd, alpha)?, false),
            _ => unpack!(saddle::<S, 15, 1>(&mass, &force, &rows, yd, alpha)?, false),
        },
    }
    for fc in rows.iter().flatten() {
        out.drift[fc.leg.index()] = (fc.phi.clone(), fc.c.clone() * yd.clone());
    }
    Ok(out)
}

/// The generalized force of a force (F_x, F_y) at the trunk centre of mass
/// H + c_T (sin θ_T, cos θ_T) (spec/06 §6.7): J_vᵀ F.
pub fn trunk_force<S: Real>(model: &Model<S>, y: &Coords<S>, fx: &S, fy: &S) -> Coords<S> {
    let (s, c) = y[TH_T].sin_cos();
    let mut f = Coords::<S>::zeros();
    f[X_H] = fx.clone();
    f[Y_H] = fy.clone();
    f[TH_T] = model.c_t.clone() * (c * fx.clone() - s * fy.clone());
    f
}

/// Potential energy V = g [m y_H − Σ_i (μ1 cos θ_i1 + μ2 cos θ_i2 + μ3 cos θ_i3) + μ_T cos θ_T]
/// (spec/01-model.md §1.3; its gradient is `model::potential_gradient`).
pub fn potential_energy<S: Real>(model: &Model<S>, y: &Coords<S>) -> S {
    let mut v = model.mass.clone() * y[Y_H].clone() + model.mu_t.clone() * y[TH_T].cos();
    let mu = [&model.mu1, &model.mu2, &model.mu3];
    for leg in Leg::BOTH {
        for (j, &col) in leg.angles().iter().enumerate() {
            v -= mu[j].clone() * y[col].cos();
        }
    }
    v * model.g.clone()
}

/// Mechanical energy ½ ẏᵀ M ẏ + V.
pub fn mechanical_energy<S: Real>(model: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> S {
    let t = (mass_matrix(model, y) * yd.clone()).dot(yd) / S::from_int(2);
    t + potential_energy(model, y)
}

/// A plastic impact (spec/06 §6.10): the impulses Λ_i on every foot of `support` that make
/// C_i ẏ⁺ = 0 for all of them, from M (ẏ⁺ − ẏ⁻) = Σ C_iᵀ Λ_i. Returns ẏ⁺ and Λ per leg
/// (zero for a free foot), N·s, N·s, N·m·s.
pub fn plastic_impact<S: Real>(
    model: &Model<S>,
    support: &Support<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> Result<(Coords<S>, [Reaction<S>; 2]), Singular> {
    let mass = mass_matrix(model, y);
    let rows = foot_constraints(model, support, y, yd);
    let momentum = mass.clone() * yd.clone();
    macro_rules! solve {
        ($d:literal) => {{
            let mut a = SMatrix::<S, $d, $d>::zeros();
            let mut b = SVector::<S, $d>::zeros();
            a.fixed_view_mut::<N, N>(0, 0).copy_from(&mass);
            b.fixed_rows_mut::<N>(0).copy_from(&momentum);
            for (j, fc) in rows.iter().flatten().enumerate() {
                let r = N + 3 * j;
                a.fixed_view_mut::<N, 3>(0, r)
                    .copy_from(&(-fc.c.transpose()));
                a.fixed_view_mut::<3, N>(r, 0).copy_from(&fc.c);
            }
            let x = Lu::new(a)?.solve(&b);
            let mut imp = [Reaction::<S>::zeros(), Reaction::<S>::zeros()];
            for (j, fc) in rows.iter().flatten().enumerate() {
                imp[fc.leg.index()] = x.fixed_rows::<3>(N + 3 * j).into_owned();
            }
            (x.fixed_rows::<N>(0).into_owned(), imp)
        }};
    }
    Ok(match rows.iter().flatten().count() {
        0 => (yd.clone(), [Reaction::<S>::zeros(), Reaction::<S>::zeros()]),
        1 => solve!(12),
        _ => solve!(15),
    })
}
