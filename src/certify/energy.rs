//! The energy identity ẏᵀh + ½ẏᵀṀẏ + ∂V/∂y·ẏ = 0 (spec/01-model.md §1.7) in 256-bit
//! arithmetic, at the walk's states and at seeded random states: the property that shows
//! the printed Appendix h's erratum (E1, E2).

use super::force_law::ForceLaw;
use super::property::{at_sample, worst, Property, CERTIFICATE_BITS};
use crate::config::WalkInput;
use crate::model::{mass_matrix, potential_gradient, Coords, Model, N};
use crate::reference::{with_precision, Mp};
use crate::rng::SplitMix64;
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use num_traits::{One, Zero};
use rug::ops::Pow;
use rug::{Float, Integer, Rational};

/// Number of seeded random states of the energy identity.
pub const RANDOM_STATES: usize = 64;

/// Seed of the random states (fixed: the report is deterministic).
pub const SEED: u64 = 0x1992_0b5c_41e1_e7a5;

/// The energy identity at the walk's states and at [`RANDOM_STATES`] seeded random states.
pub(super) fn energy_identity(
    out: &mut Vec<Property>,
    input: &WalkInput,
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    law: ForceLaw,
) {
    // Energy identity at the walk's states and at seeded random states (256 bits).
    let (walk_energy, random_energy) = with_precision(CERTIFICATE_BITS, || {
        let model = input.model.to_model::<Mp>();
        let walk = worst(samples.iter().map(|s| {
            let m = &s.state.motion;
            (
                energy_residual(law, &model, &lift(&m.y), &lift(&m.yd)),
                at_sample(plan, s),
            )
        }));
        let mut rng = SplitMix64::new(SEED);
        let random = worst((0..RANDOM_STATES).map(|i| {
            let (y, yd) = random_state(&mut rng);
            (
                energy_residual(law, &model, &lift(&y), &lift(&yd)),
                format!("random state {i} (seed {SEED:#x})"),
            )
        }));
        (walk, random)
    });
    let energy_reason = "256-bit central differences of M along ẏ (δ = 1e-25): truncation δ²·|∂³M| ≈ 1e-48, roundoff ε₂₅₆/δ ≈ 1e-52 of the power scale; a wrong term of h shows at ≥ 1e-3";
    out.push(Property::new(
        "energy identity ẏᵀh + ½ẏᵀṀẏ + ∂V/∂y·ẏ = 0 at the walk's states",
        "spec/01-model.md §1.7",
        walk_energy,
        1e-40,
        energy_reason,
    ));
    out.push(Property::new(
        "energy identity at 64 seeded random states (|x_H|, |y_H| ≤ 1 m, |θ| ≤ π, |ẏ| ≤ 5)",
        "spec/01-model.md §1.7",
        random_energy,
        1e-40,
        energy_reason,
    ));
}

/// Ṁ ẏ by central differences of M along ẏ (δ = 1e-25), then the relative residual of the
/// energy identity: |ẏᵀh + ½ẏᵀṀẏ + ∂V/∂y·ẏ| / Σ|terms| (0 at rest).
fn energy_residual(law: ForceLaw, model: &Model<Mp>, y: &Coords<Mp>, yd: &Coords<Mp>) -> f64 {
    let delta = Mp::from_rational(&Rational::from((
        Integer::from(1),
        Integer::from(10).pow(25),
    )));
    let step = |sign: i32| {
        Coords::<Mp>::from_fn(|i, _| {
            y[i].clone() + Mp::from_int(sign) * delta.clone() * yd[i].clone()
        })
    };
    let dm = mass_matrix(model, &step(1)) - mass_matrix(model, &step(-1));
    let two_delta = Mp::from_int(2) * delta;
    let md_yd = Coords::<Mp>::from_fn(|i, _| {
        (0..N).fold(Mp::zero(), |acc, j| {
            acc + dm[(i, j)].clone() * yd[j].clone()
        }) / two_delta.clone()
    });
    let h = law.h(model, y, yd);
    let dv = potential_gradient(model, y);
    let half = Mp::one() / Mp::from_int(2);
    let mut res = Mp::zero();
    let mut scale = Mp::zero();
    for k in 0..N {
        for term in [
            yd[k].clone() * h[k].clone(),
            half.clone() * yd[k].clone() * md_yd[k].clone(),
            dv[k].clone() * yd[k].clone(),
        ] {
            scale += term.abs();
            res += term;
        }
    }
    let scale = scale.to_f64();
    if scale == 0.0 {
        return 0.0;
    }
    res.abs().to_f64() / scale
}

/// An f64 vector lifted exactly to the MPFR precision in force.
fn lift(v: &Coords<f64>) -> Coords<Mp> {
    Coords::<Mp>::from_fn(|i, _| Mp(Float::with_val(crate::reference::precision(), v[i])))
}

/// A random state: x_H, y_H in [−1, 1] m, angles in [−π, π], rates in [−5, 5].
fn random_state(rng: &mut SplitMix64) -> (Coords<f64>, Coords<f64>) {
    let y = Coords::<f64>::from_fn(|i, _| {
        let u = rng.symmetric_unit();
        if i < 2 {
            u
        } else {
            u * std::f64::consts::PI
        }
    });
    let yd = Coords::<f64>::from_fn(|_, _| 5.0 * rng.symmetric_unit());
    (y, yd)
}
