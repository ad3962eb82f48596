//! What a long computation says about itself while it runs: how far it got ([`Progress`]) and
//! whether it was asked to stop ([`Cancel`]). The library only counts and checks; the
//! application layer decides what to draw (`src/app/progress.rs`: a bar on a terminal,
//! nothing otherwise) and the Python package sets the stop flag on Ctrl-C.

/// A listener to a long computation's progress. A computation announces each stage it
/// enters, with the number of units it will count (`None` when it counts none), then the
/// units as they finish; the listener draws them (or not). Called from worker threads, so
/// `Sync`.
pub trait Progress: Sync {
    /// A stage begins, `label` (for example "256-bit walk"), counting `len` units of `unit`.
    fn stage(&self, label: &str, len: Option<u64>, unit: &'static str);
    /// `n` more units of the current stage are done.
    fn advance(&self, n: u64);
    /// The current stage is over.
    fn finish(&self);
}

/// Progress nobody watches (tests, the Python package, output that is not a terminal).
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

impl Progress for Quiet {
    fn stage(&self, _: &str, _: Option<u64>, _: &'static str) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}

/// A request to stop a long computation, set from another thread (the Python package sets it
/// on Ctrl-C). The library knows only the flag: the loops that take long — the closed loop's
/// steps, the chunks of a streamed walk, the samples of a drift run — check it and stop with
/// [`WalkErrorCause::Interrupted`](crate::walk::WalkErrorCause::Interrupted).
#[derive(Clone, Debug, Default)]
pub struct Cancel(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl Cancel {
    /// A flag not set.
    pub fn new() -> Self {
        Cancel::default()
    }
    /// Asks every computation watching this flag to stop.
    pub fn cancel(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    /// Whether [`Cancel::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

thread_local! {
    static CURRENT: std::cell::RefCell<Option<Cancel>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` with `cancel` as this thread's flag ([`current`]), restoring the previous one after.
pub fn with_cancel<R>(cancel: &Cancel, f: impl FnOnce() -> R) -> R {
    let previous = CURRENT.with(|c| c.replace(Some(cancel.clone())));
    let out = f();
    CURRENT.with(|c| *c.borrow_mut() = previous);
    out
}

/// This thread's flag, if a caller set one ([`with_cancel`]); a loop that fans out to worker
/// threads takes it along.
pub fn current() -> Option<Cancel> {
    CURRENT.with(|c| c.borrow().clone())
}

/// Whether `cancel` is set (`false` without a flag).
pub fn is_cancelled(cancel: &Option<Cancel>) -> bool {
    cancel.as_ref().is_some_and(Cancel::is_cancelled)
}
