//! Opening an input file (a configuration, a states file, a CSV for `compare`) so that a
//! FIFO nobody writes to is an error instead of a wait that never ends (README "Input
//! files").
//!
//! `open(2)` of a FIFO for reading blocks until a writer opens it, forever if none does. The
//! file is opened with `O_NONBLOCK` (which returns at once), and a FIFO is then probed with
//! non-blocking reads: data (kept, not lost) or a writer with nothing written yet (`EAGAIN`)
//! means a writer is there, and the file goes back to blocking reads; an end of file means no
//! writer yet, probed again every `PROBE` (20 ms) until [`FIFO_WAIT`] has passed, then refused.

use std::fs::File;
use std::io::{self, Read};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::os::unix::io::AsRawFd;
use std::path::Path;
use std::time::{Duration, Instant};

/// How long a FIFO may stay without a writer: long enough for a writer started just after
/// the reader (`impactless compare p & impactless walk --out p`), short enough to tell the
/// user soon.
pub const FIFO_WAIT: Duration = Duration::from_secs(5);

/// Interval between two probes of a FIFO without a writer.
const PROBE: Duration = Duration::from_millis(20);

/// An opened input: the file, after the bytes a probe has already read from it.
pub struct Input {
    first: Option<u8>,
    file: File,
}

impl Read for Input {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        if let Some(b) = self.first.take() {
            buf[0] = b;
            return Ok(1);
        }
        self.file.read(buf)
    }
}

/// Sets or clears `O_NONBLOCK` on `file`.
fn set_nonblocking(file: &File, on: bool) -> io::Result<()> {
    let fd = file.as_raw_fd();
    // SAFETY: fcntl(2) on a descriptor this function's caller owns, no pointers involved.
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
    if flags < 0 {
        return Err(io::Error::last_os_error());
    }
    let flags = if on {
        flags | libc::O_NONBLOCK
    } else {
        flags & !libc::O_NONBLOCK
    };
    // SAFETY: as above.
    if unsafe { libc::fcntl(fd, libc::F_SETFL, flags) } < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// Opens `path` for reading without blocking on a FIFO that has no writer (module
/// documentation). The error of a FIFO that gets no writer within [`FIFO_WAIT`] says so.
pub fn open(path: &Path) -> io::Result<Input> {
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    let mut first = None;
    if file.metadata()?.file_type().is_fifo() {
        let start = Instant::now();
        let mut byte = [0u8; 1];
        loop {
            match (&file).read(&mut byte) {
                Ok(1) => {
                    first = Some(byte[0]);
                    break;
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
                Ok(_) => {
                    if start.elapsed() >= FIFO_WAIT {
                        return Err(io::Error::other(format!(
                            "a FIFO that no process wrote to within {} s \
                             (start its writer first, or use a regular file)",
                            FIFO_WAIT.as_secs()
                        )));
                    }
                    std::thread::sleep(PROBE);
                }
            }
        }
    }
    set_nonblocking(&file, false)?;
    Ok(Input { first, file })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn mkfifo(path: &Path) {
        let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
        // SAFETY: a plain mkfifo(3) call on a path we own.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
    }

    #[test]
    fn a_fifo_keeps_its_first_byte_and_a_regular_file_reads_whole() {
        let dir = std::env::temp_dir().join(format!("impactless-input-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let plain = dir.join("plain");
        std::fs::write(&plain, "abc\n").unwrap();
        let mut s = String::new();
        open(&plain).unwrap().read_to_string(&mut s).unwrap();
        assert_eq!(s, "abc\n");
        // A writer that opens the FIFO 200 ms after the reader, well inside FIFO_WAIT.
        let fifo = dir.join("fifo");
        mkfifo(&fifo);
        let f2 = fifo.clone();
        let writer = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(200));
            let mut w = std::fs::OpenOptions::new().write(true).open(f2).unwrap();
            w.write_all(b"xyz").unwrap();
        });
        let mut s = String::new();
        open(&fifo).unwrap().read_to_string(&mut s).unwrap();
        writer.join().unwrap();
        assert_eq!(s, "xyz");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
