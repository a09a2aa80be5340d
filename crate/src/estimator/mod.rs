//! The IMU estimator (§2.2–2.4), bottom to top: the gyro's [`saturation`] repair, [`stance`] detection and the [`ins`] (strapdown and the
//! error-state EKF core), the [`aiding`] measurements (one file each), the output types ([`trajectory`]) and
//! [`settings`] with their [`schema`], the [`tracker`] state machine that schedules the measurements, and the [`batch`] runs.
pub mod aiding;
pub mod batch;
pub mod ins;
pub mod saturation;
pub mod schema;
mod setting_ranges;
pub mod settings;
pub mod stance;
pub mod tracker;
pub mod trajectory;
pub mod white_noise;

pub use batch::{track, track_aided, track_with_progress, BatchOptions};
pub use settings::TrackerSettings;
pub use tracker::Tracker;
pub use trajectory::{
    misclosure, Diagnostics, GapDiagnostics, Misclosure, Step, TrackSample, Trajectory,
    UpdateRecord,
};
