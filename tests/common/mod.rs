//! Shared helpers of the certification suite (issue 2, §6).
//!
//! * An **independent body kinematics** of the seven-link biped, written here from the body
//!   positions of spec/01-model.md §1.1 only (e(θ) = (sin θ, −cos θ) along a leg link,
//!   f(θ) = (sin θ, cos θ) along the trunk): per body its centre of mass r, the Jacobians
//!   J_v = ∂r/∂y (2×9) and J_ω = ∂ω/∂ẏ (1×9), and the velocity-product acceleration J̇_v ẏ. It
//!   uses none of the crate's formulas (no μ constants, no M, h, C, c0): only the Table 1
//!   parameters of [`Model`]. From it: M and h in the Newton–Euler form of spec §1.8, ∂V/∂y,
//!   T and V, CoM accelerations, ankle kinematics.
//! * Gauss–Legendre nodes and weights (Newton on the Legendre polynomials).
//! * A proptest runner with a fixed seed that reports the measured extremes of each property.
//! * The default walk (K = 6, dt = 0.01 s) in f64, computed once per test binary.
#![allow(dead_code)]

use impactless::model::{Coords, Leg, Model, ModelSpec, N};
use impactless::program::GaitSpec;
use impactless::walk::{nominal_walk, Sample, WalkPlan};
use impactless::Real;
use nalgebra::{SMatrix, SVector, Vector2};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use rug::Rational;
use std::cell::Cell;
use std::fmt::Debug;
use std::sync::OnceLock;

// Column indices of y = [x_H, y_H, θ_R1, θ_R2, θ_R3, θ_L1, θ_L2, θ_L3, θ_T] (issue 2,
// "Conventions"), spelled out here rather than taken from the crate.
pub const XH: usize = 0;
pub const YH: usize = 1;
pub const TH_T: usize = 8;
pub const LEG_COLS: [[usize; 3]; 2] = [[2, 3, 4], [5, 6, 7]];

/// The columns (θ_i1, θ_i2, θ_i3) of `leg`.
pub fn cols(leg: Leg) -> [usize; 3] {
    match leg {
        Leg::R => LEG_COLS[0],
        Leg::L => LEG_COLS[1],
    }
}

/// The exact value of an f64 in the scalar type (exact at ≥ 53 bits).
pub fn lift<S: Real>(x: f64) -> S {
    S::from_rational(&Rational::from_f64(x).expect("finite"))
}

/// A coordinate vector from nine f64, exactly.
pub fn lift_vec<S: Real>(v: &[f64; N]) -> Coords<S> {
    Coords::<S>::from_fn(|i, _| lift::<S>(v[i]))
}

/// max |a_ij| as f64 (for reports and tolerances; the subtraction is done in S before).
pub fn amax<S: Real, const R: usize, const C: usize>(a: &SMatrix<S, R, C>) -> f64 {
    a.iter().map(|v| v.to_f64().abs()).fold(0.0, f64::max)
}

/// One rigid body at a state (y, ẏ).
#[derive(Clone, Debug)]
pub struct Body<S: Real> {
    pub name: &'static str,
    pub mass: S,
    /// Moment of inertia about the centre of mass, J_proximal − m c² (Steiner).
    pub inertia_com: S,
    /// Centre of mass r.
    pub pos: Vector2<S>,
    /// J_v = ∂r/∂y (2×9): ṙ = J_v ẏ.
    pub jv: SMatrix<S, 2, N>,
    /// J_ω (as a column): ω = J_ω·ẏ, CCW positive.
    pub jw: SVector<S, N>,
    /// J̇_v ẏ: r̈ = J_v ÿ + J̇_v ẏ.
    pub bias: Vector2<S>,
}

impl<S: Real> Body<S> {
    pub fn velocity(&self, yd: &Coords<S>) -> Vector2<S> {
        self.jv.clone() * yd.clone()
    }
    pub fn acceleration(&self, ydd: &Coords<S>) -> Vector2<S> {
        self.jv.clone() * ydd.clone() + self.bias.clone()
    }
    pub fn omega(&self, yd: &Coords<S>) -> S {
        self.jw.dot(yd)
    }
    pub fn alpha(&self, ydd: &Coords<S>) -> S {
        self.jw.dot(ydd)
    }
}

/// e(θ) = (sin θ, −cos θ): unit vector along a leg link.
fn e<S: Real>(th: &S) -> Vector2<S> {
    Vector2::new(th.sin(), -th.cos())
}
/// de/dθ = (cos θ, sin θ).
fn e_prime<S: Real>(th: &S) -> Vector2<S> {
    Vector2::new(th.cos(), th.sin())
}

/// A point P = H + Σ a_k e(θ_{col_k}) of a leg chain: (P, ∂P/∂y, J̇ ẏ).
///
/// Ṗ = v_H + Σ a_k θ̇_k e'(θ_k), and since d e'(θ)/dt = −θ̇ e(θ),
/// P̈ = a_H + Σ a_k (θ̈_k e'(θ_k) − θ̇_k² e(θ_k)): the velocity-product part is −Σ a_k θ̇_k² e(θ_k).
pub fn leg_point<S: Real>(
    y: &Coords<S>,
    yd: &Coords<S>,
    terms: &[(usize, S)],
) -> (Vector2<S>, SMatrix<S, 2, N>, Vector2<S>) {
    let mut pos = Vector2::new(y[XH].clone(), y[YH].clone());
    let mut jv = SMatrix::<S, 2, N>::zeros();
    jv[(0, XH)] = S::one();
    jv[(1, YH)] = S::one();
    let mut bias = Vector2::<S>::zeros();
    for (col, a) in terms {
        let th = &y[*col];
        pos += e(th) * a.clone();
        let d = e_prime(th) * a.clone();
        jv[(0, *col)] += d.x.clone();
        jv[(1, *col)] += d.y.clone();
        bias -= e(th) * (a.clone() * yd[*col].sq());
    }
    (pos, jv, bias)
}

/// The seven bodies: R thigh, shank, foot, L thigh, shank, foot, trunk.
pub fn bodies<S: Real>(model: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> Vec<Body<S>> {
    let mut out = Vec::with_capacity(7);
    for leg in [Leg::R, Leg::L] {
        let [c1, c2, c3] = cols(leg);
        // (name, chain terms (column, length), mass, inertia about the proximal joint, c).
        type Link<'a, S> = (&'static str, Vec<(usize, S)>, &'a S, &'a S, &'a S);
        let links: [Link<S>; 3] = [
            (
                "thigh",
                vec![(c1, model.c1.clone())],
                &model.m1,
                &model.j1,
                &model.c1,
            ),
            (
                "shank",
                vec![(c1, model.l1.clone()), (c2, model.c2.clone())],
                &model.m2,
                &model.j2,
                &model.c2,
            ),
            (
                "foot",
                vec![
                    (c1, model.l1.clone()),
                    (c2, model.l2.clone()),
                    (c3, model.c3.clone()),
                ],
                &model.m3,
                &model.j3,
                &model.c3,
            ),
        ];
        for (k, (name, terms, m, j, c)) in links.into_iter().enumerate() {
            let (pos, jv, bias) = leg_point(y, yd, &terms);
            let mut jw = SVector::<S, N>::zeros();
            // A leg link's CCW angular velocity is the rate of its absolute angle.
            jw[[c1, c2, c3][k]] = S::one();
            out.push(Body {
                name,
                mass: m.clone(),
                inertia_com: j.clone() - m.clone() * c.sq(),
                pos,
                jv,
                jw,
                bias,
            });
        }
    }
    // Trunk: r_T = H + c_T (sin θ_T, cos θ_T); θ_T clockwise-positive, so ω_T = −θ̇_T.
    let (st, ct) = y[TH_T].sin_cos();
    let c_t = model.c_t.clone();
    let mut jv = SMatrix::<S, 2, N>::zeros();
    jv[(0, XH)] = S::one();
    jv[(1, YH)] = S::one();
    jv[(0, TH_T)] = c_t.clone() * ct.clone();
    jv[(1, TH_T)] = -(c_t.clone() * st.clone());
    let w2 = yd[TH_T].sq();
    let mut jw = SVector::<S, N>::zeros();
    jw[TH_T] = -S::one();
    out.push(Body {
        name: "trunk",
        mass: model.m_t.clone(),
        inertia_com: model.j_t.clone() - model.m_t.clone() * c_t.sq(),
        pos: Vector2::new(
            y[XH].clone() + c_t.clone() * st.clone(),
            y[YH].clone() + c_t.clone() * ct.clone(),
        ),
        jv,
        jw,
        // d²/dt² of c_T (sin θ, cos θ) at θ̈ = 0 is −c_T θ̇² (sin θ, cos θ).
        bias: -(Vector2::new(st, ct) * (c_t * w2)),
    });
    out
}

/// g⃗ = (0, −g).
pub fn gravity<S: Real>(model: &Model<S>) -> Vector2<S> {
    Vector2::new(S::zero(), -model.g.clone())
}

/// M = Σ m J_vᵀ J_v + J_c J_ωᵀ J_ω (spec §1.8).
pub fn mass_matrix_from_bodies<S: Real>(bodies: &[Body<S>]) -> SMatrix<S, N, N> {
    let mut m = SMatrix::<S, N, N>::zeros();
    for b in bodies {
        m += b.jv.transpose() * b.jv.clone() * b.mass.clone()
            + b.jw.clone() * b.jw.transpose() * b.inertia_com.clone();
    }
    m
}

/// h = Σ J_vᵀ m (g⃗ − J̇_v ẏ) (spec §1.8; J_ω is constant, so no angular term).
pub fn forces_from_bodies<S: Real>(model: &Model<S>, bodies: &[Body<S>]) -> SVector<S, N> {
    let g = gravity(model);
    let mut h = SVector::<S, N>::zeros();
    for b in bodies {
        h += b.jv.transpose() * ((g.clone() - b.bias.clone()) * b.mass.clone());
    }
    h
}

/// ∂V/∂y with V = Σ m g r_y: Σ m g (∂r_y/∂y).
pub fn potential_gradient_from_bodies<S: Real>(
    model: &Model<S>,
    bodies: &[Body<S>],
) -> SVector<S, N> {
    let mut dv = SVector::<S, N>::zeros();
    for b in bodies {
        dv += b.jv.row(1).transpose() * (b.mass.clone() * model.g.clone());
    }
    dv
}

/// (T, V): T = Σ ½ m |ṙ|² + ½ J_c ω², V = Σ m g r_y.
pub fn energies<S: Real>(model: &Model<S>, bodies: &[Body<S>], yd: &Coords<S>) -> (S, S) {
    let half = S::one() / S::from_int(2);
    let mut t = S::zero();
    let mut v = S::zero();
    for b in bodies {
        let vel = b.velocity(yd);
        t += half.clone()
            * (b.mass.clone() * vel.dot(&vel) + b.inertia_com.clone() * b.omega(yd).sq());
        v += b.mass.clone() * model.g.clone() * b.pos.y.clone();
    }
    (t, v)
}

/// Ankle of `leg`: (position, velocity, acceleration), A = H + l1 e(θ1) + l2 e(θ2).
pub fn ankle_motion<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    ydd: &Coords<S>,
    leg: Leg,
) -> (Vector2<S>, Vector2<S>, Vector2<S>) {
    let [c1, c2, _] = cols(leg);
    let (pos, jv, bias) = leg_point(y, yd, &[(c1, model.l1.clone()), (c2, model.l2.clone())]);
    let vel = jv.clone() * yd.clone();
    let acc = jv * ydd.clone() + bias;
    (pos, vel, acc)
}

/// 2-D cross product a × b (the z component).
pub fn cross<S: Real>(a: &Vector2<S>, b: &Vector2<S>) -> S {
    a.x.clone() * b.y.clone() - a.y.clone() * b.x.clone()
}

/// Gauss–Legendre nodes and weights on [−1, 1]: Newton on P_n from the Chebyshev guesses,
/// P_n by the three-term recurrence, w_i = 2 / ((1 − x_i²) P_n'(x_i)²).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let legendre = |x: f64| {
        // (P_n(x), P_n'(x))
        let (mut p0, mut p1) = (1.0, x);
        for k in 2..=n {
            let kf = k as f64;
            let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
            p0 = p1;
            p1 = p2;
        }
        let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
        (p1, dp)
    };
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (p, dp) = legendre(x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-17 {
                    break;
                }
            }
            let (_, dp) = legendre(x);
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Runs `test` on `cases` values of `strategy` (proptest, fixed seed so the certification is
/// reproducible, no regression files), and prints the smallest and largest measure it
/// returned (the residuals quoted in the report). Panics on the first failing case (shrunk).
pub fn for_all<St>(
    what: &str,
    cases: u32,
    strategy: St,
    test: impl Fn(St::Value) -> Result<f64, TestCaseError>,
) -> (f64, f64)
where
    St: Strategy,
    St::Value: Debug,
{
    let config = Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(1992),
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let lo = Cell::new(f64::INFINITY);
    let hi = Cell::new(0.0f64);
    let result = runner.run(&strategy, |v| {
        let r = test(v)?;
        lo.set(lo.get().min(r));
        hi.set(hi.get().max(r));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{what}: {e}");
    }
    eprintln!(
        "{what}: over {cases} cases min {:.3e}, max {:.3e}",
        lo.get(),
        hi.get()
    );
    (lo.get(), hi.get())
}

/// A random configuration and velocity: x_H, y_H ∈ [−1, 1] m, every angle ∈ [−π, π],
/// every rate ∈ [−5, 5] (m/s or rad/s). Not restricted to walking poses: the identities hold
/// everywhere.
pub fn arb_state() -> impl Strategy<Value = ([f64; N], [f64; N])> {
    let pi = std::f64::consts::PI;
    (
        proptest::array::uniform9(-1.0f64..1.0),
        proptest::array::uniform9(-5.0f64..5.0),
    )
        .prop_map(move |(mut y, yd)| {
            for v in y.iter_mut().skip(2) {
                *v *= pi;
            }
            (y, yd)
        })
}

/// The default walk (Table 1, the paper's gait, K = 6, dt = 0.01 s) in f64, once per binary.
pub fn default_walk() -> &'static (WalkPlan<f64>, Vec<Sample<f64>>) {
    static WALK: OnceLock<(WalkPlan<f64>, Vec<Sample<f64>>)> = OnceLock::new();
    WALK.get_or_init(|| {
        nominal_walk::<f64>(
            &ModelSpec::default(),
            &GaitSpec::default(),
            &Rational::from((1, 100)),
        )
        .expect("default walk")
    })
}

/// Peak |value| of column `f` over the walk's samples.
pub fn peak(samples: &[Sample<f64>], f: impl Fn(&Sample<f64>) -> f64) -> f64 {
    samples.iter().map(|s| f(s).abs()).fold(0.0, f64::max)
}
