//! Conditioning of the linear systems solved at every sample (spec/05-validation-and-feasibility.md
//! §5.1, stage 3): κ₁ of the four matrices, the one reduction to the worst instant along a walk,
//! used by validation and by the drift report. An f64 solve loses about log10 κ of its digits,
//! which is what the drift report's f64-vs-reference columns show.

use crate::linalg::{condition1, mul, norm1, Lu};
use crate::model::{mass_matrix_from, projected_input, Coords, Leg, Model, Trig, N};
use crate::program::{leg_rows, Instant};
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use nalgebra::SMatrix;
use serde::{Serialize, Serializer};
use std::fmt;
use std::ops::Index;

/// A matrix solved at every sample of the walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Matrix {
    /// The constraint Jacobian C, solved for ẏ_n and ÿ_n (Eq. 8).
    C,
    /// D_c Bᵀ, solved for τ_n (Eq. 9).
    DcBt,
    /// The mass matrix M (Eq. 1), factored for λ_c.
    M,
    /// C_c M⁻¹ C_cᵀ, solved for λ_c (Eq. 6).
    CcMinvCct,
}

impl Matrix {
    /// All four, in the order of every report.
    pub const ALL: [Matrix; 4] = [Matrix::C, Matrix::DcBt, Matrix::M, Matrix::CcMinvCct];

    /// The name printed in reports (ASCII: also the drift JSON's `matrix`).
    pub fn name(self) -> &'static str {
        match self {
            Matrix::C => "C",
            Matrix::DcBt => "D_c B^T",
            Matrix::M => "M",
            Matrix::CcMinvCct => "C_c M^-1 C_c^T",
        }
    }

    /// The paper's equation the matrix is solved in.
    pub fn equation(self) -> &'static str {
        match self {
            Matrix::C => "8",
            Matrix::DcBt => "9",
            Matrix::M => "1",
            Matrix::CcMinvCct => "6",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Matrix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Matrix {
    fn serialize<Z: Serializer>(&self, s: Z) -> Result<Z::Ok, Z::Error> {
        s.serialize_str(self.name())
    }
}

/// κ₁ of the four matrices (the order of [`Matrix::ALL`]) at configuration `y` with constraint
/// Jacobian `c` and standing leg `standing`; `None` where singular.
pub fn matrix_conditioning<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    c: &SMatrix<S, N, N>,
    standing: Leg,
) -> [Option<S>; 4] {
    conditioning_at(
        model,
        &Trig::new(y),
        c,
        standing,
        projected_input_conditioning(standing),
    )
}

/// κ₁ of D_c Bᵀ with `standing` leg. D_c Bᵀ is the constant integer matrix of spec/03 §3.4
/// ([`projected_input`]): the product formed from D_c at any configuration differs from it
/// only in the signs of zero entries, which no step of κ₁ sees (pivots and norms take
/// magnitudes), so this is its κ₁ at every instant, to the bit (tests/certify_structure.rs).
pub fn projected_input_conditioning<S: Real>(standing: Leg) -> Option<S> {
    condition1(&projected_input::<S>(standing))
}

/// [`matrix_conditioning`] from the configuration's trigonometry and the κ₁ of D_c Bᵀ
/// ([`projected_input_conditioning`], one per standing leg): M is factored once for both its
/// κ₁ and C_c M⁻¹ C_cᵀ.
pub fn conditioning_at<S: Real>(
    model: &Model<S>,
    trig: &Trig<S>,
    c: &SMatrix<S, N, N>,
    standing: Leg,
    projected_input: Option<S>,
) -> [Option<S>; 4] {
    let mass = mass_matrix_from(model, trig);
    let c_c = leg_rows(c, standing);
    let mass_lu = Lu::new(mass.clone()).ok();
    let kappa_mass = mass_lu
        .as_ref()
        .map(|lu| norm1(&mass) * norm1(&lu.inverse()));
    let g = mass_lu.map(|lu| mul(&c_c, &lu.solve(&c_c.transpose())));
    [
        condition1(c),
        projected_input,
        kappa_mass,
        g.and_then(|g| condition1(&g)),
    ]
}

/// The largest and smallest κ₁ of one matrix along the walk.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Conditioning {
    /// Which matrix.
    pub matrix: Matrix,
    /// max κ₁ over the instants (infinite if singular somewhere).
    pub max: f64,
    /// min κ₁ over the instants.
    pub min: f64,
    /// Where the maximum occurs: walk time, s, and phase.
    pub t: f64,
    /// Phase of the largest κ₁.
    pub phase: String,
}

impl Conditioning {
    /// Where the maximum occurs.
    pub fn at(&self) -> Instant {
        Instant {
            phase: self.phase.clone(),
            t: self.t,
        }
    }
}

/// The conditioning of the four matrices along a walk (the worst-κ reduction).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct WalkConditioning([Conditioning; 4]);

impl WalkConditioning {
    /// Nothing seen yet.
    fn empty() -> Self {
        WalkConditioning(Matrix::ALL.map(|matrix| Conditioning {
            matrix,
            max: 0.0,
            min: f64::INFINITY,
            t: 0.0,
            phase: String::new(),
        }))
    }

    /// Reduces per-instant κ₁ (the order of [`Matrix::ALL`]; `None`, NaN or ∞ where singular)
    /// to the largest and smallest of each matrix and where the largest first occurs.
    pub fn along<I, F>(instants: I) -> Self
    where
        I: IntoIterator<Item = (F, [Option<f64>; 4])>,
        F: FnOnce() -> Instant,
    {
        let mut out = Self::empty();
        for (at, kappas) in instants {
            let mut at = Some(at);
            let mut instant: Option<Instant> = None;
            for (slot, k) in out.0.iter_mut().zip(kappas) {
                let k = k.filter(|k| k.is_finite()).unwrap_or(f64::INFINITY);
                if k > slot.max {
                    slot.max = k;
                    let i = instant.get_or_insert_with(|| at.take().expect("once")());
                    slot.t = i.t;
                    slot.phase.clone_from(&i.phase);
                }
                slot.min = slot.min.min(k);
            }
        }
        out
    }

    /// The four, in the order of [`Matrix::ALL`].
    pub fn iter(&self) -> std::slice::Iter<'_, Conditioning> {
        self.0.iter()
    }
}

impl Index<Matrix> for WalkConditioning {
    type Output = Conditioning;
    fn index(&self, m: Matrix) -> &Conditioning {
        &self.0[m.index()]
    }
}

impl<'a> IntoIterator for &'a WalkConditioning {
    type Item = &'a Conditioning;
    type IntoIter = std::slice::Iter<'a, Conditioning>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// κ₁ of the four matrices at every sample of a computed walk, reduced.
pub fn walk_conditioning<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> WalkConditioning {
    WalkConditioning::along(samples.iter().map(|s| {
        let m = &s.state.motion;
        let k = matrix_conditioning(&plan.model, &m.y, &m.c, plan.standing(s.phase));
        let at = move || Instant {
            phase: plan.timeline.phases[s.phase].name(),
            t: s.t.to_f64(),
        };
        (at, k.map(|k| k.map(|k| k.to_f64())))
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_equations_are_those_of_the_reports() {
        let names: Vec<_> = Matrix::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(names, ["C", "D_c B^T", "M", "C_c M^-1 C_c^T"]);
        let eqs: Vec<_> = Matrix::ALL.iter().map(|m| m.equation()).collect();
        assert_eq!(eqs, ["8", "9", "1", "6"]);
        for (i, m) in Matrix::ALL.iter().enumerate() {
            assert_eq!(m.index(), i);
        }
    }

    #[test]
    fn the_reduction_keeps_the_first_worst_instant_and_counts_singular_as_infinite() {
        let at = |t: f64| {
            move || Instant {
                phase: "SS0".into(),
                t,
            }
        };
        let w = WalkConditioning::along([
            (at(0.0), [Some(2.0), Some(1.0), Some(5.0), None]),
            (at(1.0), [Some(3.0), Some(1.0), Some(f64::NAN), Some(4.0)]),
            (at(2.0), [Some(3.0), Some(0.5), Some(6.0), None]),
        ]);
        assert_eq!(
            (w[Matrix::C].max, w[Matrix::C].min, w[Matrix::C].t),
            (3.0, 2.0, 1.0)
        );
        assert_eq!((w[Matrix::DcBt].max, w[Matrix::DcBt].min), (1.0, 0.5));
        assert_eq!(w[Matrix::DcBt].t, 0.0);
        // NaN is not a number to compare: it counts as singular, like `None`.
        assert_eq!((w[Matrix::M].max, w[Matrix::M].t), (f64::INFINITY, 1.0));
        assert_eq!(
            (w[Matrix::CcMinvCct].max, w[Matrix::CcMinvCct].t),
            (f64::INFINITY, 0.0)
        );
        assert_eq!(w[Matrix::CcMinvCct].min, 4.0);
    }
}
