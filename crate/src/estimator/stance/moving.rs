//! A stance that begins with the foot still moving. SHOE takes a foot that neither turns nor accelerates for a
//! still one, and a foot lowered down a stair at a steady 0.5–0.8 m/s is such a foot (pyshoe-vicon
//! 2018-02-09-11-18-04 at 15.8–16.4 s: log10 T 4.6–5.0 against a threshold of 4.9). Its ZUPTs take the
//! descent away, and the level-floor hold then holds the lost height. A true stance is reached by slowing
//! down: the filter's speed falls into it from the swing's.
//!
//! So a stance began moving when, at its first sample, the filter's speed v is above v_m
//! (`ekf.moving_stance_speed_mps`) and below v_max (`ekf.moving_stance_max_speed_mps`), and no speed in the
//! `DECELERATION_WINDOW_S` before it exceeded v + v_m. Its stance updates (ZUPT, level hold) wait until the
//! filter's speed falls to v_m, and if it never does, its footstep sets no floor for the level hold. A speed above v_max is the filter's own error after a missed stance, which the
//! ZUPT has to remove, and two stances in a row are never held back, so one wrong call cannot starve the
//! filter of its ZUPTs. On the pyshoe-vicon trials the rule holds back 17 of the 47 stances that Vicon shows
//! moving (mean speed above 0.3 m/s) and none of the 463 it shows still (under 0.1 m/s) (docs/RESULTS.md).
use super::SlidingExtreme;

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
        }
    }

    /// One sample: the filter's speed after its propagation, m/s, and whether a stance begins at it. Returns
    /// whether the sample's stance updates wait.
    pub fn sample(&mut self, speed_mps: f64, stance_begins: bool) -> bool {
        if self.speed_mps <= 0.0 {
            return false;
        }
        if stance_begins {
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
}
