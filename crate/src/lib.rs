//! Footpath: foot-mounted inertial pedestrian tracking after Zizzo & Ren 2017.
//!
//! The pipeline, one module per stage:
//! - [`recording`]: the sample model and the file formats (Footpath CSV, generic CSV with a column map);
//! - [`calibration`]: applying E and b per IMU (Eqs. 2 and 4) and averaging two IMUs (§2.1);
//! - [`stance`]: stance-phase detectors (§2.3, SHOE, adaptive);
//! - [`ins`]: strapdown mechanisation and the 15-state error-state EKF with ZUPT and HDR (§2.2, §2.4);
//! - [`tracker`]: the whole IMU pipeline, batch and streaming, producing samples and steps;
//! - [`ultrasound`]: the transducer geometry between the feet (§2.5);
//! - [`map`]: floor plans with walls and landmarks (§2.6);
//! - [`metrics`]: alignment, per-step error, loop misclosure (§3);
//! - [`simulator`]: walks with every sensor of the seed hardware, and their truth;
//! - [`experiments`]: the paper's Type 1 and Type 2 trials on simulated walks (Tables 1–3).
//!
//! Navigation frame: x and y horizontal, z up, origin and heading at the first sample.
//! Body frame: the (averaged) IMU's axes. Time is seconds as `f64`. No I/O or clock in here.
#![deny(missing_docs)]

pub mod calibration;
pub mod error;
pub mod experiments;
pub mod ins;
pub mod live;
pub mod map;
pub mod metrics;
pub mod output;
pub mod recording;
pub mod simulator;
pub mod stance;
pub mod tracker;
pub mod ultrasound;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};
