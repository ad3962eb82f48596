//! Conditioning of the linear systems solved at every sample (spec/04-numerics.md §4):
//! C (Eq. 8), D_c Bᵀ (Eq. 9) and C_c M⁻¹ C_cᵀ (Eq. 6). An f64 solve loses about
//! log10 κ digits, which is what the drift report's f64-vs-reference columns show.

use crate::linalg::{condition1, Lu};
use crate::model::{input_matrix, mass_matrix, Model};
use crate::program::{complement, leg_rows};
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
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

/// κ₁ of C, D_c Bᵀ and C_c M⁻¹ C_cᵀ at one sample (`None` where singular).
pub fn sample_conditioning<S: Real>(
    model: &Model<S>,
    plan: &WalkPlan<S>,
    s: &Sample<S>,
) -> [Option<S>; 3] {
    let m = &s.state.motion;
    let standing = plan.standing(s.phase);
    let d_bt = complement(model, &m.y, standing) * input_matrix::<S>().transpose();
    let c_c = leg_rows(&m.c, standing);
    let g = Lu::new(mass_matrix(model, &m.y))
        .ok()
        .map(|lu| c_c.clone() * lu.solve(&c_c.transpose()));
    [
        condition1(&m.c),
        condition1(&d_bt),
        g.and_then(|g| condition1(&g)),
    ]
}

/// The worst (largest) κ₁ of each matrix along the walk.
pub fn walk_conditioning<S: Real>(plan: &WalkPlan<S>, samples: &[Sample<S>]) -> Vec<Conditioning> {
    let names = ["C", "D_c B^T", "C_c M^-1 C_c^T"];
    let mut out: Vec<Conditioning> = names
        .iter()
        .map(|n| Conditioning {
            matrix: n,
            max: 0.0,
            min: f64::INFINITY,
            t: 0.0,
            phase: String::new(),
        })
        .collect();
    for s in samples {
        let k = sample_conditioning(&plan.model, plan, s);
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
