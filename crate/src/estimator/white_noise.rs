//! The sensors' white noise at the start of a walk, from the Allan variance of the still samples: what the
//! tracker sets its process noise from when `ekf.noise_from_rest` asks for it.
use nalgebra::Vector3;

/// Samples averaged per block for the Allan variance of the white noise at the start.
const ALLAN_BLOCK: usize = 8;

/// The white-noise variance per sample of ω and f, per axis, (rad/s)² and (m/s²)², from the Allan variance at
/// blocks of m = `ALLAN_BLOCK` samples: AVAR = ½ ⟨(ȳ_{k+1} − ȳ_k)²⟩ over successive block means, σ² = m AVAR.
/// It sees the noise that integrates into the attitude and velocity (an oversampled, filtered sensor's
/// sample-to-sample scatter does not), and differencing the blocks leaves out a slow sway of the foot.
pub fn white_noise_var(
    window: impl Iterator<Item = ([f64; 3], [f64; 3])>,
) -> (Vector3<f64>, Vector3<f64>) {
    let mut means: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    let (mut g, mut a, mut k) = (Vector3::zeros(), Vector3::zeros(), 0);
    for (gyro_radps, accel_mps2) in window {
        g += Vector3::from(gyro_radps);
        a += Vector3::from(accel_mps2);
        k += 1;
        if k == ALLAN_BLOCK {
            means.push((g / k as f64, a / k as f64));
            (g, a, k) = (Vector3::zeros(), Vector3::zeros(), 0);
        }
    }
    let (mut gv, mut av) = (Vector3::zeros(), Vector3::zeros());
    for w in means.windows(2) {
        let (dg, da) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        gv += dg.component_mul(&dg);
        av += da.component_mul(&da);
    }
    // σ² = m · ½ Σ d² / (blocks − 1)
    let scale = ALLAN_BLOCK as f64 / (2.0 * (means.len().max(2) - 1) as f64);
    (gv * scale, av * scale)
}
