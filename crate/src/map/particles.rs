//! The map-constrained particle filter of the IUP system (§2.6): particles move by each step (length and heading
//! change), a step that crosses a wall keeps 1/(10000·N_p) of the weight, the others 1/N_p; then normalise and
//! resample (systematic). The position is the particle of highest potential under subtractive clustering
//! (Chiu 1994), not the mean, so a split cloud does not put the user inside a wall.
use super::FloorPlan;
use crate::error::setting;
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
    /// Step-length noise, 1-sigma, fraction of the step.
    pub length_std: f64,
    /// Heading-change noise per step, 1-sigma, deg.
    pub heading_std_deg: f64,
    /// Start position spread, 1-sigma, m.
    pub start_std_m: f64,
    /// Start heading spread, 1-sigma, deg.
    pub start_heading_std_deg: f64,
    /// Weight factor of a step through a wall (§2.6: 1/10000).
    pub wall_weight: f64,
    /// Subtractive clustering radius r_a, m (potential exp(−4 d² / r_a²)).
    pub cluster_radius_m: f64,
    /// Neighbours whose potential term is below this are left out (bounds the error, see `cluster`).
    pub cluster_cutoff: f64,
    /// Cell size of the wall index, m.
    pub grid_cell_m: f64,
}

impl Default for ParticleSettings {
    fn default() -> Self {
        Self {
            particles: 1000,
            length_std: 0.05,
            heading_std_deg: 2.0,
            start_std_m: 0.1,
            start_heading_std_deg: 2.0,
            wall_weight: 1e-4,
            cluster_radius_m: 0.5,
            cluster_cutoff: 1e-6,
            grid_cell_m: 1.0,
        }
    }
}

impl ParticleSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        if !(1..=1_000_000).contains(&self.particles) {
            return Err(setting("particles.particles", "must be 1 to 1,000,000"));
        }
        for (name, v) in [
            ("length_std", self.length_std),
            ("heading_std_deg", self.heading_std_deg),
            ("start_std_m", self.start_std_m),
            ("start_heading_std_deg", self.start_heading_std_deg),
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
    cell: f64,
    cols: usize,
    rows: usize,
    cells: Vec<Vec<u32>>,
}

/// Exact test: do segments ab and cd intersect (touching counts)?
pub fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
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
        let mut index = Self {
            walls,
            origin: lo,
            cell: cell_m,
            cols,
            rows,
            cells: vec![Vec::new(); cols * rows],
        };
        for (k, w) in index.walls.clone().iter().enumerate() {
            let (c0, r0) = index.cell_of([w[0].min(w[2]), w[1].min(w[3])]);
            let (c1, r1) = index.cell_of([w[0].max(w[2]), w[1].max(w[3])]);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    index.cells[r * cols + c].push(k as u32);
                }
            }
        }
        index
    }

    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let c = ((p[0] - self.origin[0]) / self.cell)
            .floor()
            .clamp(0.0, (self.cols - 1) as f64) as usize;
        let r = ((p[1] - self.origin[1]) / self.cell)
            .floor()
            .clamp(0.0, (self.rows - 1) as f64) as usize;
        (c, r)
    }

    /// Does the step from `a` to `b` cross a wall? Tests the walls of every cell in the step's bounding box
    /// (a step is shorter than a cell, so that is a handful of cells).
    pub fn crosses(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (c0, r0) = self.cell_of([a[0].min(b[0]), a[1].min(b[1])]);
        let (c1, r1) = self.cell_of([a[0].max(b[0]), a[1].max(b[1])]);
        for r in r0..=r1 {
            for c in c0..=c1 {
                for &k in &self.cells[r * self.cols + c] {
                    let w = self.walls[k as usize];
                    if segments_intersect(a, b, [w[0], w[1]], [w[2], w[3]]) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// The plain test over every wall (the reference for the index).
    pub fn crosses_any(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        self.walls
            .iter()
            .any(|w| segments_intersect(a, b, [w[0], w[1]], [w[2], w[3]]))
    }
}

/// The particle cloud, struct-of-arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct Particles {
    /// Positions x, m.
    pub x_m: Vec<f64>,
    /// Positions y, m.
    pub y_m: Vec<f64>,
    /// Headings, rad.
    pub heading_rad: Vec<f64>,
    /// Normalised weights.
    pub weight: Vec<f64>,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepOutcome {
    /// Particles whose step crossed a wall.
    pub blocked: usize,
    /// Every particle was blocked: the step was taken without the map (recovery) instead of collapsing.
    pub all_blocked: bool,
    /// The position estimate (highest-potential particle), m.
    pub estimate_m: [f64; 2],
}

impl Particles {
    /// Particles around a start pose; the settings are checked (at least one particle, finite spreads).
    pub fn new(
        start: [f64; 2],
        heading_rad: f64,
        s: &ParticleSettings,
        rng: &mut impl Rng,
    ) -> Result<Self> {
        s.validate()?;
        if !(start.iter().all(|v| v.is_finite()) && heading_rad.is_finite()) {
            return Err(setting("particles.start", "the start pose must be finite"));
        }
        let n = s.particles;
        let mut g = || rng.sample::<f64, _>(StandardNormal);
        let mut p = Self {
            x_m: Vec::with_capacity(n),
            y_m: Vec::with_capacity(n),
            heading_rad: Vec::with_capacity(n),
            weight: vec![1.0 / n as f64; n],
        };
        for _ in 0..n {
            p.x_m.push(start[0] + s.start_std_m * g());
            p.y_m.push(start[1] + s.start_std_m * g());
            p.heading_rad
                .push(heading_rad + s.start_heading_std_deg.to_radians() * g());
        }
        Ok(p)
    }

    /// One step: propagate by (length, heading change) with noise, weight by the walls, normalise, resample,
    /// and estimate by subtractive clustering.
    pub fn step(
        &mut self,
        length_m: f64,
        heading_change_rad: f64,
        walls: &WallIndex,
        s: &ParticleSettings,
        rng: &mut impl Rng,
    ) -> StepOutcome {
        let n = self.x_m.len();
        let mut crossed = Vec::with_capacity(n);
        let sh = s.heading_std_deg.to_radians();
        for i in 0..n {
            let h = self.heading_rad[i]
                + heading_change_rad
                + sh * rng.sample::<f64, _>(StandardNormal);
            let l = length_m * (1.0 + s.length_std * rng.sample::<f64, _>(StandardNormal));
            let (sn, cs) = h.sin_cos();
            let (x, y) = (self.x_m[i] + l * cs, self.y_m[i] + l * sn);
            crossed.push(walls.crosses([self.x_m[i], self.y_m[i]], [x, y]));
            self.heading_rad[i] = h;
            self.x_m[i] = x;
            self.y_m[i] = y;
        }
        let blocked = crossed.iter().filter(|&&c| c).count();
        let all_blocked = blocked == n;
        // §2.6: w = 1/(10000 N) through a wall, 1/N otherwise; when every particle is blocked the map gives no
        // information this step, so the weights stay uniform rather than collapsing.
        for (weight, &through) in self.weight.iter_mut().zip(&crossed) {
            let w = if through && !all_blocked {
                s.wall_weight
            } else {
                1.0
            };
            *weight *= w / n as f64;
        }
        let total: f64 = self.weight.iter().sum();
        for w in &mut self.weight {
            *w /= total;
        }
        self.resample_systematic(rng);
        // Large clouds: the binned potentials (cost independent of N²); small ones: the neighbour search.
        let k = if n > 2000 {
            cluster_binned(
                &self.x_m,
                &self.y_m,
                s.cluster_radius_m,
                s.cluster_cutoff,
                s.cluster_radius_m / 20.0,
            )
        } else {
            cluster(
                &self.x_m,
                &self.y_m,
                s.cluster_radius_m,
                s.cluster_cutoff,
                s.grid_cell_m,
            )
        };
        StepOutcome {
            blocked,
            all_blocked,
            estimate_m: [self.x_m[k], self.y_m[k]],
        }
    }

    /// Systematic (low-variance) resampling: one uniform draw, N evenly spaced pointers.
    pub fn resample_systematic(&mut self, rng: &mut impl Rng) {
        let n = self.weight.len();
        let u0: f64 = rng.random::<f64>() / n as f64;
        let (mut x, mut y, mut h) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let mut c = self.weight[0];
        let mut i = 0;
        for m in 0..n {
            let u = u0 + m as f64 / n as f64;
            while u > c && i + 1 < n {
                i += 1;
                c += self.weight[i];
            }
            x.push(self.x_m[i]);
            y.push(self.y_m[i]);
            h.push(self.heading_rad[i]);
        }
        self.x_m = x;
        self.y_m = y;
        self.heading_rad = h;
        self.weight = vec![1.0 / n as f64; n];
    }
}

/// Subtractive clustering (Chiu 1994), first centre: the particle of highest potential
/// P_i = Σ_j exp(−4 |x_i − x_j|² / r_a²). Neighbours further than R_c = r_a √(ln(1/ε) / 4) are left out, where
/// each term is below ε = `cutoff`; so every potential is under-estimated by less than N·ε. Neighbours are
/// found on a grid of `cell_m` (at least R_c).
pub fn cluster(x: &[f64], y: &[f64], radius_m: f64, cutoff: f64, cell_m: f64) -> usize {
    let n = x.len();
    if n == 0 {
        return 0;
    }
    let alpha = 4.0 / (radius_m * radius_m);
    let rc = radius_m * ((1.0 / cutoff).ln() / 4.0).sqrt();
    let cell = cell_m.max(rc);
    let (mut x0, mut y0) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        x0 = x0.min(x[i]);
        y0 = y0.min(y[i]);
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

/// Subtractive clustering on a grid, for large clouds: particles are counted in square bins of
/// `bin_m`, and the potential of every bin comes from a separable convolution of the counts with
/// exp(−4 d²/r_a²) = exp(−4 dx²/r_a²) · exp(−4 dy²/r_a²), truncated where a factor drops below ε. The particle
/// nearest the best bin's centre is returned. Cost: bins × kernel width, independent of N². Bins grow when
/// the cloud is wider than 255 of them.
///
/// Error bound: moving both ends of a pair by at most half a bin diagonal changes a term by at most
/// √2 · bin · max|d/dd exp(−α d²)| = √2 · bin · √(2α/e), with α = 4/r_a²; with bin = r_a/20 that is 0.12 per
/// term at worst. The truncation adds less than ε per term.
pub fn cluster_binned(x: &[f64], y: &[f64], radius_m: f64, cutoff: f64, bin_m: f64) -> usize {
    let n = x.len();
    if n == 0 {
        return 0;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for i in 0..n {
        x0 = x0.min(x[i]);
        y0 = y0.min(y[i]);
        x1 = x1.max(x[i]);
        y1 = y1.max(y[i]);
    }
    // A very wide cloud would need a huge grid: fall back to the neighbour search.
    let (cols, rows) = (
        ((x1 - x0) / bin_m) as usize + 1,
        ((y1 - y0) / bin_m) as usize + 1,
    );
    if cols.saturating_mul(rows) > 1 << 22 {
        return cluster(x, y, radius_m, cutoff, radius_m);
    }
    let mut counts = vec![0.0f64; cols * rows];
    let bin = |i: usize| {
        (
            ((x[i] - x0) / bin_m) as usize,
            ((y[i] - y0) / bin_m) as usize,
        )
    };
    for i in 0..n {
        let (c, r) = bin(i);
        counts[r * cols + c] += 1.0;
    }
    let alpha = 4.0 / (radius_m * radius_m);
    let reach = ((cutoff.recip().ln() / alpha).sqrt() / bin_m).ceil() as usize;
    let kernel: Vec<f64> = (0..=reach)
        .map(|k| (-alpha * (k as f64 * bin_m).powi(2)).exp())
        .collect();
    let convolve = |src: &[f64], len: usize, stride: usize, count: usize, step: usize| {
        let mut out = vec![0.0; src.len()];
        for line in 0..count {
            let base = line * step;
            for i in 0..len {
                let v = src[base + i * stride];
                if v == 0.0 {
                    continue;
                }
                let lo = i.saturating_sub(reach);
                let hi = (i + reach).min(len - 1);
                for j in lo..=hi {
                    out[base + j * stride] += v * kernel[i.abs_diff(j)];
                }
            }
        }
        out
    };
    // Along x (each row), then along y (each column).
    let along_x = convolve(&counts, cols, 1, rows, cols);
    let potential = convolve(&along_x, rows, cols, cols, 1);
    let best_bin = (0..potential.len())
        .filter(|&k| counts[k] > 0.0)
        .max_by(|&a, &b| potential[a].total_cmp(&potential[b]))
        .expect("a particle");
    let (bc, br) = (best_bin % cols, best_bin / cols);
    let centre = [
        x0 + (bc as f64 + 0.5) * bin_m,
        y0 + (br as f64 + 0.5) * bin_m,
    ];
    (0..n)
        .filter(|&i| bin(i) == (bc, br))
        .min_by(|&a, &b| {
            let d = |i: usize| (x[i] - centre[0]).powi(2) + (y[i] - centre[1]).powi(2);
            d(a).total_cmp(&d(b))
        })
        .expect("the best bin has a particle")
}

/// The plain O(N²) potentials (the reference for [`cluster`]).
pub fn potentials_exact(x: &[f64], y: &[f64], radius_m: f64) -> Vec<f64> {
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
        for _ in 0..5000 {
            let a = [rng.random::<f64>() * 30.0, rng.random::<f64>() * 20.0];
            let h: f64 = rng.random::<f64>() * std::f64::consts::TAU;
            let b = [a[0] + 0.8 * h.cos(), a[1] + 0.8 * h.sin()];
            assert_eq!(
                index.crosses(a, b),
                index.crosses_any(a, b),
                "{a:?} -> {b:?}"
            );
        }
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
    fn particles_stay_out_of_walls_and_survive_when_all_are_blocked() {
        // A corridor 1 m wide along x; the steps point into the north wall after a few.
        let plan = FloorPlan {
            walls: vec![[-1.0, -0.5, 20.0, -0.5], [-1.0, 0.5, 20.0, 0.5]],
            landmarks: vec![],
        };
        let index = WallIndex::new(&plan, 1.0);
        let s = ParticleSettings::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut p = Particles::new([0.0, 0.0], 0.0, &s, &mut rng).unwrap();
        let none = ParticleSettings {
            particles: 0,
            ..Default::default()
        };
        assert!(Particles::new([0.0, 0.0], 0.0, &none, &mut rng)
            .unwrap_err()
            .to_string()
            .contains("particles.particles"));
        for _ in 0..10 {
            let o = p.step(0.7, 0.0, &index, &s, &mut rng);
            assert!(o.estimate_m[1].abs() < 0.5);
        }
        let inside = p.y_m.iter().filter(|y| y.abs() < 0.5).count();
        assert!(inside as f64 > 0.95 * s.particles as f64, "{inside} inside");
        // Straight into the wall: every particle blocked; no NaN, no collapse.
        let o = p.step(3.0, std::f64::consts::FRAC_PI_2, &index, &s, &mut rng);
        assert!(o.all_blocked);
        assert!(p.weight.iter().all(|w| w.is_finite()) && p.x_m.iter().all(|v| v.is_finite()));
    }
}
