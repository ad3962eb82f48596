//! Writing results: everything is computed first, then written in one go; a file is written
//! to a temporary sibling and renamed, so an error never leaves a half-written file. A place
//! that cannot be written is the user's to fix (bad input).

use crate::failure::BadInput;
use std::fs;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically, or to standard output when `path` is `None`.
pub fn emit(path: Option<&Path>, bytes: &[u8]) -> Result<(), BadInput> {
    match path {
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|_| out.flush())
                .map_err(|e| BadInput(format!("cannot write to standard output: {e}")))
        }
        Some(path) => {
            let name = path
                .file_name()
                .ok_or_else(|| BadInput(format!("`{}` is not a file name", path.display())))?;
            let dir = path
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let tmp = dir.join(format!(
                ".{}.tmp-{}",
                name.to_string_lossy(),
                std::process::id()
            ));
            let write = || -> std::io::Result<()> {
                let mut f = fs::File::create(&tmp)?;
                f.write_all(bytes)?;
                f.sync_all()?;
                fs::rename(&tmp, path)
            };
            write().map_err(|e| {
                let _ = fs::remove_file(&tmp);
                BadInput(format!("cannot write `{}`: {e}", path.display()))
            })
        }
    }
}
