//! Strapdown mechanisation: the nominal navigation state and one integration step.
use crate::math::quat_exp;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The nominal state the EKF corrects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// Attitude: rotates body vectors into the nav frame.
    pub nav_from_body: UnitQuaternion<f64>,
    /// Position, m, nav frame.
    pub pos_in_nav_m: Vector3<f64>,
    /// Velocity, m/s, nav frame.
    pub vel_in_nav_mps: Vector3<f64>,
    /// Gyro bias estimate, rad/s, body frame.
    pub gyro_bias_radps: Vector3<f64>,
    /// Accelerometer bias estimate, m/s^2, body frame.
    pub accel_bias_mps2: Vector3<f64>,
}

/// What one step needs to build its error transition F.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLinearisation {
    /// Attitude before the step, as a matrix.
    pub nav_from_body_before: Matrix3<f64>,
    /// Attitude the specific force was rotated by: the mean of the attitudes before and after the step.
    pub nav_from_body_mid: Matrix3<f64>,
    /// Bias-corrected specific force rotated into nav, m/s^2.
    pub accel_in_nav_mps2: Vector3<f64>,
    /// Bias-corrected specific force, body frame, m/s^2 (for the noise model).
    pub accel_in_body_mps2: Vector3<f64>,
    /// Bias-corrected angular rate, body frame, rad/s.
    pub gyro_in_body_radps: Vector3<f64>,
    /// Step length, s.
    pub dt_s: f64,
    /// Extra gyro variance of this step per body axis, (rad/s)²: a repaired clipped sample's
    /// ([`crate::estimator::saturation`]); 0 from `propagate`.
    pub gyro_repair_var_radps2: Vector3<f64>,
}

impl NavState {
    /// At rest at the origin with the given attitude and biases.
    pub fn at_rest(nav_from_body: UnitQuaternion<f64>, gyro_bias_radps: Vector3<f64>) -> Self {
        Self {
            nav_from_body,
            pos_in_nav_m: Vector3::zeros(),
            vel_in_nav_mps: Vector3::zeros(),
            gyro_bias_radps,
            accel_bias_mps2: Vector3::zeros(),
        }
    }

    /// Integrate sample k, measured at the end of the interval of `dt_s` that it closes:
    /// C_k = C_{k−1} exp([ω dt]×);  r_k = r_{k−1} + v_{k−1} dt;  v_k = v_{k−1} + (½(C_{k−1} + C_k) f + g) dt,
    /// with f = f_m − b_a, ω = ω_m − b_ω and g = (0, 0, −|g|). The specific force is rotated by the attitude at
    /// the time it was measured. Rotating it by C_{k−1} pairs it with an attitude half a sample old (as if the
    /// gyro ran late), and shortened real strides by 1.5–3 % (docs/RESULTS.md).
    pub fn propagate(
        &mut self,
        accel_in_body_mps2: &Vector3<f64>,
        gyro_in_body_radps: &Vector3<f64>,
        dt_s: f64,
        gravity_mps2: f64,
    ) -> StepLinearisation {
        let f_body = accel_in_body_mps2 - self.accel_bias_mps2;
        let w_body = gyro_in_body_radps - self.gyro_bias_radps;
        let before = self.nav_from_body.to_rotation_matrix().into_inner();
        self.nav_from_body *= quat_exp(&(w_body * dt_s));
        let after = self.nav_from_body.to_rotation_matrix().into_inner();
        // The integrated attitude at sample k runs half a sample ahead (ω_k turns the whole interval before
        // it), so the attitude at the time f_k was measured is the mean of C_{k−1} and C_k.
        let mid = (before + after) * 0.5;
        let f_nav = mid * f_body;
        self.pos_in_nav_m += self.vel_in_nav_mps * dt_s;
        self.vel_in_nav_mps += (f_nav + Vector3::new(0.0, 0.0, -gravity_mps2)) * dt_s;
        StepLinearisation {
            nav_from_body_before: before,
            nav_from_body_mid: mid,
            accel_in_nav_mps2: f_nav,
            accel_in_body_mps2: f_body,
            gyro_in_body_radps: w_body,
            dt_s,
            gyro_repair_var_radps2: Vector3::zeros(),
        }
    }

    /// Yaw ψ = atan2(C_10, C_00), rad (ZYX Euler angles).
    pub fn yaw_rad(&self) -> f64 {
        let c = self.nav_from_body.to_rotation_matrix();
        c[(1, 0)].atan2(c[(0, 0)])
    }

    /// Roll, pitch, yaw, rad (ZYX Euler angles).
    pub fn roll_pitch_yaw_rad(&self) -> [f64; 3] {
        let (r, p, y) = self.nav_from_body.euler_angles();
        [r, p, y]
    }
}

/// Initial attitude from gravity at rest: roll and pitch level the mean specific force, yaw = 0.
pub fn attitude_from_gravity(mean_accel_in_body_mps2: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a = mean_accel_in_body_mps2;
    let roll = a.y.atan2(a.z);
    let pitch = (-a.x).atan2((a.y * a.y + a.z * a.z).sqrt());
    UnitQuaternion::from_euler_angles(roll, pitch, 0.0)
}
