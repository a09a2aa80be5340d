//! Any text as an SVG floor plan, at a scale taken from the first byte: no panic, and an accepted plan has
//! finite walls.
#![no_main]
use footpath::systems::iup::svg::floor_plan_from_svg;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let scale = [1.0, 0.01, 0.001, 1e-6][usize::from(k) % 4];
    if let Ok((plan, _)) = floor_plan_from_svg("plan.svg", text, scale) {
        assert!(plan.walls.iter().flatten().all(|v| v.is_finite()));
    }
});
