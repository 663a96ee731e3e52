//! Samples missed on a stream, counted from a sequence number the samples carry.

/// Counts the numbers skipped in a sequence that should grow by one per sample. A number
/// not larger than the previous one starts a new run (a restarted publisher) and counts
/// nothing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GapCounter {
    last: Option<u64>,
    /// Samples seen.
    pub seen: u64,
    /// Numbers skipped.
    pub missed: u64,
    /// Times the sequence went back or repeated.
    pub restarts: u64,
}

impl GapCounter {
    /// Notes a sample with sequence number `n`.
    pub fn note(&mut self, n: u64) {
        self.seen += 1;
        match self.last {
            Some(last) if n > last => self.missed += n - last - 1,
            Some(_) => self.restarts += 1,
            None => {}
        }
        self.last = Some(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_skipped_numbers_and_restarts() {
        let mut g = GapCounter::default();
        for n in [1, 2, 3, 6, 7, 1, 2, 4] {
            g.note(n);
        }
        assert_eq!((g.seen, g.missed, g.restarts), (8, 3, 1));
    }
}
