//! Progress on standard error for long runs (README "Command line"): a bar when asked for and
//! stderr is a terminal (indicatif draws nothing otherwise), nothing at all when not asked.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `n` steps labelled `message`; hidden unless `show`.
pub fn bar(n: u64, show: bool, message: String, unit: &str) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n);
    bar.set_message(message);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}})"
        ))
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar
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
