//! Why a library operation produced no result, split the way the command line's exit status
//! is (README "Command line"): input the user can correct, or a computation that failed on
//! input that passed validation.

use crate::walk::WalkError;
use std::fmt;

/// Input the user can correct: one line per problem (exit status 2).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A failure of a walk command.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The input is wrong (exit status 2).
    BadInput(BadInput),
    /// The input passed validation and the computation still failed (exit status 3): not
    /// the user's input, a limit of the validation or of the implementation.
    Computation(WalkError),
    /// A figure could not be drawn (a plotting-backend failure, exit status 3).
    Drawing(String),
}

impl From<BadInput> for Failure {
    fn from(e: BadInput) -> Self {
        Failure::BadInput(e)
    }
}

impl From<std::io::Error> for Failure {
    /// A write to the output failed (the command line names the output in its message).
    fn from(e: std::io::Error) -> Self {
        Failure::BadInput(BadInput(format!("cannot write the output: {e}")))
    }
}

impl From<WalkError> for Failure {
    /// A walk that cannot be computed; but a ZMP blend without a ZMP (spec/03 §3.13) is the
    /// input's: the gait asks for a program its dynamics cannot have (exit status 2).
    fn from(e: WalkError) -> Self {
        match e.cause {
            crate::walk::WalkErrorCause::NoZmp(_) => Failure::BadInput(BadInput(e.to_string())),
            _ => Failure::Computation(e),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::BadInput(e) => e.fmt(f),
            Failure::Computation(e) => write!(
                f,
                "computation failed: {e} (the input passed validation: not bad input)"
            ),
            Failure::Drawing(e) => write!(f, "cannot draw the figure: {e} (not bad input)"),
        }
    }
}

impl std::error::Error for Failure {}
