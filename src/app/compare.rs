//! `impactless compare FILE.csv` (README "Certifying another implementation"): the input
//! resolved as every walk command resolves it, the file opened and streamed through
//! [`mod@crate::analysis::compare`], at most `--max-rows` rows; the messages name the flags.

use crate::analysis::compare::{check_tolerance, compare_reader, CompareReport, OtherCsv};
use crate::app::input::{walk_input, InputOptions};
use crate::config::Precision;
use crate::failure::{BadInput, Failure};
use std::path::Path;

/// How the command line asks for another command's CSV, for the message that refuses it.
fn made_by(csv: OtherCsv) -> String {
    match csv {
        OtherCsv::JointCoordinates => "`impactless walk --coordinates joint`".into(),
        other => other.made_by(),
    }
}

/// Compares the CSV at `file` with the walk `opts` describe, in `against` arithmetic, within
/// `tol` relative to each column's peak.
pub fn compare(
    file: &Path,
    opts: &InputOptions,
    against: Precision,
    tol: f64,
) -> Result<CompareReport, Failure> {
    check_tolerance(tol)?;
    let input = walk_input(opts)?;
    let path = file.display().to_string();
    let f = crate::input_file::open(file)
        .map_err(|e| BadInput(format!("cannot read `{path}`: {e}")))?;
    compare_reader(f, &path, &input, against, tol, opts.row_limit()).map_err(|e| e.worded(made_by))
}
