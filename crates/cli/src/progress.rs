//! Progress bars: indicatif on a terminal, nothing otherwise or with `--quiet`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mps_model::progress::Progress;
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A phase without a total (a search) draws a spinner only once it has run this long.
const SPINNER_AFTER: Duration = Duration::from_secs(1);

/// A [`Progress`] that draws an indicatif bar on stderr when it is a terminal.
pub struct Bar {
    bar: Mutex<Option<ProgressBar>>,
    enabled: bool,
    /// When a phase without a total began, while its spinner is still hidden.
    hidden_since: Mutex<Option<Instant>>,
}

impl Bar {
    /// A bar that draws only if stderr is a terminal and `quiet` is off.
    pub fn new(quiet: bool) -> Bar {
        Bar {
            bar: Mutex::new(None),
            enabled: !quiet && std::io::stderr().is_terminal(),
            hidden_since: Mutex::new(None),
        }
    }
}

impl Progress for Bar {
    fn start(&self, phase: &str, total: u64) {
        if !self.enabled {
            return;
        }
        if total == 0 {
            // A count of states with no end known: a spinner, drawn from SPINNER_AFTER on.
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
            if let Ok(style) = ProgressStyle::with_template("{msg:>10} {spinner} {human_pos} states expanded {elapsed}")
            {
                bar.set_style(style);
            }
            bar.set_message(phase.to_string());
            if let (Ok(mut slot), Ok(mut since)) = (self.bar.lock(), self.hidden_since.lock()) {
                *slot = Some(bar);
                *since = Some(Instant::now());
            }
            return;
        }
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template("{msg:>10} [{bar:30}] {pos}/{len} {elapsed}") {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(phase.to_string());
        if let Ok(mut slot) = self.bar.lock() {
            *slot = Some(bar);
        }
    }

    fn advance(&self, n: u64) {
        if let Ok(slot) = self.bar.lock() {
            if let Some(b) = slot.as_ref() {
                b.inc(n);
                if let Ok(mut since) = self.hidden_since.lock() {
                    if since.is_some_and(|t| t.elapsed() >= SPINNER_AFTER) {
                        b.set_draw_target(ProgressDrawTarget::stderr());
                        *since = None;
                    }
                }
            }
        }
    }

    fn finish(&self) {
        if let Ok(mut slot) = self.bar.lock() {
            if let Some(b) = slot.take() {
                b.finish_and_clear();
            }
            if let Ok(mut since) = self.hidden_since.lock() {
                *since = None;
            }
        }
    }
}
