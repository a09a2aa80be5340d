//! The IMU/US system: ultrasound ranging between the feet (§2.5). The sensor geometry shared by the simulator
//! and the tracker, trilateration (Eqs. 10–19), the paper's step fusion, and the inter-foot ranges as EKF
//! updates inside the tracker (a [`crate::estimator::aiding::range::PulseAiding`]).
pub mod geometry;
pub mod range_aiding;
pub mod steps;
pub mod trilateration;

pub use crate::estimator::aiding::range::RangeAidingDiagnostics;
pub use range_aiding::{track_with_range_updates, RangeAiding};
pub use steps::{apply_ultrasound, StepFusion, UltrasoundSettings, UltrasoundStep, WindowFix};

pub use geometry::{Transducer, UltrasoundGeometry};
