//! The times of a stance's samples, for its step: the step is stamped at the stance's middle sample, and a
//! long rest keeps only its second half.
use std::collections::VecDeque;

/// The times of a stance's samples, kept from the middle on: the middle offset (n − 1) / 2 of n samples never
/// goes back, so the times before it are never asked for again.
#[derive(Debug, Clone, Default)]
pub struct StanceTimes {
    times_s: VecDeque<f64>,
    /// Offset in the stance of `times_s[0]`.
    front: usize,
    /// Samples in the stance so far.
    count: usize,
}

impl StanceTimes {
    /// Add the next stance sample's time, s.
    pub fn push(&mut self, time_s: f64) {
        self.times_s.push_back(time_s);
        self.count += 1;
        while self.front < (self.count - 1) / 2 {
            self.times_s.pop_front();
            self.front += 1;
        }
    }

    /// The time of the stance's sample at `offset` (at least the middle one's).
    pub fn get(&self, offset: usize) -> Option<f64> {
        offset
            .checked_sub(self.front)
            .and_then(|k| self.times_s.get(k).copied())
    }

    /// Samples in the stance so far.
    pub fn len(&self) -> usize {
        self.count
    }

    /// No sample yet.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Forget the stance (it ended).
    pub fn clear(&mut self) {
        self.times_s.clear();
        self.front = 0;
        self.count = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stance_keeps_only_its_times_from_the_middle_on() {
        let mut t = StanceTimes::default();
        for n in 1..=10_001usize {
            t.push(n as f64);
            let mid = (n - 1) / 2;
            // The middle sample's time, as a stance of n samples asks for it.
            assert_eq!(t.get(mid), Some((mid + 1) as f64));
        }
        assert!(
            t.times_s.len() <= 5_002,
            "half the rest: {}",
            t.times_s.len()
        );
        t.clear();
        t.push(7.0);
        assert_eq!(t.get(0), Some(7.0));
    }
}
