//! `impactless`: the command-line tool (README "Command line").

use std::process::ExitCode;

fn main() -> ExitCode {
    fit_address_space_limit();
    impactless::cli::run(std::env::args_os())
}

/// Under an address-space limit (`ulimit -v`; README "Resources"), one malloc arena: glibc
/// gives every thread that allocates concurrently an arena of its own and reserves 64 MB of
/// address space for each, so the default `plot` (19 MB resident) aborted under a 100 MB
/// limit with two worker threads. Without a limit the arenas stay as glibc chooses.
fn fit_address_space_limit() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        let mut limit = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit fills the struct; mallopt before any thread is started.
        unsafe {
            if libc::getrlimit(libc::RLIMIT_AS, &mut limit) == 0
                && limit.rlim_cur != libc::RLIM_INFINITY
            {
                libc::mallopt(libc::M_ARENA_MAX, 1);
            }
        }
    }
}
