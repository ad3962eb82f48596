//! The layout of one sample's values (README "CSV columns"): 39 numbers in five groups, y,
//! ẏ, ÿ (nine coordinates each), τ_n (six joints) and the ground reactions λ_R, λ_L (three
//! each). The CSV, the drift and compare reports and the tests read a sample through
//! [`values`] and name its columns through [`column_names`], built from the names below; the
//! closed loop's CSV adds [`feedback_column_names`], built from the same names.

use crate::inverse_dynamics::InverseDynamics;
use crate::scalar::Real;
use serde::Serialize;
use std::fmt;
use std::ops::Range;

/// Names of y in column order (spec/01-model.md §1.1: hip, right leg, left leg, trunk).
pub const COORD_NAMES: [&str; 9] = [
    "x_H", "y_H", "th_R1", "th_R2", "th_R3", "th_L1", "th_L2", "th_L3", "th_T",
];
/// Names of τ in column order.
pub const TORQUE_NAMES: [&str; 6] = ["tau_R1", "tau_R2", "tau_R3", "tau_L1", "tau_L2", "tau_L3"];
/// Names of the ground reactions in column order: λ_R, then λ_L.
pub const REACTION_NAMES: [&str; 6] = ["F_Rx", "F_Ry", "M_R", "F_Lx", "F_Ly", "M_L"];

/// The components of a ground reaction, in column order (λ_R's are [`REACTION_NAMES`]'s
/// first three with the leg: `F_Rx`, `F_Ry`, `M_R`).
pub const REACTION_COMPONENTS: [&str; 3] = ["Fx", "Fy", "M"];

/// Number of values of a sample.
pub const COLUMNS: usize = 39;

/// A group of columns, in column order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Group {
    /// y_n.
    Y,
    /// ẏ_n.
    Yd,
    /// ÿ_n.
    Ydd,
    /// τ_n (Eq. 9).
    Tau,
    /// λ_R, λ_L (Eqs. 6, 19).
    Lambda,
}

impl Group {
    /// The groups in column order.
    pub const ALL: [Group; 5] = [Group::Y, Group::Yd, Group::Ydd, Group::Tau, Group::Lambda];

    /// The group's name in reports (`y`, `yd`, `ydd`, `tau`, `lambda`).
    pub fn name(self) -> &'static str {
        match self {
            Group::Y => "y",
            Group::Yd => "yd",
            Group::Ydd => "ydd",
            Group::Tau => "tau",
            Group::Lambda => "lambda",
        }
    }

    /// The group's columns (indices into [`values`] and [`column_names`]).
    pub fn columns(self) -> Range<usize> {
        match self {
            Group::Y => 0..9,
            Group::Yd => 9..18,
            Group::Ydd => 18..27,
            Group::Tau => 27..33,
            Group::Lambda => 33..COLUMNS,
        }
    }

    /// The group of column `i` (< [`COLUMNS`]).
    pub fn of(i: usize) -> Group {
        Group::ALL
            .into_iter()
            .find(|g| g.columns().contains(&i))
            .expect("a column index below COLUMNS")
    }

    /// The names of the group's columns: the coordinate names, prefixed `d_` and `dd_` for
    /// the rates and accelerations.
    fn names(self) -> Vec<String> {
        let plain = |names: &[&str]| names.iter().map(|s| s.to_string()).collect();
        match self {
            Group::Y => plain(&COORD_NAMES),
            Group::Yd => COORD_NAMES.iter().map(|s| format!("d_{s}")).collect(),
            Group::Ydd => COORD_NAMES.iter().map(|s| format!("dd_{s}")).collect(),
            Group::Tau => plain(&TORQUE_NAMES),
            Group::Lambda => plain(&REACTION_NAMES),
        }
    }
}

impl fmt::Display for Group {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Names of the 39 value columns, in column order.
pub fn column_names() -> Vec<String> {
    Group::ALL.into_iter().flat_map(Group::names).collect()
}

/// The closed loop's columns after the walk's (README "Closed loop"): max |φ*| (`phi_star`),
/// Δλ_b per reaction component (`dlam_Fx`, …) and Δτ per joint (`dtau_R1`, …, `d` before
/// each torque name).
pub fn feedback_column_names() -> Vec<String> {
    let mut names = vec!["phi_star".to_string()];
    names.extend(REACTION_COMPONENTS.iter().map(|c| format!("dlam_{c}")));
    names.extend(TORQUE_NAMES.iter().map(|t| format!("d{t}")));
    names
}

/// The 39 values of the inverse dynamics at one instant, in column order.
pub fn values<S: Real>(st: &InverseDynamics<S>) -> impl Iterator<Item = &S> {
    // Slice iterators (the vectors are contiguous): nalgebra's strided iterators cost ≈ 20
    // instructions a value, a slice's one or two (every row of every output reads these).
    let m = &st.motion;
    m.y.as_slice()
        .iter()
        .chain(m.yd.as_slice())
        .chain(m.ydd.as_slice())
        .chain(st.tau.as_slice())
        .chain(st.reactions[0].as_slice())
        .chain(st.reactions[1].as_slice())
}

/// The values of the groups `groups`, each in column order, groups in the order given.
pub fn group_values<'a, S: Real>(
    st: &'a InverseDynamics<S>,
    groups: &'a [Group],
) -> impl Iterator<Item = &'a S> + 'a {
    groups.iter().flat_map(move |g| {
        let r = g.columns();
        values(st).skip(r.start).take(r.len())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_tile_the_columns_in_order() {
        let mut next = 0;
        for g in Group::ALL {
            let r = g.columns();
            assert_eq!(r.start, next, "{g} starts where the previous group ends");
            assert_eq!(r.len(), g.names().len(), "{g}: one name per column");
            next = r.end;
        }
        assert_eq!(next, COLUMNS);
        assert_eq!(column_names().len(), COLUMNS);
        assert_eq!(Group::of(18), Group::Ydd);
        assert_eq!(Group::of(38), Group::Lambda);
    }

    /// The reaction names are the components with the leg; the closed loop's columns are
    /// the ones its CSV has always had.
    #[test]
    fn reaction_and_feedback_names_follow_the_components() {
        for (i, leg) in ["R", "L"].into_iter().enumerate() {
            for (j, c) in REACTION_COMPONENTS.iter().enumerate() {
                let (quantity, axis) = c.split_at(1);
                assert_eq!(REACTION_NAMES[3 * i + j], format!("{quantity}_{leg}{axis}"));
            }
        }
        assert_eq!(
            feedback_column_names().join(","),
            "phi_star,dlam_Fx,dlam_Fy,dlam_M,dtau_R1,dtau_R2,dtau_R3,dtau_L1,dtau_L2,dtau_L3"
        );
    }

    #[test]
    fn values_follow_the_names() {
        let plan = crate::walk::WalkPlan::<f64>::new(
            &crate::model::ModelSpec::default(),
            &crate::program::GaitSpec::default(),
        )
        .unwrap();
        let st = plan.state(1, &0.1).unwrap();
        let v: Vec<f64> = values(&st).copied().collect();
        let names = column_names();
        assert_eq!(v.len(), COLUMNS);
        let at = |n: &str| v[names.iter().position(|c| c == n).unwrap()];
        assert_eq!(at("x_H"), st.motion.y[0]);
        assert_eq!(at("dd_th_T"), st.motion.ydd[8]);
        assert_eq!(at("tau_L3"), st.tau[5]);
        assert_eq!(at("F_Ry"), st.reactions[0][1]);
        assert_eq!(at("M_L"), st.reactions[1][2]);
        let tau: Vec<f64> = group_values(&st, &[Group::Tau, Group::Y])
            .copied()
            .collect();
        assert_eq!(&tau[..6], st.tau.as_slice());
        assert_eq!(&tau[6..], st.motion.y.as_slice());
    }
}
