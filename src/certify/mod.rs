//! Certification of a run against the reference (spec/04-numerics.md §4.4): the
//! column-by-column difference of two runs ([`table`]), the certificate of a model
//! ([`mod@certificate`]), the precision-drift report of f64
//! against MPFR ([`drift`]), and the comparison of another implementation's CSV ([`mod@compare`]).

pub mod certificate;
pub mod certificate_render;
pub mod compare;
pub mod drift;
pub mod table;

pub use certificate::{certificate, Certificate, ForceLaw, Property};
pub use compare::{check_tolerance, compare, compare_file, CompareReport, TOLERANCE_RULE};
pub use drift::{drift_report, DriftReport, Rung, StepDrift};
pub use table::{
    column_drift, drift_markdown, group_worst, sci3, worst, ColumnDrift, DriftAccumulator,
    DriftRow, Lift, Table,
};
