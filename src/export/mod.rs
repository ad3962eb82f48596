//! Interoperability (spec/07-interoperability.md): the biped as a URDF (tested with
//! Pinocchio) and an MJCF (MuJoCo) file, the map between the crate's coordinates y and the exported
//! joint coordinates q, the walk in joint coordinates, and the crate's M and h at given
//! states for peer tools to check against.
//!
//! Both files describe one kinematic tree (spec/07-interoperability.md §7.1): two slides (x
//! forward, z up) and a hinge carry the trunk at the hip; each thigh hangs from the trunk at
//! the hip, shank from thigh at the knee, foot from shank at the ankle. Every hinge turns
//! about −y, so that a positive joint angle is counter-clockwise in the paper's figure.

mod dynamics;
mod joint;
mod mjcf;
mod tree;
mod urdf;

pub use dynamics::{dynamics_at_states, dynamics_header, dynamics_of_file, dynamics_to};
pub use joint::{
    ankle_wrench, from_joint, joint_column_names, joint_csv_header, joint_csv_row, joint_map,
    joint_torques, joint_values, to_joint, Coordinates, ANKLE_FRAMES, JOINT_COLUMNS, JOINT_NAMES,
    WRENCH_NAMES,
};
pub use mjcf::{
    mjcf, mjcf_with, Contact, CONTACT_RADIUS, CONTACT_SOLIMP, CONTACT_SOLREF, CONTACT_TIMESTEP,
};
pub use urdf::urdf;

use crate::failure::BadInput;
use crate::model::ModelSpec;
use std::fmt;
use std::str::FromStr;

/// A file format of `impactless export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// URDF (tested with Pinocchio's `buildModelFromUrdf`).
    Urdf,
    /// MJCF (MuJoCo's `MjModel.from_xml_string`).
    Mjcf,
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "urdf" => Ok(Format::Urdf),
            "mjcf" => Ok(Format::Mjcf),
            _ => Err(format!("expected `urdf` or `mjcf`, got `{s}`")),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Urdf => "urdf",
            Format::Mjcf => "mjcf",
        })
    }
}

/// `impactless export`: `model` (checked for what the export reads: the model alone, a
/// walk's gait, gains or perturbation do not concern it) as a file in `format`.
pub fn export(model: &ModelSpec, format: Format) -> Result<String, BadInput> {
    match format {
        Format::Urdf => Ok(urdf(model)),
        Format::Mjcf => mjcf(model),
    }
}
