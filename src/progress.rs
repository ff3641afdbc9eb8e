//! Progress bars on standard error, one style for every command.

use indicatif::{ProgressBar, ProgressStyle};

/// Whether to draw a progress bar: not asked to be quiet, not under CI, and a terminal to draw on.
pub fn wanted(quiet: bool) -> bool {
    use std::io::IsTerminal;
    !quiet && std::env::var_os("CI").is_none() && std::io::stderr().is_terminal()
}

/// A bar of `len` steps, each counted as one `unit` ("trials"; empty for bare counts), with the
/// ETA and a message.
pub fn bar(len: u64, unit: &str) -> ProgressBar {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:32}} {{pos}}/{{len}}{unit} · ETA {{eta}} · {{msg}}"
        ))
        .expect("a valid template"),
    );
    b
}
