//! Progress bars on standard error, one style for every command.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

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

/// Trials finished so far, and how many there will be, for a caller that shows progress its own
/// way (the Python package's tqdm bar reads it from another thread while the batch runs). Clones
/// share one count, so the caller keeps a clone and hands one to the options; nothing else
/// depends on it.
#[derive(Debug, Clone, Default)]
pub struct Counter(Arc<[AtomicU64; 2]>);

impl Counter {
    /// A count at zero, of a total not yet known.
    pub fn new() -> Counter {
        Counter::default()
    }

    /// Counts `n` more trials finished.
    pub fn add(&self, n: u64) {
        self.0[0].fetch_add(n, Ordering::Relaxed);
    }

    /// The trials finished so far.
    pub fn get(&self) -> u64 {
        self.0[0].load(Ordering::Relaxed)
    }

    /// Says how many trials the work will run in all (a batch or a sweep sets it when it
    /// starts; `check`, which runs rounds until its expectations are decided, sets the most it
    /// may run).
    pub fn set_total(&self, n: u64) {
        self.0[1].store(n, Ordering::Relaxed);
    }

    /// The trials the work will run in all, `None` while not known.
    pub fn total(&self) -> Option<u64> {
        Some(self.0[1].load(Ordering::Relaxed)).filter(|&n| n > 0)
    }
}

#[cfg(test)]
mod tests {
    use super::Counter;

    #[test]
    fn clones_share_one_count() {
        let a = Counter::new();
        let b = a.clone();
        assert_eq!(a.total(), None);
        b.add(3);
        a.add(2);
        b.set_total(9);
        assert_eq!((a.get(), b.get(), a.total()), (5, 5, Some(9)));
    }
}
