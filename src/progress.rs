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
