//! The terminal progress bar for the map computations' [`Progress`] reports.

use edm_map::Progress;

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
