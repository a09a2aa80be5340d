//! The firmware's synthetic build runs in simavr (firmware/sim/uart_capture.c); its UART bytes go through the
//! Rust decoder: zero CRC errors, no bad frames, a continuous sequence, and the rate the hello announced.
//! Skips, saying why, when the AVR toolchain or simavr is missing (`npm test` installs them).
use std::path::Path;
use std::process::Command;

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn synthetic_firmware_in_simavr_decodes_cleanly_at_its_announced_rate() {
    let firmware = Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware");
    if !have("avr-g++") || !have("make") || !Path::new("/usr/include/simavr/sim_avr.h").exists() {
        eprintln!("SKIP: avr-g++, make or simavr headers missing; run `npm test` (scripts/setup.sh installs them)");
        return;
    }
    let out = Command::new("make")
        .arg("-C")
        .arg(&firmware)
        .args(["capture", "SECONDS=4"])
        .output()
        .expect("make runs");
    assert!(
        out.status.success(),
        "make capture failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(firmware.join("build/capture.bin")).unwrap();
    let mut decoder = footpath::recording::protocol::Decoder::new();
    let mut builder = footpath::recording::protocol::RecordingBuilder::new();
    let mut seqs = Vec::new();
    for chunk in bytes.chunks(61) {
        for m in decoder.feed(chunk) {
            if let footpath::recording::protocol::Message::Imu(f) = &m {
                seqs.push(f.seq);
            }
            builder.push(&m);
        }
    }
    let s = &decoder.stats;
    assert_eq!(s.crc_errors, 0);
    assert_eq!(s.bad_frames, 0);
    assert_eq!(s.lost_imu_frames, 0);
    assert_eq!(s.lost_ultrasound_frames, 0);
    assert!(
        seqs.windows(2).all(|w| w[1] == w[0].wrapping_add(1)),
        "sequence has gaps"
    );
    let hello = decoder.hello.clone().expect("a hello");
    assert_eq!(hello.protocol, 1);
    let rec = builder.recording;
    let rate = (rec.len() - 1) as f64 / rec.duration_s();
    assert!(
        (rate / hello.imu_rate_hz as f64 - 1.0).abs() < 1e-4,
        "measured {rate} Hz, announced {} Hz",
        hello.imu_rate_hz
    );
    assert!(
        rec.len() as f64 > 3.9 * hello.imu_rate_hz as f64,
        "{} samples in 4 s",
        rec.len()
    );
    let us_rate = s.ultrasound_frames as f64 / 4.0;
    assert!(
        (us_rate / hello.ultrasound_rate_hz as f64 - 1.0).abs() < 0.05,
        "{us_rate} ultrasound cycles/s, announced {}",
        hello.ultrasound_rate_hz
    );
    // The walk is a walk: the tracker finds its strides.
    let samples = footpath::calibration::calibrate_and_average(&rec, None).unwrap();
    let t = footpath::estimator::track(
        &samples,
        rec.proximity.as_ref(),
        &footpath::estimator::TrackerSettings::default(),
    )
    .unwrap();
    assert!(t.step_count() >= 2, "{} steps", t.step_count());
}
