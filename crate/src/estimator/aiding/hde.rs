//! Heuristic Drift Elimination (HDE; Borenstein and Ojeda 2010), beyond the paper. Corridors in most buildings
//! run along a few dominant directions, 90° apart. A straight stride close to one of them is taken to follow
//! it, and the difference is heading drift. HDR (Eq. 7) only holds the heading of a straight walk where it is;
//! HDE pulls it back to the building's grid, so the drift of each turn does not carry on. Off by default.
use super::heading::yaw_update;
use crate::estimator::ins::{ekf::UpdateReport, EkfSettings, ErrorStateEkf, NavState};
use crate::math::wrap_angle;

/// HDE's update: the heading is `error_rad` off (a straight stride's direction less the dominant direction it
/// follows, [`DominantDirections::deviation`]). Scalar yaw update, y = −error, H = ∂ψ/∂δφ,
/// R = `ekf.hde_yaw_var_rad2`.
pub fn hde(ekf: &mut ErrorStateEkf, nav: &mut NavState, error_rad: f64) -> UpdateReport {
    let var = ekf.settings().hde_yaw_var_rad2;
    yaw_update(ekf, nav, error_rad, var)
}

/// What HDE remembers between strides: the dominant grid (once known) and the previous stride's direction.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DominantDirections {
    base_rad: Option<f64>,
    /// While learning: Σ (cos kθ, sin kθ) over the straight strides so far, k = 360° / spacing, and their count.
    learning: ([f64; 2], usize),
    previous_stride_rad: Option<f64>,
}

impl DominantDirections {
    /// The grid given by the settings, or none yet (learnt from the first straight strides).
    pub fn new(s: &EkfSettings) -> Self {
        Self {
            base_rad: s.hde_base_deg.map(f64::to_radians),
            learning: ([0.0; 2], 0),
            previous_stride_rad: None,
        }
    }

    /// The heading error of a stride from the previous footstep that points `direction_rad` and is
    /// `length_m` long: its direction less the nearest dominant direction, when the stride is straight and
    /// within `ekf.hde_threshold_deg` of it. `None` when HDE does not apply.
    pub fn deviation(&self, s: &EkfSettings, direction_rad: f64, length_m: f64) -> Option<f64> {
        let base = self.base_rad?;
        let previous = self.previous_stride_rad?;
        if !s.hde_enabled
            || length_m < s.hde_min_stride_m
            || wrap_angle(direction_rad - previous).abs() > s.hde_straight_deg.to_radians()
        {
            return None;
        }
        // δ = (θ − θ_base) reduced to (−spacing/2, spacing/2]
        let spacing = s.hde_spacing_deg.to_radians();
        let d = (direction_rad - base).rem_euclid(spacing);
        let d = if d > spacing / 2.0 { d - spacing } else { d };
        (d.abs() <= s.hde_threshold_deg.to_radians()).then_some(d)
    }

    /// Remember the stride just closed. Without `ekf.hde_base_deg`, the first `ekf.hde_learn_strides` straight
    /// strides set the grid: their mean direction modulo the spacing (the circular mean of kθ, k = 360° /
    /// spacing, over k); HDE uses the mean so far while it learns.
    pub fn observe(&mut self, s: &EkfSettings, direction_rad: f64, length_m: f64) {
        if length_m < s.hde_min_stride_m {
            self.previous_stride_rad = None;
            return;
        }
        let learning = s.hde_base_deg.is_none() && self.learning.1 < s.hde_learn_strides;
        if let (true, Some(p)) = (learning, self.previous_stride_rad) {
            if wrap_angle(direction_rad - p).abs() <= s.hde_straight_deg.to_radians() {
                let k = std::f64::consts::TAU / s.hde_spacing_deg.to_radians();
                let (sum, n) = &mut self.learning;
                sum[0] += (k * direction_rad).cos();
                sum[1] += (k * direction_rad).sin();
                *n += 1;
                self.base_rad = Some(sum[1].atan2(sum[0]) / k);
            }
        }
        self.previous_stride_rad = Some(direction_rad);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on() -> EkfSettings {
        EkfSettings {
            hde_enabled: true,
            ..Default::default()
        }
    }

    #[test]
    fn a_straight_stride_near_the_grid_gives_its_deviation_and_a_turn_gives_none() {
        let s = on();
        let mut g = DominantDirections::new(&s);
        let deg = f64::to_radians;
        // The first stride only starts the straight test; the next two, straight, set the grid at 3°.
        assert_eq!(g.deviation(&s, deg(2.0), 1.2), None);
        g.observe(&s, deg(2.0), 1.2);
        g.observe(&s, deg(2.0), 1.2);
        g.observe(&s, deg(4.0), 1.2);
        // Straight along 5° (2° off the grid line at 3°).
        assert!((g.deviation(&s, deg(5.0), 1.2).unwrap() - deg(2.0)).abs() < 1e-9);
        // A turn: no HDE, and no learning.
        g.observe(&s, deg(40.0), 1.2);
        assert_eq!(g.deviation(&s, deg(95.0), 1.2), None);
        g.observe(&s, deg(95.0), 1.2);
        // Straight along 97°: 4° off the 93° line.
        let d = g.deviation(&s, deg(97.0), 1.2).unwrap();
        assert!((d - deg(4.0)).abs() < 1e-9, "{}", d.to_degrees());
        // Straight along 180° after 177°: learnt too, so the grid moves to 2° (the mean of 2°, 4° and 180°
        // on a 90° grid), and −178° lies on its line.
        g.observe(&s, deg(177.0), 1.2);
        g.observe(&s, deg(-180.0), 1.2);
        let d = g.deviation(&s, deg(-178.0), 1.2).unwrap();
        assert!(d.abs() < 1e-9, "{}", d.to_degrees());
        // Straight, but 30° off any grid line: a diagonal corridor, left alone.
        g.observe(&s, deg(33.0), 1.2);
        assert_eq!(g.deviation(&s, deg(33.0), 1.2), None);
        // Too short a stride is neither used nor straight.
        assert_eq!(g.deviation(&s, deg(34.0), 0.1), None);
        g.observe(&s, deg(34.0), 0.1);
        assert_eq!(g.deviation(&s, deg(34.0), 1.2), None);
        // Disabled: never.
        let mut off = g;
        off.observe(&s, deg(5.0), 1.2);
        assert_eq!(off.deviation(&EkfSettings::default(), deg(5.0), 1.2), None);
    }

    #[test]
    fn the_grid_is_the_mean_of_the_first_straight_strides_modulo_the_spacing() {
        // Straight strides along 1°, 89°+... : on a 90° grid, 0° and 90° are the same line.
        let s = EkfSettings {
            hde_learn_strides: 3,
            ..on()
        };
        let mut g = DominantDirections::new(&s);
        let deg = f64::to_radians;
        g.observe(&s, deg(-1.0), 1.0);
        g.observe(&s, deg(1.0), 1.0);
        g.observe(&s, deg(3.0), 1.0);
        g.observe(&s, deg(50.0), 1.0);
        g.observe(&s, deg(92.0), 1.0);
        g.observe(&s, deg(93.0), 1.0);
        // Learnt from 1°, 3° and 93°: the grid at 2.33°; the stride after that no longer moves it.
        g.observe(&s, deg(100.0), 1.0);
        let d = g.deviation(&s, deg(100.0), 1.0).unwrap();
        assert!(
            (d.to_degrees() - (100.0 - 90.0 - 7.0 / 3.0)).abs() < 1e-3,
            "{}",
            d.to_degrees()
        );
    }

    #[test]
    fn a_given_base_needs_no_learning_and_bad_settings_are_named() {
        let s = EkfSettings {
            hde_base_deg: Some(45.0),
            ..on()
        };
        let mut g = DominantDirections::new(&s);
        g.observe(&s, 47f64.to_radians(), 1.0);
        let d = g.deviation(&s, 48f64.to_radians(), 1.0).unwrap();
        assert!((d - 3f64.to_radians()).abs() < 1e-12);
        let bad = EkfSettings {
            hde_threshold_deg: 50.0,
            ..on()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("ekf.hde_threshold_deg"), "{e}");
        let bad = EkfSettings {
            hde_yaw_var_rad2: f64::NAN,
            ..on()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("hde_yaw_var_rad2"));
    }
}
