//! Ultrasound ranging between the feet (§2.5). This module holds the sensor geometry shared by the simulator
//! and the trilateration stage.
pub mod geometry;

pub use geometry::{Transducer, UltrasoundGeometry};
