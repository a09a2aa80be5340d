//! Small math shared by every layer: angles, the skew matrix and the rotation exponential.
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Wrap an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut x = a % two_pi;
    if x > std::f64::consts::PI {
        x -= two_pi;
    } else if x <= -std::f64::consts::PI {
        x += two_pi;
    }
    x
}

/// The angle half-way from `a` to `b` the short way round, rad, in (−π, π]: the mean of 170° and −170° is 180°,
/// not 0°.
pub fn mean_angle(a: f64, b: f64) -> f64 {
    wrap_angle(a + 0.5 * wrap_angle(b - a))
}

/// Skew-symmetric matrix [v]× with [v]× u = v × u.
#[rustfmt::skip]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        0.0,  -v.z,  v.y,
        v.z,   0.0, -v.x,
       -v.y,   v.x,  0.0,
    )
}

/// Rotation exp([θ]×) as a unit quaternion, exact for any angle.
pub fn quat_exp(theta: &Vector3<f64>) -> UnitQuaternion<f64> {
    let angle2 = theta.norm_squared();
    if angle2 < 1e-2 {
        // Taylor series of cos(|θ|/2) and sin(|θ|/2)/|θ| to 4th order; the first omitted terms are
        // |θ|⁶/46080 and |θ|⁶/645120, below 3e-11 for |θ| < 0.1 rad (one sample turns by < 0.05 rad).
        let w = 1.0 - angle2 / 8.0 + angle2 * angle2 / 384.0;
        let s = 0.5 - angle2 / 48.0 + angle2 * angle2 / 3840.0;
        UnitQuaternion::new_normalize(Quaternion::new(w, s * theta.x, s * theta.y, s * theta.z))
    } else {
        UnitQuaternion::from_scaled_axis(*theta)
    }
}

/// Squared distance from point p to segment w, m².
pub fn point_segment_distance2(p: [f64; 2], w: &[f64; 4]) -> f64 {
    let (dx, dy) = (w[2] - w[0], w[3] - w[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - w[0]) * dx + (p[1] - w[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - w[0] - t * dx).powi(2) + (p[1] - w[1] - t * dy).powi(2)
}

/// A 2-D covariance (xx, xy, yy) turned by the rotation of angle θ given as (sin θ, cos θ): Σ' = R Σ Rᵀ.
pub fn rotate_cov2(sin_cos: (f64, f64), [xx, xy, yy]: [f64; 3]) -> [f64; 3] {
    let (s, c) = sin_cos;
    [
        c * c * xx - 2.0 * c * s * xy + s * s * yy,
        c * s * (xx - yy) + (c * c - s * s) * xy,
        s * s * xx + 2.0 * c * s * xy + c * c * yy,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_angle_goes_the_short_way_round() {
        let deg = |a: f64| a.to_radians();
        for (a, b, mean) in [
            (10.0, 30.0, 20.0),
            (170.0, -170.0, 180.0),
            (-170.0, 170.0, 180.0),
            (-10.0, 10.0, 0.0),
        ] {
            let m = mean_angle(deg(a), deg(b));
            // Compare on the circle: 180° and −180° are the same heading.
            let off = wrap_angle(m - deg(mean));
            assert!(
                off.abs() < 1e-12,
                "mean of {a}° and {b}°: {}°",
                m.to_degrees()
            );
        }
    }

    #[test]
    fn quat_exp_matches_the_exact_rotation_on_both_branches() {
        for theta in [
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(0.5, 0.2, -1.0),
        ] {
            let got = quat_exp(&theta);
            let want = UnitQuaternion::from_scaled_axis(theta);
            assert!(got.angle_to(&want) < 1e-10, "{theta:?}");
        }
    }

    #[test]
    fn rotate_cov2_is_r_sigma_r_transposed() {
        let (a, cov) = (0.7f64, [0.04, 0.01, 0.09]);
        let r = nalgebra::Matrix2::new(a.cos(), -a.sin(), a.sin(), a.cos());
        let m = nalgebra::Matrix2::new(cov[0], cov[1], cov[1], cov[2]);
        let want = r * m * r.transpose();
        let got = rotate_cov2(a.sin_cos(), cov);
        for (g, w) in got.iter().zip([want[(0, 0)], want[(0, 1)], want[(1, 1)]]) {
            assert!((g - w).abs() < 1e-15);
        }
    }
}
