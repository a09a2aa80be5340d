// The batch wall test against testing every wall: shared by the native unit test in
// `crate/src/systems/iup/particles.rs` and the wasm tests, where the cell pass runs in SIMD (included with `include!`).

/// Batches of `n` steps (odd, so the SIMD tail runs too) like a filter step's: one displacement turned and scaled
/// a little, of lengths below, at and above one index cell, some starting off the grid, in single precision as
/// the particles hold them. In the last batch every tenth step ends on a wall's end (exact in f32). Each answer
/// of `crosses_each` must equal `crosses_any`; returns how many steps crossed a wall.
fn check_batch_wall_test(seed: u64, batches: usize, n: usize) -> usize {
    use footpath::systems::iup::walls::{CrossingScratch, WallIndex};
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let plan = footpath::systems::iup::room_grid_500_walls();
    let index = WallIndex::new(&plan, 1.0);
    let (mut crossed, mut scratch) = (Vec::new(), CrossingScratch::default());
    let mut crossings = 0;
    for batch in 0..batches {
        let centre = [
            rng.random::<f64>() * 54.0 - 2.0,
            rng.random::<f64>() * 54.0 - 2.0,
        ];
        let heading = rng.random::<f64>() * std::f64::consts::TAU;
        let length = [0.3, 0.7, 1.0, 1.6][batch % 4];
        let (mut x0, mut y0, mut x1, mut y1) = (vec![], vec![], vec![], vec![]);
        for i in 0..n {
            let (x, y) = (
                centre[0] + 2.0 * (rng.random::<f64>() - 0.5),
                centre[1] + 2.0 * (rng.random::<f64>() - 0.5),
            );
            let a = heading + 0.1 * (rng.random::<f64>() - 0.5);
            let m = length * (1.0 + 0.05 * (rng.random::<f64>() - 0.5));
            let mut b = [x + m * a.cos(), y + m * a.sin()];
            if batch + 1 == batches && i % 10 == 0 {
                let w = plan.walls[i % plan.walls.len()];
                b = [w[0], w[1]];
            }
            x0.push(x as f32);
            y0.push(y as f32);
            x1.push(b[0] as f32);
            y1.push(b[1] as f32);
        }
        let blocked = index.crosses_each((&x0, &y0), (&x1, &y1), &mut crossed, &mut scratch);
        let mut expected_blocked = 0;
        for i in 0..n {
            let a = [f64::from(x0[i]), f64::from(y0[i])];
            let b = [f64::from(x1[i]), f64::from(y1[i])];
            let expected = index.crosses_any(a, b);
            expected_blocked += usize::from(expected);
            assert_eq!(crossed[i], expected, "batch {batch}, step {i}");
        }
        assert_eq!(blocked, expected_blocked);
        crossings += blocked;
    }
    crossings
}
