//! Ultrasound ranging between the feet (§2.5): the sensor geometry shared by the simulator and the tracker, and
//! trilateration (Eqs. 10–19).
pub mod geometry;
pub mod steps;
pub mod trilateration;

pub use steps::{apply_ultrasound, UltrasoundSettings, UltrasoundStep};

pub use geometry::{Transducer, UltrasoundGeometry};
