//! Certification of the crate's only solver, the LU with partial pivoting of `src/linalg.rs`
//! (spec/04-numerics.md §4.3), shared by f64 and MPFR. Random N×N matrices (N = 3, 6, 9: the
//! sizes of C_c M⁻¹ C_cᵀ, D_c Bᵀ, and M and C) with chosen singular values,
//! A = Q₁ diag(σ) Q₂ with Q₁, Q₂ products of three random Householder reflections and σ
//! log-spaced from 1 down to 1/κ, κ from 1 (well conditioned) to 1e8 (ill conditioned).
//!
//! The bounds are Higham's (*Accuracy and Stability of Numerical Algorithms*, 2nd ed.,
//! Thms 9.3, 9.4), with γ_k = kε/(1 − kε) and ε the scalar's `epsilon()` (2^(1−p)):
//! * reconstruction: PA = L̂Û + ΔA with |ΔA| ≤ γ_N |L̂||Û|. Forming P A − L̂Û in the same
//!   arithmetic adds another γ_N |L̂||Û| (the products) and one rounding of the difference,
//!   so ‖PA − fl(L̂Û)‖₁ ≤ γ_{2N+1} ‖|L̂||Û|‖₁. Independent of κ: LU is backward stable
//!   whatever the conditioning; ‖|L̂||Û|‖₁ / ‖A‖₁ (the growth) is measured, not assumed.
//! * solve residual: (A + ΔA) x̂ = b with |ΔA| ≤ γ_{3N} |L̂||Û|, so
//!   ‖b − A x̂‖₁ ≤ γ_{3N} ‖|L̂||Û|‖₁ ‖x̂‖₁, plus γ_{N+1}(‖b‖₁ + ‖A‖₁‖x̂‖₁) for forming the
//!   residual itself. Also independent of κ.
//! * forward error against a known x with b = fl(A x): the backward error above and the
//!   rounding of b (γ_N |A||x|) are amplified by κ₁(A) = ‖A‖₁‖A⁻¹‖₁, measured per matrix with
//!   `linalg::condition1`: ‖x̂ − x‖₁/‖x‖₁ ≤ κ₁ (γ_{3N} g + γ_N) / (1 − κ₁ γ_{3N} g), g the
//!   measured growth. This is the c·ε·κ tolerance, with c = 3N g + N to first order.
//!
//! * pivoting: P is a permutation and every multiplier |l_ij| ≤ 1 (exactly, no tolerance).
//!
//! Each check returns measured/bound, so ≤ 1 is the assertion and the printed maxima show the
//! margin. A factorization whose L is wrong by 100× the bound is rejected by the same check
//! (`reconstruction_check_rejects_a_wrong_factor`).

mod common;

use common::for_all;
use impactless::linalg::{condition1, mul_in_place, norm1, tr_mul_in_place, Lu};
use impactless::reference::{with_precision, Mp};
use impactless::Real;
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use rug::Rational;

/// The f64 `x`, exactly, in the scalar type.
fn lift<S: Real>(x: f64) -> S {
    S::from_rational(&Rational::from_f64(x).expect("finite"))
}

/// γ_k = kε/(1 − kε).
fn gamma<S: Real>(k: usize) -> f64 {
    let ke = k as f64 * S::epsilon().to_f64();
    ke / (1.0 - ke)
}

/// Random draws: three Householder vectors per side, the right-hand side x, log10 κ.
#[derive(Clone, Debug)]
struct Draw<const N: usize> {
    left: [[f64; N]; 3],
    right: [[f64; N]; 3],
    x: [f64; N],
    log_kappa: f64,
}

fn arb_draw<const N: usize>(max_log_kappa: f64) -> impl Strategy<Value = Draw<N>> {
    let v = || proptest::array::uniform::<_, N>(-1.0f64..1.0);
    (
        [v(), v(), v()],
        [v(), v(), v()],
        v(),
        0.0f64..=max_log_kappa,
    )
        .prop_map(|(left, right, x, log_kappa)| Draw {
            left,
            right,
            x,
            log_kappa,
        })
}

/// I − 2 v vᵀ / (vᵀ v), orthogonal up to rounding (v ≠ 0 almost surely).
fn householder<S: Real, const N: usize>(v: &[f64; N]) -> SMatrix<S, N, N> {
    let v = SVector::<S, N>::from_fn(|i, _| lift::<S>(v[i]));
    let vtv = v.dot(&v);
    SMatrix::<S, N, N>::identity() - v.clone() * v.transpose() * (S::from_int(2) / vtv)
}

fn product<S: Real, const N: usize>(vs: &[[f64; N]; 3]) -> SMatrix<S, N, N> {
    vs.iter()
        .fold(SMatrix::<S, N, N>::identity(), |q, v| q * householder(v))
}

/// A = Q₁ diag(σ) Q₂, σ_i = κ^(−i/(N−1)).
fn matrix<S: Real, const N: usize>(d: &Draw<N>) -> SMatrix<S, N, N> {
    let sigma = SMatrix::<S, N, N>::from_fn(|i, j| {
        if i == j {
            lift::<S>(10f64.powf(-d.log_kappa * i as f64 / (N - 1) as f64))
        } else {
            S::zero()
        }
    });
    product::<S, N>(&d.left) * sigma * product::<S, N>(&d.right)
}

fn abs<S: Real, const R: usize, const C: usize>(a: &SMatrix<S, R, C>) -> SMatrix<S, R, C> {
    a.map(|v| v.abs())
}

/// P A for the factorization's row permutation.
fn permuted<S: Real, const N: usize>(lu: &Lu<S, N>, a: &SMatrix<S, N, N>) -> SMatrix<S, N, N> {
    let p = lu.permutation();
    SMatrix::<S, N, N>::from_fn(|i, j| a[(p[i], j)].clone())
}

/// What one matrix measured: κ₁, growth ‖|L||U|‖₁/‖A‖₁, and measured/bound of the three checks.
#[derive(Clone, Copy, Debug)]
struct Measure {
    kappa: f64,
    growth: f64,
    reconstruction: f64,
    residual: f64,
    forward: f64,
}

/// ‖PA − LU‖₁ / (γ_{2N+1} ‖|L||U|‖₁) for given factors.
fn reconstruction_ratio<S: Real, const N: usize>(
    pa: &SMatrix<S, N, N>,
    l: &SMatrix<S, N, N>,
    u: &SMatrix<S, N, N>,
) -> f64 {
    let lu_abs = norm1(&(abs(l) * abs(u))).to_f64();
    let err = norm1(&(pa.clone() - l.clone() * u.clone())).to_f64();
    err / (gamma::<S>(2 * N + 1) * lu_abs)
}

fn measure<S: Real, const N: usize>(d: &Draw<N>) -> Measure {
    let a = matrix::<S, N>(d);
    let lu = Lu::new(a.clone()).expect("σ_min > 0: regular");
    let (l, u) = (lu.lower(), lu.upper());
    // Partial pivoting: P is a permutation and every multiplier |l_ij| ≤ 1 (the pivot is the
    // column's largest entry), which is what keeps the growth small; without pivoting the
    // bounds below would still hold but with a growth that can be arbitrarily large.
    let mut p = lu.permutation();
    p.sort_unstable();
    assert_eq!(
        p,
        std::array::from_fn::<usize, N, _>(|i| i),
        "not a permutation"
    );
    assert!(
        l.iter().all(|v| v.abs() <= S::one()),
        "multiplier above 1: {l:?}"
    );
    let norm_a = norm1(&a).to_f64();
    let lu_abs = norm1(&(abs(&l) * abs(&u))).to_f64();
    let growth = lu_abs / norm_a;
    let reconstruction = reconstruction_ratio(&permuted(&lu, &a), &l, &u);

    let x = SVector::<S, N>::from_fn(|i, _| lift::<S>(d.x[i]));
    let b = a.clone() * x.clone();
    let xh = lu.solve(&b);
    let nx = norm1(&xh).to_f64();
    let res = norm1(&(b.clone() - a.clone() * xh.clone())).to_f64();
    let res_bound =
        gamma::<S>(3 * N) * lu_abs * nx + gamma::<S>(N + 1) * (norm1(&b).to_f64() + norm_a * nx);
    let residual = res / res_bound;

    let kappa = condition1(&a).expect("regular").to_f64();
    let be = gamma::<S>(3 * N) * growth;
    assert!(kappa * be < 0.5, "first-order bound needs κ γ g ≪ 1");
    let fwd_bound = kappa * (be + gamma::<S>(N)) / (1.0 - kappa * be);
    let forward = norm1(&(xh - x.clone())).to_f64() / norm1(&x).to_f64() / fwd_bound;
    Measure {
        kappa,
        growth,
        reconstruction,
        residual,
        forward,
    }
}

/// Runs `cases` draws of size N at κ ≤ 10^max_log_kappa in f64 and, for every `mp_every`-th
/// draw, at 256 bits; asserts each ratio ≤ 1 and prints the largest ratios.
fn certify<const N: usize>(cases: u32, max_log_kappa: f64, mp: bool) {
    let worst = std::cell::Cell::new([0.0f64; 5]);
    let what = format!(
        "LU {N}×{N} {} κ ≤ 1e{max_log_kappa}: max measured/bound",
        if mp { "MPFR 256" } else { "f64" }
    );
    for_all(&what, cases, arb_draw::<N>(max_log_kappa), |d| {
        let m = if mp {
            with_precision(256, || measure::<Mp, N>(&d))
        } else {
            measure::<f64, N>(&d)
        };
        // The matrix has the conditioning it was built for (κ₁ and κ₂ agree within a factor N).
        let k2 = 10f64.powf(d.log_kappa);
        prop_assert!(
            m.kappa >= k2 / N as f64 && m.kappa <= k2 * N as f64,
            "{m:?}"
        );
        for (what, r) in [
            ("‖PA − LU‖", m.reconstruction),
            ("‖b − Ax̂‖", m.residual),
            ("‖x̂ − x‖", m.forward),
        ] {
            prop_assert!(r <= 1.0, "{what} at {r:.3} of its bound ({m:?})");
        }
        let w = worst.get();
        worst.set([
            w[0].max(m.kappa),
            w[1].max(m.growth),
            w[2].max(m.reconstruction),
            w[3].max(m.residual),
            w[4].max(m.forward),
        ]);
        Ok(m.reconstruction.max(m.residual).max(m.forward))
    });
    let w = worst.get();
    eprintln!(
        "  {what}: κ₁ ≤ {:.2e}, growth ≤ {:.2}, reconstruction {:.2e}, residual {:.2e}, forward {:.2e}",
        w[0], w[1], w[2], w[3], w[4]
    );
}

// Default tier: ~100 f64 and ~24 MPFR matrices, well under a second in all.

#[test]
fn lu_reconstructs_and_solves_well_conditioned_f64() {
    certify::<3>(32, 1.0, false);
    certify::<6>(32, 1.0, false);
    certify::<9>(32, 1.0, false);
}

#[test]
fn lu_reconstructs_and_solves_ill_conditioned_f64() {
    certify::<3>(32, 8.0, false);
    certify::<6>(32, 8.0, false);
    certify::<9>(32, 8.0, false);
}

#[test]
fn lu_reconstructs_and_solves_at_256_bits() {
    certify::<3>(8, 8.0, true);
    certify::<6>(8, 8.0, true);
    certify::<9>(8, 8.0, true);
    // At 256 bits the first-order bound holds far beyond what f64 can resolve.
    certify::<9>(8, 60.0, true);
}

/// Deep tier: `cargo test --test certify_linalg -- --ignored`.
#[test]
#[ignore]
fn lu_deep_tier() {
    for mp in [false, true] {
        let n = if mp { 128 } else { 2048 };
        certify::<3>(n, 8.0, mp);
        certify::<6>(n, 8.0, mp);
        certify::<9>(n, 8.0, mp);
    }
}

#[test]
fn reconstruction_check_rejects_a_wrong_factor() {
    // The check is not vacuous: one entry of L off by 100× the bound's size fails it.
    let d = Draw::<9> {
        left: [[0.3, -0.2, 0.9, 0.1, -0.5, 0.4, 0.7, -0.8, 0.2]; 3],
        right: [[-0.6, 0.5, 0.1, 0.8, -0.3, 0.2, -0.9, 0.4, 0.6]; 3],
        x: [1.0; 9],
        log_kappa: 4.0,
    };
    let a = matrix::<f64, 9>(&d);
    let lu = Lu::new(a).unwrap();
    let (mut l, u) = (lu.lower(), lu.upper());
    let pa = permuted(&lu, &a);
    let ok = reconstruction_ratio(&pa, &l, &u);
    assert!(ok <= 1.0, "{ok}");
    let lu_abs = norm1(&(abs(&l) * abs(&u)));
    let bound = gamma::<f64>(19) * lu_abs;
    // Perturb L[8][0] by δ: ΔL U is δ times U's row 0 in row 8, ‖ΔL U‖₁ = δ max_j |U_0j|.
    l[(8, 0)] += 100.0 * bound / u.row(0).amax();
    let bad = reconstruction_ratio(&pa, &l, &u);
    eprintln!("reconstruction ratio: true factors {ok:.3e}, L off in one entry {bad:.3e}");
    assert!(bad > 10.0, "wrong L accepted: {bad}");
}

/// Bitwise identity of two scalars: the same value and, for zeros, the same sign (1/±0 is
/// ±∞).
fn identical<S: Real>(a: &S, b: &S) -> bool {
    a == b && (S::one() / a.clone() > S::zero()) == (S::one() / b.clone() > S::zero())
}

/// Entry k of a test matrix from the drawn (kind, value) pairs: 0, −0, the value's sign (±1)
/// or the value (kinds 3 and 4: random entries twice as often).
fn entry<S: Real>(entries: &[(u8, f64)], k: usize) -> S {
    let (kind, x) = entries[k % entries.len()];
    match kind {
        0 => S::zero(),
        1 => -S::zero(),
        2 => lift::<S>(x.signum()),
        _ => lift::<S>(x),
    }
}

/// `linalg::mul_in_place` and `tr_mul_in_place` (the reference path's products) give nalgebra's `*`
/// to the last bit, signed zeros included (the goldens print them), for entries drawn from
/// {0, −0, ±1, random}: the products keep nalgebra's order of roundings.
fn products_are_nalgebras<S: Real>(entries: &[(u8, f64)]) -> Result<f64, TestCaseError> {
    let pick = |k: usize| -> S { entry(entries, k) };
    let a = SMatrix::<S, 6, 9>::from_fn(|i, j| pick(9 * i + j));
    let b = SMatrix::<S, 9, 4>::from_fn(|i, j| pick(54 + 4 * i + j));
    let c = SMatrix::<S, 6, 4>::from_fn(|i, j| pick(90 + 4 * i + j));
    let (fast, nalgebra) = (mul_in_place(&a, &b), a.clone() * b.clone());
    let (fast_t, nalgebra_t) = (tr_mul_in_place(&a, &c), a.transpose() * c.clone());
    for (x, y) in fast
        .iter()
        .zip(nalgebra.iter())
        .chain(fast_t.iter().zip(nalgebra_t.iter()))
    {
        prop_assert!(identical(x, y), "{x:?} vs {y:?}");
    }
    Ok(0.0)
}

#[test]
fn in_place_products_are_nalgebras_to_the_bit() {
    let entries = proptest::collection::vec((0u8..4, -10.0f64..10.0), 1..130);
    for_all("products f64", 512, entries.clone(), |e| {
        products_are_nalgebras::<f64>(&e)
    });
    with_precision(256, || {
        for_all("products 256 bits", 64, entries, |e| {
            products_are_nalgebras::<Mp>(&e)
        })
    });
}

#[test]
fn the_bitwise_check_sees_a_signed_zero() {
    // `identical` is not value equality: 0 and −0 differ, as do 1 and 1 + ε.
    assert!(!identical(&0.0f64, &-0.0));
    assert!(identical(&-0.0f64, &-0.0));
    assert!(!identical(&1.0f64, &(1.0 + f64::EPSILON)));
    with_precision(256, || {
        assert!(!identical(&Mp::from_int(0), &-Mp::from_int(0)))
    });
}

/// The two forms of the LU (`new_in_place`/`solve_in_place` for MPFR, `new_by_value`/
/// `solve_by_value` for f64) give the same bits, signed zeros included, in both scalars:
/// random 9×9 matrices with exact zeros, negative zeros and ±1 entries (pivoting on ties
/// and zero multipliers) and four right-hand sides.
fn lu_forms_agree<S: Real>(entries: &[(u8, f64)]) -> Result<f64, TestCaseError> {
    let pick = |k: usize| -> S { entry(entries, k) };
    let a = SMatrix::<S, 9, 9>::from_fn(|i, j| pick(9 * i + j + 7));
    let b = SMatrix::<S, 9, 4>::from_fn(|i, j| pick(4 * i + j + 3));
    match (Lu::new_in_place(a.clone()), Lu::new_by_value(a)) {
        (Ok(x), Ok(y)) => {
            let (lx, ly) = (x.lower(), y.lower());
            let (ux, uy) = (x.upper(), y.upper());
            prop_assert_eq!(x.permutation(), y.permutation());
            let (sx, sy) = (x.solve_in_place(&b), y.solve_by_value(&b));
            for (p, q) in lx
                .iter()
                .zip(ly.iter())
                .chain(ux.iter().zip(uy.iter()))
                .chain(sx.iter().zip(sy.iter()))
            {
                prop_assert!(identical(p, q), "{p:?} vs {q:?}");
            }
        }
        (Err(x), Err(y)) => prop_assert_eq!(x, y),
        (x, y) => prop_assert!(
            false,
            "one form factored, the other not: {:?} {:?}",
            x.is_ok(),
            y.is_ok()
        ),
    }
    Ok(0.0)
}

#[test]
fn in_place_and_by_value_lu_agree_to_the_bit() {
    let entries = proptest::collection::vec((0u8..5, -10.0f64..10.0), 1..100);
    for_all("LU forms f64", 512, entries.clone(), |e| {
        lu_forms_agree::<f64>(&e)
    });
    with_precision(256, || {
        for_all("LU forms 256 bits", 64, entries, |e| {
            lu_forms_agree::<Mp>(&e)
        })
    });
}
