//! The walk simulator: both feet walking a scene's path, and the seed hardware's sensors on them
//! (two ADXL345 + ITG-3200 IMUs, toe/heel proximity, HC-SR04 ultrasound), with the truth. Deterministic for a
//! given seed: each sensor draws from its own ChaCha8 stream.
pub mod board;
pub mod calibration_session;
pub mod counts;
pub mod imu;
pub mod measure;
pub mod path;
pub mod proximity;
pub mod scene;
pub mod truth;
pub mod ultrasound;
pub mod walker;

pub use scene::Scene;
pub use truth::{FootTrack, Truth, TruthStep};
pub use walker::{Foot, GaitPhase, WalkerSettings};

use crate::error::setting;
use crate::recording::{ImuStream, Proximity, Recording, UltrasoundFrame};
use crate::Result;
use imu::ImuErrors;
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A simulated walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The recording, as the left foot's hardware would give it (calibrated IMUs).
    pub recording: Recording,
    /// What really happened.
    pub truth: Truth,
    /// The errors drawn for each IMU.
    pub imu_errors: Vec<ImuErrors>,
}

/// Longest walk simulated, s (a guard against runaway scenes).
pub const MAX_DURATION_S: f64 = 4.0 * 3600.0;

pub(crate) fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// The errors of IMU `k`: the residuals after calibration, or the raw device's errors, drawn from a stream of
/// their own so that a walk and a calibration session with the same seed share the device.
pub(crate) fn device_errors(
    model: &imu::ImuModel,
    ideal: bool,
    seed: u64,
    k: usize,
    r: &mut ChaCha8Rng,
) -> ImuErrors {
    match (ideal, model.output) {
        (false, imu::ImuOutput::Raw) => ImuErrors::draw_raw(model, &mut rng(seed, 40 + k as u64)),
        _ => ImuErrors::draw(model, ideal, r),
    }
}

/// Simulate `scene` with `seed`.
pub fn simulate(scene: &Scene, seed: u64) -> Result<Simulation> {
    scene.validate()?;
    let waypoints = scene.unrolled_waypoints();
    let points: Vec<[f64; 2]> = waypoints.iter().map(|w| w.0).collect();
    let line = path::CentreLine::new(&points, scene.walker.turn_radius_m)
        .ok_or_else(|| setting("path.waypoints", "all waypoints are the same point"))?;
    let stops: Vec<(f64, f64)> = line
        .waypoint_s_m
        .iter()
        .zip(&waypoints)
        .filter(|(_, w)| w.1 > 0.0)
        .map(|(s, w)| (*s, w.1))
        .collect();
    let floor = |s_m: f64| scene.path.floor_height_m(s_m);
    let gait = walker::Gait::plan(&line, &stops, &floor, &scene.walker, &mut rng(seed, 1));
    if gait.end_s > MAX_DURATION_S {
        return Err(setting(
            "path",
            format!(
                "the walk would last {:.0} s; the simulator stops at {MAX_DURATION_S:.0} s",
                gait.end_s
            ),
        ));
    }
    let sensors = &scene.sensors;
    let rate = sensors.imu.sample_rate_hz;
    let dt = 1.0 / rate;
    // The board's clock runs (1 + e) slow: true samples are dt (1 + e) apart, stamped dt apart (plus jitter).
    let board = !sensors.ideal && sensors.imu.has_board_errors();
    let clock = if sensors.ideal {
        0.0
    } else {
        board::clock_error(&sensors.imu, &mut rng(seed, 50))
    };
    let true_dt = dt * (1.0 + clock);
    let n = (gait.end_s / true_dt).ceil() as usize + 1;
    let time_s: Vec<f64> = (0..n).map(|i| i as f64 * true_dt).collect();

    let track = |foot| {
        let mut cursor = 0;
        time_s
            .iter()
            .map(|&t| gait.pose(foot, t, &mut cursor))
            .collect::<Vec<_>>()
    };
    let left = track(Foot::Left);
    let right = track(Foot::Right);

    let pos: Vec<Vector3<f64>> = left.iter().map(|p| p.pos_in_nav_m).collect();
    let att: Vec<UnitQuaternion<f64>> = left.iter().map(|p| p.nav_from_body).collect();
    let (mut accel, mut gyro) = imu::ideal_body_motion(&pos, &att, true_dt, sensors.gravity_mps2);
    // The board sits on the shoe at foot_from_board: its IMUs and ultrasound receivers sense in its axes.
    let foot_from_board = if board {
        board::mount(&sensors.imu, &mut rng(seed, 52))
    } else {
        UnitQuaternion::identity()
    };
    if board {
        for v in accel.iter_mut().chain(gyro.iter_mut()) {
            *v = foot_from_board.inverse_transform_vector(v);
        }
    }
    let (imus, imu_errors) = imu_streams(sensors, seed, board, &accel, &gyro, &gait, true_dt);

    let proximity = sensors.proximity.enabled.then(|| {
        let mut r = rng(seed, 20);
        let (toe_m, heel_m) = left
            .iter()
            .map(|p| sensors.proximity.measure(p, sensors.ideal, &mut r))
            .unzip();
        Proximity { toe_m, heel_m }
    });

    let mut frames = if sensors.ultrasound.enabled {
        ultrasound_frames(
            &sensors.ultrasound,
            &gait,
            &foot_from_board,
            sensors.ideal,
            seed,
        )
    } else {
        Vec::new()
    };
    // What the board stamps: its own clock, each read a little late.
    let recorded_time_s =
        if (clock == 0.0 && sensors.imu.stamp_jitter_std_s == 0.0) || sensors.ideal {
            time_s
        } else {
            for f in &mut frames {
                f.time_s /= 1.0 + clock;
            }
            board::stamps(n, dt, sensors.imu.stamp_jitter_std_s, &mut rng(seed, 51))
        };

    let mut recording = Recording {
        time_s: recorded_time_s,
        imus,
        proximity,
        ultrasound: frames,
        ..Default::default()
    };
    describe(&mut recording, scene, seed);
    let truth = Truth::from_poses(&recording.time_s, &left, &right);
    Ok(Simulation {
        recording,
        truth,
        imu_errors,
    })
}

/// Each IMU's recording of the body motion (`accel`, `gyro` in the board's axes, `true_dt` apart), and the
/// errors drawn for it.
fn imu_streams(
    sensors: &scene::SensorSettings,
    seed: u64,
    board: bool,
    accel: &[Vector3<f64>],
    gyro: &[Vector3<f64>],
    gait: &walker::Gait,
    true_dt: f64,
) -> (Vec<ImuStream>, Vec<ImuErrors>) {
    let n = accel.len();
    let heel_strikes_s: Vec<f64> = gait.left.iter().map(|f| f.heel_strike_s).collect();
    let mut imus = Vec::new();
    let mut imu_errors = Vec::new();
    for k in 0..sensors.imu_count {
        let mut r = rng(seed, 10 + k as u64);
        let errors = device_errors(&sensors.imu, sensors.ideal, seed, k, &mut r);
        let signals = board.then(|| {
            board::BoardSignals::draw(
                &sensors.imu,
                &heel_strikes_s,
                n,
                true_dt,
                &mut rng(seed, 60 + k as u64),
            )
        });
        // With one IMU it sits at the body origin; two sit at opposite lever arms.
        let arm_sign = match (sensors.imu_count, k) {
            (1, _) => 0.0,
            (_, 0) => 1.0,
            _ => -1.0,
        };
        let (a, g) = measure::measure(
            &sensors.imu,
            &errors,
            arm_sign,
            accel,
            gyro,
            signals.as_ref(),
            sensors.ideal,
            &mut r,
        );
        imus.push(ImuStream {
            accel_in_body_mps2: a,
            gyro_in_body_radps: g,
        });
        imu_errors.push(errors);
    }
    (imus, imu_errors)
}

/// The ultrasound frames of the walk: one pulse every `frame_interval_s`, transmitters alternating.
fn ultrasound_frames(
    us: &ultrasound::UltrasoundModel,
    gait: &walker::Gait,
    foot_from_board: &UnitQuaternion<f64>,
    ideal: bool,
    seed: u64,
) -> Vec<UltrasoundFrame> {
    let mut frames = Vec::new();
    let mut r = rng(seed, 30);
    let (mut cl, mut cr) = (0, 0);
    let mut k = 1u64;
    loop {
        let t = us.frame_interval_s * k as f64;
        if t > gait.end_s {
            break;
        }
        let mut l = gait.pose(Foot::Left, t, &mut cl);
        l.nav_from_body *= foot_from_board;
        let rt = gait.pose(Foot::Right, t, &mut cr);
        frames.push(ultrasound::measure(
            us,
            t,
            &l,
            &rt,
            (k % 2) as u8,
            ideal,
            &mut r,
        ));
        k += 1;
    }
    frames
}

/// The recording's metadata: what made it (scene, seed, sensors).
fn describe(recording: &mut Recording, scene: &Scene, seed: u64) {
    let sensors = &scene.sensors;
    let rate = sensors.imu.sample_rate_hz;
    let md = &mut recording.metadata;
    md.insert("device".into(), "footpath simulator".into());
    md.insert("scene".into(), scene.name.clone());
    md.insert("seed".into(), seed.to_string());
    md.insert("foot".into(), "left".into());
    md.insert("sample_rate_hz".into(), rate.to_string());
    md.insert(
        "imu".into(),
        format!(
            "{} x ADXL345 + ITG-3200 ({})",
            sensors.imu_count,
            match sensors.imu.output {
                imu::ImuOutput::Calibrated => "calibrated",
                imu::ImuOutput::Raw => "raw",
            }
        ),
    );
    if sensors.ideal {
        md.insert("sensors".into(), "ideal".into());
    }
}
