//! The exported model's joint coordinates q (spec/07-interoperability.md §7.3–§7.5): the map
//! q = P y and back, velocities and accelerations (the same constant P), the joint torques
//! P⁻ᵀBᵀτ, the ground reactions as wrenches at the ankle frames, and the walk CSV in these
//! coordinates (README "Joint-coordinate CSV"). The columns are listed here and nowhere else.

use crate::inverse_dynamics::InverseDynamics;
use crate::model::{Coords, Reaction, Torques, N};
use crate::scalar::Real;
use crate::walk::{Sample, WalkPlan};
use nalgebra::SMatrix;
use std::fmt;
use std::str::FromStr;

/// Joint names in the order of q: the base slides, the trunk hinge, then hip, knee, ankle of
/// R and of L. Both exported files use these names; look joints up by name in a tool (a
/// loader may order them differently).
pub const JOINT_NAMES: [&str; N] = [
    "hip_x",
    "hip_z",
    "trunk_angle",
    "R_hip",
    "R_knee",
    "R_ankle",
    "L_hip",
    "L_knee",
    "L_ankle",
];
/// The ankle frames (URDF links, MJCF sites), R then L: origin at the ankle, on the foot.
pub const ANKLE_FRAMES: [&str; 2] = ["R_ankle_frame", "L_ankle_frame"];
/// The ground wrench on each foot at its ankle frame's origin, world-aligned axes: force x,
/// force z, moment about y (= −M, the paper's moment being counter-clockwise, i.e. about −y).
pub const WRENCH_NAMES: [&str; 6] = [
    "fx_R_ankle",
    "fz_R_ankle",
    "my_R_ankle",
    "fx_L_ankle",
    "fz_L_ankle",
    "my_L_ankle",
];
/// Number of values of a sample in joint coordinates: q, v, a, τ (nine each), two wrenches.
pub const JOINT_COLUMNS: usize = 4 * N + 6;

/// The coordinates a walk CSV is written in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Coordinates {
    /// The paper's y (README "CSV columns").
    #[default]
    Absolute,
    /// The exported model's joint coordinates q.
    Joint,
}

impl FromStr for Coordinates {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "absolute" => Ok(Coordinates::Absolute),
            "joint" => Ok(Coordinates::Joint),
            _ => Err(format!("expected `absolute` or `joint`, got `{s}`")),
        }
    }
}

impl fmt::Display for Coordinates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Coordinates::Absolute => "absolute",
            Coordinates::Joint => "joint",
        })
    }
}

/// Names of the 42 value columns: `q_`, `v_`, `a_`, `tau_` + each joint name, then the
/// wrenches.
pub fn joint_column_names() -> Vec<String> {
    let mut names = Vec::with_capacity(JOINT_COLUMNS);
    for prefix in ["q", "v", "a", "tau"] {
        names.extend(JOINT_NAMES.iter().map(|j| format!("{prefix}_{j}")));
    }
    names.extend(WRENCH_NAMES.iter().map(|s| s.to_string()));
    names
}

/// P (9×9, entries 0 and ±1) with q = P y (spec/07-interoperability.md §7.3).
pub fn joint_map<S: Real>() -> SMatrix<S, N, N> {
    let mut p = SMatrix::<S, N, N>::zeros();
    p[(0, 0)] = S::one();
    p[(1, 1)] = S::one();
    p[(2, 8)] = -S::one();
    for (row, first) in [(3usize, 2usize), (6, 5)] {
        p[(row, first)] = S::one();
        p[(row, 8)] = S::one();
        p[(row + 1, first)] = -S::one();
        p[(row + 1, first + 1)] = S::one();
        p[(row + 2, first + 1)] = -S::one();
        p[(row + 2, first + 2)] = S::one();
    }
    p
}

/// q = P y: slides x_H, y_H; trunk −θ_T (counter-clockwise); hip θ_i1 + θ_T, knee
/// θ_i2 − θ_i1, ankle θ_i3 − θ_i2 (the relative angles B ẏ of spec/01-model.md §1.6). The
/// same map takes ẏ to v and ÿ to a.
pub fn to_joint<S: Real>(y: &Coords<S>) -> Coords<S> {
    let mut q = Coords::<S>::zeros();
    q[0] = y[0].clone();
    q[1] = y[1].clone();
    // 0 − θ_T, not −θ_T: the upright trunk prints as 0, not −0.
    q[2] = S::zero() - y[8].clone();
    for (row, first) in [(3usize, 2usize), (6, 5)] {
        q[row] = y[first].clone() + y[8].clone();
        q[row + 1] = y[first + 1].clone() - y[first].clone();
        q[row + 2] = y[first + 2].clone() - y[first + 1].clone();
    }
    q
}

/// y = P⁻¹ q: θ_T = −q_trunk_angle, θ_i1 = q_hip + q_trunk_angle, θ_i2 = θ_i1 + q_knee, θ_i3 = θ_i2 + q_ankle.
pub fn from_joint<S: Real>(q: &Coords<S>) -> Coords<S> {
    let mut y = Coords::<S>::zeros();
    y[0] = q[0].clone();
    y[1] = q[1].clone();
    y[8] = -q[2].clone();
    for (row, first) in [(3usize, 2usize), (6, 5)] {
        y[first] = q[row].clone() + q[2].clone();
        y[first + 1] = y[first].clone() + q[row + 1].clone();
        y[first + 2] = y[first + 1].clone() + q[row + 2].clone();
    }
    y
}

/// The generalized force of τ in joint coordinates, P⁻ᵀBᵀτ = [0, 0, 0, τ_R, τ_L]: B's rows
/// are rows 3–8 of P, so each torque acts on its own joint alone.
pub fn joint_torques<S: Real>(tau: &Torques<S>) -> Coords<S> {
    let mut out = Coords::<S>::zeros();
    for (k, t) in tau.iter().enumerate() {
        out[3 + k] = t.clone();
    }
    out
}

/// The ground reaction λ = [F_x, F_y, M] on a foot as the wrench at its ankle frame, world
/// axes: [f_x, f_z, m_y] = [F_x, F_y, −M].
pub fn ankle_wrench<S: Real>(reaction: &Reaction<S>) -> [S; 3] {
    [
        reaction[0].clone(),
        reaction[1].clone(),
        S::zero() - reaction[2].clone(),
    ]
}

/// The 42 values of the inverse dynamics at one instant in joint coordinates, in column
/// order ([`joint_column_names`]).
pub fn joint_values<S: Real>(st: &InverseDynamics<S>) -> [S; JOINT_COLUMNS] {
    let m = &st.motion;
    let tau = joint_torques(&st.tau);
    let groups = [to_joint(&m.y), to_joint(&m.yd), to_joint(&m.ydd), tau];
    let wrenches = [
        ankle_wrench(&st.reactions[0]),
        ankle_wrench(&st.reactions[1]),
    ];
    std::array::from_fn(|i| {
        if i < 4 * N {
            groups[i / N][i % N].clone()
        } else {
            let k = i - 4 * N;
            wrenches[k / 3][k % 3].clone()
        }
    })
}

/// The header line of the joint-coordinate CSV (without newline).
pub fn joint_csv_header() -> String {
    format!("t,phase,standing_leg,{}", joint_column_names().join(","))
}

/// One row of the joint-coordinate CSV, with its newline, into `line` (cleared first; reused
/// from row to row as the streamed walk's `csv_row` is).
pub fn joint_csv_row<S: Real>(line: &mut String, plan: &WalkPlan<S>, s: &Sample<S>) {
    line.clear();
    let phase = &plan.timeline.phases[s.phase];
    s.t.push_text(line);
    line.push(',');
    line.push_str(&phase.name());
    line.push(',');
    line.push_str(phase.standing.name());
    for v in joint_values(&s.state) {
        line.push(',');
        v.push_text(line);
    }
    line.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{input_matrix, K};
    use crate::reference::{with_precision, Mp};

    fn sample_y() -> Coords<f64> {
        Coords::from_column_slice(&[0.31, 0.55, 0.4, -0.2, 1.6, -0.3, -0.5, 1.4, 0.07])
    }

    #[test]
    fn the_map_and_its_inverse_are_p_and_p_inverse() {
        let y = sample_y();
        let p = joint_map::<f64>();
        // P has entries 0, ±1 and each q is one sum or difference: one rounding per entry.
        let q = to_joint(&y);
        assert_eq!(q, p * y);
        let back = from_joint(&q);
        // Up to four rounded sums per angle (θ_i3 = q_hip + q_trunk_angle + q_knee + q_ankle), each
        // off by half an ulp of a value below 2 rad: 8 ulps of 2 bound the error.
        let tol = 8.0 * 2.0 * f64::EPSILON;
        assert!((back - y).amax() <= tol, "{back} vs {y}");
        // from_joint applied to the unit vectors is P⁻¹ column by column; on small integers
        // f64 is exact, so P⁻¹ P = I holds exactly.
        let pinv = SMatrix::<f64, N, N>::from_fn(|i, j| from_joint(&Coords::ith(j, 1.0))[i]);
        assert_eq!(pinv * p, SMatrix::<f64, N, N>::identity());
        assert_eq!(p * pinv, SMatrix::<f64, N, N>::identity());
    }

    #[test]
    fn torques_map_to_their_own_joints_p_inverse_transpose_b_transpose() {
        // P⁻ᵀBᵀτ computed from the matrices equals [0, 0, 0, τ] exactly (integer matrices).
        let p = joint_map::<f64>();
        let b = input_matrix::<f64>();
        let tau = Torques::<f64>::from_column_slice(&[1.5, -2.25, 3.0, 0.5, 4.0, -1.0]);
        let pinv = SMatrix::<f64, N, N>::from_fn(|i, j| from_joint(&Coords::ith(j, 1.0))[i]);
        let via = pinv.transpose() * b.transpose() * tau;
        // Integer matrices times values, one non-zero term per row: exact.
        assert_eq!(via, joint_torques(&tau));
        // And B is rows 3..9 of P: each torque's joint rate is that joint's velocity.
        for k in 0..K {
            assert_eq!(b.row(k), p.row(3 + k));
        }
    }

    #[test]
    fn columns_match_values_and_precision_does_not_change_the_map() {
        let names = joint_column_names();
        assert_eq!(names.len(), JOINT_COLUMNS);
        assert_eq!(names[2], "q_trunk_angle");
        assert_eq!(names[4 * N - 1], "tau_L_ankle");
        assert_eq!(names[JOINT_COLUMNS - 1], "my_L_ankle");
        with_precision(128, || {
            let y = Coords::<Mp>::from_fn(|i, _| Mp::from_int(i as i32 + 1) / Mp::from_int(7));
            let back = from_joint(&to_joint(&y));
            for i in 0..N {
                let err = (back[i].clone() - y[i].clone()).abs();
                assert!(err < Mp::epsilon() * Mp::from_int(16), "coordinate {i}");
            }
        });
    }
}
