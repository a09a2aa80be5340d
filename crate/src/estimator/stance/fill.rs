//! Filling in a stance the adaptive threshold missed (`stance.adaptive_fill_*`; docs/ALGORITHMS.md). A running
//! stance is short and shallow, and one the threshold misses doubles a stride's free integration. Once a swing
//! has lasted `adaptive_fill_after_s`, the detector also applies a shallower threshold ([`shallow_threshold`]);
//! a run under it alone is a filled run, and [`FillGate`] holds it with the swing after it until it is known
//! whether the run stands alone in a long swing. A normal-threshold run that a filled run slides into joins it
//! unless it is long enough (`stance.min_stance_s`) to stand on its own.
use super::StanceDecision;
use std::collections::VecDeque;

/// The longest filled run, s: a stance missed in a stride lasts well under this. A longer run (a foot moving
/// slowly for seconds, a sensor on a vibrating table) passes as the normal threshold decides, so the gate's
/// hold, and with it the detector's latency and memory, stays bounded on any recording.
pub const MAX_FILLED_RUN_S: f64 = 1.0;

/// The shallower threshold, log10: the floor raised to at most `depth_decades` under the peak, and the same
/// fraction α of the way up: log γ' = f' + α (peak − f'), f' = max(floor, peak − depth).
pub(super) fn shallow_threshold(floor: f64, peak: f64, fraction: f64, depth_decades: f64) -> f64 {
    let raised_floor = floor.max(peak - depth_decades);
    raised_floor + fraction * (peak - raised_floor)
}

/// Holds a filled run and the swing after it. The run becomes stance if `after_samples` of swing follow it, so
/// it stands alone in a long swing; it becomes swing if a stance the normal threshold finds begins sooner (or
/// the run slides straight into one that lasts `min_stance_samples`): then it was the foot slowing into that
/// stance. A run under the normal threshold too short to stand on its own (the short-stance filter would drop
/// it) is part of the filled run it slid out of: both are one dip of the statistic, one stance or none. One as
/// short in the swing after the run is flicker, not a stance that makes the run an approach.
#[derive(Debug, Clone)]
pub(super) struct FillGate {
    after_samples: usize,
    max_run_samples: usize,
    min_stance_samples: usize,
    /// Normal-threshold stance decisions while a filled run is held (straight after it, or in the swing after
    /// it), not yet `min_stance_samples` long.
    slid_into: Vec<StanceDecision>,
    /// The current filled run grew past `max_run_samples`: the rest of it passes as swing.
    overflowed: bool,
    /// The filled run and the swing decisions after it.
    held: Vec<StanceDecision>,
    /// Swing decisions held after the run.
    swing_after: usize,
}

impl FillGate {
    /// A gate that wants `after_samples` of swing after a filled run of at most `max_run_samples`, and takes a
    /// normal-threshold run straight after it for a stance of its own once it is `min_stance_samples` long.
    pub(super) fn new(
        after_samples: usize,
        max_run_samples: usize,
        min_stance_samples: usize,
    ) -> Self {
        Self {
            after_samples,
            max_run_samples: max_run_samples.max(1),
            min_stance_samples: min_stance_samples.max(1),
            slid_into: Vec::new(),
            overflowed: false,
            held: Vec::new(),
            swing_after: 0,
        }
    }

    /// One decision, in sample order; decisions that are final go to `out`.
    pub(super) fn push(&mut self, d: StanceDecision, out: &mut VecDeque<StanceDecision>) {
        if !self.slid_into.is_empty() {
            if d.stance && !d.filled {
                self.slid_into.push(d);
                if self.slid_into.len() >= self.min_stance_samples {
                    // A stance of its own: the filled run was the approach to it.
                    self.release(false, out);
                    out.extend(self.slid_into.drain(..));
                }
                return;
            }
            self.flicker_ended(out);
        }
        if d.filled && self.overflowed {
            out.push_back(as_swing(d));
            return;
        }
        self.overflowed = false;
        if d.filled {
            self.held.push(d);
            if self.swing_after == 0 && self.held.len() > self.max_run_samples {
                self.overflowed = true;
                self.release(false, out);
            }
            return;
        }
        if self.held.is_empty() {
            out.push_back(d);
            return;
        }
        if d.stance {
            // A normal-threshold run, straight after the filled run or in the swing after it: if it lasts
            // `min_stance_samples`, a stance too soon after the run, which was the approach to it.
            self.slid_into.push(d);
            return;
        }
        self.held.push(d);
        self.swing_after += 1;
        if self.swing_after >= self.after_samples {
            self.release(true, out);
        }
    }

    /// The end of the data: a held run stands.
    pub(super) fn finish(&mut self, out: &mut VecDeque<StanceDecision>) {
        if !self.slid_into.is_empty() {
            self.flicker_ended(out);
        }
        self.release(true, out);
    }

    /// A normal-threshold run ended too short to stand alone: straight after the filled run it is the rest of
    /// that run's dip; in the swing after it, flicker, which the short-stance filter would drop anyway.
    fn flicker_ended(&mut self, out: &mut VecDeque<StanceDecision>) {
        let into = if self.swing_after == 0 {
            as_filled
        } else {
            as_swing
        };
        let run: Vec<_> = self.slid_into.drain(..).map(into).collect();
        for r in run {
            self.push(r, out);
        }
    }

    /// Pass the held run on as stance (`keep`) or as swing, with the swing held after it.
    fn release(&mut self, keep: bool, out: &mut VecDeque<StanceDecision>) {
        self.swing_after = 0;
        for d in self.held.drain(..) {
            out.push_back(if d.filled && !keep { as_swing(d) } else { d });
        }
    }
}

fn as_filled(d: StanceDecision) -> StanceDecision {
    StanceDecision { filled: true, ..d }
}

fn as_swing(d: StanceDecision) -> StanceDecision {
    StanceDecision {
        stance: false,
        filled: false,
        ..d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feed a pattern ('S' stance, 'F' filled, '.' swing) through a gate wanting 3 swing samples after a run.
    fn gate(pattern: &str) -> String {
        let mut g = FillGate::new(3, 4, 2);
        let mut out = VecDeque::new();
        for (index, c) in pattern.chars().enumerate() {
            let d = StanceDecision {
                index,
                stance: c != '.',
                statistic: 0.0,
                threshold: 0.0,
                filled: c == 'F',
            };
            g.push(d, &mut out);
        }
        g.finish(&mut out);
        out.iter()
            .enumerate()
            .map(|(k, d)| {
                assert_eq!(d.index, k, "in order, every sample once");
                match (d.stance, d.filled) {
                    (true, true) => 'F',
                    (true, false) => 'S',
                    _ => '.',
                }
            })
            .collect()
    }

    #[test]
    fn a_filled_run_stands_only_alone_in_a_long_swing() {
        // Three swing samples after it: kept.
        assert_eq!(gate("SS....FF....SS"), "SS....FF....SS");
        // A stance two samples after it, or straight after it: the approach to that stance, so swing.
        assert_eq!(gate("SS....FF..SS"), "SS........SS");
        assert_eq!(gate("SS....FFSS"), "SS......SS");
        // Straight into a run too short to stand alone (under 2 samples): one dip, so one filled run.
        assert_eq!(gate("SS....FFS...."), "SS....FFF....");
        assert_eq!(gate("SS....FSF...."), "SS....FFF....");
        // ... which a stance too soon after still makes the approach to it.
        assert_eq!(gate("SS....FFS..SS"), "SS.........SS");
        // Flicker under the normal threshold in the swing after a filled run is swing, not a stance too soon.
        assert_eq!(gate("SS....FF.S...."), "SS....FF......");
        assert_eq!(gate("SS....FFS.S...."), "SS....FFF......");
        // At the end of the data it stands.
        assert_eq!(gate("SS....FF."), "SS....FF.");
        // Stances the threshold finds pass as they are.
        assert_eq!(gate("SSS...SS.S"), "SSS...SS.S");
        // A run longer than the longest filled run is swing, all of it, and the gate holds no more than that.
        assert_eq!(gate("SS....FFFFFFF....SS"), "SS...............SS");
    }

    #[test]
    fn the_shallow_threshold_raises_a_deep_floor_only() {
        // Floor 4.6, peak 6.9, α 0.3: the floor lies 2.3 decades down, so it is raised to 4.9.
        assert!((shallow_threshold(4.6, 6.9, 0.3, 2.0) - 5.5).abs() < 1e-12);
        // A floor already within the depth stays: the normal threshold.
        assert!((shallow_threshold(5.5, 6.9, 0.3, 2.0) - (5.5 + 0.3 * 1.4)).abs() < 1e-12);
    }
}
