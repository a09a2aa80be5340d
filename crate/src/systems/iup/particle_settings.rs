//! The particle filter's settings (§2.6 and beyond the paper), with units; the page and `--pf-config` read them
//! as JSON.
use crate::error::setting;
use crate::Result;
use serde::{Deserialize, Serialize};

/// Particle filter settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParticleSettings {
    /// Particles.
    pub particles: usize,
    /// Step-length noise, 1-sigma, fraction of the step. The paper gives no value; 2 % is about twice the
    /// simulated IMU's step-length error, so the cloud covers it without blurring the estimate.
    pub length_std: f64,
    /// Heading-change noise per step, 1-sigma, deg (the paper gives none; about twice the simulated IMU's
    /// heading drift per step).
    pub heading_std_deg: f64,
    /// Weight factor of a step through a wall (§2.6: 1/10000).
    pub wall_weight: f64,
    /// Subtractive clustering radius r_a, m (potential exp(−4 d² / r_a²)).
    pub cluster_radius_m: f64,
    /// Neighbours whose potential term is below this are left out (bounds the error, see `cluster`).
    pub cluster_cutoff: f64,
    /// Cell size of the wall index, m.
    pub grid_cell_m: f64,
    /// Adapt the particle count by KLD sampling (beyond the paper, ref. [22]); `particles` is then the maximum.
    pub adaptive: bool,
    /// Fewest particles when adaptive.
    pub min_particles: usize,
    /// KLD bound ε (Kullback–Leibler distance, nats).
    pub kld_epsilon: f64,
    /// Standard normal quantile z_{1−δ} of the KLD bound (2.326: δ = 0.01).
    pub kld_z: f64,
    /// KLD bin size in x and y, m.
    pub kld_bin_m: f64,
    /// KLD bin size in heading, deg.
    pub kld_bin_deg: f64,
    /// Fixed-lag smoothing (beyond the paper): each step's position is clustered from the particles whose
    /// descendants are still alive this many steps later, so the walls met later also correct it; 0 = the
    /// filter's own estimate, as in the paper. The last steps of a walk use the lag that remains.
    pub smoothing_lag_steps: usize,
}

impl Default for ParticleSettings {
    fn default() -> Self {
        Self {
            particles: 1000,
            length_std: 0.02,
            heading_std_deg: 0.5,
            wall_weight: 1e-4,
            cluster_radius_m: 0.5,
            cluster_cutoff: 1e-6,
            grid_cell_m: 1.0,
            adaptive: false,
            min_particles: 300,
            kld_epsilon: 0.05,
            kld_z: 2.326,
            kld_bin_m: 0.2,
            kld_bin_deg: 5.0,
            smoothing_lag_steps: 20,
        }
    }
}

/// Most particles × (smoothing lag + 1) the smoother may keep: 25 million, 300 MB of clouds.
pub const MAX_SMOOTHING_PARTICLE_STEPS: usize = 25_000_000;

impl ParticleSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        if !(1..=1_000_000).contains(&self.particles) {
            return Err(setting("particles.particles", "must be 1 to 1,000,000"));
        }
        // The smoother keeps lag + 1 clouds of 12 bytes a particle.
        let kept = self
            .particles
            .saturating_mul(self.smoothing_lag_steps.saturating_add(1));
        if self.smoothing_lag_steps > 0 && kept > MAX_SMOOTHING_PARTICLE_STEPS {
            return Err(setting(
                "particles.smoothing_lag_steps",
                format!(
                    "{} steps of {} particles would keep {} MB of clouds; at most {} particles × (lag + 1) \
                     ({} MB) are allowed: lower the lag or the particle count",
                    self.smoothing_lag_steps,
                    self.particles,
                    kept * 12 / 1_000_000,
                    MAX_SMOOTHING_PARTICLE_STEPS,
                    MAX_SMOOTHING_PARTICLE_STEPS * 12 / 1_000_000
                ),
            ));
        }
        if self.min_particles == 0 {
            return Err(setting("particles.min_particles", "must be at least 1"));
        }
        for (name, v) in [
            ("length_std", self.length_std),
            ("heading_std_deg", self.heading_std_deg),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(setting(
                    &format!("particles.{name}"),
                    "must be zero or positive",
                ));
            }
        }
        for (name, v) in [
            ("wall_weight", self.wall_weight),
            ("cluster_radius_m", self.cluster_radius_m),
            ("cluster_cutoff", self.cluster_cutoff),
            ("grid_cell_m", self.grid_cell_m),
            ("kld_epsilon", self.kld_epsilon),
            ("kld_z", self.kld_z),
            ("kld_bin_m", self.kld_bin_m),
            ("kld_bin_deg", self.kld_bin_deg),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(setting(&format!("particles.{name}"), "must be positive"));
            }
        }
        Ok(())
    }
}
