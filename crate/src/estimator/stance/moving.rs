//! A stance that begins with the foot still moving. SHOE takes a foot that neither turns nor accelerates for a
//! still one, and a foot lowered down a stair at a steady 0.5–0.8 m/s is such a foot (pyshoe-vicon
//! 2018-02-09-11-18-04 at 15.8–16.4 s: log10 T 4.6–5.0 against a threshold of 4.9). Its ZUPTs take the
//! descent away, and the level-floor hold then holds the lost height. A true stance is reached by slowing
//! down: the filter's speed falls into it from the swing's.
//!
//! So a stance began moving when, at its first sample, the filter's speed v is above v_m
//! (`ekf.moving_stance_speed_mps`) and below v_max (`ekf.moving_stance_max_speed_mps`), and no speed in the
//! `DECELERATION_WINDOW_S` before it exceeded v + v_m. Its stance updates (ZUPT, level hold) wait until the
//! filter's speed falls to v_m, and if it never does, its footstep sets no floor for the level hold. A speed
//! above v_max is the filter's own error after a missed stance, which the ZUPT has to remove, and two stances
//! in a row are never held back, so one wrong call cannot starve the filter of its ZUPTs. On the pyshoe-vicon
//! trials the rule holds back 17 of the 47 stances that Vicon shows moving (mean speed above 0.3 m/s) and none
//! of the 463 it shows still (under 0.1 m/s) (docs/RESULTS.md).
use super::{SlidingExtreme, StanceDecision};

/// How far back a stance's deceleration is looked for, s: a touchdown slows the foot from its swing speed
/// within about 0.1–0.2 s.
pub const DECELERATION_WINDOW_S: f64 = 0.3;

/// The check, fed the filter's speed at every sample.
#[derive(Debug, Clone)]
pub struct MovingStance {
    /// v_m, m/s; 0 turns the check off.
    speed_mps: f64,
    /// v_max, m/s.
    max_speed_mps: f64,
    /// The filter's largest speed over the last `DECELERATION_WINDOW_S`, m/s.
    recent_max_mps: SlidingExtreme<true>,
    /// Samples seen.
    samples: usize,
    /// The current stance's updates wait.
    holding: bool,
    /// The stance before was held back when it began.
    previous_held: bool,
    /// Stances held back so far.
    pub held_stances: usize,
    /// How far the current stance's detector statistic went under its threshold, decades (+∞ for a detector
    /// whose statistic is not log10 T; −∞ before the stance's first sample).
    deepest_decades: f64,
    /// The depth a stance after a held one needs to have stood, decades (`ekf.level_floor_min_depth_decades`).
    min_depth_decades: f64,
    /// The detector's statistic is log10 T (SHOE, adaptive), so depths are decades.
    log_statistic: bool,
    /// The stance before the current one was held back.
    follows_held: bool,
}

impl MovingStance {
    /// A check with v_m = `speed_mps` (0 = off) and v_max = `max_speed_mps`, for samples at `sample_rate_hz`.
    pub fn new(speed_mps: f64, max_speed_mps: f64, sample_rate_hz: f64) -> Self {
        let window = ((DECELERATION_WINDOW_S * sample_rate_hz).round() as usize).max(1);
        Self {
            speed_mps,
            max_speed_mps,
            recent_max_mps: SlidingExtreme::new(window),
            samples: 0,
            holding: false,
            previous_held: false,
            held_stances: 0,
            deepest_decades: f64::NEG_INFINITY,
            follows_held: false,
            min_depth_decades: 0.0,
            log_statistic: true,
        }
    }

    /// The depth, decades, that the stance after a held one needs to have stood, for a detector whose statistic
    /// is log10 T (`log_statistic`) or not (the paper's |ω|: every stance counts as deep).
    pub fn with_floor_depth(mut self, min_depth_decades: f64, log_statistic: bool) -> Self {
        self.min_depth_decades = min_depth_decades;
        self.log_statistic = log_statistic;
        self
    }

    /// One sample: the filter's speed after its propagation, m/s, and whether a stance begins at it. Returns
    /// whether the sample's stance updates wait.
    pub fn sample(&mut self, speed_mps: f64, stance_begins: bool) -> bool {
        if stance_begins {
            self.deepest_decades = f64::NEG_INFINITY;
        }
        if self.speed_mps <= 0.0 {
            return false;
        }
        if stance_begins {
            self.follows_held = self.previous_held;
            let before = self.recent_max_mps.current().unwrap_or(0.0);
            // v_m < v < v_max, and max(v before) < v + v_m: no deceleration into the stance
            self.holding = !self.previous_held
                && speed_mps > self.speed_mps
                && speed_mps < self.max_speed_mps
                && before < speed_mps + self.speed_mps;
            self.previous_held = self.holding;
            self.held_stances += usize::from(self.holding);
        }
        self.recent_max_mps.push(self.samples, speed_mps);
        self.samples += 1;
        if self.holding && speed_mps <= self.speed_mps {
            self.holding = false;
        }
        self.holding
    }

    /// The stance ended.
    pub fn stance_ended(&mut self) {
        self.holding = false;
    }

    /// The current stance's updates wait.
    pub fn holding(&self) -> bool {
        self.holding
    }

    /// A stance sample's detector decision: how deep under its threshold the statistic went, decades (log10 T
    /// detectors; the paper's detector, |ω| in deg/s, counts as deep).
    pub fn stance_sample(&mut self, d: &StanceDecision) {
        let depth = if self.log_statistic {
            d.threshold - d.statistic
        } else {
            f64::INFINITY
        };
        self.deepest_decades = self.deepest_decades.max(depth);
    }

    /// Whether the foot stood in the current stance (before [`Self::stance_ended`]): its updates no longer
    /// wait, and, right after a stance that was held back, its statistic went at least the floor depth
    /// ([`Self::with_floor_depth`]) under the threshold: the stance after a held one is the next that may begin
    /// with the foot still moving, and it is never held back itself.
    pub fn stood(&self) -> bool {
        !self.holding && (!self.follows_held || self.deepest_decades >= self.min_depth_decades)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feed `speeds` at 100 Hz, a stance beginning at sample `start`; the samples whose updates waited.
    fn held(check: &mut MovingStance, speeds: &[f64], start: usize) -> Vec<usize> {
        (0..speeds.len())
            .filter(|&k| check.sample(speeds[k], k == start))
            .collect()
    }

    #[test]
    fn a_stance_reached_by_slowing_down_is_not_held() {
        let mut check = MovingStance::new(0.3, 1.5, 100.0);
        // A swing at 3 m/s, then the touchdown: 0.4 m/s left to the filter at the stance's first sample.
        let mut speeds = vec![3.0; 40];
        speeds.extend([2.0, 1.0, 0.4, 0.2, 0.05, 0.0]);
        assert!(held(&mut check, &speeds, 42).is_empty());
        assert_eq!(check.held_stances, 0);
    }

    #[test]
    fn a_stance_entered_at_a_steady_speed_waits_until_the_foot_slows() {
        let mut check = MovingStance::new(0.3, 1.5, 100.0);
        // A foot lowered at a steady 0.7 m/s, declared still at sample 40, stopping from sample 60.
        let mut speeds = vec![0.7; 60];
        speeds.extend([0.5, 0.35, 0.25, 0.1, 0.0]);
        assert_eq!(held(&mut check, &speeds, 40), (40..=61).collect::<Vec<_>>());
        assert_eq!(check.held_stances, 1);
        // The next stance is never held back, even when it begins the same way.
        check.stance_ended();
        assert!(held(&mut check, &[0.7; 30], 10).is_empty());
        // Off, nothing is held.
        let mut off = MovingStance::new(0.0, 1.5, 100.0);
        assert!(held(&mut off, &[0.7; 30], 10).is_empty());
    }

    #[test]
    fn a_speed_no_foot_keeps_in_stance_is_the_filters_error() {
        let mut check = MovingStance::new(0.3, 1.5, 100.0);
        assert!(held(&mut check, &[4.0; 30], 10).is_empty());
    }

    /// A stance of `n` samples at `speed`, its statistic `depth` decades under the threshold: whether it stood.
    fn stance(check: &mut MovingStance, speed: f64, n: usize, depth: f64) -> bool {
        let d = StanceDecision {
            index: 0,
            stance: true,
            statistic: 4.0 - depth,
            threshold: 4.0,
            filled: false,
        };
        for k in 0..n {
            check.sample(speed, k == 0);
            check.stance_sample(&d);
        }
        let stood = check.stood();
        check.stance_ended();
        stood
    }

    #[test]
    fn after_a_foot_moved_through_a_stance_only_a_deep_stance_stood() {
        let mut check = MovingStance::new(0.3, 1.5, 100.0).with_floor_depth(1.5, true);
        // Normal stances stand however shallow they are (a run's stances go 0.4–0.9 decades under).
        assert!(stance(&mut check, 0.05, 20, 0.5));
        // A foot lowered at 0.7 m/s throughout: held to its end, it stood on nothing.
        assert!(!stance(&mut check, 0.7, 20, 0.5));
        // The next stance is not held back, but it stood only if it went deep.
        assert!(!stance(&mut check, 0.2, 20, 0.5));
        assert_eq!(check.held_stances, 1);
        // Held again, then a stance that went deep: it stood.
        assert!(!stance(&mut check, 0.7, 20, 0.5));
        assert_eq!(check.held_stances, 2);
        assert!(stance(&mut check, 0.05, 20, 2.5));
        // The paper's detector (|ω|, not log10 T) counts as deep.
        let mut paper = MovingStance::new(0.3, 1.5, 100.0).with_floor_depth(1.5, false);
        assert!(!stance(&mut paper, 0.7, 20, 0.5));
        let d = StanceDecision {
            index: 0,
            stance: true,
            statistic: 19.0,
            threshold: 20.0,
            filled: false,
        };
        for k in 0..20 {
            paper.sample(0.2, k == 0);
            paper.stance_sample(&d);
        }
        assert!(paper.stood());
    }
}
