//! The Footpath format: any bytes after its first metadata line and canonical header, so the fuzzer spends its
//! time in the rows and the metadata. A recording read back and written again reads back the same.
#![no_main]
use footpath::recording::{import_csv, write_footpath_csv};
use libfuzzer_sys::fuzz_target;

const HEAD: &str = "# footpath-recording: 1\ntime (s),imu0 accel x (m/s^2),imu0 accel y (m/s^2),imu0 accel z (m/s^2),\
imu0 gyro x (rad/s),imu0 gyro y (rad/s),imu0 gyro z (rad/s)\n";

fuzz_target!(|data: &[u8]| {
    let bytes = [HEAD.as_bytes(), data].concat();
    if let Ok((rec, _)) = import_csv("fuzz.csv", &bytes, None) {
        let text = write_footpath_csv(&rec);
        let (again, _) = import_csv("again.csv", text.as_bytes(), None).expect("its own output reads back");
        assert_eq!(again.time_s, rec.time_s);
        assert_eq!(again.imus, rec.imus);
    }
});
