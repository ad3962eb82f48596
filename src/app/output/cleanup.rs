//! Removal of the temporary files on SIGINT, SIGTERM and SIGHUP (README "What a killed run
//! leaves"). The paths of the registered temporary files (up to 16 at once) are kept in
//! static slots as C strings; the handler, which may only make async-signal-safe calls,
//! unlinks them and dies of the signal with its default action (so the parent sees the
//! signal, as without handler) — or, while a set is renamed into place
//! (`holding_signals`), records the signal for the end of the renames.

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
static TEMP: [AtomicPtr<libc::c_char>; SLOTS] = [const { AtomicPtr::new(ptr::null_mut()) }; SLOTS];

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
                slot.compare_exchange(ptr::null_mut(), c_path, Ordering::SeqCst, Ordering::SeqCst)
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

/// Whether a signal arrived while [`holding_signals`] runs: a long computation held this way
/// (a sweep) checks it and stops, and the signal ends the process when `f` returns.
pub fn signal_held() -> bool {
    HELD.load(Ordering::SeqCst) != 0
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
