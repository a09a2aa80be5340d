//! Strapdown INS and the 15-state error-state EKF core (§2.2, §2.4): prediction, the generic updates and the
//! closed-loop reset. The measurements themselves are in [`crate::estimator::aiding`].
//!
//! Frames: `nav` has z up and x, y horizontal; its heading is fixed by the first sample (yaw = 0).
//! `body` is the averaged IMU's frame. `nav_from_body` rotates body vectors into nav.
//!
//! Error state (Eq. 6): δx = [δφ, δω, δr, δv, δa], each 3x1, in this order; see [`state`].
pub mod consider;
pub mod ekf;
pub mod interval;
pub mod settings;
pub mod state;
pub mod strapdown;

pub use ekf::ErrorStateEkf;
pub use settings::EkfSettings;
pub use strapdown::NavState;
