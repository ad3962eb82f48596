//! Where results go (README "--out"): standard output, or `--out FILE`.
//!
//! - A regular file, or a path that does not exist yet, is written to a temporary sibling
//!   (`.<name prefix>~<pid>-<n>.tmp`, at most 56 bytes, so it fits wherever the target's own
//!   name does) and renamed over the target when everything is written: an error or a
//!   signal never leaves a half-written file. A symbolic link to a regular file replaces
//!   the file it points to; the link stays.
//! - An existing target that is not a regular file (a device such as `/dev/null` or
//!   `/dev/full`, a FIFO, a socket, a terminal, `/dev/stdout`) cannot be replaced
//!   atomically; it is opened and written in place, as standard output is.
//! - SIGINT, SIGTERM and SIGHUP while temporary files exist remove them before the process
//!   dies of the signal ([`cleanup`]); SIGKILL cannot be caught and leaves them.
//! - `plot` and `report` write several files as one set ([`FileSet`]): every target checked
//!   and opened before anything is computed, all renamed into place together.
//! - A closed pipe on standard output (`impactless walk | head -1`) is the reader's
//!   choice, not an error: writing stops quietly and the status is that of the command
//!   as if it had finished (0 for `walk`).
//! - Any other write error (`/dev/full`: no space left on device) is reported with the
//!   target's name; a place that cannot be written is the user's to fix (exit status 2).

pub mod cleanup;
mod set;
mod target;

pub use set::FileSet;
pub use target::Output;

use crate::failure::{BadInput, Failure};
use std::io::{self, Write};
use std::path::Path;
use target::write_failure;

/// How a write ended.
enum Ended {
    /// Everything written.
    Done,
    /// The reader closed the pipe: stop quietly.
    Closed,
}

/// Opens `path` (standard output when `None`), lets `write` fill it, and finishes it (see
/// the module documentation). An error of `write` that came from the output itself is
/// reported as a write error of the target (or, for a closed pipe, not at all); any other
/// error is returned as it is, and an atomic target is left untouched.
pub fn write_with(
    path: Option<&Path>,
    write: impl FnOnce(&mut Output) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let mut out = Output::open(path)?;
    let result = write(&mut out);
    let ended = match (result, out.error.take()) {
        (_, Some(e)) => match write_failure(&out.name, &e) {
            Some(bad) => return Err(bad.into()),
            None => Ended::Closed,
        },
        (Err(e), None) => return Err(e),
        (Ok(()), None) => Ended::Done,
    };
    match ended {
        Ended::Closed => Ok(()),
        Ended::Done => {
            let name = out.name.clone();
            out.finish()
                .or_else(|e| match write_failure(&name, &(e.kind(), e.to_string())) {
                    Some(bad) => Err(bad.into()),
                    None => Ok(()),
                })
        }
    }
}

/// Writes `bytes` to `path` (standard output when `None`), see [`write_with`].
pub fn emit(path: Option<&Path>, bytes: &[u8]) -> Result<(), Failure> {
    write_with(path, |out| out.write_all(bytes).map_err(|e| io_failure(&e)))
}

/// A write error inside a command's writer, for [`write_with`] to replace by its own message.
pub fn io_failure(e: &io::Error) -> Failure {
    BadInput(format!("cannot write: {e}")).into()
}
