//! The map-constrained particle filter of the IUP system (§2.6): particles move by each step (length and heading
//! change), a step that crosses a wall keeps 1/(10000·N_p) of the weight, the others 1/N_p; then normalise and
//! resample (systematic). The position is the particle of highest potential under subtractive clustering
//! (Chiu 1994), not the mean, so a split cloud does not put the user inside a wall.
use super::plan::FloorPlan;
use crate::error::setting;
use crate::math::point_segment_distance2;
use crate::Result;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Particle filter settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParticleSettings {
    /// Particles.
    pub particles: usize,
    /// Step-length noise, 1-sigma, fraction of the step. The paper gives no value; 2 % is about twice the
    /// simulated IMU's step-length error, so the cloud covers it without blurring the estimate.
    pub length_std: f64,
    /// Heading-change noise per step, 1-sigma, deg (the paper gives none; about twice the simulated IMU's
    /// heading drift per step).
    pub heading_std_deg: f64,
    /// Weight factor of a step through a wall (§2.6: 1/10000).
    pub wall_weight: f64,
    /// Subtractive clustering radius r_a, m (potential exp(−4 d² / r_a²)).
    pub cluster_radius_m: f64,
    /// Neighbours whose potential term is below this are left out (bounds the error, see `cluster`).
    pub cluster_cutoff: f64,
    /// Cell size of the wall index, m.
    pub grid_cell_m: f64,
    /// Adapt the particle count by KLD sampling (beyond the paper, ref. [22]); `particles` is then the maximum.
    pub adaptive: bool,
    /// Fewest particles when adaptive.
    pub min_particles: usize,
    /// KLD bound ε (Kullback–Leibler distance, nats).
    pub kld_epsilon: f64,
    /// Standard normal quantile z_{1−δ} of the KLD bound (2.326: δ = 0.01).
    pub kld_z: f64,
    /// KLD bin size in x and y, m.
    pub kld_bin_m: f64,
    /// KLD bin size in heading, deg.
    pub kld_bin_deg: f64,
    /// Fixed-lag smoothing (beyond the paper): each step's position is clustered from the particles whose
    /// descendants are still alive this many steps later, so the walls met later also correct it; 0 = the
    /// filter's own estimate, as in the paper. The last steps of a walk use the lag that remains.
    pub smoothing_lag_steps: usize,
}

impl Default for ParticleSettings {
    fn default() -> Self {
        Self {
            particles: 1000,
            length_std: 0.02,
            heading_std_deg: 0.5,
            wall_weight: 1e-4,
            cluster_radius_m: 0.5,
            cluster_cutoff: 1e-6,
            grid_cell_m: 1.0,
            adaptive: false,
            min_particles: 300,
            kld_epsilon: 0.05,
            kld_z: 2.326,
            kld_bin_m: 0.2,
            kld_bin_deg: 5.0,
            smoothing_lag_steps: 20,
        }
    }
}

/// Most particles × (smoothing lag + 1) the smoother may keep: 25 million, 300 MB of clouds.
pub const MAX_SMOOTHING_PARTICLE_STEPS: usize = 25_000_000;

impl ParticleSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        if !(1..=1_000_000).contains(&self.particles) {
            return Err(setting("particles.particles", "must be 1 to 1,000,000"));
        }
        // The smoother keeps lag + 1 clouds of 12 bytes a particle.
        let kept = self
            .particles
            .saturating_mul(self.smoothing_lag_steps.saturating_add(1));
        if self.smoothing_lag_steps > 0 && kept > MAX_SMOOTHING_PARTICLE_STEPS {
            return Err(setting(
                "particles.smoothing_lag_steps",
                format!(
                    "{} steps of {} particles would keep {} MB of clouds; at most {} particles × (lag + 1) \
                     ({} MB) are allowed: lower the lag or the particle count",
                    self.smoothing_lag_steps,
                    self.particles,
                    kept * 12 / 1_000_000,
                    MAX_SMOOTHING_PARTICLE_STEPS,
                    MAX_SMOOTHING_PARTICLE_STEPS * 12 / 1_000_000
                ),
            ));
        }
        if self.min_particles == 0 {
            return Err(setting("particles.min_particles", "must be at least 1"));
        }
        for (name, v) in [
            ("length_std", self.length_std),
            ("heading_std_deg", self.heading_std_deg),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(setting(
                    &format!("particles.{name}"),
                    "must be zero or positive",
                ));
            }
        }
        for (name, v) in [
            ("wall_weight", self.wall_weight),
            ("cluster_radius_m", self.cluster_radius_m),
            ("cluster_cutoff", self.cluster_cutoff),
            ("grid_cell_m", self.grid_cell_m),
            ("kld_epsilon", self.kld_epsilon),
            ("kld_z", self.kld_z),
            ("kld_bin_m", self.kld_bin_m),
            ("kld_bin_deg", self.kld_bin_deg),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(setting(&format!("particles.{name}"), "must be positive"));
            }
        }
        Ok(())
    }
}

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

/// min and max of two finite numbers by comparison: `f64::min`/`max` become calls to `fmin`/`fmax` in wasm
/// (their NaN rules differ from wasm's instructions), a tenth of a filter step there. Positions are finite.
#[inline]
fn lesser(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline]
fn greater(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Coordinates the clustering reads: the particles' single precision, or double. The two passes over every
/// particle have a wasm SIMD form for f32 with the same results.
pub trait Coord: Copy + Into<f64> {
    /// Least and greatest value, (+∞, −∞) for none.
    fn min_max(v: &[Self]) -> (f64, f64) {
        min_max_lanes(v)
    }

    /// `out` ← the bin r·cols + c of each point, (c, r) = ⌊(p − origin)·inv⌋ with c ≤ `last[0]` and
    /// r ≤ `last[1]`, for points at or beyond `origin` in both axes (the clustering's origin is the minimum).
    fn bins(
        (x, y): (&[Self], &[Self]),
        origin: [f64; 2],
        inv: f64,
        cols: u32,
        last: [u32; 2],
        out: &mut Vec<u32>,
    ) {
        bins_scalar((x, y), origin, inv, cols, last, out);
    }
}

impl Coord for f64 {}

impl Coord for f32 {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    fn min_max(v: &[f32]) -> (f64, f64) {
        use core::arch::wasm32::*;
        let whole = v.len() / 4 * 4;
        let (mut lo, mut hi) = (f32x4_splat(f32::INFINITY), f32x4_splat(f32::NEG_INFINITY));
        for i in (0..whole).step_by(4) {
            // SAFETY: i + 4 <= v.len(); v128_load needs no alignment.
            let x = unsafe { v128_load(v.as_ptr().add(i) as *const v128) };
            lo = f32x4_pmin(lo, x);
            hi = f32x4_pmax(hi, x);
        }
        let (mut l, mut h) = (f64::INFINITY, f64::NEG_INFINITY);
        for (a, b) in [
            (f32x4_extract_lane::<0>(lo), f32x4_extract_lane::<0>(hi)),
            (f32x4_extract_lane::<1>(lo), f32x4_extract_lane::<1>(hi)),
            (f32x4_extract_lane::<2>(lo), f32x4_extract_lane::<2>(hi)),
            (f32x4_extract_lane::<3>(lo), f32x4_extract_lane::<3>(hi)),
        ] {
            l = lesser(l, f64::from(a));
            h = greater(h, f64::from(b));
        }
        let (tl, th) = min_max_lanes(&v[whole..]);
        (lesser(l, tl), greater(h, th))
    }

    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    fn bins(
        (x, y): (&[f32], &[f32]),
        origin: [f64; 2],
        inv: f64,
        cols: u32,
        last: [u32; 2],
        out: &mut Vec<u32>,
    ) {
        use core::arch::wasm32::*;
        let n = x.len();
        let y = &y[..n];
        let whole = n / 4 * 4;
        out.clear();
        out.resize(n, 0);
        // Kept for the last few points, before the names go to the vectors.
        let (inv_1, cols_1) = (inv, cols);
        let (ox, oy, inv) = (
            f64x2_splat(origin[0]),
            f64x2_splat(origin[1]),
            f64x2_splat(inv),
        );
        let (last_c, last_r, cols) = (
            u32x4_splat(last[0]),
            u32x4_splat(last[1]),
            u32x4_splat(cols),
        );
        // ⌊(v − o)·inv⌋ of four f32 as u32 (the values lie from 0 up, p being at or beyond the origin).
        let floor4 = |v: v128, o: v128| {
            let (lo, hi) = simd::promote4(v);
            let scaled = |p: v128| f64x2_mul(f64x2_sub(p, o), inv);
            simd::floor_u32x4(scaled(lo), scaled(hi))
        };
        for i in (0..whole).step_by(4) {
            // SAFETY: i + 4 <= n, each slice's length; loads and stores need no alignment.
            let (vx, vy) = unsafe {
                (
                    v128_load(x.as_ptr().add(i) as *const v128),
                    v128_load(y.as_ptr().add(i) as *const v128),
                )
            };
            let c = u32x4_min(floor4(vx, ox), last_c);
            let r = u32x4_min(floor4(vy, oy), last_r);
            let k = i32x4_add(i32x4_mul(r, cols), c);
            unsafe { v128_store(out.as_mut_ptr().add(i) as *mut v128, k) };
        }
        // The last few, one at a time (as `bins_scalar`).
        for i in whole..n {
            let c = (((f64::from(x[i]) - origin[0]) * inv_1) as u32).min(last[0]);
            let r = (((f64::from(y[i]) - origin[1]) * inv_1) as u32).min(last[1]);
            out[i] = r * cols_1 + c;
        }
    }
}

/// wasm SIMD pieces shared by the passes over every particle.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd {
    use core::arch::wasm32::*;

    /// Four f32 as two pairs of f64: lanes 0–1, then 2–3.
    #[inline(always)]
    pub fn promote4(v: v128) -> (v128, v128) {
        (
            f64x2_promote_low_f32x4(v),
            f64x2_promote_low_f32x4(i32x4_shuffle::<2, 3, 0, 1>(v, v)),
        )
    }

    /// ⌊v⌋ of two pairs of f64 as four u32 (`lo`'s lanes, then `hi`'s), for 0 <= v < 2³²: that is `v as u32`
    /// there; other lanes get garbage, for the caller to mask or clamp. floor(v) + 2⁵² holds floor(v) in the
    /// low 32 bits of its 64-bit lane (little-endian, as wasm's lanes). LLVM turns a saturating vector cast
    /// back into scalar conversions, so this is the fast form.
    #[inline(always)]
    pub fn floor_u32x4(lo: v128, hi: v128) -> v128 {
        let magic = f64x2_splat(4_503_599_627_370_496.0); // 2⁵²
        let bits = |v: v128| f64x2_add(f64x2_floor(v), magic);
        i32x4_shuffle::<0, 2, 4, 6>(bits(lo), bits(hi))
    }
}

/// [`Coord::bins`], one point at a time.
fn bins_scalar<T: Copy + Into<f64>>(
    (x, y): (&[T], &[T]),
    origin: [f64; 2],
    inv: f64,
    cols: u32,
    last: [u32; 2],
    out: &mut Vec<u32>,
) {
    out.clear();
    out.extend(x.iter().zip(y).map(|(&xi, &yi)| {
        let c = (((xi.into() - origin[0]) * inv) as u32).min(last[0]);
        let r = (((yi.into() - origin[1]) * inv) as u32).min(last[1]);
        r * cols + c
    }));
}

/// Least and greatest value, (+∞, −∞) for none, in eight independent lanes so that the loop vectorises: a
/// plain min/max reduction does not, without fast-math.
fn min_max_lanes<T: Copy + Into<f64>>(v: &[T]) -> (f64, f64) {
    const LANES: usize = 8;
    let (mut lo, mut hi) = ([f64::INFINITY; LANES], [f64::NEG_INFINITY; LANES]);
    let mut take = |j: usize, v: f64| {
        lo[j] = lesser(lo[j], v);
        hi[j] = greater(hi[j], v);
    };
    let mut chunks = v.chunks_exact(LANES);
    for c in &mut chunks {
        for (j, &v) in c.iter().enumerate() {
            take(j, v.into());
        }
    }
    for &v in chunks.remainder() {
        take(0, v.into());
    }
    (
        lo.into_iter().fold(f64::INFINITY, lesser),
        hi.into_iter().fold(f64::NEG_INFINITY, greater),
    )
}

/// The values in double precision.
fn to_f64<T: Copy + Into<f64>>(v: &[T]) -> Vec<f64> {
    v.iter().map(|&x| x.into()).collect()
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
        let cols = (((hi[0] - lo[0]) / cell_m).ceil() as usize).clamp(1, 4096);
        let rows = (((hi[1] - lo[1]) / cell_m).ceil() as usize).clamp(1, 4096);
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

/// The particle cloud, struct-of-arrays. Each particle carries its own rotation and scale of the IMU step:
/// propagating by "step length and heading change" (§2.6) with noise is the same as rotating each particle's
/// copy of the step by a heading offset that random-walks, and this form stays defined for steps too short to
/// have a direction (standing, shuffling).
#[derive(Debug, Clone, PartialEq)]
pub struct Particles {
    /// Positions x, m (map frame). Single precision, as are the headings: four particles to a wasm SIMD
    /// operation instead of two, and half the memory traffic. Its spacing is 4 µm at 50 m from the origin (0.1 mm
    /// at 1 km); the wall tests and the clustering work in double precision on these values, so they are exact
    /// for the positions held.
    pub x_m: Vec<f32>,
    /// Positions y, m.
    pub y_m: Vec<f32>,
    /// Heading offset of each particle from the IMU heading, as its cosine (kept as cos and sin, so a step
    /// costs no trigonometry; [`Particles::heading_offset_rad`] gives the angle).
    pub heading_cos: Vec<f32>,
    /// Sine of the heading offset.
    pub heading_sin: Vec<f32>,
    crossed: Vec<bool>,
    crossing: CrossingScratch,
    /// Scratch: the moved positions of a step, and the resampling's outputs.
    scratch: [Vec<f32>; 4],
    bins: BinBuffers,
    /// The last step's resampling: the index, in the cloud before it, of each particle's parent. Empty when the
    /// step did not resample (every particle is then its own parent).
    parents: Vec<u32>,
}

/// Largest |draw| of [`counter_normal`]: 510/147.8 = 3.45 (all four bytes at an end).
pub const COUNTER_NORMAL_MAX: f64 = 510.0 / 147.800_541_270_998;

/// A 32-bit integer hash with low bias (Wellons' "lowbias32": two multiply–xorshift rounds), a permutation of
/// the u32s. Integer-only, so a loop over particles computes four at once in wasm SIMD.
#[inline(always)]
fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// The `k`-th standard normal of a counter-based stream keyed by `key` (one key a filter step, drawn from the
/// seeded generator, so a run stays deterministic for its seed): the Irwin–Hall sum of the four bytes of a hash
/// of the Weyl sequence k·φ + key, scaled to unit variance. No state passes from one particle to the next and
/// all of it is 32-bit integer work, so the propagation loop vectorises (the ziggurat, one draw at a time from
/// the generator, cost five times as much in wasm). Its values lie on a lattice of 1/148 sigma and its tails
/// stop at ±3.45 sigma, which only trims the rarest particle moves.
#[inline(always)]
pub fn counter_normal(key: u32, k: u32) -> f32 {
    const PHI: u32 = 0x9e37_79b9; // 2³² / golden ratio, odd
    let h = hash32(k.wrapping_mul(PHI).wrapping_add(key));
    let sum = (h & 0xff) + ((h >> 8) & 0xff) + ((h >> 16) & 0xff) + (h >> 24);
    // Each byte: mean 127.5, variance (256² − 1)/12; four of them: variance (256² − 1)/3.
    // The sum is an integer below 2²⁴, so it converts to f32 exactly.
    const MEAN: f32 = 4.0 * 127.5;
    const INV_STD: f32 = 1.0 / 147.800_54; // 1 / sqrt((256² − 1) / 3)
    (sum as f32 - MEAN) * INV_STD
}

/// Turn the unit vector (c, s) by the small angle `a`, rad: (c, s) ← R(a)(c, s). For |a| < 0.5 rad the sine and
/// cosine come from their Taylor series to a⁵ and a⁶ (error below 2e-7 and 3e-8), else from `sin_cos`; then one
/// Newton step puts the vector back on the unit circle.
#[inline]
fn turn(c: f32, s: f32, a: f32) -> (f32, f32) {
    let (sa, ca) = if a.abs() < 0.5 {
        small_sin_cos(a)
    } else {
        a.sin_cos()
    };
    rotate_unit(c, s, sa, ca)
}

/// sin and cos of |a| < 0.5 rad by their Taylor series (see [`turn`]). Multiplications by the reciprocals: a
/// division in the particle loop costs as much as the rest of it.
#[inline(always)]
fn small_sin_cos(a: f32) -> (f32, f32) {
    let a2 = a * a;
    (
        a * (1.0 - a2 * (1.0 / 6.0) * (1.0 - a2 * (1.0 / 20.0))),
        1.0 - a2 * 0.5 * (1.0 - a2 * (1.0 / 12.0) * (1.0 - a2 * (1.0 / 30.0))),
    )
}

/// (c, s) turned by the angle of sine `sa` and cosine `ca`, then one Newton step back onto the unit circle.
#[inline(always)]
fn rotate_unit(c: f32, s: f32, sa: f32, ca: f32) -> (f32, f32) {
    let (c1, s1) = (c * ca - s * sa, s * ca + c * sa);
    let k = 1.5 - 0.5 * (c1 * c1 + s1 * s1);
    (c1 * k, s1 * k)
}

/// The noise of one filter step: its key into the counter-based normals, and the sigmas.
struct StepNoise {
    key: u32,
    /// Heading-change noise, 1-sigma, rad.
    heading_sigma_rad: f32,
    /// Step-length noise, 1-sigma, fraction of the step.
    length_sigma: f32,
}

impl StepNoise {
    /// Move every particle by its copy of the step: the heading offset random-walks, δ_i ← δ_i + σ_ψ·n₁, and the
    /// length scales by (1 + σ_l·n₂), with n₁, n₂ the particle's two counter normals. `SMALL`: every turn is
    /// below 0.5 rad, so the Taylor series replaces `sin_cos` and the loop has no branch.
    #[inline(always)]
    fn propagate<const SMALL: bool>(
        &self,
        [sx, sy]: [f32; 2],
        (heading_cos, heading_sin): (&mut [f32], &mut [f32]),
        (x_m, y_m): (&[f32], &[f32]),
        (new_x, new_y): (&mut [f32], &mut [f32]),
    ) {
        let n = heading_cos.len();
        let (heading_sin, x_m, y_m) = (&mut heading_sin[..n], &x_m[..n], &y_m[..n]);
        let (new_x, new_y) = (&mut new_x[..n], &mut new_y[..n]);
        for i in 0..n {
            let k = 2 * i as u32;
            let a = self.heading_sigma_rad * counter_normal(self.key, k);
            let scale = 1.0 + self.length_sigma * counter_normal(self.key, k + 1);
            let (sa, ca) = if SMALL { small_sin_cos(a) } else { a.sin_cos() };
            let (cs, sn) = rotate_unit(heading_cos[i], heading_sin[i], sa, ca);
            heading_cos[i] = cs;
            heading_sin[i] = sn;
            new_x[i] = x_m[i] + scale * (cs * sx - sn * sy);
            new_y[i] = y_m[i] + scale * (sn * sx + cs * sy);
        }
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepOutcome {
    /// Particles whose step crossed a wall.
    pub blocked: usize,
    /// Every particle was blocked: the step was rejected (the cloud stayed, its headings spread) instead of
    /// collapsing.
    pub all_blocked: bool,
    /// The position estimate (highest-potential particle), m.
    pub estimate_m: [f64; 2],
    /// Position covariance of the resampled cloud [xx, xy, yy], m².
    pub covariance_m2: [f64; 3],
    /// Particles after this step (changes only with `adaptive`).
    pub particles: usize,
}

impl StepOutcome {
    /// RMS distance of the cloud from its mean, sqrt(xx + yy), m: the position uncertainty in one number.
    pub fn spread_m(&self) -> f64 {
        (self.covariance_m2[0] + self.covariance_m2[2]).sqrt()
    }
}

impl Particles {
    /// Particles around a start position with its 1-sigma spread, m, and heading offsets of 1-sigma
    /// `heading_std_deg`; the settings are checked (at least one particle, finite spreads).
    pub fn new(
        start: [f64; 2],
        position_std_m: f64,
        heading_std_deg: f64,
        s: &ParticleSettings,
        rng: &mut impl Rng,
    ) -> Result<Self> {
        s.validate()?;
        if !start
            .iter()
            .chain(&[position_std_m, heading_std_deg])
            .all(|v| v.is_finite())
            || position_std_m < 0.0
            || heading_std_deg < 0.0
        {
            return Err(setting(
                "start",
                "the start position and its spreads must be finite (spreads zero or positive)",
            ));
        }
        let n = s.particles;
        let mut g = || rng.sample::<f64, _>(StandardNormal);
        let mut p = Self {
            x_m: Vec::with_capacity(n),
            y_m: Vec::with_capacity(n),
            heading_cos: Vec::with_capacity(n),
            heading_sin: Vec::with_capacity(n),
            crossed: Vec::with_capacity(n),
            crossing: CrossingScratch::default(),
            scratch: Default::default(),
            bins: BinBuffers::default(),
            parents: Vec::new(),
        };
        for _ in 0..n {
            p.x_m.push((start[0] + position_std_m * g()) as f32);
            p.y_m.push((start[1] + position_std_m * g()) as f32);
            let (sn, cs) = (heading_std_deg.to_radians() * g()).sin_cos();
            p.heading_cos.push(cs as f32);
            p.heading_sin.push(sn as f32);
        }
        Ok(p)
    }

    /// Each particle's normalised weight, 1/N: every step ends resampled, so the weights are always equal.
    pub fn weight(&self) -> f64 {
        1.0 / self.len() as f64
    }

    /// Heading offset of particle `i`, rad.
    pub fn heading_offset_rad(&self, i: usize) -> f64 {
        f64::from(self.heading_sin[i]).atan2(f64::from(self.heading_cos[i]))
    }

    /// Each particle's parent in the cloud before the last step (an index into it), or `None` when that step
    /// kept every particle (each is then its own parent). The smoother follows these back.
    pub fn parents(&self) -> Option<&[u32]> {
        (!self.parents.is_empty()).then_some(&self.parents[..])
    }

    /// Particles.
    pub fn len(&self) -> usize {
        self.x_m.len()
    }

    /// Never true for a cloud made by [`Particles::new`].
    pub fn is_empty(&self) -> bool {
        self.x_m.is_empty()
    }

    /// One step of the IMU (or IMU/US) track, as a displacement in the map frame: propagate with noise, weight
    /// by the walls, normalise, resample, and estimate by subtractive clustering.
    pub fn step(
        &mut self,
        step_in_map_m: [f64; 2],
        walls: &WallIndex,
        s: &ParticleSettings,
        rng: &mut impl Rng,
    ) -> StepOutcome {
        let n = self.len();
        let sh = s.heading_std_deg.to_radians();
        // The moved positions go to scratch; they replace the old ones unless every particle is blocked.
        let [new_x, new_y, ..] = &mut self.scratch;
        new_x.resize(n, 0.0);
        new_y.resize(n, 0.0);
        let noise = StepNoise {
            key: rng.random(),
            heading_sigma_rad: sh as f32,
            length_sigma: s.length_std as f32,
        };
        // Tails stop at ±3.45 sigma, so below 0.144 rad (8.3°) a sigma keeps every turn in the series' range.
        let propagate = if COUNTER_NORMAL_MAX * sh < 0.5 {
            StepNoise::propagate::<true>
        } else {
            StepNoise::propagate::<false>
        };
        propagate(
            &noise,
            step_in_map_m.map(|v| v as f32),
            (&mut self.heading_cos, &mut self.heading_sin),
            (&self.x_m, &self.y_m),
            (new_x, new_y),
        );
        // The wall tests, apart from the arithmetic above so that it vectorises.
        let blocked = walls.crosses_each(
            (&self.x_m, &self.y_m),
            (new_x, new_y),
            &mut self.crossed,
            &mut self.crossing,
        );
        let all_blocked = blocked == n && n > 0;
        if all_blocked {
            // Recovery: the map says this step cannot happen, so the IMU step is wrong (most often its
            // heading). The particles stay where they stood and their headings spread three times as fast, so
            // the next steps can find the way the walker really went. The estimate never passes a wall; a
            // plan missing a door holds the track back and shows as blocked steps.
            let key: u32 = rng.random();
            for (i, (c, sn)) in self
                .heading_cos
                .iter_mut()
                .zip(&mut self.heading_sin)
                .enumerate()
            {
                (*c, *sn) = turn(*c, *sn, 2.0 * sh as f32 * counter_normal(key, i as u32));
            }
        } else {
            std::mem::swap(&mut self.x_m, &mut self.scratch[0]);
            std::mem::swap(&mut self.y_m, &mut self.scratch[1]);
        }
        // The weights are equal after every resampling; a step with no particle through a wall (or with every
        // one, which is held back) leaves them equal.
        let reweighted = blocked > 0 && !all_blocked;
        let target = if s.adaptive {
            kld_particle_count(self, s)
        } else {
            n
        };
        // Systematic resampling of equal weights to the same count keeps every particle once: skipped.
        self.parents.clear();
        if reweighted || target != n {
            // §2.6: w = 1/(10000 N) through a wall, 1/N otherwise. The prior weights are equal, so relative to a
            // clear particle's, a blocked one weighs `wall_weight`; the resampling normalises by their sum.
            let through_w = if reweighted { s.wall_weight } else { 1.0 };
            self.resample_two_level(target, through_w, rng);
        }
        let k = cluster_for_cloud_with(&self.x_m, &self.y_m, s, &mut self.bins);
        StepOutcome {
            blocked,
            all_blocked,
            estimate_m: [f64::from(self.x_m[k]), f64::from(self.y_m[k])],
            covariance_m2: self.covariance_m2(),
            particles: self.len(),
        }
    }

    /// Position covariance [xx, xy, yy] of the (equally weighted) cloud, m²: the mean, then the centred sums,
    /// each in four independent lanes so that the sums are not one chain of dependent additions.
    pub fn covariance_m2(&self) -> [f64; 3] {
        const LANES: usize = 4;
        let n = self.len();
        let (x, y) = (&self.x_m[..n], &self.y_m[..n]);
        let whole = n / LANES * LANES;
        let mut sum = [[0.0f64; LANES]; 2];
        for i in (0..whole).step_by(LANES) {
            for j in 0..LANES {
                sum[0][j] += f64::from(x[i + j]);
                sum[1][j] += f64::from(y[i + j]);
            }
        }
        for i in whole..n {
            sum[0][0] += f64::from(x[i]);
            sum[1][0] += f64::from(y[i]);
        }
        let inv_n = 1.0 / n as f64;
        let [mx, my] = sum.map(|l| l.iter().sum::<f64>() * inv_n);
        let mut c = [[0.0f64; LANES]; 3];
        let mut take = |i: usize, j: usize| {
            let (dx, dy) = (f64::from(x[i]) - mx, f64::from(y[i]) - my);
            c[0][j] += dx * dx;
            c[1][j] += dx * dy;
            c[2][j] += dy * dy;
        };
        for i in (0..whole).step_by(LANES) {
            for j in 0..LANES {
                take(i + j, j);
            }
        }
        for i in whole..n {
            take(i, 0);
        }
        c.map(|l| l.iter().sum::<f64>() * inv_n)
    }

    /// Systematic (low-variance) resampling to `n` particles after a step: one uniform draw, n evenly spaced
    /// pointers over the cumulative weights. The weights before the step are equal (every step ends resampled),
    /// so each particle's weight relative to a clear one is `through_w` if its step crossed a wall, else 1: the
    /// scan reads the crossing flags and needs no weight array.
    fn resample_two_level(&mut self, n: usize, through_w: f64, rng: &mut impl Rng) {
        let crossed = &self.crossed[..self.len()];
        let m_in = crossed.len();
        let blocked = crossed.iter().filter(|&&c| c).count();
        let total = (m_in - blocked) as f64 + blocked as f64 * through_w;
        let weight_of = |i: usize| if crossed[i] { through_w } else { 1.0 };
        let du = total / n as f64;
        let u0: f64 = rng.random::<f64>() * du;
        // Each pointer's particle, copied at once into the four outputs.
        let [ox, oy, oc, os] = &mut self.scratch;
        for o in [&mut *ox, &mut *oy, &mut *oc, &mut *os] {
            o.clear();
            o.resize(n, 0.0);
        }
        let parents = &mut self.parents;
        parents.clear();
        parents.resize(n, 0);
        let (x, y) = (&self.x_m[..m_in], &self.y_m[..m_in]);
        let (hc, hs) = (&self.heading_cos[..m_in], &self.heading_sin[..m_in]);
        let mut c = weight_of(0);
        let mut i = 0;
        for (m, ((((ox, oy), oc), os), parent)) in ox
            .iter_mut()
            .zip(oy.iter_mut())
            .zip(oc.iter_mut())
            .zip(os.iter_mut())
            .zip(parents.iter_mut())
            .enumerate()
        {
            let u = u0 + m as f64 * du;
            while u > c && i + 1 < m_in {
                i += 1;
                c += weight_of(i);
            }
            (*ox, *oy, *oc, *os) = (x[i], y[i], hc[i], hs[i]);
            *parent = i as u32;
        }
        std::mem::swap(&mut self.x_m, &mut self.scratch[0]);
        std::mem::swap(&mut self.y_m, &mut self.scratch[1]);
        std::mem::swap(&mut self.heading_cos, &mut self.scratch[2]);
        std::mem::swap(&mut self.heading_sin, &mut self.scratch[3]);
    }
}

/// KLD sampling (Fox 2003), the adaptive count of ref. [22]: enough particles that the Kullback–Leibler
/// distance between the sample and the true posterior stays below ε with probability 1 − δ, given k occupied
/// bins of (x, y, heading). n = (k − 1)/(2ε) · (1 − 2/(9(k − 1)) + √(2/(9(k − 1))) z_{1−δ})³, between
/// `min_particles` and `particles`. Bins count the particles that keep their weight (not through a wall).
pub fn kld_particle_count(p: &Particles, s: &ParticleSettings) -> usize {
    let bin_h = s.kld_bin_deg.to_radians();
    let all_blocked = p.crossed.iter().all(|&c| c);
    let mut bins: Vec<(i64, i64, i64)> = (0..p.len())
        .filter(|&i| all_blocked || !p.crossed.get(i).copied().unwrap_or(false))
        .map(|i| {
            (
                (f64::from(p.x_m[i]) / s.kld_bin_m).floor() as i64,
                (f64::from(p.y_m[i]) / s.kld_bin_m).floor() as i64,
                (p.heading_offset_rad(i) / bin_h).floor() as i64,
            )
        })
        .collect();
    bins.sort_unstable();
    bins.dedup();
    let k = bins.len() as f64;
    let n = if k < 2.0 {
        0.0
    } else {
        let a = 2.0 / (9.0 * (k - 1.0));
        (k - 1.0) / (2.0 * s.kld_epsilon) * (1.0 - a + a.sqrt() * s.kld_z).powi(3)
    };
    (n.ceil() as usize).clamp(s.min_particles.min(s.particles), s.particles)
}

/// The filter's clustering of a cloud: the index of its highest-potential particle. Large clouds use the binned
/// potentials (cost independent of N²); small ones the neighbour search.
pub fn cluster_for_cloud_with(
    x: &[f32],
    y: &[f32],
    s: &ParticleSettings,
    bins: &mut BinBuffers,
) -> usize {
    if x.len() > 2000 {
        // The binning error (up to 0.24 per term at bins of r_a/10) dwarfs a 1e-3 truncation, which halves
        // the kernel against 1e-6.
        cluster_binned_with(
            x,
            y,
            s.cluster_radius_m,
            s.cluster_cutoff.max(1e-3),
            s.cluster_radius_m / 10.0,
            bins,
        )
    } else {
        cluster(x, y, s.cluster_radius_m, s.cluster_cutoff, s.grid_cell_m)
    }
}

/// Subtractive clustering (Chiu 1994), first centre: the particle of highest potential
/// P_i = Σ_j exp(−4 |x_i − x_j|² / r_a²). Neighbours further than R_c = r_a √(ln(1/ε) / 4) are left out, where
/// each term is below ε = `cutoff`; so every potential is under-estimated by less than N·ε. Neighbours are
/// found on a grid of `cell_m` (at least R_c).
pub fn cluster<T: Coord>(x: &[T], y: &[T], radius_m: f64, cutoff: f64, cell_m: f64) -> usize {
    let n = x.len();
    let (x, y) = (to_f64(x), to_f64(&y[..n]));
    if n == 0 {
        return 0;
    }
    let alpha = 4.0 / (radius_m * radius_m);
    let rc = radius_m * ((1.0 / cutoff).ln() / 4.0).sqrt();
    let cell = cell_m.max(rc);
    let (mut x0, mut y0) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        x0 = lesser(x0, x[i]);
        y0 = lesser(y0, y[i]);
    }
    let key = |i: usize| (((x[i] - x0) / cell) as i64, ((y[i] - y0) / cell) as i64);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<u32>> =
        std::collections::HashMap::new();
    for i in 0..n {
        grid.entry(key(i)).or_default().push(i as u32);
    }
    let rc2 = rc * rc;
    let (mut best, mut best_p) = (0, f64::NEG_INFINITY);
    for i in 0..n {
        let (cx, cy) = key(i);
        let mut p = 0.0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(list) = grid.get(&(cx + dx, cy + dy)) {
                    for &j in list {
                        let d2 = (x[i] - x[j as usize]).powi(2) + (y[i] - y[j as usize]).powi(2);
                        if d2 <= rc2 {
                            p += (-alpha * d2).exp();
                        }
                    }
                }
            }
        }
        if p > best_p {
            best_p = p;
            best = i;
        }
    }
    best
}

/// Subtractive clustering on a grid, for large clouds: particles are counted in square bins of `bin_m`, and a
/// bin's potential is the separable convolution of the counts with exp(−4 d²/r_a²) = exp(−4 dx²/r_a²) ·
/// exp(−4 dy²/r_a²), truncated where a factor drops below ε. The search is in two levels: the best bin of a
/// grid [`COARSE_FACTOR`] times coarser, then the best fine bin within one coarse bin of it. The particle
/// nearest that bin's centre is returned. Cost: N plus bins × kernel width / COARSE_FACTOR², independent of
/// N². A cloud that would need more than 2²² bins goes to the neighbour search, [`cluster`].
///
/// The fine potentials are those of the whole fine grid; the coarse level only picks where to look. A
/// test checks that this finds the best bin of the whole fine grid on split, wide and elongated clouds.
///
/// Error bound: moving both ends of a pair by at most half a bin diagonal changes a term by at most
/// √2 · bin · max|d/dd exp(−α d²)| = √2 · bin · √(2α/e), with α = 4/r_a²; with bin = r_a/10 (as in a filter
/// step) that is 0.24 per term at worst. The truncation adds less than ε per term.
pub fn cluster_binned<T: Coord>(x: &[T], y: &[T], radius_m: f64, cutoff: f64, bin_m: f64) -> usize {
    cluster_binned_with(x, y, radius_m, cutoff, bin_m, &mut BinBuffers::default())
}

/// Reusable buffers for [`cluster_binned_with`], so a filter step allocates nothing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BinBuffers {
    coarse_counts: Vec<f64>,
    coarse_kernel: Vec<f64>,
    bin_of: Vec<u32>,
    counts: Vec<f64>,
    along_x: Vec<f64>,
    potential: Vec<f64>,
    kernel: Vec<f64>,
}

/// [`cluster_binned`] with caller-owned buffers.
pub fn cluster_binned_with<T: Coord>(
    x: &[T],
    y: &[T],
    radius_m: f64,
    cutoff: f64,
    bin_m: f64,
    buf: &mut BinBuffers,
) -> usize {
    let n = x.len();
    if n == 0 {
        return 0;
    }
    let ((x0, x1), (y0, y1)) = (T::min_max(x), T::min_max(y));
    let inv = 1.0 / bin_m;
    let (cols, rows) = (
        ((x1 - x0) * inv) as usize + 1,
        ((y1 - y0) * inv) as usize + 1,
    );
    // A very wide cloud would need a huge grid: fall back to the neighbour search.
    if cols.saturating_mul(rows) > 1 << 22 {
        return cluster(x, y, radius_m, cutoff, radius_m);
    }
    let cells = cols * rows;
    // The bin of each particle, then the counts (a scatter, one at a time).
    let last = [(cols - 1) as u32, (rows - 1) as u32];
    T::bins((x, y), [x0, y0], inv, cols as u32, last, &mut buf.bin_of);
    buf.counts.clear();
    buf.counts.resize(cells, 0.0);
    for &k in &buf.bin_of {
        buf.counts[k as usize] += 1.0;
    }
    let alpha = 4.0 / (radius_m * radius_m);
    let reach = ((cutoff.recip().ln() / alpha).sqrt() * inv).ceil() as usize;
    // The kernel at offsets −reach..=reach bins.
    let kernel_at = |reach: usize, spacing_m: f64| {
        (0..=2 * reach)
            .map(move |k| (-alpha * (k.abs_diff(reach) as f64 * spacing_m).powi(2)).exp())
    };
    buf.kernel.clear();
    buf.kernel.extend(kernel_at(reach, bin_m));
    // First the best bin of a grid COARSE_FACTOR times coarser (its counts pooled from the fine ones)...
    let (ccols, crows) = (cols.div_ceil(COARSE_FACTOR), rows.div_ceil(COARSE_FACTOR));
    buf.coarse_counts.clear();
    buf.coarse_counts.resize(ccols * crows, 0.0);
    for (r, row) in buf.counts.chunks_exact(cols).enumerate() {
        let coarse_row = &mut buf.coarse_counts[(r / COARSE_FACTOR) * ccols..][..ccols];
        for (o, part) in coarse_row.iter_mut().zip(row.chunks(COARSE_FACTOR)) {
            *o += part.iter().sum::<f64>();
        }
    }
    buf.coarse_kernel.clear();
    buf.coarse_kernel.extend(kernel_at(
        reach.div_ceil(COARSE_FACTOR),
        bin_m * COARSE_FACTOR as f64,
    ));
    convolve_separable(
        &buf.coarse_counts,
        ccols,
        &buf.coarse_kernel,
        &mut buf.along_x,
        &mut buf.potential,
    );
    let best_coarse = best_occupied(
        &buf.potential,
        &buf.coarse_counts,
        0..crows,
        0..ccols,
        ccols,
    );
    // ... then the best fine bin within one coarse bin of it, from the fine counts.
    let (cc, cr) = (best_coarse % ccols, best_coarse / ccols);
    let window_cols = cc.saturating_sub(1) * COARSE_FACTOR..((cc + 2) * COARSE_FACTOR).min(cols);
    let window_rows = cr.saturating_sub(1) * COARSE_FACTOR..((cr + 2) * COARSE_FACTOR).min(rows);
    let best_bin = best_fine_bin(
        &buf.counts,
        cols,
        &buf.kernel,
        (window_rows, window_cols),
        &mut buf.along_x,
    );
    let (bc, br) = (best_bin % cols, best_bin / cols);
    let centre = [
        x0 + (bc as f64 + 0.5) * bin_m,
        y0 + (br as f64 + 0.5) * bin_m,
    ];
    let mut best = (usize::MAX, f64::INFINITY);
    for (i, &k) in buf.bin_of.iter().enumerate() {
        if k as usize == best_bin {
            let d = (x[i].into() - centre[0]).powi(2) + (y[i].into() - centre[1]).powi(2);
            if d < best.1 {
                best = (i, d);
            }
        }
    }
    best.0
}

/// [`cluster_binned_with`] searches a grid this many times coarser in each direction first, then the fine bins
/// within one coarse bin of the best coarse one.
pub const COARSE_FACTOR: usize = 3;

/// The potential of every bin of a grid of `counts` (rows of `cols`), by a separable convolution with the
/// kernel at offsets −reach..=reach bins: along x (each row), then along y (each column). Zero bins and rows
/// contribute nothing and are skipped; a bin's spread along a row is one contiguous multiply-add.
fn convolve_separable(
    counts: &[f64],
    cols: usize,
    kernel: &[f64],
    along_x: &mut Vec<f64>,
    potential: &mut Vec<f64>,
) {
    let (cells, reach) = (counts.len(), kernel.len() / 2);
    let rows = cells / cols;
    along_x.clear();
    along_x.resize(cells, 0.0);
    for (src, out) in counts
        .chunks_exact(cols)
        .zip(along_x.chunks_exact_mut(cols))
    {
        for (i, &v) in src.iter().enumerate() {
            if v == 0.0 {
                continue;
            }
            let lo = i.saturating_sub(reach);
            let hi = (i + reach).min(cols - 1);
            for (o, &k) in out[lo..=hi].iter_mut().zip(&kernel[lo + reach - i..]) {
                *o += v * k;
            }
        }
    }
    potential.clear();
    potential.resize(cells, 0.0);
    for r in 0..rows {
        let src = &along_x[r * cols..(r + 1) * cols];
        if src.iter().all(|&v| v == 0.0) {
            continue;
        }
        for rr in r.saturating_sub(reach)..=(r + reach).min(rows - 1) {
            let w = kernel[rr + reach - r];
            for (o, &v) in potential[rr * cols..(rr + 1) * cols].iter_mut().zip(src) {
                *o += w * v;
            }
        }
    }
}

/// The bin of highest potential among the occupied bins of the given rows and columns (the first in row order
/// on a tie). There is one if any bin there is occupied.
fn best_occupied(
    potential: &[f64],
    counts: &[f64],
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    stride: usize,
) -> usize {
    let mut best = (usize::MAX, f64::NEG_INFINITY);
    for r in rows {
        for c in cols.clone() {
            let k = r * stride + c;
            if counts[k] > 0.0 && potential[k] > best.1 {
                best = (k, potential[k]);
            }
        }
    }
    best.0
}

/// The fine bin of highest potential within `window` (rows, columns) of the grid of `counts` (rows of `cols`):
/// the potentials of the window's occupied bins alone, from every bin within the kernel's reach. The same
/// values as [`convolve_separable`] over the whole grid gives them, up to rounding.
fn best_fine_bin(
    counts: &[f64],
    cols: usize,
    kernel: &[f64],
    (window_rows, window_cols): (std::ops::Range<usize>, std::ops::Range<usize>),
    along_x: &mut Vec<f64>,
) -> usize {
    let (rows, reach) = (counts.len() / cols, kernel.len() / 2);
    let source_rows = window_rows.start.saturating_sub(reach)..(window_rows.end + reach).min(rows);
    let width = window_cols.len();
    // Along x, for the window's columns, in every row that reaches the window.
    along_x.clear();
    for r in source_rows.clone() {
        let row = &counts[r * cols..(r + 1) * cols];
        along_x.extend(window_cols.clone().map(|c| {
            let lo = c.saturating_sub(reach);
            let hi = (c + reach).min(cols - 1);
            row[lo..=hi]
                .iter()
                .zip(&kernel[lo + reach - c..])
                .map(|(&v, &k)| v * k)
                .sum::<f64>()
        }));
    }
    // Along y, for the window's occupied bins; the best of them (the first in row order on a tie).
    let mut best = (usize::MAX, f64::NEG_INFINITY);
    for r in window_rows {
        for (j, c) in window_cols.clone().enumerate() {
            if counts[r * cols + c] == 0.0 {
                continue;
            }
            let mut p = 0.0;
            for rr in r.saturating_sub(reach)..=(r + reach).min(rows - 1) {
                p += kernel[rr + reach - r] * along_x[(rr - source_rows.start) * width + j];
            }
            if p > best.1 {
                best = (r * cols + c, p);
            }
        }
    }
    best.0
}

/// The plain O(N²) potentials (the reference for [`cluster`]).
pub fn potentials_exact<T: Copy + Into<f64>>(x: &[T], y: &[T], radius_m: f64) -> Vec<f64> {
    let (x, y) = (to_f64(x), to_f64(y));
    let alpha = 4.0 / (radius_m * radius_m);
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .map(|j| (-alpha * ((x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2))).exp())
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn segment_intersections_are_exact() {
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        // Touching an end counts; parallel apart does not; collinear overlap does.
        assert!(segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 0.1],
            [1.0, 0.1]
        ));
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [3.0, 0.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [1.5, 0.0],
            [3.0, 0.0]
        ));
    }

    #[test]
    fn the_wall_index_agrees_with_testing_every_wall() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut plan = FloorPlan::default();
        for _ in 0..300 {
            let (x, y): (f64, f64) = (rng.random::<f64>() * 30.0, rng.random::<f64>() * 20.0);
            let a: f64 = rng.random::<f64>() * std::f64::consts::TAU;
            let l = 0.5 + 3.0 * rng.random::<f64>();
            plan.walls.push([x, y, x + l * a.cos(), y + l * a.sin()]);
        }
        let index = WallIndex::new(&plan, 1.0);
        let mut crossings = 0;
        for k in 0..20_000 {
            // Starts a little beyond the plan too (off the grid), and steps below, at and above one index
            // cell (the near-wall lists' reach), so every path of `crosses` is taken.
            let a = [
                rng.random::<f64>() * 34.0 - 2.0,
                rng.random::<f64>() * 24.0 - 2.0,
            ];
            let h: f64 = rng.random::<f64>() * std::f64::consts::TAU;
            let l = [0.3, 0.8, 1.0, 1.6][k % 4];
            let mut b = [a[0] + l * h.cos(), a[1] + l * h.sin()];
            if k % 50 == 0 {
                // A step ending exactly on a wall's end: touching counts.
                let w = plan.walls[k % plan.walls.len()];
                b = [w[0], w[1]];
            }
            let expected = index.crosses_any(a, b);
            crossings += expected as usize;
            assert_eq!(index.crosses(a, b), expected, "{a:?} -> {b:?}");
        }
        assert!(crossings > 2000, "only {crossings} crossing steps tested");
    }

    #[test]
    fn counter_normals_have_unit_variance_and_independent_streams() {
        let n = 400_000u32;
        let (mut sum, mut sum2, mut cross, mut lag, mut max) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
        let mut prev = 0.0;
        for k in 0..n {
            let (a, b) = (
                f64::from(counter_normal(17, k)),
                f64::from(counter_normal(18, k)),
            );
            sum += a;
            sum2 += a * a;
            cross += a * b;
            lag += a * prev;
            prev = a;
            max = max.max(a.abs());
        }
        let n = n as f64;
        // Standard errors: 1/√n = 0.0016 for the mean and the correlations, √(2/n)·… for the variance.
        assert!((sum / n).abs() < 0.01, "mean {}", sum / n);
        assert!((sum2 / n - 1.0).abs() < 0.01, "variance {}", sum2 / n);
        assert!(
            (cross / n).abs() < 0.01,
            "keys 17 and 18 correlate: {}",
            cross / n
        );
        assert!(
            (lag / n).abs() < 0.01,
            "successive draws correlate: {}",
            lag / n
        );
        assert!(max <= COUNTER_NORMAL_MAX && max > 3.0, "largest draw {max}");
    }

    // The check shared with the wasm tests (where the cell pass runs in SIMD).
    use crate as footpath;
    include!("../../../tests/common/walls.rs");

    #[test]
    fn the_batch_wall_test_agrees_with_testing_every_wall() {
        let crossings = check_batch_wall_test(4, 60, 2001);
        assert!(crossings > 5000, "only {crossings} crossing steps tested");
    }

    #[test]
    fn clustering_picks_the_exact_highest_potential_particle_of_a_split_cloud() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // 700 particles around (0, 0), 300 around (3, 0): the mean (0.9, 0) is in neither.
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for k in 0..1000 {
            let c = if k < 700 { 0.0 } else { 3.0 };
            x.push(c + 0.2 * rng.sample::<f64, _>(StandardNormal));
            y.push(0.2 * rng.sample::<f64, _>(StandardNormal));
        }
        let k = cluster(&x, &y, 0.5, 1e-6, 1.0);
        let exact = potentials_exact(&x, &y, 0.5);
        let best = exact.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        // The bound: each potential is under-estimated by less than N·ε = 1e-3.
        assert!(exact[k] >= best - 1000.0 * 1e-6, "{} vs {best}", exact[k]);
        assert!(
            x[k].abs() < 0.3,
            "the estimate {} lies in the bigger cloud",
            x[k]
        );
    }

    #[test]
    fn binned_clustering_finds_the_best_bin_of_the_whole_fine_grid() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let (radius, cutoff) = (0.5, 1e-3);
        let bin = radius / 10.0;
        for case in 0..12 {
            // Two clouds of 10,000 particles in all, their share, spreads and distance varying; some wide and
            // elongated, as a filter's cloud after a long corridor.
            let share = 0.5 + 0.04 * case as f64;
            let (sx, sy) = (0.1 + 0.1 * (case % 4) as f64, 0.1 + 0.4 * (case % 3) as f64);
            let apart = 0.5 * (case % 5) as f64;
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for k in 0..10_000 {
                let c = if (k as f64) < share * 10_000.0 {
                    0.0
                } else {
                    apart
                };
                x.push(5.0 + c + sx * rng.sample::<f64, _>(StandardNormal));
                y.push(-3.0 + sy * rng.sample::<f64, _>(StandardNormal));
            }
            let k = cluster_binned(&x, &y, radius, cutoff, bin);
            // The reference: every bin of the fine grid.
            let ((x0, x1), (y0, y1)) = (<f64 as Coord>::min_max(&x), <f64 as Coord>::min_max(&y));
            let (cols, rows) = (
                ((x1 - x0) / bin) as usize + 1,
                ((y1 - y0) / bin) as usize + 1,
            );
            let bin_of = |i: usize| {
                let c = (((x[i] - x0) / bin) as usize).min(cols - 1);
                let r = (((y[i] - y0) / bin) as usize).min(rows - 1);
                r * cols + c
            };
            let mut counts = vec![0.0; cols * rows];
            for i in 0..x.len() {
                counts[bin_of(i)] += 1.0;
            }
            let alpha = 4.0 / (radius * radius);
            let reach = ((cutoff.recip().ln() / alpha).sqrt() / bin).ceil() as usize;
            let kernel: Vec<f64> = (0..=2 * reach)
                .map(|j| (-alpha * (j.abs_diff(reach) as f64 * bin).powi(2)).exp())
                .collect();
            let (mut along, mut potential) = (Vec::new(), Vec::new());
            convolve_separable(&counts, cols, &kernel, &mut along, &mut potential);
            let best = best_occupied(&potential, &counts, 0..rows, 0..cols, cols);
            let chosen = potential[bin_of(k)];
            assert!(
                chosen >= potential[best] * (1.0 - 1e-12),
                "case {case}: the chosen bin's potential {chosen} is below the best, {}",
                potential[best]
            );
            if apart >= 1.0 && share >= 0.6 {
                assert!(
                    (x[k] - 5.0).abs() < apart / 2.0,
                    "case {case}: the estimate {} is not in the larger cloud",
                    x[k]
                );
            }
        }
    }

    #[test]
    fn particles_stay_out_of_walls_and_survive_when_all_are_blocked() {
        // A corridor 1 m wide along x; the steps point into the north wall after a few.
        let plan = FloorPlan {
            walls: vec![[-1.0, -0.5, 20.0, -0.5], [-1.0, 0.5, 20.0, 0.5]],
            ..Default::default()
        };
        let index = WallIndex::new(&plan, 1.0);
        let s = ParticleSettings::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut p = Particles::new([0.0, 0.0], 0.1, 2.0, &s, &mut rng).unwrap();
        let none = ParticleSettings {
            particles: 0,
            ..Default::default()
        };
        assert!(Particles::new([0.0, 0.0], 0.1, 2.0, &none, &mut rng)
            .unwrap_err()
            .to_string()
            .contains("particles.particles"));
        for _ in 0..10 {
            let o = p.step([0.7, 0.0], &index, &s, &mut rng);
            assert!(o.estimate_m[1].abs() < 0.5);
        }
        let inside = p.y_m.iter().filter(|y| y.abs() < 0.5).count();
        assert!(inside as f64 > 0.95 * s.particles as f64, "{inside} inside");
        // Straight into the wall: every particle blocked; the cloud stays, no NaN, no collapse.
        let before = p.y_m.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
        let o = p.step([0.0, 3.0], &index, &s, &mut rng);
        assert!(o.all_blocked);
        assert!(p.y_m.iter().cloned().fold(f32::NEG_INFINITY, f32::max) <= before);
        assert!(p.weight().is_finite() && p.x_m.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn kld_sampling_shrinks_a_tight_cloud_and_keeps_a_wide_one() {
        let s = ParticleSettings {
            particles: 5000,
            adaptive: true,
            ..Default::default()
        };
        let walls = WallIndex::new(&FloorPlan::default(), 1.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut tight = Particles::new([0.0, 0.0], 0.01, 0.1, &s, &mut rng).unwrap();
        let o = tight.step([0.5, 0.0], &walls, &s, &mut rng);
        assert!(
            o.particles < 1000,
            "{} particles for a 1 cm cloud",
            o.particles
        );
        assert!(o.particles >= s.min_particles);
        let mut wide = Particles::new([0.0, 0.0], 2.0, 30.0, &s, &mut rng).unwrap();
        let o = wide.step([0.5, 0.0], &walls, &s, &mut rng);
        assert_eq!(o.particles, 5000, "a 2 m cloud keeps the maximum");
        assert!(
            (o.spread_m() - 2.0 * 2f64.sqrt()).abs() < 0.2,
            "{}",
            o.spread_m()
        );
    }
}
