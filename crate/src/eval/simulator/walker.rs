//! The walker: both feet of a person walking a centre line, through heel strike, foot flat, push-off and
//! swing.
//!
//! Each foot is a rigid body whose origin is the IMU, `sensor_height_m` above the floor when the foot is flat.
//! In the heel rocker the foot turns about its heel contact point, in the toe rocker about its toe; in swing the
//! IMU follows a quintic whose position, velocity and acceleration match both rockers, plus a clearance lift.
//! Pitch is a rotation about the foot's lateral axis, positive toe down (nalgebra's Ry), so heel strike has a
//! negative pitch and toe-off a positive one.
use super::path::CentreLine;
use crate::error::setting;
use crate::Result;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Gait and body settings. Defaults are a typical adult walk (Perry & Burnfield, *Gait Analysis*, 2010:
/// stance 60 % of the cycle, loading response to 10 %, heel-off near 35 %, foot-ground angle about -20° at
/// heel strike and 50–60° at toe-off).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkerSettings {
    /// Cadence, steps per minute (both feet counted).
    pub cadence_steps_per_min: f64,
    /// Mean step length (heel strike to the other foot's heel strike), m.
    pub step_length_m: f64,
    /// Step-to-step variation of the step length, 1-sigma, fraction of the mean.
    pub step_length_std: f64,
    /// Step-to-step variation of the step time, 1-sigma, fraction of the mean.
    pub step_time_std: f64,
    /// Lateral distance between the two feet's IMUs, m.
    pub step_width_m: f64,
    /// Stance as a fraction of the gait cycle.
    pub stance_fraction: f64,
    /// Heel rocker (heel strike to foot flat), fraction of the gait cycle.
    pub heel_rocker_fraction: f64,
    /// Toe rocker (heel-off to toe-off), fraction of the gait cycle.
    pub toe_rocker_fraction: f64,
    /// Foot pitch at heel strike, deg (negative = toe up).
    pub heel_strike_pitch_deg: f64,
    /// Foot pitch at toe-off for a full stride, deg (positive = heel up).
    pub toe_off_pitch_deg: f64,
    /// Extra lift of the IMU at mid-swing for a full stride, m.
    pub swing_lift_m: f64,
    /// Corner radius of the walked centre line, m.
    pub turn_radius_m: f64,
    /// IMU height above the floor with the foot flat, m.
    pub sensor_height_m: f64,
    /// Heel contact point behind the IMU, m.
    pub heel_behind_sensor_m: f64,
    /// Toe contact point in front of the IMU, m.
    pub toe_ahead_of_sensor_m: f64,
    /// Standing still before the first step, s (the tracker's initial alignment needs rest).
    pub stand_start_s: f64,
    /// Standing still after the last step, s.
    pub stand_end_s: f64,
}

impl Default for WalkerSettings {
    fn default() -> Self {
        Self {
            cadence_steps_per_min: 108.0,
            step_length_m: 0.7,
            step_length_std: 0.04,
            step_time_std: 0.03,
            step_width_m: 0.18,
            stance_fraction: 0.6,
            heel_rocker_fraction: 0.08,
            toe_rocker_fraction: 0.25,
            heel_strike_pitch_deg: -20.0,
            toe_off_pitch_deg: 55.0,
            swing_lift_m: 0.06,
            turn_radius_m: 0.5,
            sensor_height_m: 0.05,
            heel_behind_sensor_m: 0.09,
            toe_ahead_of_sensor_m: 0.17,
            stand_start_s: 3.0,
            stand_end_s: 2.0,
        }
    }
}

impl WalkerSettings {
    /// Check ranges; names the offending setting.
    pub fn validate(&self) -> Result<()> {
        let check = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(setting(
                    &format!("walker.{name}"),
                    format!("{v} is outside [{lo}, {hi}]"),
                ))
            }
        };
        check(
            "cadence_steps_per_min",
            self.cadence_steps_per_min,
            40.0,
            180.0,
        )?;
        check("step_length_m", self.step_length_m, 0.2, 1.2)?;
        check("step_length_std", self.step_length_std, 0.0, 0.15)?;
        check("step_time_std", self.step_time_std, 0.0, 0.1)?;
        check("step_width_m", self.step_width_m, 0.05, 0.5)?;
        check("stance_fraction", self.stance_fraction, 0.5, 0.8)?;
        check(
            "heel_rocker_fraction",
            self.heel_rocker_fraction,
            0.02,
            0.15,
        )?;
        check("toe_rocker_fraction", self.toe_rocker_fraction, 0.05, 0.35)?;
        check(
            "heel_strike_pitch_deg",
            self.heel_strike_pitch_deg,
            -40.0,
            0.0,
        )?;
        check("toe_off_pitch_deg", self.toe_off_pitch_deg, 0.0, 80.0)?;
        check("swing_lift_m", self.swing_lift_m, 0.0, 0.3)?;
        check("turn_radius_m", self.turn_radius_m, 0.0, 20.0)?;
        check("sensor_height_m", self.sensor_height_m, 0.01, 0.2)?;
        check("heel_behind_sensor_m", self.heel_behind_sensor_m, 0.01, 0.3)?;
        check(
            "toe_ahead_of_sensor_m",
            self.toe_ahead_of_sensor_m,
            0.01,
            0.3,
        )?;
        check("stand_start_s", self.stand_start_s, 0.5, 600.0)?;
        check("stand_end_s", self.stand_end_s, 0.0, 600.0)?;
        // Flat foot must remain after the rockers and swing of a stride at the fastest sampled pace.
        let flat = 1.0
            - self.heel_rocker_fraction
            - self.toe_rocker_fraction
            - (1.0 - self.stance_fraction);
        if flat < 0.05 + 6.0 * self.step_time_std {
            return Err(setting(
                "walker.toe_rocker_fraction",
                "stance minus the rockers leaves too little foot-flat time (need 5 % of the cycle at 3 sigma)",
            ));
        }
        Ok(())
    }

    fn step_time_s(&self) -> f64 {
        60.0 / self.cadence_steps_per_min
    }
}

/// Which foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    /// Left foot (carries the IMUs and the receivers).
    Left,
    /// Right foot (carries the transmitters).
    Right,
}

impl Foot {
    fn other(self) -> Self {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }
}

/// Gait phase of one foot at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GaitPhase {
    /// Heel strike to foot flat: turning about the heel.
    HeelRocker,
    /// Foot flat: at rest on the floor.
    FootFlat,
    /// Heel-off to toe-off: turning about the toe.
    ToeRocker,
    /// In the air.
    Swing,
}

/// Where a foot lands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footfall {
    /// Heel strike time, s (`-inf` for the standing start).
    pub heel_strike_s: f64,
    /// IMU ground position with the foot flat, m.
    pub pos_m: [f64; 2],
    /// Floor height under the foot, m (0 on a level walk; stairs raise it).
    pub floor_m: f64,
    /// Foot heading, rad (unwrapped along the walk).
    pub heading_rad: f64,
    /// Toe-off pitch of the swing that ends here, rad.
    pub toe_off_pitch_rad: f64,
    /// Swing lift of the swing that ends here, m.
    pub lift_m: f64,
    /// Swing duration into this footfall, s.
    pub swing_s: f64,
    /// Toe-rocker duration before that swing, s.
    pub toe_rocker_s: f64,
}

/// The planned walk: footfalls of each foot and the end time.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Left-foot footfalls, the standing start first.
    pub left: Vec<Footfall>,
    /// Right-foot footfalls, the standing start first.
    pub right: Vec<Footfall>,
    /// Time when the walk (with the final standing) ends, s.
    pub end_s: f64,
    settings: WalkerSettings,
}

/// A foot's pose at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPose {
    /// IMU position, m, nav frame.
    pub pos_in_nav_m: Vector3<f64>,
    /// Attitude.
    pub nav_from_body: UnitQuaternion<f64>,
    /// Gait phase.
    pub phase: GaitPhase,
}

/// Quintic Hermite segment over [0, T]: value, rate and acceleration match at both ends.
#[derive(Debug, Clone, Copy)]
struct Quintic {
    c: [f64; 6],
    duration_s: f64,
}

impl Quintic {
    fn new(p0: f64, v0: f64, a0: f64, p1: f64, v1: f64, a1: f64, t: f64) -> Self {
        let d = p1 - p0;
        let c3 = 10.0 * d - (6.0 * v0 + 4.0 * v1) * t - (1.5 * a0 - 0.5 * a1) * t * t;
        let c4 = -15.0 * d + (8.0 * v0 + 7.0 * v1) * t + (1.5 * a0 - a1) * t * t;
        let c5 = 6.0 * d - 3.0 * (v0 + v1) * t - 0.5 * (a0 - a1) * t * t;
        Self {
            c: [p0, v0 * t, 0.5 * a0 * t * t, c3, c4, c5],
            duration_s: t,
        }
    }

    fn at(&self, t: f64) -> f64 {
        let u = (t / self.duration_s).clamp(0.0, 1.0);
        let c = &self.c;
        c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))))
    }
}

/// Ry(θ), its first and second derivatives with respect to θ.
fn pitch_matrices(theta: f64) -> [Matrix3<f64>; 3] {
    let (s, c) = theta.sin_cos();
    #[rustfmt::skip]
    let r = Matrix3::new(
         c, 0.0,  s,
        0.0, 1.0, 0.0,
        -s, 0.0,  c,
    );
    #[rustfmt::skip]
    let d1 = Matrix3::new(
        -s, 0.0,  c,
        0.0, 0.0, 0.0,
        -c, 0.0, -s,
    );
    #[rustfmt::skip]
    let d2 = Matrix3::new(
        -c, 0.0, -s,
        0.0, 0.0, 0.0,
         s, 0.0, -c,
    );
    [r, d1, d2]
}

fn yaw_matrix(psi: f64) -> Matrix3<f64> {
    let (s, c) = psi.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rocking about a contact point `pivot_in_body` (which stays on the floor at `pivot_in_nav`):
/// p = pivot + Rz(ψ) Ry(θ) (−r);  ṗ = Rz Ry'(θ)(−r) θ̇;  p̈ = Rz [Ry''(θ)(−r) θ̇² + Ry'(θ)(−r) θ̈].
fn rocker(
    pivot_in_nav: Vector3<f64>,
    pivot_in_body: Vector3<f64>,
    heading_rad: f64,
    theta: [f64; 3],
) -> [Vector3<f64>; 3] {
    let rz = yaw_matrix(heading_rad);
    let [r, d1, d2] = pitch_matrices(theta[0]);
    let arm = -pivot_in_body;
    [
        pivot_in_nav + rz * r * arm,
        rz * d1 * arm * theta[1],
        rz * (d2 * arm * theta[1] * theta[1] + d1 * arm * theta[2]),
    ]
}

fn gaussian(rng: &mut impl Rng) -> f64 {
    // Clamp to 3 sigma so that a rare draw cannot break the gait timing.
    rng.sample::<f64, _>(StandardNormal).clamp(-3.0, 3.0)
}

impl Gait {
    /// Plan the footfalls along `line`, stopping for `stops` (arc length m, pause s) on the way, on a floor of
    /// height `floor_height_m(arc length)`.
    pub fn plan(
        line: &CentreLine,
        stops: &[(f64, f64)],
        floor_height_m: &dyn Fn(f64) -> f64,
        settings: &WalkerSettings,
        rng: &mut impl Rng,
    ) -> Self {
        let w = settings;
        let step_s = w.step_time_s();
        let cycle_s = 2.0 * step_s;
        let half_width = 0.5 * w.step_width_m;
        let footfall_at = |s: f64, foot: Foot| {
            let (c, h) = line.at(s);
            let side = if foot == Foot::Left { 1.0 } else { -1.0 };
            let (sn, cs) = h.sin_cos();
            (
                [c[0] - sn * half_width * side, c[1] + cs * half_width * side],
                h,
            )
        };
        let standing = |foot: Foot| {
            let (pos_m, heading_rad) = footfall_at(0.0, foot);
            Footfall {
                heel_strike_s: f64::NEG_INFINITY,
                pos_m,
                floor_m: floor_height_m(0.0),
                heading_rad,
                toe_off_pitch_rad: 0.0,
                lift_m: 0.0,
                swing_s: 0.0,
                toe_rocker_s: 0.0,
            }
        };
        let mut gait = Gait {
            left: vec![standing(Foot::Left)],
            right: vec![standing(Foot::Right)],
            end_s: 0.0,
            settings: w.clone(),
        };
        // Leg boundaries: start, every stop, end.
        let mut bounds: Vec<(f64, f64)> = vec![(0.0, 0.0)];
        for &(s, pause) in stops {
            if s > bounds.last().map_or(0.0, |b| b.0) + 0.5 * w.step_length_m
                && s < line.length_m() - 0.5 * w.step_length_m
            {
                bounds.push((s, pause));
            }
        }
        bounds.push((line.length_m(), 0.0));
        let mut t = w.stand_start_s;
        let mut lead = Foot::Left;
        let full_stride_m = 2.0 * w.step_length_m;
        for leg in bounds.windows(2) {
            let (s_a, s_b) = (leg[0].0, leg[1].0);
            let n = ((s_b - s_a) / w.step_length_m).round().max(1.0) as usize;
            let mut lengths: Vec<f64> = (0..n)
                .map(|_| (1.0 + w.step_length_std * gaussian(rng)).max(0.3))
                .collect();
            let total: f64 = lengths.iter().sum();
            for l in &mut lengths {
                *l *= (s_b - s_a) / total;
            }
            let mut s = s_a;
            let mut foot = lead;
            let mut time = t;
            let mut targets: Vec<(Foot, f64)> = Vec::with_capacity(n + 1);
            for l in &lengths {
                s += l;
                targets.push((foot, s.min(s_b)));
                foot = foot.other();
            }
            targets.push((foot, s_b));
            for (k, &(foot, s_target)) in targets.iter().enumerate() {
                let tau = step_s * (1.0 + w.step_time_std * gaussian(rng));
                let pace = tau / step_s;
                let swing_s = (1.0 - w.stance_fraction) * cycle_s * pace;
                let toe_rocker_s = w.toe_rocker_fraction * cycle_s * pace;
                // The first step of a leg starts at heel-off of the leading foot.
                time += if k == 0 { toe_rocker_s + swing_s } else { tau };
                let (pos_m, heading) = footfall_at(s_target, foot);
                let list = match foot {
                    Foot::Left => &mut gait.left,
                    Foot::Right => &mut gait.right,
                };
                let prev = list.last().expect("standing start");
                let stride_m = (pos_m[0] - prev.pos_m[0]).hypot(pos_m[1] - prev.pos_m[1]);
                let size = (stride_m / full_stride_m).clamp(0.3, 1.3);
                // Unwrap the heading against the previous footfall of this foot.
                let mut heading_rad = heading;
                while heading_rad - prev.heading_rad > std::f64::consts::PI {
                    heading_rad -= 2.0 * std::f64::consts::PI;
                }
                while heading_rad - prev.heading_rad < -std::f64::consts::PI {
                    heading_rad += 2.0 * std::f64::consts::PI;
                }
                list.push(Footfall {
                    heel_strike_s: time,
                    pos_m,
                    floor_m: floor_height_m(s_target),
                    heading_rad,
                    toe_off_pitch_rad: w.toe_off_pitch_deg.to_radians() * size,
                    lift_m: w.swing_lift_m * size,
                    swing_s,
                    toe_rocker_s,
                });
            }
            lead = targets.last().expect("closing step").0.other();
            t = time + w.heel_rocker_fraction * cycle_s + leg[1].1;
        }
        gait.end_s = t + w.stand_end_s;
        gait
    }

    /// Footfalls of one foot.
    pub fn footfalls(&self, foot: Foot) -> &[Footfall] {
        match foot {
            Foot::Left => &self.left,
            Foot::Right => &self.right,
        }
    }

    fn heel_in_body(&self) -> Vector3<f64> {
        let w = &self.settings;
        Vector3::new(-w.heel_behind_sensor_m, 0.0, -w.sensor_height_m)
    }

    fn toe_in_body(&self) -> Vector3<f64> {
        let w = &self.settings;
        Vector3::new(w.toe_ahead_of_sensor_m, 0.0, -w.sensor_height_m)
    }

    fn heel_rocker_s(&self) -> f64 {
        2.0 * self.settings.step_time_s() * self.settings.heel_rocker_fraction
    }

    /// Ground point of `pivot_in_body` when the foot stands flat at `f`.
    fn contact_in_nav(&self, f: &Footfall, pivot_in_body: Vector3<f64>) -> Vector3<f64> {
        let flat = Vector3::new(
            f.pos_m[0],
            f.pos_m[1],
            f.floor_m + self.settings.sensor_height_m,
        );
        flat + yaw_matrix(f.heading_rad) * pivot_in_body
    }

    /// Pitch rate at heel strike and at toe-off, rad/s: the mean rocker rate, so the quintics start and end
    /// moving as a real foot does.
    fn heel_strike_pitch(&self) -> [f64; 3] {
        let theta = self.settings.heel_strike_pitch_deg.to_radians();
        [theta, -theta / self.heel_rocker_s(), 0.0]
    }

    fn toe_off_pitch(&self, next: &Footfall) -> [f64; 3] {
        let theta = next.toe_off_pitch_rad;
        [theta, 1.5 * theta / next.toe_rocker_s, 0.0]
    }

    /// The pose of `foot` at time `t_s`; `cursor` remembers the stride (times must not decrease between calls
    /// that share a cursor).
    pub fn pose(&self, foot: Foot, t_s: f64, cursor: &mut usize) -> FootPose {
        let list = self.footfalls(foot);
        while *cursor + 1 < list.len() && list[*cursor + 1].heel_strike_s <= t_s {
            *cursor += 1;
        }
        let here = &list[*cursor];
        let heading = here.heading_rad;
        let hr = self.heel_rocker_s();
        let pose = |p: Vector3<f64>, psi: f64, theta: f64, phase| FootPose {
            pos_in_nav_m: p,
            nav_from_body: UnitQuaternion::from_euler_angles(0.0, theta, psi),
            phase,
        };
        // Heel rocker: θ from the heel-strike pitch to 0 (a quintic ending at rest).
        if t_s < here.heel_strike_s + hr {
            let [t0, w0, a0] = self.heel_strike_pitch();
            let q = Quintic::new(t0, w0, a0, 0.0, 0.0, 0.0, hr);
            let tt = t_s - here.heel_strike_s;
            let theta = q.at(tt);
            let heel = self.contact_in_nav(here, self.heel_in_body());
            let [p, _, _] = rocker(heel, self.heel_in_body(), heading, [theta, 0.0, 0.0]);
            return pose(p, heading, theta, GaitPhase::HeelRocker);
        }
        let flat = Vector3::new(
            here.pos_m[0],
            here.pos_m[1],
            here.floor_m + self.settings.sensor_height_m,
        );
        let Some(next) = list.get(*cursor + 1) else {
            return pose(flat, heading, 0.0, GaitPhase::FootFlat);
        };
        let toe_off_s = next.heel_strike_s - next.swing_s;
        let heel_off_s = toe_off_s - next.toe_rocker_s;
        if t_s < heel_off_s {
            return pose(flat, heading, 0.0, GaitPhase::FootFlat);
        }
        let toe = self.contact_in_nav(here, self.toe_in_body());
        let to = self.toe_off_pitch(next);
        if t_s < toe_off_s {
            let q = Quintic::new(0.0, 0.0, 0.0, to[0], to[1], to[2], next.toe_rocker_s);
            let theta = q.at(t_s - heel_off_s);
            let [p, _, _] = rocker(toe, self.toe_in_body(), heading, [theta, 0.0, 0.0]);
            return pose(p, heading, theta, GaitPhase::ToeRocker);
        }
        // Swing: quintics in x, y, z, pitch and heading between the two rockers' boundary states.
        let hs = self.heel_strike_pitch();
        let [p0, v0, a0] = rocker(toe, self.toe_in_body(), heading, to);
        let heel_next = self.contact_in_nav(next, self.heel_in_body());
        let [p1, v1, a1] = rocker(heel_next, self.heel_in_body(), next.heading_rad, hs);
        let tt = t_s - toe_off_s;
        let d = next.swing_s;
        let axis = |k: usize| Quintic::new(p0[k], v0[k], a0[k], p1[k], v1[k], a1[k], d).at(tt);
        let u = (tt / d).clamp(0.0, 1.0);
        // Lift 64 u³(1−u)³: zero value, rate and acceleration at both ends, 1 at mid-swing.
        let lift = next.lift_m * 64.0 * (u * (1.0 - u)).powi(3);
        let p = Vector3::new(axis(0), axis(1), axis(2) + lift);
        let theta = Quintic::new(to[0], to[1], to[2], hs[0], hs[1], hs[2], d).at(tt);
        let psi = Quintic::new(heading, 0.0, 0.0, next.heading_rad, 0.0, 0.0, d).at(tt);
        pose(p, psi, theta, GaitPhase::Swing)
    }

    /// Height of the heel and toe contact points at a pose, m, nav frame (above the floor on a level walk).
    pub fn heel_and_toe_height_m(&self, pose: &FootPose) -> (f64, f64) {
        let r = pose.nav_from_body.to_rotation_matrix();
        let heel = pose.pos_in_nav_m + r * self.heel_in_body();
        let toe = pose.pos_in_nav_m + r * self.toe_in_body();
        (heel.z, toe.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_matches_its_boundary_conditions() {
        let t = 0.7;
        let q = Quintic::new(1.0, 2.0, 3.0, -1.0, 0.5, -2.0, t);
        // Exact derivatives of Σ c_k u^k with u = t / T.
        let d1 = |u: f64| {
            (1..6)
                .map(|k| k as f64 * q.c[k] * u.powi(k as i32 - 1))
                .sum::<f64>()
                / t
        };
        let d2 = |u: f64| {
            (2..6)
                .map(|k| (k * (k - 1)) as f64 * q.c[k] * u.powi(k as i32 - 2))
                .sum::<f64>()
                / (t * t)
        };
        assert!((q.at(0.0) - 1.0).abs() < 1e-12 && (q.at(t) + 1.0).abs() < 1e-12);
        assert!((d1(0.0) - 2.0).abs() < 1e-12 && (d1(1.0) - 0.5).abs() < 1e-12);
        assert!((d2(0.0) - 3.0).abs() < 1e-12 && (d2(1.0) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn rocker_derivatives_match_finite_differences() {
        let pivot = Vector3::new(1.0, 2.0, 0.0);
        let r = Vector3::new(0.17, 0.0, -0.05);
        let theta = |t: f64| 0.3 + 2.0 * t + 1.5 * t * t;
        let pos = |t: f64| rocker(pivot, r, 0.4, [theta(t), 0.0, 0.0])[0];
        let [_, v, a] = rocker(pivot, r, 0.4, [0.3, 2.0, 3.0]);
        let h = 1e-5;
        let v_fd = (pos(h) - pos(-h)) / (2.0 * h);
        let a_fd = (pos(h) - 2.0 * pos(0.0) + pos(-h)) / (h * h);
        assert!((v - v_fd).norm() < 1e-8, "{v} vs {v_fd}");
        assert!((a - a_fd).norm() < 1e-3, "{a} vs {a_fd}");
    }
}
