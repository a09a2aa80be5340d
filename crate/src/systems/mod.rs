//! The systems built on the IMU estimator: [`imu_us`], ultrasound between the feet (§2.5), and [`iup`], the
//! map particle filter on a floor plan (§2.6).
pub mod imu_stream;
pub mod imu_us;
pub mod iup;
