//! `footpath simulate --imu-model`: the seed board's recording differs from the scene's own, and an unknown
//! model is refused by name.
use std::path::PathBuf;
use std::process::Command;

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../www/scenes/type1-gait-lab.json")
}

fn simulate(out: &std::path::Path, model: Option<&str>) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_footpath"));
    c.arg("simulate").arg(scene()).arg("--out").arg(out);
    if let Some(m) = model {
        c.args(["--imu-model", m]);
    }
    c.output().unwrap()
}

#[test]
fn the_imu_model_flag_changes_the_sensors_not_the_walk() {
    let dir = std::env::temp_dir().join(format!("footpath-simulate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (plain, board) = (dir.join("plain.csv"), dir.join("board.csv"));
    assert!(simulate(&plain, None).status.success());
    let out = simulate(&board, Some("seed-board"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
    assert_ne!(read(&plain), read(&board));
    // The same walk: as many true steps (the board's clock samples it at slightly other times).
    assert_eq!(
        read(&dir.join("plain.truth-steps.csv")).lines().count(),
        read(&dir.join("board.truth-steps.csv")).lines().count()
    );
    let bad = simulate(&dir.join("x.csv"), Some("seedboard"));
    assert!(!bad.status.success());
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(e.contains("--imu-model") && e.contains("seed-board"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
