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

use crate::failure::{BadInput, Failure};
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
    name: String,
    /// Where the temporary file is renamed to (atomic targets only).
    rename: Option<(cleanup::TempFile, PathBuf)>,
    /// The first error of a write (kind and text), whatever the writer made of it.
    error: Option<(io::ErrorKind, String)>,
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

/// How a write ended.
enum Ended {
    /// Everything written.
    Done,
    /// The reader closed the pipe: stop quietly.
    Closed,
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
    fn finish(mut self) -> io::Result<()> {
        self.settle()?;
        self.rename()
    }

    /// Flushes, and for an atomic target syncs the temporary file (everything is on disk
    /// but the rename).
    fn settle(&mut self) -> io::Result<()> {
        self.sink.flush()?;
        if self.rename.is_some() {
            if let Sink::File(f) = self.sink.get_ref() {
                f.sync_all()?;
            }
        }
        Ok(())
    }

    /// Renames the temporary file of an atomic target over it (nothing for a device).
    fn rename(mut self) -> io::Result<()> {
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
fn write_failure(name: &str, e: &(io::ErrorKind, String)) -> Option<BadInput> {
    (e.0 != io::ErrorKind::BrokenPipe).then(|| BadInput(format!("cannot write {name}: {}", e.1)))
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

/// Removal of the temporary files on SIGINT, SIGTERM and SIGHUP (README "What a killed run
/// leaves"). The paths of the registered temporary files (up to 16 at once) are kept in
/// static slots as C strings; the handler, which may only make async-signal-safe calls,
/// unlinks them and dies of the signal with its default action (so the parent sees the
/// signal, as without handler) — or, while a set is renamed into place
/// (`holding_signals`), records the signal for the end of the renames.
pub mod cleanup {
    use std::ffi::CString;
    use std::fs;
    use std::io;
    use std::path::{Path, PathBuf};
    use std::ptr;
    use std::sync::atomic::{AtomicBool, AtomicI32, AtomicPtr, Ordering};
    use std::sync::Once;

    /// Temporary files at once the handler knows of (a `plot`/`report` set has nine).
    const SLOTS: usize = 16;

    /// The temporary files the handler removes (null: a free slot).
    static TEMP: [AtomicPtr<libc::c_char>; SLOTS] =
        [const { AtomicPtr::new(ptr::null_mut()) }; SLOTS];

    /// Set while [`holding_signals`] runs: the handler then only records the signal.
    static HOLDING: AtomicBool = AtomicBool::new(false);

    /// The signal that arrived while holding (0: none).
    static HELD: AtomicI32 = AtomicI32::new(0);

    /// A temporary file removed when dropped (unless renamed) or when a signal ends the
    /// process.
    pub struct TempFile {
        path: PathBuf,
        /// Our registration in [`TEMP`] (null when another one held the slot).
        c_path: *mut libc::c_char,
    }

    // The raw pointer is only a token for the static slot.
    unsafe impl Send for TempFile {}

    impl TempFile {
        /// Registers `path` for removal (before the file is created: see `Output::open`).
        pub fn new(path: PathBuf) -> TempFile {
            install_handlers();
            let c_path = CString::new(path.as_os_str().as_encoded_bytes())
                .map(CString::into_raw)
                .unwrap_or(ptr::null_mut());
            // A free slot; with all taken (more outputs at once than a command opens) the
            // file is still removed on every error, only not by the signal handler.
            let registered = !c_path.is_null()
                && TEMP.iter().any(|slot| {
                    slot.compare_exchange(
                        ptr::null_mut(),
                        c_path,
                        Ordering::SeqCst,
                        Ordering::SeqCst,
                    )
                    .is_ok()
                });
            let c_path = if registered {
                c_path
            } else {
                if !c_path.is_null() {
                    // SAFETY: made by `CString::into_raw` above and not shared.
                    drop(unsafe { CString::from_raw(c_path) });
                }
                ptr::null_mut()
            };
            TempFile { path, c_path }
        }

        /// Forgets the path: nothing is removed (the file was never created by us).
        pub fn disarm(mut self) {
            self.unregister();
            self.path = PathBuf::new();
        }

        /// Renames the file to `target` (then nothing is removed).
        pub fn rename_to(mut self, target: &Path) -> io::Result<()> {
            self.unregister();
            let result = fs::rename(&self.path, target);
            if result.is_ok() {
                self.path = PathBuf::new();
            }
            result
        }

        /// Takes our path out of the handler's slot (a handler that already took it is
        /// ending the process anyway).
        fn unregister(&mut self) {
            if self.c_path.is_null() {
                return;
            }
            let freed = TEMP.iter().any(|slot| {
                slot.compare_exchange(
                    self.c_path,
                    ptr::null_mut(),
                    Ordering::SeqCst,
                    Ordering::SeqCst,
                )
                .is_ok()
            });
            if freed {
                // SAFETY: made by `CString::into_raw` in `new`, no longer reachable by the
                // handler.
                drop(unsafe { CString::from_raw(self.c_path) });
            }
            self.c_path = ptr::null_mut();
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            self.unregister();
            if !self.path.as_os_str().is_empty() {
                let _ = fs::remove_file(&self.path);
            }
        }
    }

    extern "C" fn on_signal(signal: libc::c_int) {
        if HOLDING.load(Ordering::SeqCst) {
            // Renaming a set into place: the signal is acted on when the last is renamed.
            HELD.store(signal, Ordering::SeqCst);
            return;
        }
        die(signal);
    }

    /// Removes every registered temporary file and dies of `signal` (async-signal-safe).
    fn die(signal: libc::c_int) {
        for slot in &TEMP {
            let p = slot.swap(ptr::null_mut(), Ordering::SeqCst);
            // SAFETY: unlink is async-signal-safe; `p` is a valid C string leaked by
            // `TempFile::new` (never freed while in the slot).
            if !p.is_null() {
                unsafe { libc::unlink(p) };
            }
        }
        // SAFETY: raise is async-signal-safe. SA_RESETHAND has restored the default action
        // (or the handler was never installed for it), so the signal ends the process.
        unsafe { libc::raise(signal) };
    }

    /// Runs `f` (the renames of a set) with SIGINT, SIGTERM and SIGHUP held: one that
    /// arrives meanwhile ends the process only after `f`, with nothing left behind.
    pub fn holding_signals<R>(f: impl FnOnce() -> R) -> R {
        install_handlers();
        HOLDING.store(true, Ordering::SeqCst);
        let r = f();
        HOLDING.store(false, Ordering::SeqCst);
        match HELD.swap(0, Ordering::SeqCst) {
            0 => r,
            signal => {
                die(signal);
                r
            }
        }
    }

    fn install_handlers() {
        static ONCE: Once = Once::new();
        ONCE.call_once(|| {
            for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
                // SAFETY: a plain sigaction with a handler that makes only async-signal-safe
                // calls; a signal the parent had ignored (e.g. SIGINT of a background job)
                // stays ignored.
                unsafe {
                    let mut old: libc::sigaction = std::mem::zeroed();
                    if libc::sigaction(signal, ptr::null(), &mut old) == 0
                        && old.sa_sigaction == libc::SIG_IGN
                    {
                        continue;
                    }
                    let mut action: libc::sigaction = std::mem::zeroed();
                    action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
                    action.sa_flags = libc::SA_RESETHAND;
                    libc::sigemptyset(&mut action.sa_mask);
                    libc::sigaction(signal, &action, ptr::null_mut());
                }
            }
        });
    }
}
