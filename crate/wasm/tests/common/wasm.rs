// Shared by the Node and Chromium wasm tests (included with `include!`).
use footpath_wasm::{default_settings, import, recording_from_arrays, StreamTracker};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

const DEMO: &[u8] = include_bytes!("../../../../www/demo/short_walk.csv");
const REFERENCE: &str = include_str!("../../../tests/reference/short_walk_steps.csv");

fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    v.dyn_into::<js_sys::Error>()
        .expect("a JS Error")
        .message()
        .into()
}

#[wasm_bindgen_test]
fn demo_walk_matches_the_native_reference() {
    let rec = import("demo.csv", DEMO, JsValue::UNDEFINED).unwrap();
    let t = rec.track(JsValue::UNDEFINED, None).unwrap();
    let steps = t.steps().to_vec();
    let reference: Vec<Vec<f64>> = REFERENCE
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(steps.len(), reference.len() * 8);
    for (k, r) in reference.iter().enumerate() {
        assert_eq!(steps[8 * k], r[1], "stance index of step {k}");
        for (c, rc) in [(2, 3), (3, 4), (4, 5)] {
            assert!(
                (steps[8 * k + c] - r[rc]).abs() < 1e-3,
                "step {k}: {} vs {}",
                steps[8 * k + c],
                r[rc]
            );
        }
    }
    assert_eq!(t.positions_m().length() as usize, 3 * t.length());
    // The filter's 1-sigma position, per sample: positive and growing from the start's near zero.
    let sd = t.position_std_m().to_vec();
    assert_eq!(sd.len(), 3 * t.length());
    assert!(sd.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(sd[sd.len() - 3] > sd[0]);
    // The update log: empty from `track`, kept by `trackWithProgress`, one time and NIS per ZUPT.
    assert_eq!(t.update_nis("zupt").length(), 0);
    let logged = rec
        .track_with_progress(JsValue::UNDEFINED, None, &js_sys::Function::new_no_args(""))
        .unwrap();
    let (times, nis) = (
        logged.update_times_s("zupt").to_vec(),
        logged.update_nis("zupt").to_vec(),
    );
    assert!(nis.len() > 100 && nis.len() == times.len());
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    assert!(nis.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(logged.update_nis("no such kind").length() == 0);
}

#[wasm_bindgen_test]
fn errors_arrive_as_js_errors_with_position() {
    let bad = b"Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n0,1,2,3,0,0,1\n0.01,1,2,3,zz,0,1\n";
    let e = import("bad.csv", bad, JsValue::NULL)
        .err()
        .expect("an error");
    assert_eq!(
        message(e),
        "bad.csv:3:5: `Accelerometer X (g)`: expected a number, found `zz`"
    );
    let nan = recording_from_arrays(
        &[0.0, 0.01, 0.02],
        &[0.0, 0.0, 9.8, f64::NAN, 0.0, 9.8, 0.0, 0.0, 9.8],
        &[0.0; 9],
    )
    .unwrap();
    let e = nan.track(JsValue::UNDEFINED, None).err().expect("an error");
    assert_eq!(
        message(e),
        "sample 1 (t = 0.01 s), `accel_in_body_mps2`: not a finite number (NaN or infinite)"
    );
    let settings = default_settings().unwrap();
    js_sys::Reflect::set(&settings, &"bogus".into(), &1.into()).unwrap();
    let e = StreamTracker::new(settings, 100.0).err().expect("an error");
    assert!(message(e).contains("unknown field `bogus`"));
}

const TYPE1: &str = include_str!("../../../../www/scenes/type1-gait-lab.json");
const TYPE1_REFERENCE: &str = include_str!("../../../tests/reference/type1_seed1_step_errors.csv");
const TYPE1_IUP_REFERENCE: &str = include_str!("../../../tests/reference/type1_seed1_iup_steps.csv");

/// The particle filter in wasm gives the native run's estimates for the same seed.
#[wasm_bindgen_test]
fn simulated_iup_matches_the_native_reference() {
    let trial = footpath_wasm::simulate_trial("type1.json", TYPE1, 1, JsValue::UNDEFINED, JsValue::UNDEFINED).unwrap();
    let report = trial.iup_report().unwrap();
    let get = |o: &JsValue, k: &str| js_sys::Reflect::get(o, &k.into()).unwrap();
    let est: Vec<[f64; 2]> = serde_wasm_bindgen::from_value(get(&report, "estimate_xy")).unwrap();
    let rows: Vec<Vec<f64>> = TYPE1_IUP_REFERENCE
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(est.len(), rows.len());
    for (k, r) in rows.iter().enumerate() {
        assert!((est[k][0] - r[3]).abs() < 1e-6 && (est[k][1] - r[4]).abs() < 1e-6, "step {k}");
    }
    let counts = trial.particle_counts().to_vec();
    let xy = trial.particles_xy_m();
    assert_eq!(xy.length() as usize, 2 * counts.iter().sum::<u32>() as usize);
    let violations: [usize; 2] = serde_wasm_bindgen::from_value(get(&report, "map_violations")).unwrap();
    assert_eq!(violations, [0, 0]);
}

#[wasm_bindgen_test]
fn simulated_trial_matches_the_native_reference() {
    let trial = footpath_wasm::simulate_trial("type1.json", TYPE1, 1, JsValue::UNDEFINED, JsValue::UNDEFINED).unwrap();
    let truth = trial.truth_positions_m().to_vec();
    let est = trial.estimate_positions_m().to_vec();
    assert_eq!(truth.len(), est.len());
    assert_eq!(trial.walls().length(), 32);
    let rows: Vec<Vec<f64>> = TYPE1_REFERENCE
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let report = trial.report().unwrap();
    let errors = js_sys::Reflect::get(&report, &"errors".into()).unwrap();
    let abs: Vec<f64> = serde_wasm_bindgen::from_value(js_sys::Reflect::get(&errors, &"absolute_m".into()).unwrap()).unwrap();
    assert_eq!(abs.len(), rows.len());
    for (k, r) in rows.iter().enumerate() {
        assert!((abs[k] - r[5]).abs() < 1e-4, "step {k}: {} vs {}", abs[k], r[5]);
    }
}

#[wasm_bindgen_test]
fn a_bad_scene_is_a_js_error_with_its_position() {
    let Err(e) = footpath_wasm::simulate_trial("s.json", "{\n \"version\": 1,\n oops }", 1, JsValue::UNDEFINED, JsValue::UNDEFINED) else {
        panic!("accepted a broken scene");
    };
    assert!(message(e).starts_with("s.json:3:"));
}

include!("../../../tests/common/walls.rs");

/// The batch wall test (its cell pass runs in wasm SIMD here) answers as the test against every wall.
#[wasm_bindgen_test]
fn the_batch_wall_test_agrees_with_testing_every_wall_in_wasm() {
    let crossings = check_batch_wall_test(9, 40, 1001);
    assert!(crossings > 2000, "only {crossings} crossing steps tested");
}

/// The clustering's passes over every particle run in wasm SIMD for the particles' f32 positions: the same
/// particle as the scalar passes on the same values in f64, on split, wide and odd-sized clouds.
#[wasm_bindgen_test]
fn simd_clustering_picks_the_particle_the_scalar_passes_pick() {
    use footpath::systems::iup::clustering::cluster_binned;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for trial in 0..30 {
        let n = 2001 + 37 * trial;
        let spread = [0.05, 0.3, 2.0][trial % 3];
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for k in 0..n {
            let centre = if k % 3 == 0 { [40.0, -3.0] } else { [41.5, -2.0] };
            x.push((centre[0] + spread * (rng.random::<f64>() - 0.5)) as f32);
            y.push((centre[1] + spread * (rng.random::<f64>() - 0.5)) as f32);
        }
        let (x64, y64): (Vec<f64>, Vec<f64>) = (x.iter().map(|&v| v.into()).collect(), y.iter().map(|&v| v.into()).collect());
        let simd = cluster_binned(&x, &y, 0.5, 1e-3, 0.05);
        let scalar = cluster_binned(&x64, &y64, 0.5, 1e-3, 0.05);
        assert_eq!(simd, scalar, "trial {trial}");
    }
}
