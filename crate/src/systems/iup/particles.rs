//! The map-constrained particle filter of the IUP system (§2.6): particles move by each step (length and heading
//! change), a step that crosses a wall keeps 1/(10000·N_p) of the weight, the others 1/N_p; then normalise and
//! resample (systematic). The position is the particle of highest potential under subtractive clustering
//! (Chiu 1994), not the mean, so a split cloud does not put the user inside a wall.
use super::clustering::*;
use super::particle_settings::*;
use super::walls::*;
use crate::error::setting;
use crate::Result;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::Serialize;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::iup::coords::Coord;
    use crate::systems::iup::plan::FloorPlan;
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
