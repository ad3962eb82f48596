//! Analyses of a computed walk (spec/04-numerics.md §4.4, spec/05-feasibility.md): the
//! column-by-column difference of two runs ([`table`]), the precision-drift report of f64
//! against MPFR ([`drift`]), the comparison of another implementation's CSV ([`mod@compare`]),
//! κ₁ of the matrices solved at every sample ([`conditioning`]) and the demands the walk makes
//! on the ground ([`feasibility`]). They sit below the figures and the certificate, which draw
//! and certify what these measure; nothing here imports either.

pub mod compare;
pub mod conditioning;
pub mod drift;
pub mod feasibility;
pub mod table;

pub use compare::{
    check_tolerance, compare, compare_reader, CompareError, CompareReport, OtherCsv, TOLERANCE_RULE,
};
pub use drift::{drift_report, DriftReport, Rung, StepDrift};
pub use table::{
    column_drift, drift_markdown, group_worst, sci3, worst, ColumnDrift, DriftAccumulator,
    DriftRow, Lift, Table,
};
