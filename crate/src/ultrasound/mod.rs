//! Ultrasound ranging between the feet (§2.5): the sensor geometry shared by the simulator and the tracker,
//! trilateration (Eqs. 10–19), the paper's step fusion, and the inter-foot range update inside the EKF.
pub mod geometry;
pub mod range_aiding;
pub mod steps;
pub mod trilateration;

pub use range_aiding::{RangeAiding, RangeAidingDiagnostics};
pub use steps::{apply_ultrasound, StepFusion, UltrasoundSettings, UltrasoundStep, WindowFix};

pub use geometry::{Transducer, UltrasoundGeometry};
