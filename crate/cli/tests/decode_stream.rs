//! `footpath decode` streams a capture block by block and writes what the whole-capture decoder writes.
use footpath::recording::protocol::{decode_capture, encode_recording, Hello};
use footpath::recording::write_footpath_csv;
use std::path::PathBuf;
use std::process::Command;

#[test]
fn a_streamed_decode_writes_the_whole_capture_decoders_recording() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("footpath-decode-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A simulated walk of four laps (about 27,000 samples, with ultrasound): several parts of the stream.
    let scene_file = root.join("www/scenes/type1-gait-lab.json");
    let mut scene = footpath::eval::simulator::Scene::from_json(
        "type1",
        &std::fs::read_to_string(&scene_file).unwrap(),
    )
    .unwrap();
    scene.path.laps = 4;
    let sim = footpath::eval::simulator::simulate(&scene, 3).unwrap();
    let simulated = dir.join("walk.bin");
    std::fs::write(
        &simulated,
        encode_recording(&sim.recording, &Hello::default()),
    )
    .unwrap();
    for capture in [root.join("tests/fixtures/synthetic-capture.bin"), simulated] {
        let out = dir.join("out.csv");
        let run = Command::new(env!("CARGO_BIN_EXE_footpath"))
            .args([
                "decode",
                capture.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let (rec, stats, _) = decode_capture(&std::fs::read(&capture).unwrap());
        assert!(rec.len() > 100);
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            write_footpath_csv(&rec)
        );
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            stdout.contains(&format!(
                "{} IMU, {} ultrasound",
                stats.imu_frames, stats.ultrasound_frames
            )),
            "{stdout}"
        );
        assert!(
            stdout.contains(&format!("samples       {} over", rec.len())),
            "{stdout}"
        );
        assert!(!dir.join("out.csv.partial").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
