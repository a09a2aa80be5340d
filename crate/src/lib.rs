//! Footpath: foot-mounted inertial pedestrian tracking after Zizzo & Ren 2017.
//!
//! The modules are layers, bottom to top; each uses only the ones below it (`crate/tests/layers.rs` checks
//! this, and `docs/ARCHITECTURE.md` draws it):
//! - [`error`] and [`math`]: the error type; angles, the skew matrix, the rotation exponential;
//! - [`recording`]: the sample model and the file formats (Footpath CSV, generic CSV, the board's protocol);
//! - [`calibration`]: applying E and b per IMU (Eqs. 2 and 4) and averaging two IMUs (§2.1);
//! - [`estimator`]: stance detection (§2.3), the strapdown INS and 15-state error-state EKF (§2.2), the aiding
//!   measurements (ZUPT, ZARU, HDR, HDE, the level hold, ranges; §2.4), the tracker and its output;
//! - [`systems`]: IMU/US, ultrasound between the feet (§2.5), and IUP, the map particle filter (§2.6);
//! - [`eval`]: metrics (§3), the walk simulator, the paper's experiments (Tables 1–3), benchmark inputs;
//! - [`export`] and [`live`]: text outputs, and live tracking from the board's byte stream.
//!
//! Navigation frame: x and y horizontal, z up, origin and heading at the first sample.
//! Body frame: the (averaged) IMU's axes. Time is seconds as `f64`. No I/O or clock in here, and no
//! wasm-bindgen: the edges are crates of their own, `crate/wasm` (the page's and Node's API) and `crate/cli`.
#![deny(missing_docs)]

pub mod error;
pub mod math;

pub mod recording;

pub mod calibration;

pub mod estimator;

pub mod systems;

pub mod eval;

pub mod export;
pub mod live;

pub use error::{Error, Result};
