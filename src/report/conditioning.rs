//! Conditioning of the linear systems solved at every sample (spec/04-numerics.md §4):
//! C (Eq. 8), D_c Bᵀ (Eq. 9), M and C_c M⁻¹ C_cᵀ (Eq. 6). An f64 solve loses about
//! log10 κ digits, which is what the drift report's f64-vs-reference columns show.

use crate::linalg::{condition1, Lu};
use crate::model::{input_matrix, mass_matrix, Coords, Leg, Model, N};
use crate::program::{complement, leg_rows};
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use nalgebra::SMatrix;
use serde::Serialize;

/// The worst condition number of one matrix along the walk.
#[derive(Clone, Debug, Serialize)]
pub struct Conditioning {
    pub matrix: &'static str,
    /// max κ₁ over the samples.
    pub max: f64,
    /// min κ₁ over the samples.
    pub min: f64,
    pub t: f64,
    pub phase: String,
}

/// The matrices whose conditioning is reported, with the equation each is solved in.
pub const MATRICES: [(&str, &str); 4] = [
    ("C", "8"),
    ("D_c B^T", "9"),
    ("M", "1"),
    ("C_c M^-1 C_c^T", "6"),
];

/// κ₁ of C, D_c Bᵀ, M and C_c M⁻¹ C_cᵀ (the order of [`MATRICES`]) at configuration `y` with
/// constraint Jacobian `c` and standing leg `standing`; `None` where singular.
pub fn matrix_conditioning<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    c: &SMatrix<S, N, N>,
    standing: Leg,
) -> [Option<S>; 4] {
    let d_bt = complement(model, y, standing) * input_matrix::<S>().transpose();
    let mass = mass_matrix(model, y);
    let c_c = leg_rows(c, standing);
    let g = Lu::new(mass.clone())
        .ok()
        .map(|lu| c_c.clone() * lu.solve(&c_c.transpose()));
    [
        condition1(c),
        condition1(&d_bt),
        condition1(&mass),
        g.and_then(|g| condition1(&g)),
    ]
}

/// The worst (largest) κ₁ of each matrix along the walk.
pub fn walk_conditioning<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> Vec<Conditioning> {
    let mut out: Vec<Conditioning> = MATRICES
        .iter()
        .map(|(n, _)| Conditioning {
            matrix: n,
            max: 0.0,
            min: f64::INFINITY,
            t: 0.0,
            phase: String::new(),
        })
        .collect();
    for s in samples {
        let m = &s.state.motion;
        let k = matrix_conditioning(&plan.model, &m.y, &m.c, plan.standing(s.phase));
        for (slot, v) in out.iter_mut().zip(k) {
            let v = v.map_or(f64::INFINITY, |v| v.to_f64());
            if v > slot.max {
                slot.max = v;
                slot.t = s.t.to_f64();
                slot.phase = plan.timeline.phases[s.phase].name();
            }
            slot.min = slot.min.min(v);
        }
    }
    out
}
