//! The covariance the filter reports: the error covariance of its estimate when the gyro bias is less known
//! and less stable than its gain assumes (a consider covariance, the covariance analysis of a filter whose gain
//! leaves errors out; Maybeck 1979, vol. 1, ch. 6). The gain, and so every estimate, stays the filter's own;
//! only the uncertainty the filter states (the trajectory's σ, its 95 % regions) comes from here.
//!
//! Why: the gain's tight gyro-bias prior keeps stance motion out of the bias (docs/RESULTS.md lists the looser
//! ones tried), but it also makes the filter claim a heading, and so a position, far better than it has. Here
//! P_c starts with the honest bias prior, gains the honest bias walk, and is carried through every step and
//! every update with the filter's own transition and gain:
//! P_c⁺ = Φ P_c Φᵀ + Q_c at a prediction, P_c⁺ = (I − K H) P_c (I − K H)ᵀ + K R Kᵀ at an update (Joseph form,
//! right for any gain K).
// Block indices read like the equations (P[i][j]); iterator forms would hide them.
#![allow(clippy::needless_range_loop)]
use super::state::B_GYRO_BIAS;
use nalgebra::{DMatrix, Matrix3};

/// 15x15 covariance as 5x5 blocks of 3x3 (as [`super::ekf::Blocks`]).
pub type Blocks = [[Matrix3<f64>; 5]; 5];

/// The reported covariance and what it adds to the gain's model.
#[derive(Debug, Clone)]
pub struct ConsiderCovariance {
    /// P_c.
    pub p: Blocks,
    /// Gyro-bias walk variance rate added to the gain's, (rad/s)²/s.
    pub extra_gyro_bias_walk_var: f64,
}

impl ConsiderCovariance {
    /// P_c from the gain's initial P: the gyro-bias block at least `gyro_bias_std_radps`² per axis.
    pub fn new(
        p: &Blocks,
        gyro_bias_std_radps: f64,
        gyro_bias_walk_std: f64,
        walk_std: f64,
    ) -> Self {
        let mut p = *p;
        for k in 0..3 {
            let v = &mut p[B_GYRO_BIAS][B_GYRO_BIAS][(k, k)];
            *v = v.max(gyro_bias_std_radps.powi(2));
        }
        Self {
            p,
            extra_gyro_bias_walk_var: (gyro_bias_walk_std.powi(2) - walk_std.powi(2)).max(0.0),
        }
    }

    /// After a propagation over `dt_s` (the transitions applied by the caller): the extra bias walk.
    pub fn add_walk(&mut self, dt_s: f64) {
        self.p[B_GYRO_BIAS][B_GYRO_BIAS] +=
            Matrix3::from_diagonal_element(self.extra_gyro_bias_walk_var * dt_s);
    }

    /// An update of block `b` with gain blocks `k` (3x3 each), measurement rows `h` on block b (3x3; a scalar
    /// update uses its first row) and noise `r`: M = P_c − K H P_c, P_c⁺ = M − M Hᵀ Kᵀ + K R Kᵀ.
    pub fn update(&mut self, b: usize, k: &[Matrix3<f64>; 5], h: &Matrix3<f64>, r: &Matrix3<f64>) {
        let p = &mut self.p;
        // M = (I − K H) P_c: row block i loses K_i H P_c[b][j]; every row reads the old row b.
        let hp: [Matrix3<f64>; 5] = std::array::from_fn(|j| h * p[b][j]);
        for i in 0..5 {
            for j in 0..5 {
                p[i][j] -= k[i] * hp[j];
            }
        }
        // P_c⁺ = M (I − K H)ᵀ + K R Kᵀ: column block j loses M[i][b] Hᵀ K_jᵀ.
        let mh: [Matrix3<f64>; 5] = std::array::from_fn(|i| p[i][b] * h.transpose());
        for i in 0..5 {
            for j in 0..5 {
                p[i][j] += -mh[i] * k[j].transpose() + k[i] * r * k[j].transpose();
            }
        }
        symmetrise(p);
    }

    /// A dense update (rows `h`, m x 15, gain `k`, 15 x m, noise `r`): the Joseph form on the dense P_c.
    pub fn dense_update(&mut self, h: &DMatrix<f64>, k: &DMatrix<f64>, r: &DMatrix<f64>) {
        let n = 15;
        let p = DMatrix::from_fn(n, n, |r, c| self.p[r / 3][c / 3][(r % 3, c % 3)]);
        let a = DMatrix::identity(n, n) - k * h;
        let q = &a * p * a.transpose() + k * r * k.transpose();
        for (r, c) in (0..n).flat_map(|r| (0..n).map(move |c| (r, c))) {
            self.p[r / 3][c / 3][(r % 3, c % 3)] = 0.5 * (q[(r, c)] + q[(c, r)]);
        }
    }
}

/// P = ½ (P + Pᵀ), block by block.
fn symmetrise(p: &mut Blocks) {
    for i in 0..5 {
        for j in i..5 {
            let m = (p[i][j] + p[j][i].transpose()) * 0.5;
            p[i][j] = m;
            p[j][i] = m.transpose();
        }
    }
}

/// The stride-scale term of the reported position covariance (xx, xy, yy, m²), for a walk now `displacement_xy_m`
/// from its start. Strides all off by the fraction s put the walk off by s d along its horizontal
/// displacement d; with s ~ N(0, σ²), σ = `ekf.consider_stride_scale_std`, independent of the errors P_c holds,
/// the position covariance gains σ² d dᵀ. Only the reported covariance takes it: the gain leaves it out.
pub fn stride_scale_cov_m2(displacement_xy_m: [f64; 2], scale_std: f64) -> [f64; 3] {
    let [dx, dy] = displacement_xy_m;
    let v = scale_std * scale_std;
    // σ² d dᵀ
    [v * dx * dx, v * dx * dy, v * dy * dy]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::ins::ekf::test_support::{nav, random_spd};
    use crate::estimator::ins::state::{ATT, B_VEL, GYRO_BIAS, N};
    use crate::estimator::ins::{EkfSettings, ErrorStateEkf};
    use nalgebra::{SMatrix, Vector3};

    fn blocks(p: &SMatrix<f64, N, N>) -> Blocks {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| p.fixed_view::<3, 3>(3 * i, 3 * j).into_owned())
        })
    }

    fn dense(p: &Blocks) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|r, c| p[r / 3][c / 3][(r % 3, c % 3)])
    }

    #[test]
    fn the_block_update_is_the_dense_joseph_form_for_any_gain() {
        let p = random_spd(7);
        let k_dense = random_spd(8).fixed_view::<N, 3>(0, 4).into_owned();
        let h_block = random_spd(9).fixed_view::<3, 3>(0, 0).into_owned();
        let r = random_spd(10).fixed_view::<3, 3>(3, 3).into_owned();
        let b = B_VEL;
        let mut c = ConsiderCovariance::new(&blocks(&p), 0.0, 0.0, 0.0);
        let k: [Matrix3<f64>; 5] =
            std::array::from_fn(|i| k_dense.fixed_view::<3, 3>(3 * i, 0).into_owned());
        c.update(b, &k, &h_block, &r);
        // H: h_block on block b's columns.
        let mut h = SMatrix::<f64, 3, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, 3 * b).copy_from(&h_block);
        let a = SMatrix::<f64, N, N>::identity() - k_dense * h;
        let want = a * p * a.transpose() + k_dense * r * k_dense.transpose();
        let diff = (dense(&c.p) - want).abs().max();
        assert!(diff < 1e-13, "max diff {diff}");
    }

    #[test]
    fn the_reported_covariance_holds_the_gains_and_grows_with_the_honest_bias_prior() {
        let gain = EkfSettings {
            consider_gyro_bias_std_dps: 0.0,
            ..EkfSettings::default()
        };
        let honest = EkfSettings {
            consider_gyro_bias_std_dps: 0.3,
            ..EkfSettings::default()
        };
        let run = |s: &EkfSettings| {
            let mut ekf = ErrorStateEkf::new(s);
            let mut x = nav();
            // Turning strides: 0.5 s of swing, then a ZUPT, eight times.
            for k in 0..800 {
                let gyro = Vector3::new(0.2, -0.1, if k % 100 < 50 { 1.5 } else { 0.0 });
                let accel = Vector3::new(0.3, 0.1, 9.81);
                let lin = x.propagate(&accel, &gyro, 0.01, 9.80665);
                ekf.predict(&lin);
                if k % 100 == 99 {
                    let y = -x.vel_in_nav_mps;
                    ekf.update_block(&mut x, B_VEL, &y, &Matrix3::from_diagonal_element(1e-4));
                }
            }
            let (p, pc) = (ekf.covariance(), ekf.reported_covariance());
            (p, pc)
        };
        let (p, pc) = run(&gain);
        assert_eq!(p, pc, "without a consider prior the report is the gain's P");
        let (p2, pc2) = run(&honest);
        assert_eq!(p, p2, "the gain's P does not see the consider prior");
        let extra = pc2 - p2;
        let min_eig = extra.symmetric_eigenvalues().min();
        assert!(
            min_eig > -1e-12,
            "P_c − P is positive semi-definite: {min_eig}"
        );
        let yaw = |m: &SMatrix<f64, N, N>| m[(ATT.start + 2, ATT.start + 2)];
        assert!(yaw(&pc2) > 10.0 * yaw(&p2), "{} vs {}", yaw(&pc2), yaw(&p2));
        assert!(pc2[(GYRO_BIAS.start, GYRO_BIAS.start)] > p2[(GYRO_BIAS.start, GYRO_BIAS.start)]);
    }

    #[test]
    fn the_stride_scale_term_is_the_spread_of_a_scaled_walk() {
        // Walks scaled about their start by 1 + s, s drawn from ±σ (two points, mean 0, variance σ²), end
        // at (1 + s) d: their sample covariance about d is σ² d dᵀ, along d only.
        let (d, std) = ([3.0, -4.0], 0.025);
        let ends: Vec<[f64; 2]> = [-std, std]
            .iter()
            .map(|s| [(1.0 + s) * d[0], (1.0 + s) * d[1]])
            .collect();
        let cov = |a: usize, b: usize| {
            ends.iter()
                .map(|e| (e[a] - d[a]) * (e[b] - d[b]))
                .sum::<f64>()
                / ends.len() as f64
        };
        let [xx, xy, yy] = super::stride_scale_cov_m2(d, std);
        for (got, want) in [(xx, cov(0, 0)), (xy, cov(0, 1)), (yy, cov(1, 1))] {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
        // Along d: σ² |d|² (|d| = 5 m, so σ = 0.125 m); across d: nothing.
        let across = [4.0 / 5.0, 3.0 / 5.0];
        let quad = |u: [f64; 2]| xx * u[0] * u[0] + 2.0 * xy * u[0] * u[1] + yy * u[1] * u[1];
        assert!((quad([0.6, -0.8]) - (std * 5.0f64).powi(2)).abs() < 1e-15);
        assert!(quad(across).abs() < 1e-15);
        assert_eq!(super::stride_scale_cov_m2(d, 0.0), [0.0; 3]);
    }
}
