//! Shared helpers of the certification suite (issue 2, item 6).
//!
//! * An **independent body kinematics** of the seven-link biped, written here from the body
//!   positions of spec/01-model.md §1.1 only (e(θ) = (sin θ, −cos θ) along a leg link,
//!   f(θ) = (sin θ, cos θ) along the trunk): per body its centre of mass r, the Jacobians
//!   J_v = ∂r/∂y (2×9) and J_ω = ∂ω/∂ẏ (1×9), and the velocity-product acceleration J̇_v ẏ. It
//!   uses none of the crate's formulas (no μ constants, no M, h, C, c0): only the Table 1
//!   parameters of [`Model`]. From it: M and h in the Newton–Euler form of spec §1.8, ∂V/∂y,
//!   T and V, CoM accelerations, ankle kinematics.
//! * Gauss–Legendre nodes and weights (Newton on the Legendre polynomials), in any `Real`.
//! * A proptest runner with a fixed seed that reports the measured extremes of each property.
//! * The default walk (K = 6, dt = 0.01 s) in f64, computed once per test binary.
//! * Whole-walk checks, shared by `certify_walk.rs` (the default walk) and
//!   `certify_walk_properties.rs` (random feasible walks): continuity at the switches,
//!   linear and angular momentum balance, work–energy per phase, D_c C_cᵀ, φ/φ̇/φ̈ along the
//!   walk, the swing ankle at lift-off and touchdown, the support transfer of each DS phase.
//!   Each returns the measured residuals; the callers hold the tolerances. The momentum,
//!   work–energy and D_c C_cᵀ checks are generic: `certify_reference_identities.rs` runs
//!   them at 256 bits.
//! * Golden snapshot diffing ([`golden`]): what moved when a golden no longer matches.
#![allow(dead_code)]

pub mod golden;

use impactless::inverse_dynamics::InverseDynamics;
use impactless::model::{input_matrix, Coords, Leg, Model, ModelSpec, Reaction, N};
use impactless::program::{
    complement, constraint_jacobian, constraint_residual, program_targets, GaitSpec, PhaseKind,
    PhaseProgram,
};
use impactless::sample::{column_names, group_values, Group};
use impactless::walk::{nominal_walk, Sample, WalkError, WalkPlan};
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

/// max |a_ij| in the scalar type (nalgebra's `amax` needs a SIMD field, which `Mp` is not).
pub fn abs_max<S: Real, const R: usize, const C: usize>(a: &SMatrix<S, R, C>) -> S {
    a.iter().fold(S::zero(), |m, v| larger(m, v.abs()))
}

/// The larger of `a` and `b` (`b` if `a` < `b`; no NaN in these checks).
pub fn larger<S: Real>(a: S, b: S) -> S {
    if b > a {
        b
    } else {
        a
    }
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

/// Gauss–Legendre nodes and weights on [−1, 1] in f64: [`gauss_legendre_in`] at f64.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    gauss_legendre_in::<f64>(n)
}

/// Gauss–Legendre nodes and weights on [−1, 1] in the scalar type: Newton on P_n from the
/// Chebyshev guesses cos(π (i + 3/4) / (n + 1/2)), P_n by the three-term recurrence,
/// w_i = 2 / ((1 − x_i²) P_n'(x_i)²). Only `Real` operations and exact small integers (no
/// f64 constant), so the rule has the working precision. Newton stops after the first
/// correction below 4ε: the node it leaves is then off by O(correction²) plus rounding
/// (measured: ≤ 5 steps in f64 for n ≤ 256, ≤ 7 at 256 bits for n = 64, 128; never more
/// than 100).
pub fn gauss_legendre_in<S: Real>(n: usize) -> Vec<(S, S)> {
    let ni = i32::try_from(n).expect("a modest number of nodes");
    let legendre = |x: &S| {
        // (P_n(x), P_n'(x))
        let (mut p0, mut p1) = (S::one(), x.clone());
        for k in 2..=ni {
            let p2 = (S::from_int(2 * k - 1) * x.clone() * p1.clone()
                - S::from_int(k - 1) * p0.clone())
                / S::from_int(k);
            p0 = p1;
            p1 = p2;
        }
        let dp = S::from_int(ni) * (x.clone() * p1.clone() - p0) / (x.sq() - S::one());
        (p1, dp)
    };
    let tol = S::epsilon() * S::from_int(4);
    (0..ni)
        .map(|i| {
            // π (i + 3/4) / (n + 1/2), the quarters and halves exact.
            let arg = S::pi() * (S::from_int(4 * i + 3) / S::from_int(4))
                / (S::from_int(2 * ni + 1) / S::from_int(2));
            let mut x = arg.cos();
            for _ in 0..100 {
                let (p, dp) = legendre(&x);
                let dx = p / dp;
                x -= dx.clone();
                if dx.abs() < tol {
                    break;
                }
            }
            let (_, dp) = legendre(&x);
            let w = S::from_int(2) / ((S::one() - x.sq()) * dp.clone() * dp);
            (x, w)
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

// ---------------------------------------------------------------------------------------
// Whole-walk checks. They measure; the tests assert. The momentum, work–energy and
// D_c C_cᵀ checks are generic over S (f64 here, `Mp` in certify_reference_identities.rs).

/// The 21 quantities that must be continuous at a switch: τ (6), λ_R, λ_L (6), ÿ (9).
pub const CONTINUOUS: [Group; 3] = [Group::Tau, Group::Lambda, Group::Ydd];

/// Names of the continuous quantities, in the order of [`continuous_quantities`].
pub fn continuous_names() -> Vec<String> {
    let names = column_names();
    CONTINUOUS
        .iter()
        .flat_map(|g| names[g.columns()].to_vec())
        .collect()
}

/// τ, λ_R, λ_L, ÿ of a state, in the order of [`continuous_names`].
pub fn continuous_quantities(st: &InverseDynamics<f64>) -> [f64; 21] {
    let mut v = [0.0; 21];
    for (slot, x) in v.iter_mut().zip(group_values(st, &CONTINUOUS)) {
        *slot = *x;
    }
    v
}

/// The jumps of the continuous quantities at the switches of a sampled walk.
#[derive(Clone, Debug)]
pub struct SwitchJumps {
    /// Consecutive rows of different phases (the switch row pairs).
    pub switches: usize,
    /// (t, t) of switch row pairs whose times differ (there must be none).
    pub unequal_t: Vec<(f64, f64)>,
    /// Largest |left limit − right limit| over the switches, per quantity.
    pub jump: [f64; 21],
    /// Peak |value| over the whole walk, per quantity.
    pub peak: [f64; 21],
}

impl SwitchJumps {
    /// Jump of quantity `j` relative to its peak (absolute for an identically zero quantity).
    pub fn relative(&self, j: usize) -> f64 {
        if self.peak[j] > 0.0 {
            self.jump[j] / self.peak[j]
        } else {
            self.jump[j]
        }
    }
    /// The largest relative jump.
    pub fn max_relative(&self) -> f64 {
        (0..21).map(|j| self.relative(j)).fold(0.0, f64::max)
    }
    /// One message per quantity whose jump exceeds `rel` times its peak, or, for an
    /// identically zero quantity (ÿ_H, θ̈_T, θ̈_i3), is not an exact zero.
    pub fn violations(&self, rel: f64) -> Vec<String> {
        (0..21)
            .filter_map(|j| {
                let (jump, peak) = (self.jump[j], self.peak[j]);
                if peak > 0.0 {
                    (jump > rel * peak).then(|| {
                        format!("{}: jump {jump:e} of peak {peak:e}", continuous_names()[j])
                    })
                } else {
                    (jump != 0.0).then(|| {
                        format!(
                            "{}: jump {jump:e} of an identically zero quantity",
                            continuous_names()[j]
                        )
                    })
                }
            })
            .collect()
    }
}

/// Jumps of τ, λ, ÿ between the two rows of every switch (left limit first, same t).
pub fn switch_jumps(samples: &[Sample<f64>]) -> SwitchJumps {
    let q: Vec<[f64; 21]> = samples
        .iter()
        .map(|s| continuous_quantities(&s.state))
        .collect();
    let mut out = SwitchJumps {
        switches: 0,
        unequal_t: Vec::new(),
        jump: [0.0; 21],
        peak: [0.0; 21],
    };
    for v in &q {
        for (p, x) in out.peak.iter_mut().zip(v) {
            *p = p.max(x.abs());
        }
    }
    for k in 0..samples.len().saturating_sub(1) {
        if samples[k].phase == samples[k + 1].phase {
            continue;
        }
        out.switches += 1;
        if samples[k].t != samples[k + 1].t {
            out.unequal_t.push((samples[k].t, samples[k + 1].t));
        }
        for ((jump, l), r) in out.jump.iter_mut().zip(&q[k]).zip(&q[k + 1]) {
            *jump = jump.max((l - r).abs());
        }
    }
    out
}

/// Linear and angular momentum balance of the whole biped at every sample, from the body
/// kinematics (not M or h): the largest relative residuals (linear, angular) over the walk.
///
/// Σ m_j a_j = Σ m_j g⃗ + Σ_legs F and Σ (r_j × m_j a_j + J_cj ω̇_j) = Σ r_j × m_j g⃗ +
/// Σ_legs (A × F + M) about the origin (v × m v = 0), each residual relative to the sum of
/// the magnitudes of its terms. Computed in S; only the final ratios are converted to f64.
pub fn momentum_residual<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> (f64, f64) {
    let p = &plan.model;
    let g = gravity(p);
    let (mut wl, mut wa) = (S::zero(), S::zero());
    for s in samples {
        let m = &s.state.motion;
        let bd = bodies(p, &m.y, &m.yd);
        let mut dp = Vector2::<S>::zeros();
        let mut weight = Vector2::<S>::zeros();
        let mut dl = S::zero();
        let mut gravity_moment = S::zero();
        let (mut scale_l, mut scale_a) = (S::zero(), S::zero());
        for b in &bd {
            let ma = b.acceleration(&m.ydd) * b.mass.clone();
            let mg = g.clone() * b.mass.clone();
            dp += ma.clone();
            weight += mg.clone();
            let h = cross(&b.pos, &ma) + b.inertia_com.clone() * b.alpha(&m.ydd);
            let gm = cross(&b.pos, &mg);
            dl += h.clone();
            gravity_moment += gm.clone();
            scale_l += abs_max(&ma) + b.mass.clone() * p.g.clone();
            scale_a += h.abs() + gm.abs();
        }
        let mut ground = Vector2::<S>::zeros();
        let mut ground_moment = S::zero();
        for leg in [Leg::R, Leg::L] {
            let lam = &s.state.reactions[leg.index()];
            let f = Vector2::new(lam[0].clone(), lam[1].clone());
            let (a, _, _) = ankle_motion(p, &m.y, &m.yd, &m.ydd, leg);
            let af = cross(&a, &f);
            ground += f.clone();
            ground_moment += af.clone() + lam[2].clone();
            scale_l += abs_max(&f);
            scale_a += af.abs() + lam[2].abs();
        }
        let rl = abs_max(&(ground + weight - dp)) / scale_l;
        let ra = (ground_moment + gravity_moment - dl).abs() / scale_a;
        wl = larger(wl, rl);
        wa = larger(wa, ra);
    }
    (wl.to_f64(), wa.to_f64())
}

/// E = T + V of a state, from the body kinematics.
pub fn walk_energy<S: Real>(plan: &WalkPlan<S>, st: &InverseDynamics<S>) -> S {
    let m = &st.motion;
    let (t, v) = energies(&plan.model, &bodies(&plan.model, &m.y, &m.yd), &m.yd);
    t + v
}

/// The work–energy balance of one phase, in the scalar type.
#[derive(Clone, Debug)]
pub struct PhaseWork<S: Real> {
    pub phase: String,
    /// E(T) − E(0).
    pub delta_e: S,
    /// ∫ τ·(B ẏ) dt over the phase (Gauss–Legendre).
    pub work: S,
    /// ∫|τ·Bẏ| dt + |E(0)| + |E(T)|: the magnitude the residual is relative to.
    pub scale: S,
}

impl<S: Real> PhaseWork<S> {
    /// |ΔE − W| / scale (the difference taken in S).
    pub fn residual(&self) -> f64 {
        ((self.delta_e.clone() - self.work.clone()).abs() / self.scale.clone()).to_f64()
    }
    /// |W − W_finer| / scale of `finer`: how much a finer quadrature of the same phase
    /// changes the work (the difference taken in S).
    pub fn work_change(&self, finer: &PhaseWork<S>) -> f64 {
        ((self.work.clone() - finer.work.clone()).abs() / finer.scale.clone()).to_f64()
    }
}

/// Work–energy per phase with `nodes`-point Gauss–Legendre quadrature of τ·(B ẏ) on
/// `plan.state(phase, t)`. Fixed feet do no work and a swing foot has no reaction, so ΔE is
/// the torques' work alone.
pub fn work_energy_residuals<S: Real>(
    plan: &WalkPlan<S>,
    nodes: usize,
) -> Result<Vec<PhaseWork<S>>, WalkError> {
    work_energy_panels(plan, nodes, 1)
}

/// As [`work_energy_residuals`], with the `nodes`-point rule on each of `panels` equal
/// sub-intervals of every phase (composite Gauss–Legendre: halving the panel doubles the
/// relative distance of the inverse kinematics' complex branch points from the interval).
pub fn work_energy_panels<S: Real>(
    plan: &WalkPlan<S>,
    nodes: usize,
    panels: usize,
) -> Result<Vec<PhaseWork<S>>, WalkError> {
    let phases: Vec<usize> = (0..plan.timeline.phases.len()).collect();
    work_energy_phases(plan, &phases, nodes, panels)
}

/// As [`work_energy_panels`], for the phases (indices into the timeline) `phases` only.
pub fn work_energy_phases<S: Real>(
    plan: &WalkPlan<S>,
    phases: &[usize],
    nodes: usize,
    panels: usize,
) -> Result<Vec<PhaseWork<S>>, WalkError> {
    let b = input_matrix::<S>();
    let rule = gauss_legendre_in::<S>(nodes);
    let half = S::one() / S::from_int(2);
    let panels = i32::try_from(panels).expect("a modest number of panels");
    phases
        .iter()
        .map(|&i| {
            let tt = plan.programs[i].duration.clone();
            let h = tt.clone() / S::from_int(panels);
            let (mut w, mut wabs) = (S::zero(), S::zero());
            for p in 0..panels {
                let a = h.clone() * S::from_int(p);
                for (x, wt) in &rule {
                    let t = a.clone() + half.clone() * h.clone() * (x.clone() + S::one());
                    let st = plan.state(i, &t)?;
                    let power = st.tau.dot(&(b.clone() * st.motion.yd.clone()));
                    let c = half.clone() * h.clone() * wt.clone();
                    w += c.clone() * power.clone();
                    wabs += c * power.abs();
                }
            }
            let e0 = walk_energy(plan, &plan.state(i, &S::zero())?);
            let e1 = walk_energy(plan, &plan.state(i, &tt)?);
            Ok(PhaseWork {
                phase: plan.timeline.phases[i].name(),
                delta_e: e1.clone() - e0.clone(),
                work: w,
                scale: wabs + e0.abs() + e1.abs(),
            })
        })
        .collect()
}

/// φ, φ̇, φ̈ at one instant from the ankle kinematics here and the program targets:
/// (|φ|∞, |φ̇|∞, |φ̈|∞, |C ẏ + ∂φ/∂t|∞), C being the crate's Jacobian in the last one.
pub fn program_violation<S: Real>(
    model: &Model<S>,
    prog: &PhaseProgram<S>,
    t_local: &S,
    y: &Coords<S>,
    yd: &Coords<S>,
    ydd: &Coords<S>,
) -> [f64; 4] {
    let tg = program_targets(prog, t_local);
    let phi = amax(&constraint_residual(model, y, &tg));
    let mut pos = vec![
        y[XH].clone() - tg.hip_x.pos.clone(),
        y[YH].clone() - tg.hip_y.clone(),
        y[TH_T].clone(),
    ];
    let mut vel = vec![
        yd[XH].clone() - tg.hip_x.vel.clone(),
        yd[YH].clone(),
        yd[TH_T].clone(),
    ];
    let mut acc = vec![
        ydd[XH].clone() - tg.hip_x.acc.clone(),
        ydd[YH].clone(),
        ydd[TH_T].clone(),
    ];
    // −∂φ/∂t in constraint-row order (rows a, R leg, L leg).
    let mut rates = Coords::<S>::zeros();
    rates[0] = tg.hip_x.vel.clone();
    for (k, leg) in [Leg::R, Leg::L].into_iter().enumerate() {
        let (a, v, ac) = ankle_motion(model, y, yd, ydd, leg);
        let t = &tg.ankle[k];
        let c3 = cols(leg)[2];
        pos.push(a.x.clone() - t.pos.x.clone());
        pos.push(a.y.clone() - t.pos.y.clone());
        pos.push(y[c3].clone() - tg.foot_angle.clone());
        vel.push(v.x.clone() - t.vel.x.clone());
        vel.push(v.y.clone() - t.vel.y.clone());
        vel.push(yd[c3].clone());
        acc.push(ac.x.clone() - t.acc.x.clone());
        acc.push(ac.y.clone() - t.acc.y.clone());
        acc.push(ydd[c3].clone());
        rates[3 + 3 * k] = t.vel.x.clone();
        rates[4 + 3 * k] = t.vel.y.clone();
    }
    let m = |v: &Vec<S>| v.iter().map(|x| x.to_f64().abs()).fold(0.0, f64::max);
    let phid = amax(&(constraint_jacobian(model, y) * yd.clone() - rates));
    [phi.max(m(&pos)), m(&vel), m(&acc), phid]
}

/// [`program_violation`] at every sample: the largest (|φ|, |φ̇|, |φ̈|, |Cẏ + ∂φ/∂t|).
pub fn program_residuals(plan: &WalkPlan<f64>, samples: &[Sample<f64>]) -> [f64; 4] {
    let mut worst = [0.0f64; 4];
    for s in samples {
        let m = &s.state.motion;
        let d = program_violation(
            &plan.model,
            &plan.programs[s.phase],
            &s.t_local,
            &m.y,
            &m.yd,
            &m.ydd,
        );
        for k in 0..4 {
            worst[k] = worst[k].max(d[k]);
        }
    }
    worst
}

/// max |D_c C_cᵀ| over the samples: the crate's D_c (Eq. 17) of the standing leg against
/// the standing foot's constraint rows [J_v(ankle); e_θ3] from the ankle kinematics here.
/// The maximum is taken in S; only it is converted to f64.
pub fn complement_residual<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> f64 {
    let p = &plan.model;
    let mut worst = S::zero();
    for s in samples {
        let m = &s.state.motion;
        let standing = plan.standing(s.phase);
        let [c1, c2, c3] = cols(standing);
        let (_, jv, _) = leg_point(&m.y, &m.yd, &[(c1, p.l1.clone()), (c2, p.l2.clone())]);
        let mut cc = SMatrix::<S, 3, N>::zeros();
        cc.fixed_rows_mut::<2>(0).copy_from(&jv);
        cc[(2, c3)] = S::one();
        let prod = complement(p, &m.y, standing) * cc.transpose();
        worst = larger(worst, abs_max(&prod));
    }
    worst.to_f64()
}

/// The swing ankle (b1) at lift-off (t* = 0) and touchdown (t* = T) of every SS phase, from
/// the ankle kinematics here: the largest (position error against the footprint, |velocity|,
/// |acceleration|), foot angle θ_i3 and its rates included. A swing moves its ankle by 2s.
pub fn swing_ankle_ends<S: Real>(
    plan: &WalkPlan<S>,
    gait: &GaitSpec,
) -> Result<[f64; 3], WalkError> {
    let stride = Rational::from(2 * gait.s.rational());
    let mut worst = [0.0f64; 3];
    for (i, phase) in plan.timeline.phases.iter().enumerate() {
        if phase.kind != PhaseKind::Single {
            continue;
        }
        let leg = phase.swing().expect("an SS phase has a swing leg");
        let lift = phase.ankles[leg.index()].clone();
        let land = Rational::from(&lift + &stride);
        for (t, x) in [(S::zero(), lift), (plan.programs[i].duration.clone(), land)] {
            let st = plan.state(i, &t)?;
            let m = &st.motion;
            let (a, v, ac) = ankle_motion(&plan.model, &m.y, &m.yd, &m.ydd, leg);
            let c3 = cols(leg)[2];
            let dx = (a.x.clone() - S::from_rational(&x)).to_f64().abs();
            let pos = dx.max(a.y.to_f64().abs());
            let vel =
                v.x.to_f64()
                    .abs()
                    .max(v.y.to_f64().abs())
                    .max(m.yd[c3].to_f64().abs());
            let acc =
                ac.x.to_f64()
                    .abs()
                    .max(ac.y.to_f64().abs())
                    .max(m.ydd[c3].to_f64().abs());
            worst = [worst[0].max(pos), worst[1].max(vel), worst[2].max(acc)];
        }
    }
    Ok(worst)
}

/// The support transfer of one DS phase (Eq. 19 and Eq. 6 at its ends).
#[derive(Clone, Debug)]
pub struct SupportTransfer {
    pub phase: String,
    /// The managed leg's reaction at t* = T_d (lift-off): must be exactly zero.
    pub managed_at_liftoff: Reaction<f64>,
    /// The managed leg's reaction at t* = 0 minus λ_b0 (exactly zero: cos 0 = 1).
    pub managed_at_start_minus_b0: Reaction<f64>,
    /// max |λ_c(0)| of the landing (standing) leg, which had no reaction as a swing leg.
    pub landing_at_touchdown: f64,
}

/// [`SupportTransfer`] of every DS phase of the plan.
pub fn support_transfers(plan: &WalkPlan<f64>) -> Result<Vec<SupportTransfer>, WalkError> {
    let mut out = Vec::new();
    for (i, phase) in plan.timeline.phases.iter().enumerate() {
        if phase.kind != PhaseKind::Double {
            continue;
        }
        let managed = phase.managed().expect("a DS phase has a managed leg");
        let prog = &plan.programs[i];
        let end = plan.state(i, &prog.duration)?;
        let start = plan.state(i, &0.0)?;
        let b0 = plan.lambda_b0[i].expect("λ_b0 of a DS phase");
        out.push(SupportTransfer {
            phase: phase.name(),
            managed_at_liftoff: end.reactions[managed.index()],
            managed_at_start_minus_b0: start.reactions[managed.index()] - b0,
            landing_at_touchdown: start.reactions[phase.standing.index()].amax(),
        });
    }
    Ok(out)
}
