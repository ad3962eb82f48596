//! The exit-status contract (README "Command line"): 0 success; 1 a check that did not pass;
//! 2 bad input, with a one-line reason per problem (validation reports every problem it
//! finds, each on its own line); 3 a computation that failed on input that passed
//! validation.

use crate::failure::Failure;
use std::process::ExitCode;

/// One line on standard error, `impactless: error: …` (a closed standard error is not
/// worth a panic).
pub fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "impactless: error: {line}");
}

/// The exit-status contract: prints a failure on standard error and gives its status.
pub fn exit_status(result: Result<ExitCode, Failure>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(Failure::BadInput(e)) => {
            // One line per problem (validation reports all of them).
            for line in e.0.lines().filter(|l| !l.trim().is_empty()) {
                say(line);
            }
            ExitCode::from(2)
        }
        Err(e @ (Failure::Computation(_) | Failure::Drawing(_))) => {
            say(&e.to_string());
            ExitCode::from(3)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::failure::BadInput;
    use crate::model::ModelSpec;
    use crate::program::GaitSpec;
    use crate::walk::WalkPlan;

    #[test]
    fn a_computation_failure_is_exit_3_and_says_so() {
        // A real failure of the computation: 10 s into SS1 the hip is ~5 m past the standing
        // foot (validation never lets a walk get there).
        let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        let failure = Failure::from(plan.state(2, &10.0).unwrap_err());
        let text = failure.to_string();
        assert!(
            text.starts_with("computation failed: SS1 at t = 10.8 s: leg R:"),
            "{text}"
        );
        assert_eq!(exit_status(Err(failure)), ExitCode::from(3));
        let bad = Failure::from(BadInput(
            "--tol must be a finite non-negative number".into(),
        ));
        assert_eq!(exit_status(Err(bad)), ExitCode::from(2));
        assert_eq!(exit_status(Ok(ExitCode::from(1))), ExitCode::from(1));
    }
}
