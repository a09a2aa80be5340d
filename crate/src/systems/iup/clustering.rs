//! Subtractive clustering (Chiu 1994) of a particle cloud: the particle of highest potential, exactly by a
//! neighbour search on small clouds, or from binned potentials on large ones.
use super::coords::*;
use super::particle_settings::ParticleSettings;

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
pub(super) fn convolve_separable(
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
pub(super) fn best_occupied(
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
pub(super) fn best_fine_bin(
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
