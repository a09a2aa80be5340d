//! The §3 metrics on hand-made cases with known answers.
use footpath::eval::metrics::{
    align_best_fit_rotation, align_on_first_step, misclosure, step_errors,
};

fn square(side: f64, per_side: usize) -> Vec<[f64; 2]> {
    let corners = [
        [0.0, 0.0],
        [side, 0.0],
        [side, side],
        [0.0, side],
        [0.0, 0.0],
    ];
    let mut out = vec![corners[0]];
    for w in corners.windows(2) {
        for k in 1..=per_side {
            let u = k as f64 / per_side as f64;
            out.push([
                w[0][0] + u * (w[1][0] - w[0][0]),
                w[0][1] + u * (w[1][1] - w[0][1]),
            ]);
        }
    }
    out
}

fn rotate(p: [f64; 2], a: f64, t: [f64; 2]) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [c * p[0] - s * p[1] + t[0], s * p[0] + c * p[1] + t[1]]
}

#[test]
fn a_known_offset_gives_that_error_at_every_step() {
    let truth = square(4.0, 5);
    // Alignment is the identity (no first-step correction); the estimate is 0.3 m off in y after the start.
    let mut est = truth.clone();
    for p in est.iter_mut().skip(1) {
        p[1] += 0.3;
    }
    let id = footpath::eval::metrics::Alignment2d {
        rotation_rad: 0.0,
        translation_m: [0.0, 0.0],
    };
    let e = step_errors(&est, &truth, &id);
    assert_eq!(e.absolute_m[0], 0.0);
    assert!(e.absolute_m[1..].iter().all(|v| (v - 0.3).abs() < 1e-12));
    // Percentage against the distance along the truth: step 5 is 4 m along.
    assert!((e.percent[5] - 100.0 * 0.3 / 4.0).abs() < 1e-9);
    assert!((e.travelled_m.last().unwrap() - 16.0).abs() < 1e-9);
    // Area under the curve by trapezoids: half a step from 0 to 0.3, then 19 steps at 0.3.
    assert!((e.cumulative_m - (0.15 + 19.0 * 0.3)).abs() < 1e-9);
    assert!((e.final_percent - 100.0 * 0.3 / 16.0).abs() < 1e-9);
}

#[test]
fn a_rotated_and_shifted_estimate_aligns_back_exactly() {
    let truth = square(4.0, 5);
    let est: Vec<[f64; 2]> = truth.iter().map(|p| rotate(*p, 0.7, [3.0, -2.0])).collect();
    let a = align_on_first_step(&est, &truth, 1).unwrap();
    let e = step_errors(&est, &truth, &a);
    assert!(e.max_m < 1e-9, "{}", e.max_m);
    assert!((a.rotation_rad + 0.7).abs() < 1e-12);
    let b = align_best_fit_rotation(&est, &truth).unwrap();
    assert!(step_errors(&est, &truth, &b).max_m < 1e-9);
}

#[test]
fn best_fit_rotation_survives_a_bad_first_step_where_first_step_alignment_does_not() {
    let truth = square(4.0, 5);
    let mut est = truth.clone();
    est[1][1] += 0.3; // the first step points 17° off
    let first = step_errors(&est, &truth, &align_on_first_step(&est, &truth, 1).unwrap());
    let best = step_errors(
        &est,
        &truth,
        &align_best_fit_rotation(&est, &truth).unwrap(),
    );
    assert!(first.max_m > 1.0, "{}", first.max_m);
    assert!(best.max_m < 0.35, "{}", best.max_m);
}

#[test]
fn a_closed_square_misclosure() {
    let m = misclosure([0.0, 0.0, 0.0], [0.3, 0.4, 0.0], 16.0);
    assert!((m.horizontal_m - 0.5).abs() < 1e-12);
    assert!((m.horizontal_percent - 100.0 * 0.5 / 16.0).abs() < 1e-12);
    let m = misclosure([1.0, 1.0, 0.0], [1.0, 1.0, 0.12], 16.0);
    assert_eq!(m.horizontal_m, 0.0);
    assert!((m.full_m - 0.12).abs() < 1e-12);
    // No path: percentages stay finite.
    assert_eq!(misclosure([0.0; 3], [1.0, 0.0, 0.0], 0.0).full_percent, 0.0);
}
