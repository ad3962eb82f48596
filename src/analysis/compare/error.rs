//! Why a comparison produced no report ([`CompareError`]): the CSV of another command, named
//! by how its caller asks for it, or any other failure, worded here.

use crate::failure::{BadInput, Failure};
use crate::walk::WalkError;
use std::fmt;

/// What `compare` reads, for the messages about a CSV that is something else.
const TAKES: &str = "compare takes the CSV of `impactless walk` (its default absolute coordinates)";

/// Another command's CSV, which `compare` does not take: its header is recognised and the
/// command named ([`CompareError::OtherCsv`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OtherCsv {
    /// The walk in joint coordinates (README "Joint-coordinate CSV").
    JointCoordinates,
    /// The closed loop of `impactless simulate`, with its feedback columns.
    ClosedLoop,
}

impl OtherCsv {
    /// The CSV whose header is `cols`, if it is another command's.
    pub(super) fn of(cols: &[&str]) -> Option<OtherCsv> {
        let joined = cols.join(",");
        if joined == crate::export::joint_csv_header() {
            Some(OtherCsv::JointCoordinates)
        } else if joined == crate::simulation::output::header() {
            Some(OtherCsv::ClosedLoop)
        } else {
            None
        }
    }

    /// How it is asked for, in the library's words (by the parameter: `coordinates`).
    pub fn made_by(self) -> String {
        match self {
            OtherCsv::JointCoordinates => "`impactless walk` with coordinates = joint".into(),
            OtherCsv::ClosedLoop => "`impactless simulate`".into(),
        }
    }

    /// The CSV, named by `made_by` (how it is asked for).
    fn described(self, made_by: &str) -> String {
        match self {
            OtherCsv::JointCoordinates => format!("the joint-coordinate CSV of {made_by}"),
            OtherCsv::ClosedLoop => {
                format!("the CSV of {made_by} (the closed loop, with its feedback columns)")
            }
        }
    }
}

/// Why a comparison produced no report.
#[derive(Clone, Debug, PartialEq)]
pub enum CompareError {
    /// The file is another command's CSV (its header, on `line` of `file`): the front end
    /// says how that CSV is asked for ([`CompareError::worded`]).
    OtherCsv {
        /// The file, as named in messages.
        file: String,
        /// The header's line.
        line: u64,
        /// Which CSV it is.
        csv: OtherCsv,
    },
    /// Anything else: bad input (one line per problem) or a failed computation.
    Failure(Failure),
}

impl CompareError {
    /// The failure, another command's CSV named by `made_by` (how the front end asks for it).
    pub fn worded(self, made_by: impl Fn(OtherCsv) -> String) -> Failure {
        match self {
            CompareError::OtherCsv { file, line, csv } => BadInput(format!(
                "{file}:{line}: this is {}; {TAKES}",
                csv.described(&made_by(csv))
            ))
            .into(),
            CompareError::Failure(f) => f,
        }
    }
}

impl From<CompareError> for Failure {
    /// In the library's words ([`OtherCsv::made_by`]).
    fn from(e: CompareError) -> Failure {
        e.worded(OtherCsv::made_by)
    }
}

impl From<Failure> for CompareError {
    fn from(f: Failure) -> CompareError {
        CompareError::Failure(f)
    }
}

impl From<BadInput> for CompareError {
    fn from(e: BadInput) -> CompareError {
        CompareError::Failure(e.into())
    }
}

impl From<WalkError> for CompareError {
    fn from(e: WalkError) -> CompareError {
        CompareError::Failure(e.into())
    }
}

impl fmt::Display for CompareError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Failure::from(self.clone()).fmt(f)
    }
}

impl std::error::Error for CompareError {}
