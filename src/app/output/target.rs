//! One output target: standard output, a device written in place, or a regular file written
//! to a temporary sibling and renamed over it (the rules: [`super`]).

use super::cleanup;
use crate::failure::BadInput;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
/// Buffer between the formatting and the system calls.
const BUFFER: usize = 1 << 16;

/// Bytes of the target's name kept in the temporary name (for the user who finds one).
const TEMP_PREFIX: usize = 32;

/// The destination of one command's output.
pub struct Output {
    sink: BufWriter<Sink>,
    /// The name used in messages.
    pub(super) name: String,
    /// Where the temporary file is renamed to (atomic targets only).
    pub(super) rename: Option<(cleanup::TempFile, PathBuf)>,
    /// The first error of a write (kind and text), whatever the writer made of it.
    pub(super) error: Option<(io::ErrorKind, String)>,
}

enum Sink {
    Stdout(io::Stdout),
    File(File),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Sink::Stdout(s) => s.write(buf),
            Sink::File(f) => f.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File(f) => f.flush(),
        }
    }
}

impl Output {
    /// Opens standard output (`None`) or `path` (see the module documentation).
    pub fn open(path: Option<&Path>) -> Result<Output, BadInput> {
        let Some(path) = path else {
            return Ok(Output {
                sink: BufWriter::with_capacity(BUFFER, Sink::Stdout(io::stdout())),
                name: "standard output".into(),
                rename: None,
                error: None,
            });
        };
        let name = format!("`{}`", path.display());
        let cannot = |e: io::Error| BadInput(format!("cannot write {name}: {e}"));
        match fs::metadata(path) {
            Ok(meta) if meta.is_dir() => {
                Err(BadInput(format!("cannot write {name}: it is a directory")))
            }
            Ok(meta) if !meta.is_file() => {
                // A device, FIFO, socket or terminal: written in place (no truncation: a
                // device ignores it and a FIFO has nothing to truncate).
                let file = OpenOptions::new().write(true).open(path).map_err(cannot)?;
                Ok(Output {
                    sink: BufWriter::with_capacity(BUFFER, Sink::File(file)),
                    name,
                    rename: None,
                    error: None,
                })
            }
            Ok(_) => {
                // A regular file, perhaps through symbolic links: replace the file itself.
                let target = fs::canonicalize(path).map_err(cannot)?;
                Self::atomic(&target, name)
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => Self::atomic(path, name),
            Err(e) => Err(cannot(e)),
        }
    }

    /// A temporary sibling of `target`, renamed over it by [`Output::finish`].
    fn atomic(target: &Path, name: String) -> Result<Output, BadInput> {
        let file_name = target
            .file_name()
            .ok_or_else(|| BadInput(format!("cannot write {name}: it does not name a file")))?;
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let tmp = dir.join(temp_name(&file_name.to_string_lossy()));
        // Registered before it is created: a signal between the two finds the name (unlink
        // of a file not yet there is harmless), never a created file it does not know.
        let guard = cleanup::TempFile::new(tmp.clone());
        let file = match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => file,
            Err(e) => {
                // Not ours (create_new failed): nothing to remove.
                guard.disarm();
                return Err(BadInput(format!(
                    "cannot write {name}: cannot create a file in `{}`: {e}",
                    dir.display()
                )));
            }
        };
        Ok(Output {
            sink: BufWriter::with_capacity(BUFFER, Sink::File(file)),
            name,
            rename: Some((guard, target.to_path_buf())),
            error: None,
        })
    }

    /// Flushes, and for an atomic target syncs and renames the temporary file over it.
    pub(super) fn finish(mut self) -> io::Result<()> {
        self.settle()?;
        self.rename()
    }

    /// Flushes, and for an atomic target syncs the temporary file (everything is on disk
    /// but the rename).
    pub(super) fn settle(&mut self) -> io::Result<()> {
        self.sink.flush()?;
        if self.rename.is_some() {
            if let Sink::File(f) = self.sink.get_ref() {
                f.sync_all()?;
            }
        }
        Ok(())
    }

    /// Renames the temporary file of an atomic target over it (nothing for a device).
    pub(super) fn rename(mut self) -> io::Result<()> {
        match self.rename.take() {
            Some((guard, target)) => guard.rename_to(&target),
            None => Ok(()),
        }
    }
}

impl Output {
    fn record<T>(&mut self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r {
            self.error.get_or_insert_with(|| (e.kind(), e.to_string()));
        }
        r
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.sink.write(buf);
        self.record(r)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        let r = self.sink.write_all(buf);
        self.record(r)
    }
    fn flush(&mut self) -> io::Result<()> {
        let r = self.sink.flush();
        self.record(r)
    }
}

/// A short temporary name for a file named `name`: a dot, at most [`TEMP_PREFIX`] bytes of
/// the name, the process id and a counter (several outputs of one process never collide).
fn temp_name(name: &str) -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut end = name.len().min(TEMP_PREFIX);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    format!(".{}~{}-{n}.tmp", &name[..end], std::process::id())
}

/// The first io error of an output, as the user sees it; `None` for a closed pipe.
pub(super) fn write_failure(name: &str, e: &(io::ErrorKind, String)) -> Option<BadInput> {
    (e.0 != io::ErrorKind::BrokenPipe).then(|| BadInput(format!("cannot write {name}: {}", e.1)))
}
