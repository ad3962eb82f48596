//! A per-thread cache of the small blocks GMP and MPFR allocate (spec/04-numerics.md §4.6).
//!
//! Every `Mp` owns its limbs, so a 256-bit sample allocates and frees about a thousand
//! 40-byte blocks (the matrices' zeros, the products); glibc's per-thread cache holds only
//! seven blocks a size, so most of them went through `_int_free`/`_int_malloc` (a seventh of
//! a sample's instructions). Installed once ([`install`]) as GMP's memory functions, the
//! cache keeps up to [`CAPACITY`] freed blocks per size (multiples of 8 bytes up to
//! [`LARGEST`]) per thread and hands them out again; anything else, and every block once a
//! thread's cache is full or gone, is `malloc`/`realloc`/`free` as before. Every block is a
//! `malloc` block, so blocks allocated before the installation, or freed on another thread,
//! are all handled alike; the numbers computed are the same bits.

use std::cell::UnsafeCell;
use std::os::raw::c_void;
use std::ptr::null_mut;
use std::sync::Once;

/// The largest block size cached, bytes (a 1024-bit number's limbs and header: 136).
const LARGEST: usize = 512;
/// Size classes: one per multiple of 8 bytes up to [`LARGEST`].
const CLASSES: usize = LARGEST / 8;
/// Freed blocks kept per size class and thread (a sample's zeros and temporaries of one
/// size are about a thousand).
const CAPACITY: u32 = 4096;

/// Per size class, a list of freed blocks linked through their first word (every block is
/// at least 8 bytes), and its length.
struct Cache {
    head: [*mut c_void; CLASSES],
    len: [u32; CLASSES],
}

impl Drop for Cache {
    fn drop(&mut self) {
        for head in &mut self.head {
            while !head.is_null() {
                let p = *head;
                // SAFETY: a cached block is a live `malloc` block no one else holds, whose
                // first word links the next.
                unsafe {
                    *head = *(p as *mut *mut c_void);
                    libc::free(p);
                }
            }
        }
    }
}

thread_local! {
    static CACHE: UnsafeCell<Cache> = const {
        UnsafeCell::new(Cache { head: [null_mut(); CLASSES], len: [0; CLASSES] })
    };
}

/// The size class of a block of `size` bytes, if cached.
fn class(size: usize) -> Option<usize> {
    (size > 0 && size <= LARGEST && size % 8 == 0).then(|| size / 8 - 1)
}

/// Runs `f` on this thread's cache; `None` once the thread's cache is gone (at its exit).
/// The functions below call nothing that allocates through GMP while they hold it, so the
/// access is never re-entered.
fn with_cache<R>(f: impl FnOnce(&mut Cache) -> R) -> Option<R> {
    // SAFETY: the cache is this thread's, and `f` is the only reference to it (see above).
    CACHE.try_with(|c| f(unsafe { &mut *c.get() })).ok()
}

extern "C" fn allocate(size: usize) -> *mut c_void {
    let cached = class(size).and_then(|k| {
        with_cache(|cache| {
            let p = cache.head[k];
            if !p.is_null() {
                // SAFETY: a cached block's first word links the next.
                cache.head[k] = unsafe { *(p as *mut *mut c_void) };
                cache.len[k] -= 1;
            }
            p
        })
        .filter(|p| !p.is_null())
    });
    // SAFETY: malloc of any size; null is handled below.
    let p = cached.unwrap_or_else(|| unsafe { libc::malloc(size) });
    if p.is_null() {
        // GMP's own allocator aborts on failure too: its callers cannot handle it.
        std::process::abort();
    }
    p
}

extern "C" fn reallocate(ptr: *mut c_void, _old: usize, new: usize) -> *mut c_void {
    // SAFETY: GMP passes a block it holds, and every block is a `malloc` block.
    let p = unsafe { libc::realloc(ptr, new) };
    if p.is_null() {
        std::process::abort();
    }
    p
}

extern "C" fn free(ptr: *mut c_void, size: usize) {
    let kept = class(size).is_some_and(|k| {
        with_cache(|cache| {
            if cache.len[k] >= CAPACITY {
                return false;
            }
            // SAFETY: GMP gives the block up; it is at least 8 bytes (a size class).
            unsafe { *(ptr as *mut *mut c_void) = cache.head[k] };
            cache.head[k] = ptr;
            cache.len[k] += 1;
            true
        })
        .unwrap_or(false)
    });
    if !kept {
        // SAFETY: GMP gives the block up, and every block is a `malloc` block.
        unsafe { libc::free(ptr) };
    }
}

/// Installs the cache as GMP's (and so MPFR's) memory functions, once per process; called
/// before any reference computation ([`super::with_precision`]).
pub(super) fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: the three functions are a consistent malloc-compatible set (every block
        // they hand out or accept is a `malloc` block), so blocks allocated before the switch
        // are freed correctly after it.
        unsafe {
            gmp_mpfr_sys::gmp::set_memory_functions(Some(allocate), Some(reallocate), Some(free))
        };
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A freed block of a cached size comes back for the next request of that size; other
    /// sizes pass through.
    #[test]
    fn freed_blocks_are_reused_per_size() {
        let a = allocate(40);
        free(a, 40);
        assert_eq!(allocate(40), a, "the cached block");
        let b = allocate(48);
        assert_ne!(b, a);
        free(b, 48);
        free(a, 40);
        // An uncached size (not a multiple of 8, or too large) is malloc's.
        let c = allocate(LARGEST + 8);
        free(c, LARGEST + 8);
        let d = allocate(13);
        free(d, 13);
        assert_eq!(class(8), Some(0));
        assert_eq!(class(LARGEST), Some(CLASSES - 1));
        assert_eq!(class(LARGEST + 8), None);
        assert_eq!(class(12), None);
        assert_eq!(class(0), None);
    }
}
