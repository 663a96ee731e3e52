//! A spinner on standard error for work whose length is not known in advance (a plan that
//! searches for seconds): it shows what runs and for how long, only on a terminal, and is
//! cleared when the work ends so that it never mixes with the output.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// Redraw period of the spinner (its own thread ticks it while the caller blocks).
const TICK: Duration = Duration::from_millis(120);

/// Runs `work` with a spinner reading `message` and the elapsed time, if standard error is a
/// terminal; otherwise just runs it.
pub(crate) fn while_running<T>(message: &str, work: impl FnOnce() -> T) -> T {
    if !std::io::stderr().is_terminal() {
        return work();
    }
    let bar = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.set_message(message.to_string());
    bar.enable_steady_tick(TICK);
    let out = work();
    bar.finish_and_clear();
    out
}
