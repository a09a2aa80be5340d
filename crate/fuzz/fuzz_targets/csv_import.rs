//! Any bytes as a CSV recording, with no column map (headers, units inferred from data, the Footpath format's
//! metadata): no panic, and what is accepted is a recording a tracker can take (increasing times, finite values).
#![no_main]
use footpath::recording::import_csv;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((rec, report)) = import_csv("fuzz.csv", data, None) {
        assert!(rec.len() >= 2);
        assert_eq!(report.samples, rec.len());
        assert!(rec.time_s.windows(2).all(|w| w[0] < w[1]), "times increase");
        for imu in &rec.imus {
            assert_eq!(imu.accel_in_body_mps2.len(), rec.len());
            assert!(imu.accel_in_body_mps2.iter().chain(&imu.gyro_in_body_radps).flatten().all(|v| v.is_finite()));
        }
    }
});
