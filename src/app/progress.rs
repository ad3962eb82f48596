//! Progress on standard error for long runs (README "Command line"): a bar when asked for and
//! standard error is a terminal (indicatif draws nothing otherwise), nothing at all when not
//! asked. The library reports through [`crate::progress::Progress`]; this is the one place
//! that draws it.

use crate::progress::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::sync::Mutex;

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

/// Whether a command should draw progress: standard error is a terminal.
pub fn on_terminal() -> bool {
    std::io::IsTerminal::is_terminal(&std::io::stderr())
}

/// [`Progress`] drawn as indicatif bars on standard error: a counted stage is a bar, an
/// uncounted one a spinner naming it, `prefix` before each label (e.g. "certificate: ").
pub struct Bars {
    show: bool,
    prefix: &'static str,
    current: Mutex<Option<ProgressBar>>,
}

impl Bars {
    /// Bars drawn when `show` (see [`on_terminal`]), labels after `prefix`.
    pub fn new(show: bool, prefix: &'static str) -> Bars {
        Bars {
            show,
            prefix,
            current: Mutex::new(None),
        }
    }
}

impl Progress for Bars {
    fn stage(&self, label: &str, len: Option<u64>, unit: &'static str) {
        let mut current = self.current.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(old) = current.take() {
            old.finish_and_clear();
        }
        if !self.show {
            return;
        }
        let label = format!("{}{label}", self.prefix);
        let drawn = match len {
            Some(n) => bar(n, true, label, unit),
            None => {
                let spinner = ProgressBar::new_spinner();
                spinner.set_style(
                    ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                        .expect("a valid template"),
                );
                spinner.set_message(label);
                spinner.enable_steady_tick(std::time::Duration::from_millis(120));
                spinner
            }
        };
        *current = Some(drawn);
    }

    fn advance(&self, n: u64) {
        // Called once per row: nothing drawn, no lock taken.
        if !self.show {
            return;
        }
        if let Some(b) = &*self.current.lock().unwrap_or_else(|e| e.into_inner()) {
            b.inc(n);
        }
    }

    fn finish(&self) {
        if let Some(b) = self
            .current
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            b.finish_and_clear();
        }
    }
}
