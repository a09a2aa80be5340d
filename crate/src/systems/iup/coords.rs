//! The coordinates the clustering and the wall index read, and their two passes over every particle (bins,
//! least and greatest), with a wasm SIMD form for f32 that gives the same results.

/// min and max of two finite numbers by comparison: `f64::min`/`max` become calls to `fmin`/`fmax` in wasm
/// (their NaN rules differ from wasm's instructions), a tenth of a filter step there. Positions are finite.
#[inline]
pub(super) fn lesser(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline]
pub(super) fn greater(a: f64, b: f64) -> f64 {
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
pub(super) mod simd {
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
pub(super) fn bins_scalar<T: Copy + Into<f64>>(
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
pub(super) fn min_max_lanes<T: Copy + Into<f64>>(v: &[T]) -> (f64, f64) {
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
pub(super) fn to_f64<T: Copy + Into<f64>>(v: &[T]) -> Vec<f64> {
    v.iter().map(|&x| x.into()).collect()
}
