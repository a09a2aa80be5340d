//! Every JSON input from any text: settings, column map, calibration, floor plan, scene. The first byte picks
//! which. No panic; what is accepted passes its own checks.
#![no_main]
use footpath::calibration::CalibrationFile;
use footpath::estimator::TrackerSettings;
use footpath::eval::simulator::Scene;
use footpath::recording::ColumnMap;
use footpath::systems::iup::FloorPlan;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    match which % 5 {
        0 => {
            if let Ok(s) = serde_json::from_str::<TrackerSettings>(text) {
                let _ = s.validate();
            }
        }
        1 => {
            let _ = serde_json::from_str::<ColumnMap>(text);
        }
        2 => {
            let _ = CalibrationFile::from_json("cal.json", text);
        }
        3 => {
            if let Ok(p) = FloorPlan::from_json("plan.json", text) {
                let _ = p.bounds_m();
            }
        }
        _ => {
            let _ = Scene::from_json("scene.json", text);
        }
    }
});
