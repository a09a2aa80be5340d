//! The wall index: walls bucketed on a uniform grid, so a step's wall test looks only at the walls in the cells
//! it passes; exact segment intersection; clearance from the walls.
use super::coords::*;
use super::plan::FloorPlan;
use crate::math::point_segment_distance2;

/// Walls bucketed on a uniform grid: a segment test looks only at the walls in the cells the step passes.
#[derive(Debug, Clone)]
pub struct WallIndex {
    walls: Vec<[f64; 4]>,
    origin: [f64; 2],
    inv_cell: f64,
    cols: usize,
    rows: usize,
    /// Each wall's bounding box [x_min, y_min, x_max, y_max].
    wall_boxes: Vec<[f64; 4]>,
    /// Walls of cell k: `cell_walls[cell_start[k]..cell_start[k + 1]]` (one flat array, no per-cell vectors).
    cell_start: Vec<u32>,
    cell_walls: Vec<u32>,
    /// Per fine cell (the index cells split `CLEARANCE_SUBDIVISION` ways), the squared distance from the cell
    /// to the nearest wall, m² (capped at one index cell): a step from inside it shorter than that cannot reach
    /// a wall, so most steps need no segment test.
    clearance_m2: Vec<f64>,
    /// Per fine cell, the walls within one index cell of some point in it:
    /// `near_walls[near_start[k]..near_start[k + 1]]`. A step from inside the cell no longer than one index cell
    /// can only meet these, so they alone decide it (usually one or two).
    near_start: Vec<u32>,
    near_walls: Vec<u32>,
    fine_cols: usize,
    fine_rows: usize,
    inv_fine: f64,
    /// One index cell, squared, m²: the longest step the near-wall lists decide.
    near_reach_m2: f64,
}

const CLEARANCE_SUBDIVISION: usize = 4;
/// Index cells at most (2¹⁸), and along one side.
const MAX_INDEX_CELLS: usize = 1 << 18;
const MAX_INDEX_SIDE: usize = 4096;

// The states of a fine cell in [`WallIndex::crosses_each`].
const UNKNOWN: u8 = 0;
const SAFE: u8 = 1;
const TEST: u8 = 2;
const ONE_WALL: u8 = 3;
/// Padding for the rounding of positions in [`WallIndex::crosses_each`], m.
const PAD_M: f64 = 1e-9;

/// Buffers of [`WallIndex::crosses_each`], reused between calls.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CrossingScratch {
    /// Per fine cell: not yet looked at, safe, test fully, or test one wall.
    cell_state: Vec<u8>,
    /// Per fine cell in the one-wall state: that wall.
    cell_wall: Vec<u32>,
    /// Per step: its fine cell.
    step_cell: Vec<u32>,
    /// The steps from cells that are not safe.
    to_test: Vec<u32>,
}

/// Exact test: do segments ab and cd intersect (touching counts)?
#[inline]
pub fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= lesser(p[0], q[0])
            && r[0] <= greater(p[0], q[0])
            && r[1] >= lesser(p[1], q[1])
            && r[1] <= greater(p[1], q[1])
    };
    let (d1, d2, d3, d4) = (
        orient(c, d, a),
        orient(c, d, b),
        orient(a, b, c),
        orient(a, b, d),
    );
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

impl WallIndex {
    /// Index the plan's walls with square cells of `cell_m`.
    pub fn new(plan: &FloorPlan, cell_m: f64) -> Self {
        let walls = plan.walls.clone();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for w in &walls {
            for (x, y) in [(w[0], w[1]), (w[2], w[3])] {
                lo = [lo[0].min(x), lo[1].min(y)];
                hi = [hi[0].max(x), hi[1].max(y)];
            }
        }
        if walls.is_empty() {
            lo = [0.0; 2];
            hi = [1.0; 2];
        }
        // The index's memory is bounded whatever the plan's extent: a plan too large for cells of `cell_m`
        // gets larger cells (each test then looks at more walls), never a grid that clamps walls into the
        // wrong cells. MAX_INDEX_CELLS index cells are 16x as many fine cells: about 60 MB at most.
        let (width_m, height_m) = (hi[0] - lo[0], hi[1] - lo[1]);
        let cell_m = cell_m
            .max((width_m * height_m / MAX_INDEX_CELLS as f64).sqrt())
            .max(width_m.max(height_m) / MAX_INDEX_SIDE as f64);
        let cols = ((width_m / cell_m).ceil() as usize).clamp(1, MAX_INDEX_SIDE);
        let rows = ((height_m / cell_m).ceil() as usize).clamp(1, MAX_INDEX_SIDE);
        let wall_boxes = walls
            .iter()
            .map(|w| {
                [
                    w[0].min(w[2]),
                    w[1].min(w[3]),
                    w[0].max(w[2]),
                    w[1].max(w[3]),
                ]
            })
            .collect();
        let mut index = Self {
            walls,
            wall_boxes,
            origin: lo,
            inv_cell: 1.0 / cell_m,
            cols,
            rows,
            cell_start: Vec::new(),
            cell_walls: Vec::new(),
            clearance_m2: Vec::new(),
            near_start: Vec::new(),
            near_walls: Vec::new(),
            fine_cols: cols * CLEARANCE_SUBDIVISION,
            fine_rows: rows * CLEARANCE_SUBDIVISION,
            near_reach_m2: cell_m * cell_m,
            inv_fine: CLEARANCE_SUBDIVISION as f64 / cell_m,
        };
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); cols * rows];
        for (k, w) in index.walls.iter().enumerate() {
            let (c0, r0) = index.cell_of([w[0].min(w[2]), w[1].min(w[3])]);
            let (c1, r1) = index.cell_of([w[0].max(w[2]), w[1].max(w[3])]);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    cells[r * cols + c].push(k as u32);
                }
            }
        }
        index.cell_start.push(0);
        for c in &cells {
            index.cell_walls.extend(c);
            index.cell_start.push(index.cell_walls.len() as u32);
        }
        // On a grid 4x finer, for each fine cell: the distance from its centre to the nearest wall among the
        // 5 x 5 index cells around it, less half the fine cell's diagonal (so it holds for every point in it),
        // capped at one index cell (the reach of that search); and the walls within one index cell plus that
        // half diagonal of the centre, which are all the walls within one index cell of a point in the cell (the
        // 5 x 5 search reaches at least 1.5 cells from the centre, so it finds them all).
        let fine = cell_m / CLEARANCE_SUBDIVISION as f64;
        let half_diag = fine * std::f64::consts::FRAC_1_SQRT_2;
        // (1 + 1e-9): rounding must not drop a wall at the edge of the reach.
        let near_m = (cell_m + half_diag) * (1.0 + 1e-9);
        let (fcols, frows) = (index.fine_cols, index.fine_rows);
        index.clearance_m2.reserve_exact(frows * fcols);
        index.near_start.reserve_exact(frows * fcols + 1);
        index.near_start.push(0);
        let mut near: Vec<u32> = Vec::new();
        for k in 0..frows * fcols {
            let (fc, fr) = (k % fcols, k / fcols);
            let (c, r) = (fc / CLEARANCE_SUBDIVISION, fr / CLEARANCE_SUBDIVISION);
            let centre = [
                lo[0] + (fc as f64 + 0.5) * fine,
                lo[1] + (fr as f64 + 0.5) * fine,
            ];
            let mut d2_min = f64::INFINITY;
            near.clear();
            for rr in r.saturating_sub(2)..(r + 3).min(rows) {
                for cc in c.saturating_sub(2)..(c + 3).min(cols) {
                    for &w in &cells[rr * cols + cc] {
                        let d2 = point_segment_distance2(centre, &index.walls[w as usize]);
                        d2_min = d2_min.min(d2);
                        if d2 <= near_m * near_m {
                            near.push(w);
                        }
                    }
                }
            }
            // A wall spanning several index cells was met once per cell.
            near.sort_unstable();
            near.dedup();
            index.near_walls.extend(&near);
            index.near_start.push(index.near_walls.len() as u32);
            let d = (d2_min.sqrt() - half_diag).clamp(0.0, cell_m);
            index.clearance_m2.push(d * d);
        }
        index
    }

    /// The cell holding `p`, clamped to the grid. The float-to-integer cast truncates (floor for the
    /// non-negative values) and saturates negatives and NaN to 0, with no call to `floor`.
    #[inline]
    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let c = (((p[0] - self.origin[0]) * self.inv_cell) as usize).min(self.cols - 1);
        let r = (((p[1] - self.origin[1]) * self.inv_cell) as usize).min(self.rows - 1);
        (c, r)
    }

    /// Does the step from `a` to `b` cross a wall? A step shorter than the clearance of the fine cell it starts
    /// in meets none; a step up to one index cell long is tested exactly against that fine cell's near walls;
    /// a longer one (or one from off the grid) against the walls of every index cell in its bounding box.
    #[inline]
    pub fn crosses(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        if self.walls.is_empty() {
            return false;
        }
        let (fx, fy) = (
            (a[0] - self.origin[0]) * self.inv_fine,
            (a[1] - self.origin[1]) * self.inv_fine,
        );
        let (lo, hi) = (
            [lesser(a[0], b[0]), lesser(a[1], b[1])],
            [greater(a[0], b[0]), greater(a[1], b[1])],
        );
        if fx >= 0.0 && fy >= 0.0 && fx < self.fine_cols as f64 && fy < self.fine_rows as f64 {
            let k = fy as usize * self.fine_cols + fx as usize;
            let l2 = (b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2);
            if l2 < self.clearance_m2[k] {
                return false;
            }
            if l2 <= self.near_reach_m2 {
                let near = self.near_start[k] as usize..self.near_start[k + 1] as usize;
                return self.near_walls[near]
                    .iter()
                    .any(|&w| self.crosses_wall(w as usize, a, b, lo, hi));
            }
        }
        let (c0, r0) = self.cell_of(lo);
        let (c1, r1) = self.cell_of(hi);
        for r in r0..=r1 {
            for c in c0..=c1 {
                let k = r * self.cols + c;
                let range = self.cell_start[k] as usize..self.cell_start[k + 1] as usize;
                for &w in &self.cell_walls[range] {
                    if self.crosses_wall(w as usize, a, b, lo, hi) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Does the step a→b, with bounding box (lo, hi), meet wall `w`?
    #[inline]
    fn crosses_wall(&self, w: usize, a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
        let bb = &self.wall_boxes[w];
        // Bounding boxes apart: no intersection (the common case, four comparisons).
        if bb[0] > hi[0] || bb[2] < lo[0] || bb[1] > hi[1] || bb[3] < lo[1] {
            return false;
        }
        let w = self.walls[w];
        segments_intersect(a, b, [w[0], w[1]], [w[2], w[3]])
    }

    /// Every particle's step at once: `crossed[i]` ← does the step from (x0[i], y0[i]) to (x1[i], y1[i]) cross
    /// a wall; returns how many do. Same answers as [`WallIndex::crosses`] on each step, faster: the steps of a
    /// filter step are one displacement turned and scaled a little, so their displacements lie in one small
    /// box D. A fine cell from which no step with a displacement in D can reach a wall is marked safe once
    /// (on first use, for this call), and its particles need no test. A cell is safe when no near wall's
    /// bounding box meets the cell swept by D; a wall that met such a step would meet that box, since the box
    /// holds the step's two ends and is convex. `scratch` is reused between calls.
    pub fn crosses_each(
        &self,
        (x0, y0): (&[f32], &[f32]),
        (x1, y1): (&[f32], &[f32]),
        crossed: &mut Vec<bool>,
        scratch: &mut CrossingScratch,
    ) -> usize {
        let CrossingScratch {
            cell_state,
            cell_wall,
            step_cell,
            to_test,
        } = scratch;
        let n = x0.len();
        let (y0, x1, y1) = (&y0[..n], &x1[..n], &y1[..n]);
        crossed.clear();
        crossed.resize(n, false);
        if self.walls.is_empty() {
            return 0;
        }
        // One state per fine cell, and a last one, always TEST, for the steps off the grid.
        let off_grid = self.fine_cols * self.fine_rows;
        // Each step's fine cell (`off_grid` off the grid), and the displacement box D (holding the zero
        // displacement, so standing steps are in it), in one pass.
        step_cell.clear();
        step_cell.resize(n, 0);
        let (d_lo, d_hi) = self.cells_and_box((x0, y0), (x1, y1), &mut step_cell[..n]);
        // Padded for the rounding of the positions (1e-9 m).
        let (d_lo, d_hi) = (
            [d_lo[0] - PAD_M, d_lo[1] - PAD_M],
            [d_hi[0] + PAD_M, d_hi[1] + PAD_M],
        );
        // The near-wall lists hold every wall a step up to one index cell long can meet.
        let reach2 = d_lo[0].powi(2).max(d_hi[0].powi(2)) + d_lo[1].powi(2).max(d_hi[1].powi(2));
        let near_decides = reach2 <= self.near_reach_m2;
        cell_state.clear();
        cell_state.resize(off_grid + 1, if near_decides { UNKNOWN } else { TEST });
        cell_state[off_grid] = TEST;
        // Read only where the state says ONE_WALL, after it was written: no need to clear it.
        cell_wall.resize(off_grid + 1, 0);
        // First the steps from safe cells (most of them) are answered, and the others listed...
        to_test.clear();
        for (i, &k) in step_cell.iter().enumerate() {
            let k = k as usize;
            if cell_state[k] == UNKNOWN {
                (cell_state[k], cell_wall[k]) = self.swept_cell_state(k, d_lo, d_hi);
            }
            if cell_state[k] != SAFE {
                to_test.push(i as u32);
            }
        }
        // ... then those are tested.
        let mut blocked = 0;
        for &i in to_test.iter() {
            let i = i as usize;
            let k = step_cell[i] as usize;
            let (a, b) = (
                [f64::from(x0[i]), f64::from(y0[i])],
                [f64::from(x1[i]), f64::from(y1[i])],
            );
            let through = if cell_state[k] == ONE_WALL {
                // The only wall such a step can meet.
                let (lo, hi) = (
                    [lesser(a[0], b[0]), lesser(a[1], b[1])],
                    [greater(a[0], b[0]), greater(a[1], b[1])],
                );
                self.crosses_wall(cell_wall[k] as usize, a, b, lo, hi)
            } else {
                self.crosses(a, b)
            };
            crossed[i] = through;
            blocked += through as usize;
        }
        blocked
    }

    /// The pass of [`WallIndex::crosses_each`] over every step: `step_cell[i]` ← the fine cell step i starts in
    /// (`fine_cols · fine_rows` off the grid), and the box [d_lo, d_hi] of the displacements, holding zero. In
    /// double precision, in lanes of four; the wasm build does it in SIMD with the same results
    /// ([`WallIndex::cells_and_box_simd`]).
    fn cells_and_box(
        &self,
        (x0, y0): (&[f32], &[f32]),
        (x1, y1): (&[f32], &[f32]),
        step_cell: &mut [u32],
    ) -> ([f64; 2], [f64; 2]) {
        let n = step_cell.len();
        let (x0, y0, x1, y1) = (&x0[..n], &y0[..n], &x1[..n], &y1[..n]);
        let off_grid = (self.fine_cols * self.fine_rows) as u32;
        let (fine_cols, fine_rows) = (self.fine_cols as f64, self.fine_rows as f64);
        const LANES: usize = 4;
        // The wasm build does the first multiple of four in SIMD; the lanes start from its box.
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        let (start, mut d_lo, mut d_hi) = {
            let (lo, hi, done) = self.cells_and_box_simd((x0, y0), (x1, y1), step_cell);
            (
                done,
                [[lo[0]; LANES], [lo[1]; LANES]],
                [[hi[0]; LANES], [hi[1]; LANES]],
            )
        };
        #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
        let (start, mut d_lo, mut d_hi) = (0, [[0.0; LANES]; 2], [[0.0; LANES]; 2]);
        let mut take = |i: usize, j: usize| {
            let (x0, y0) = (f64::from(x0[i]), f64::from(y0[i]));
            let (fx, fy) = (
                (x0 - self.origin[0]) * self.inv_fine,
                (y0 - self.origin[1]) * self.inv_fine,
            );
            let on_grid = fx >= 0.0 && fy >= 0.0 && fx < fine_cols && fy < fine_rows;
            step_cell[i] = if on_grid {
                fy as u32 * self.fine_cols as u32 + fx as u32
            } else {
                off_grid
            };
            let (dx, dy) = (f64::from(x1[i]) - x0, f64::from(y1[i]) - y0);
            d_lo[0][j] = lesser(d_lo[0][j], dx);
            d_hi[0][j] = greater(d_hi[0][j], dx);
            d_lo[1][j] = lesser(d_lo[1][j], dy);
            d_hi[1][j] = greater(d_hi[1][j], dy);
        };
        let whole = start + (n - start) / LANES * LANES;
        for i in (start..whole).step_by(LANES) {
            for j in 0..LANES {
                take(i + j, j);
            }
        }
        for i in whole..n {
            take(i, 0);
        }
        (
            d_lo.map(|l| l.into_iter().fold(0.0, lesser)),
            d_hi.map(|h| h.into_iter().fold(0.0, greater)),
        )
    }

    /// [`WallIndex::cells_and_box`] for the first multiple of four steps, four at a time in wasm SIMD (the
    /// compiler does not vectorise the saturating float-to-integer casts): the same arithmetic in double
    /// precision, so the same cells. Returns the box (holding zero) and how many steps it did.
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    fn cells_and_box_simd(
        &self,
        (x0, y0): (&[f32], &[f32]),
        (x1, y1): (&[f32], &[f32]),
        step_cell: &mut [u32],
    ) -> ([f64; 2], [f64; 2], usize) {
        use core::arch::wasm32::*;
        let n = step_cell.len();
        let (x0, y0, x1, y1) = (&x0[..n], &y0[..n], &x1[..n], &y1[..n]);
        let (ox, oy) = (f64x2_splat(self.origin[0]), f64x2_splat(self.origin[1]));
        let inv = f64x2_splat(self.inv_fine);
        let (cols_f, rows_f) = (
            f64x2_splat(self.fine_cols as f64),
            f64x2_splat(self.fine_rows as f64),
        );
        let cols = u32x4_splat(self.fine_cols as u32);
        let off_grid = u32x4_splat((self.fine_cols * self.fine_rows) as u32);
        let zero = f64x2_splat(0.0);
        let (mut dx_lo, mut dx_hi, mut dy_lo, mut dy_hi) = (zero, zero, zero, zero);
        let halves = simd::promote4;
        let whole = n / 4 * 4;
        for i in (0..whole).step_by(4) {
            // SAFETY: i + 4 <= n, each slice's length; v128_load needs no alignment.
            let load = |v: &[f32]| unsafe { v128_load(v.as_ptr().add(i) as *const v128) };
            let (ax, bx) = halves(load(x0));
            let (ay, by) = halves(load(y0));
            let (ax1, bx1) = halves(load(x1));
            let (ay1, by1) = halves(load(y1));
            // Per pair: the fine cell coordinates, whether on the grid (as a 64-bit lane mask), the displacement.
            let mut cell = |px: v128, py: v128, qx: v128, qy: v128| {
                let fx = f64x2_mul(f64x2_sub(px, ox), inv);
                let fy = f64x2_mul(f64x2_sub(py, oy), inv);
                let on = v128_and(
                    v128_and(f64x2_ge(fx, zero), f64x2_ge(fy, zero)),
                    v128_and(f64x2_lt(fx, cols_f), f64x2_lt(fy, rows_f)),
                );
                let (dx, dy) = (f64x2_sub(qx, px), f64x2_sub(qy, py));
                dx_lo = f64x2_pmin(dx_lo, dx);
                dx_hi = f64x2_pmax(dx_hi, dx);
                dy_lo = f64x2_pmin(dy_lo, dy);
                dy_hi = f64x2_pmax(dy_hi, dy);
                (fx, fy, on)
            };
            let (fxa, fya, ona) = cell(ax, ay, ax1, ay1);
            let (fxb, fyb, onb) = cell(bx, by, bx1, by1);
            // `as u32` in the lanes on the grid; the others are masked below.
            let (cx, cy) = (simd::floor_u32x4(fxa, fxb), simd::floor_u32x4(fya, fyb));
            // A 64-bit mask lane is all ones or all zeros: its low 32 bits are the 32-bit mask.
            let on = i32x4_shuffle::<0, 2, 4, 6>(ona, onb);
            let k = i32x4_add(i32x4_mul(cy, cols), cx);
            let out = v128_bitselect(k, off_grid, on);
            // SAFETY: as for the loads.
            unsafe { v128_store(step_cell.as_mut_ptr().add(i) as *mut v128, out) };
        }
        let pair = |lo: v128, hi: v128| {
            (
                lesser(f64x2_extract_lane::<0>(lo), f64x2_extract_lane::<1>(lo)),
                greater(f64x2_extract_lane::<0>(hi), f64x2_extract_lane::<1>(hi)),
            )
        };
        let ((xl, xh), (yl, yh)) = (pair(dx_lo, dx_hi), pair(dy_lo, dy_hi));
        ([xl, yl], [xh, yh], whole)
    }

    /// The state of fine cell `k` for steps whose displacements lie in the box [d_lo, d_hi] (already padded for
    /// rounding): safe if no near wall's bounding box meets the cell swept by the box, one wall (and which) if
    /// one does, else test fully.
    #[cold]
    #[inline(never)]
    fn swept_cell_state(&self, k: usize, d_lo: [f64; 2], d_hi: [f64; 2]) -> (u8, u32) {
        let fine_m = 1.0 / self.inv_fine;
        let (fc, fr) = (k % self.fine_cols, k / self.fine_cols);
        let lo = [
            self.origin[0] + fc as f64 * fine_m + d_lo[0],
            self.origin[1] + fr as f64 * fine_m + d_lo[1],
        ];
        let hi = [
            self.origin[0] + (fc + 1) as f64 * fine_m + d_hi[0],
            self.origin[1] + (fr + 1) as f64 * fine_m + d_hi[1],
        ];
        let near = self.near_start[k] as usize..self.near_start[k + 1] as usize;
        let mut touching = self.near_walls[near].iter().filter(|&&w| {
            let bb = &self.wall_boxes[w as usize];
            !(bb[0] > hi[0] || bb[2] < lo[0] || bb[1] > hi[1] || bb[3] < lo[1])
        });
        match (touching.next(), touching.next()) {
            (None, _) => (SAFE, 0),
            (Some(&w), None) => (ONE_WALL, w),
            _ => (TEST, 0),
        }
    }

    /// The plain test over every wall (the reference for the index).
    pub fn crosses_any(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        self.walls
            .iter()
            .any(|w| segments_intersect(a, b, [w[0], w[1]], [w[2], w[3]]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_kilometres_wide_is_indexed_in_bounded_memory_and_still_right() {
        // Two walls 50 km long: at 0.5 m cells the grid would need 10¹⁰ cells (it took 4.5 GB and 53 s).
        let plan = FloorPlan {
            walls: vec![
                [0.0, 0.0, 50_000.0, 0.0],
                [0.0, 0.0, 0.0, 50_000.0],
                [49_000.0, 49_000.0, 49_001.0, 49_000.0],
            ],
            ..Default::default()
        };
        let index = WallIndex::new(&plan, 0.5);
        assert!(index.cols * index.rows <= MAX_INDEX_CELLS);
        assert!(
            index.fine_cols * index.fine_rows <= MAX_INDEX_CELLS * CLEARANCE_SUBDIVISION.pow(2)
        );
        // A step across the far small wall crosses it; one beside it does not.
        assert!(index.crosses([49_000.5, 48_999.5], [49_000.5, 49_000.5]));
        assert!(!index.crosses([49_002.5, 48_999.5], [49_002.5, 49_000.5]));
        assert!(index.crosses([10.0, -0.2], [10.0, 0.2]));
    }
}
