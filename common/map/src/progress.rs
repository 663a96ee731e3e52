//! Progress reporting for long computations (a terminal bar in the CLI, nothing in tests).

/// Receives progress of a computation; shared across rayon workers.
pub trait Progress: Sync {
    /// A new stage of `len` units begins.
    fn start(&self, stage: &str, len: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// The stage ended.
    fn finish(&self);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _stage: &str, _len: u64) {}
    fn advance(&self, _n: u64) {}
    fn finish(&self) {}
}

/// An `indicatif` bar on stderr, drawn only when stderr is a terminal.
#[derive(Debug, Clone)]
pub struct TerminalProgress {
    bar: indicatif::ProgressBar,
}

impl TerminalProgress {
    /// A bar on stderr if it is a terminal, else a hidden one.
    pub fn stderr() -> TerminalProgress {
        use std::io::IsTerminal;
        let bar = if std::io::stderr().is_terminal() {
            indicatif::ProgressBar::new(0)
        } else {
            indicatif::ProgressBar::hidden()
        };
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({elapsed})")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        TerminalProgress { bar }
    }
}

impl Progress for TerminalProgress {
    fn start(&self, stage: &str, len: u64) {
        self.bar.reset();
        self.bar.set_message(stage.to_owned());
        self.bar.set_length(len);
        self.bar.set_position(0);
    }
    fn advance(&self, n: u64) {
        self.bar.inc(n);
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
