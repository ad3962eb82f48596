//! Several files written as one set (`plot`, `report`): all checked and opened first, all
//! renamed into place together.

use super::{cleanup, write_failure, Output};
use crate::failure::{BadInput, Failure};
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The files of `plot` and `report` (README "impactless plot"): written into one directory
/// as a set that cannot disagree. [`FileSet::open`] checks the directory and every target
/// before anything is computed (a regular file where the directory should be, a directory
/// where a file should be, a place that cannot be written: refused, exit 2) and opens a
/// temporary file for each; [`FileSet::write`] fills one, on disk but not in place;
/// [`FileSet::commit`] renames them all over their targets with the signal handler
/// holding SIGINT, SIGTERM and SIGHUP until the last rename. An error, a signal or a failed
/// computation before the commit leaves the directory as it was (a directory created for the
/// set is removed again).
pub struct FileSet {
    dir: PathBuf,
    /// Whether [`FileSet::open`] created `dir` (then an unfinished set removes it).
    created: bool,
    /// (file name, its output), in the order of the names.
    files: Vec<(&'static str, Output)>,
    committed: bool,
}

impl FileSet {
    /// Checks `dir` (created if missing) and opens a temporary file for each of `names`.
    pub fn open(dir: &Path, names: &[&'static str]) -> Result<FileSet, Failure> {
        let shown = dir.display();
        let created = match fs::metadata(dir) {
            Ok(meta) if meta.is_dir() => false,
            Ok(_) => {
                return Err(BadInput(format!(
                    "cannot write into `{shown}`: it is a file, not a directory (--out names \
                     the directory the files are written to)"
                ))
                .into())
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                fs::create_dir_all(dir)
                    .map_err(|e| BadInput(format!("cannot create the directory `{shown}`: {e}")))?;
                true
            }
            Err(e) => return Err(BadInput(format!("cannot write into `{shown}`: {e}")).into()),
        };
        let mut set = FileSet {
            dir: dir.to_path_buf(),
            created,
            files: Vec::with_capacity(names.len()),
            committed: false,
        };
        for name in names {
            let out = Output::open(Some(&dir.join(name)))?;
            set.files.push((name, out));
        }
        Ok(set)
    }

    /// Writes `bytes` as the whole of `name` (one of the names the set was opened with) and
    /// settles it on disk; it replaces its target at [`FileSet::commit`].
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), Failure> {
        let (_, out) = self
            .files
            .iter_mut()
            .find(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("`{name}` is not a file of the set"));
        let written = out.write_all(bytes).and_then(|()| out.settle());
        written.map_err(|e| {
            let e = out.error.take().unwrap_or((e.kind(), e.to_string()));
            write_failure(&out.name, &e)
                .unwrap_or_else(|| BadInput(format!("cannot write {}: {}", out.name, e.1)))
                .into()
        })
    }

    /// Puts every file in place (see the type's documentation).
    pub fn commit(mut self) -> Result<(), Failure> {
        self.committed = true;
        let files = std::mem::take(&mut self.files);
        cleanup::holding_signals(|| {
            for (_, out) in files {
                let name = out.name.clone();
                out.rename()
                    .map_err(|e| BadInput(format!("cannot write {name}: {e}")))?;
            }
            Ok(())
        })
    }
}

impl Drop for FileSet {
    fn drop(&mut self) {
        // The temporary files go first; then the directory, if it was ours and is empty.
        self.files.clear();
        if self.created && !self.committed {
            let _ = fs::remove_dir(&self.dir);
        }
    }
}
