//! One certified property ([`Property`]: what, where stated, measured, tolerance, why, where
//! the worst residual is) and how a worst residual is found, at the precision of the
//! reference every property is measured against ([`CERTIFICATE_BITS`]).

use crate::markdown::time_text;
use crate::reference::DEFAULT_PRECISION;
use crate::walk::{Sample, WalkPlan};

/// Precision of the reference the certificate measures against, bits.
pub const CERTIFICATE_BITS: u32 = DEFAULT_PRECISION;

/// One certified property, measured when the report is made.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    /// What is certified, with its formula (also the verdict's name for it).
    pub name: &'static str,
    /// Where the property is stated, e.g. `spec/01-model.md §1.7`.
    pub spec: &'static str,
    /// The measured residual (relative unless the reason says otherwise).
    pub measured: f64,
    /// The largest measured value that passes.
    pub tolerance: f64,
    /// Why the tolerance has its size (one line).
    pub reason: String,
    /// Where the worst residual occurs.
    pub at: String,
    /// Whether `measured` ≤ `tolerance`.
    pub pass: bool,
}

impl Property {
    pub(super) fn new(
        name: &'static str,
        spec: &'static str,
        (measured, at): (f64, String),
        tolerance: f64,
        reason: impl Into<String>,
    ) -> Property {
        Property {
            name,
            spec,
            measured,
            tolerance,
            reason: reason.into(),
            at,
            // NaN never passes.
            pass: measured <= tolerance,
        }
    }
}

pub(super) fn at_sample(plan: &WalkPlan<f64>, s: &Sample<f64>) -> String {
    format!(
        "t = {} s ({})",
        time_text(s.t),
        plan.timeline.phases[s.phase].name()
    )
}

/// The largest of `items` (value, where); 0 at "—" when there are none.
pub(super) fn worst(items: impl IntoIterator<Item = (f64, String)>) -> (f64, String) {
    items
        .into_iter()
        .fold((0.0, "—".to_string()), |acc, (v, at)| {
            // NaN is the worst of all.
            if v > acc.0 || (v.is_nan() && !acc.0.is_nan()) {
                (v, at)
            } else {
                acc
            }
        })
}

pub(super) fn amax<const R: usize>(v: &nalgebra::SVector<f64, R>) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}
