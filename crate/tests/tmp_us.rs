use footpath::simulator::Scene;
#[test]
fn rest_sim() {
    for name in ["type1-gait-lab", "type2-rooms"] {
        let p = format!("{}/../www/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let sc = Scene::from_json(&p, &std::fs::read_to_string(&p).unwrap()).unwrap();
        for seed in 1..=3 {
            let mut out = vec![];
            for on in [false, true] {
                let mut set = footpath::tracker::TrackerSettings::default();
                set.ekf.init_gyro_bias_from_rest = on;
                let t = footpath::experiments::tracked_trial(&sc, seed, &set).unwrap();
                let r = &t.imu;
                out.push(format!(
                    "cum {:.2} max {:.3} mis {:?} still {} scatter {:.5}",
                    r.errors.cumulative_m,
                    r.errors.max_m,
                    r.misclosure.horizontal_m,
                    t.trajectory.diagnostics.init_gyro_bias_from_rest,
                    t.trajectory.diagnostics.init_gyro_scatter_radps
                ));
            }
            println!("{name} seed {seed}: off {} | on {}", out[0], out[1]);
        }
    }
}
