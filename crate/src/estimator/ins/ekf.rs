//! The 15-state error-state EKF core (Eq. 6), after Jiménez et al. 2010 (ref. [6]): prediction, the generic
//! updates every aiding measurement uses ([`crate::estimator::aiding`]), and the closed-loop reset.
//!
//! The covariance is kept as 5x5 blocks of 3x3 ([`crate::estimator::ins::state`]) so that prediction touches only the
//! blocks the sparse transition F changes; between measurements the transitions are multiplied into one Φ
//! and P is propagated once (see [`ErrorStateEkf::predict`]). Updates use the symmetric form P⁺ = P − L S⁻¹ Lᵀ with
//! L = P Hᵀ, computed on the upper triangle and mirrored, so P stays exactly symmetric; for the optimal gain this
//! equals the Joseph form. Tests check P stays positive definite over long runs.
// Block indices read like the equations (P[i][j]); iterator forms would hide them.
#![allow(clippy::needless_range_loop)]
use super::consider::{stride_scale_cov_m2, ConsiderCovariance};
use super::settings::EkfSettings;
use super::state::{
    block, ACCEL_BIAS, ATT, B_ACCEL_BIAS, B_ATT, B_GYRO_BIAS, B_POS, B_VEL, GYRO_BIAS, N, POS, VEL,
};
use super::strapdown::{NavState, StepLinearisation};
use crate::math::{quat_exp, skew};
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector2, Vector3};

/// Horizontal speed of a walker during a gap the filter did not see, 1-sigma per axis, m/s (a brisk walk).
pub const GAP_WALK_SPEED_STD_MPS: f64 = 1.0;
/// Vertical speed during such a gap, 1-sigma, m/s (a stair climb: about 0.3).
pub const GAP_CLIMB_SPEED_STD_MPS: f64 = 0.25;

/// The most a gap grows the position's 1-sigma, m (100 km, the bound on a floor plan's coordinates).
pub const GAP_REACH_MAX_M: f64 = 1.0e5;

/// 15x15 covariance as blocks.
pub type Blocks = [[Matrix3<f64>; 5]; 5];

/// Error-state vector δx (Eq. 6).
pub type ErrorState = SVector<f64, N>;

/// Outcome of one measurement update, for diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateReport {
    /// Dimension of the measurement: 3 for a block update, 1 for a scalar one.
    pub dim: usize,
    /// Innovation y (first `dim` entries used).
    pub innovation: [f64; 3],
    /// Normalised innovation squared yᵀ S⁻¹ y.
    pub nis: f64,
}

/// Transitions and noise of the steps since P was last propagated (see [`ErrorStateEkf::predict`]).
#[derive(Debug, Clone, Copy, Default)]
struct Deferred {
    steps: usize,
    /// The last step's A = ∂δφ/∂δω, −dt f_nav, D = ∂δv/∂δa and dt, for the one-step path.
    single: (Matrix3<f64>, Vector3<f64>, Matrix3<f64>, f64),
    att_gb: Matrix3<f64>,
    pos_att: Matrix3<f64>,
    pos_gb: Matrix3<f64>,
    /// The POS·VEL block of Φ is this scalar times I.
    pos_vel: f64,
    pos_ab: Matrix3<f64>,
    vel_att: Matrix3<f64>,
    vel_gb: Matrix3<f64>,
    vel_ab: Matrix3<f64>,
    q_att: Matrix3<f64>,
    q_vel: Matrix3<f64>,
    q_gyro_bias: f64,
    q_accel_bias: f64,
    /// Σ dt, s.
    dt_s: f64,
}

/// The filter: error covariance and its settings.
#[derive(Debug, Clone)]
pub struct ErrorStateEkf {
    settings: EkfSettings,
    p: Blocks,
    deferred: Deferred,
    /// The covariance reported (`ekf.consider_*`), when it differs from the gain's P.
    consider: Option<ConsiderCovariance>,
}

fn diag(v: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal_element(v)
}

impl ErrorStateEkf {
    /// A filter with the initial covariance from the settings.
    pub fn new(settings: &EkfSettings) -> Self {
        let s = settings;
        let mut p: Blocks = [[Matrix3::zeros(); 5]; 5];
        let tilt = s.init_tilt_std_deg.to_radians().powi(2);
        p[B_ATT][B_ATT] = Matrix3::from_diagonal(&Vector3::new(
            tilt,
            tilt,
            s.init_yaw_std_deg.to_radians().powi(2),
        ));
        p[B_GYRO_BIAS][B_GYRO_BIAS] = diag(s.init_gyro_bias_std_dps.to_radians().powi(2));
        // Position starts exactly at the origin; a tiny variance keeps P positive definite.
        p[B_POS][B_POS] = diag(1e-12);
        p[B_VEL][B_VEL] = diag(s.init_velocity_std_mps.powi(2));
        p[B_ACCEL_BIAS][B_ACCEL_BIAS] = diag(s.init_accel_bias_std_mps2.powi(2));
        let consider = (s.consider_gyro_bias_std_dps > s.init_gyro_bias_std_dps
            || s.consider_gyro_bias_walk_std > s.gyro_bias_walk_std)
            .then(|| {
                ConsiderCovariance::new(
                    &p,
                    s.consider_gyro_bias_std_dps.to_radians(),
                    s.consider_gyro_bias_walk_std,
                    s.gyro_bias_walk_std,
                )
            });
        Self {
            settings: s.clone(),
            p,
            deferred: Deferred::default(),
            consider,
        }
    }

    /// The covariance as a dense 15x15 matrix (propagates any deferred steps first).
    pub fn covariance(&mut self) -> SMatrix<f64, N, N> {
        self.flush();
        SMatrix::from_fn(|r, c| self.p[r / 3][c / 3][(r % 3, c % 3)])
    }

    /// The position covariance the filter reports (x, y, z, m^2) as of the last propagation, without
    /// propagating the deferred steps: at most `ekf.covariance_window_samples` samples old, and fresh after every
    /// update, so cheap enough for every sample's output. The consider covariance's
    /// ([`crate::estimator::ins::consider`]) when `ekf.consider_*` ask for one, else the gain's.
    pub fn reported_position_cov_as_propagated(&self) -> Matrix3<f64> {
        self.consider
            .as_ref()
            .map_or(self.p[B_POS][B_POS], |c| c.p[B_POS][B_POS])
    }

    /// The position covariance a sample reports (xx, xy, yy, zz, m²), as of the last propagation: the reported
    /// one plus the stride-scale term ([`stride_scale_cov_m2`]) for a walk `from_start_xy_m` from its start.
    pub fn sample_position_cov_m2(&self, from_start_xy_m: Vector2<f64>) -> [f64; 4] {
        let c = self.reported_position_cov_as_propagated();
        let d = [from_start_xy_m.x, from_start_xy_m.y];
        let [xx, xy, yy] = stride_scale_cov_m2(d, self.settings.consider_stride_scale_std);
        [c[(0, 0)] + xx, c[(0, 1)] + xy, c[(1, 1)] + yy, c[(2, 2)]]
    }

    /// [`Self::sample_position_cov_m2`] brought up to date (the deferred propagation done).
    pub fn final_position_cov_m2(&mut self, from_start_xy_m: Vector2<f64>) -> [f64; 4] {
        self.flush();
        self.sample_position_cov_m2(from_start_xy_m)
    }

    /// The reported covariance as a dense 15x15 matrix: the consider covariance's when there is one.
    pub fn reported_covariance(&mut self) -> SMatrix<f64, N, N> {
        self.flush();
        let p = self.consider.as_ref().map_or(&self.p, |c| &c.p);
        SMatrix::from_fn(|r, c| p[r / 3][c / 3][(r % 3, c % 3)])
    }

    /// 1-sigma of a named slice of the reported covariance, e.g. `reported_std_of(POS)` (propagates any deferred steps first).
    pub fn reported_std_of(&mut self, slice: std::ops::Range<usize>) -> [f64; 3] {
        self.flush();
        let b = block(slice);
        let m = self.consider.as_ref().map_or(&self.p[b][b], |c| &c.p[b][b]);
        [m[(0, 0)].sqrt(), m[(1, 1)].sqrt(), m[(2, 2)].sqrt()]
    }

    /// After a gap of `gap_s` that was not integrated: the velocity error restarts as at the start, uncorrelated
    /// (P_vv = σ_v0² I, P_v· = 0), and the position error grows by what a walker could cover unseen,
    /// P_rr += diag((s_h t)², (s_h t)², (s_v t)²) with s_h = [`GAP_WALK_SPEED_STD_MPS`], s_v =
    /// [`GAP_CLIMB_SPEED_STD_MPS`]. Attitude and biases keep their estimates and covariance.
    pub fn restart_after_gap(&mut self, gap_s: f64) {
        self.flush();
        for b in 0..5 {
            self.p[B_VEL][b] = Matrix3::zeros();
            self.p[b][B_VEL] = Matrix3::zeros();
        }
        self.p[B_VEL][B_VEL] = diag(self.settings.init_velocity_std_mps.powi(2));
        // Capped at GAP_REACH_MAX_M, so a clock that jumps by ages gives a vast σ, not an infinite one.
        let reach = |speed_mps: f64| (speed_mps * gap_s).min(GAP_REACH_MAX_M).powi(2);
        let (h, v) = (
            reach(GAP_WALK_SPEED_STD_MPS),
            reach(GAP_CLIMB_SPEED_STD_MPS),
        );
        self.p[B_POS][B_POS] += Matrix3::from_diagonal(&Vector3::new(h, h, v));
        if let Some(c) = self.consider.as_mut() {
            for b in 0..5 {
                c.p[B_VEL][b] = Matrix3::zeros();
                c.p[b][B_VEL] = Matrix3::zeros();
            }
            c.p[B_VEL][B_VEL] = self.p[B_VEL][B_VEL];
            c.p[B_POS][B_POS] += Matrix3::from_diagonal(&Vector3::new(h, h, v));
        }
    }

    /// The blocks of F − I for one step (F is the error transition, δx_{k+1} = F δx_k), to first order in dt:
    /// δφ' = δφ − dt C_{k−1} J_l(θ) δω;  δr' = δr + dt δv;  δv' = δv − dt [C̄ f]× ½(δφ + δφ') − dt C̄ δa
    /// (C̄ = ½(C_{k−1} + C_k) rotates f, so δv' sees the mean of the old and new δφ). Returns
    /// (A = ∂δφ'/∂δω, B = ∂δv'/∂δφ, D = ∂δv'/∂δa); F's VEL·GYRO_BIAS block is ½ B A.
    pub fn transition_blocks(
        lin: &StepLinearisation,
    ) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let dt = lin.dt_s;
        let c = lin.nav_from_body_before;
        let theta = lin.gyro_in_body_radps * dt;
        // J_l(θ) ≈ I + ½[θ]× (|θ| < 0.05 rad per sample at walking rates; the next term is O(|θ|²/6)).
        let jl = Matrix3::identity() + skew(&theta) * 0.5;
        (
            -dt * c * jl,
            -dt * skew(&lin.accel_in_nav_mps2),
            -dt * lin.nav_from_body_mid,
        )
    }

    /// The dense 15x15 transition F, for tests and diagnostics.
    pub fn transition(lin: &StepLinearisation) -> SMatrix<f64, N, N> {
        let (a, b, d) = Self::transition_blocks(lin);
        let mut f = SMatrix::<f64, N, N>::identity();
        f.fixed_view_mut::<3, 3>(ATT.start, GYRO_BIAS.start)
            .copy_from(&a);
        f.fixed_view_mut::<3, 3>(POS.start, VEL.start)
            .copy_from(&diag(lin.dt_s));
        f.fixed_view_mut::<3, 3>(VEL.start, ATT.start).copy_from(&b);
        f.fixed_view_mut::<3, 3>(VEL.start, GYRO_BIAS.start)
            .copy_from(&(b * a * 0.5));
        f.fixed_view_mut::<3, 3>(VEL.start, ACCEL_BIAS.start)
            .copy_from(&d);
        f
    }

    /// Prediction: P⁺ = F P Fᵀ + Q. Transitions of samples without a measurement are multiplied into a
    /// deferred Φ = F_k ⋯ F_1 (cheap: F's pattern is kept) and P is propagated once, by Φ P Φᵀ + Σ Q, before
    /// the next update or after `ekf.covariance_window_samples` steps. Summing Q ignores how the noise of early
    /// steps in the window is mixed by the later ones (docs/ALGORITHMS.md measures the effect). A window of 1
    /// propagates P at every sample.
    pub fn predict(&mut self, lin: &StepLinearisation) {
        let s = &self.settings;
        let dt = lin.dt_s;
        let (a, b, d) = Self::transition_blocks(lin);
        let w = &mut self.deferred;
        // Φ ← F Φ. Rows of Φ − I: ATT [·, att_gb, ·, ·, ·]; POS [pos_att, pos_gb, ·, s I, pos_ab];
        // VEL [vel_att, vel_gb, ·, ·, vel_ab]. POS uses the old VEL row, VEL the old att_gb.
        w.pos_att += w.vel_att * dt;
        w.pos_gb += w.vel_gb * dt;
        w.pos_vel += dt;
        w.pos_ab += w.vel_ab * dt;
        w.vel_att += b;
        // VEL reads the mean of the old and new ATT rows: B (Φ_att_gb + ½ A), with B = −dt [f]× applied as
        // −dt f × each column.
        w.vel_gb += skew_mul(&(lin.accel_in_nav_mps2 * -dt), &(w.att_gb + a * 0.5));
        w.att_gb += a;
        w.vel_ab += d;
        w.single = (a, lin.accel_in_nav_mps2 * -dt, d, dt);
        w.steps += 1;
        w.dt_s += dt;
        // Q (§2.4): white noise plus the residual calibration error (a fraction of each measured axis),
        // per sample in the body frame, rotated into nav: Q_φ = C diag(σ_ω² + (k_ω ω_i)² + σ_repair,i²) Cᵀ dt²,
        // likewise Q_v (σ_repair: a repaired clipped gyro sample's uncertainty, else 0). Q_v also grows with
        // the foot's own acceleration a = f − Cᵀ (0, 0, g), the specific force less gravity (shock, vibration,
        // flex), on the horizontal channels only (P_h keeps nav x and y, so the height keeps its tight prior):
        // Q_v = C diag(σ_a² + (k_a f_i)²) Cᵀ dt² + P_h C diag((k_m a_i)²) Cᵀ P_h dt².
        // C diag(v) Cᵀ = Σ_i v_i c_i c_iᵀ over the columns c_i of C.
        let (c_gyro, c_accel) = (lin.nav_from_body_before, lin.nav_from_body_mid);
        let om = lin.gyro_in_body_radps;
        let f = lin.accel_in_body_mps2;
        let dt2 = dt * dt;
        let gyro_var = om.zip_map(&lin.gyro_repair_var_radps2, |v, repair| {
            (s.gyro_noise_std_radps.powi(2) + (s.gyro_scale_error_std * v).powi(2) + repair) * dt2
        });
        let accel_var = f.map(|v| {
            (s.accel_noise_std_mps2.powi(2) + (s.accel_scale_error_std * v).powi(2)) * dt2
        });
        add_rotated_diagonal(&mut w.q_att, &c_gyro, &gyro_var);
        add_rotated_diagonal(&mut w.q_vel, &c_accel, &accel_var);
        if s.accel_motion_error_std > 0.0 {
            // a = f − Cᵀ (0, 0, g); Cᵀ (0, 0, g) is g times C's third row.
            let motion = f - c_accel.row(2).transpose() * s.gravity_mps2;
            let motion_var = motion.map(|a| (s.accel_motion_error_std * a).powi(2) * dt2);
            add_rotated_diagonal_rows::<2>(&mut w.q_vel, &c_accel, &motion_var);
        }
        w.q_gyro_bias += s.gyro_bias_walk_std.powi(2) * dt;
        w.q_accel_bias += s.accel_bias_walk_std.powi(2) * dt;
        if w.steps >= s.covariance_window_samples.max(1) {
            self.flush();
        }
    }

    /// Propagate P through the deferred transitions: P⁺ = Φ P Φᵀ + Σ Q, on F's or Φ's non-zero blocks only.
    fn flush(&mut self) {
        let w = std::mem::take(&mut self.deferred);
        if w.steps == 0 {
            return;
        }
        propagate(&mut self.p, &w);
        if let Some(c) = self.consider.as_mut() {
            propagate(&mut c.p, &w);
            c.add_walk(w.dt_s);
        }
    }
    /// The settings the filter was made with.
    pub fn settings(&self) -> &EkfSettings {
        &self.settings
    }

    /// A measurement of one whole block `b` (H = [0 … I … 0]) with innovation `y` and noise `r`: the form of
    /// ZUPT and ZARU. S = P_bb + R; K = P H^T S⁻¹; P⁺ = P − K (P Hᵀ)ᵀ on the upper triangle, mirrored.
    pub fn update_block(
        &mut self,
        nav: &mut NavState,
        b: usize,
        y: &Vector3<f64>,
        r: &Matrix3<f64>,
    ) -> UpdateReport {
        self.flush();
        // S = H P Hᵀ + R
        let s = self.p[b][b] + r;
        let s_inv = s
            .try_inverse()
            .unwrap_or_else(|| Matrix3::from_diagonal(&r.diagonal().map(|v| 1.0 / v)));
        // L = P Hᵀ (block column b); K = L S⁻¹
        let l: [Matrix3<f64>; 5] = std::array::from_fn(|i| self.p[i][b]);
        let k: [Matrix3<f64>; 5] = std::array::from_fn(|i| l[i] * s_inv);
        // P⁺ = P − K Lᵀ (upper triangle, mirrored)
        for i in 0..5 {
            for j in i..5 {
                self.p[i][j] -= k[i] * l[j].transpose();
            }
        }
        mirror(&mut self.p);
        if let Some(c) = self.consider.as_mut() {
            c.update(b, &k, &Matrix3::identity(), r);
        }
        let dx: [Vector3<f64>; 5] = std::array::from_fn(|i| k[i] * y);
        inject(nav, &dx);
        UpdateReport {
            dim: 3,
            innovation: [y.x, y.y, y.z],
            nis: (y.transpose() * s_inv * y)[0],
        }
    }

    /// A scalar measurement update on one block: y = z − h(x̂), H = hᵀ on block `b`, R = `var`.
    pub fn scalar_update(
        &mut self,
        nav: &mut NavState,
        b: usize,
        h: &Vector3<f64>,
        y: f64,
        var: f64,
    ) -> UpdateReport {
        self.flush();
        // L = P Hᵀ (5 blocks of 3x1), S = H P Hᵀ + R
        let l: [Vector3<f64>; 5] = std::array::from_fn(|i| self.p[i][b] * h);
        let sv = h.dot(&l[b]) + var;
        // P⁺ = P − L Lᵀ / S (upper triangle, mirrored)
        for i in 0..5 {
            for j in i..5 {
                self.p[i][j] -= l[i] * l[j].transpose() / sv;
            }
        }
        mirror(&mut self.p);
        if let Some(c) = self.consider.as_mut() {
            // K = L / S as the first column of each block, H = hᵀ as the first row, R = var at (0, 0).
            let k: [Matrix3<f64>; 5] = std::array::from_fn(|i| {
                Matrix3::from_columns(&[l[i] / sv, Vector3::zeros(), Vector3::zeros()])
            });
            let h_rows = Matrix3::from_rows(&[
                h.transpose(),
                Vector3::zeros().transpose(),
                Vector3::zeros().transpose(),
            ]);
            let r = Matrix3::from_diagonal(&Vector3::new(var, 0.0, 0.0));
            c.update(b, &k, &h_rows, &r);
        }
        let dx: [Vector3<f64>; 5] = std::array::from_fn(|i| l[i] * (y / sv));
        inject(nav, &dx);
        UpdateReport {
            dim: 1,
            innovation: [y, 0.0, 0.0],
            nis: y * y / sv,
        }
    }
}

/// Outcome of a dense update ([`ErrorStateEkf::dense_update`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseUpdate {
    /// Normalised innovation squared yᵀ S⁻¹ y.
    pub nis: f64,
    /// Whether it was applied (false: the NIS gate rejected it).
    pub applied: bool,
}

impl ErrorStateEkf {
    /// A measurement of any rows `h` (m x 15) with innovation `y` and noise `r` (m x m), rejected when its NIS
    /// exceeds `nis_gate`: S = H P Hᵀ + R, K = P Hᵀ S⁻¹, P⁺ = P − ½(K S Kᵀ + (K S Kᵀ)ᵀ). `None` when S is
    /// singular. For the few measurements that are not one block (the inter-foot ranges).
    pub fn dense_update(
        &mut self,
        nav: &mut NavState,
        h: &DMatrix<f64>,
        y: &DVector<f64>,
        r: DMatrix<f64>,
        nis_gate: f64,
    ) -> Option<DenseUpdate> {
        let p = self.covariance();
        let ph = DMatrix::<f64>::from_fn(N, N, |r, c| p[(r, c)]) * h.transpose();
        let s = h * &ph + r;
        let s_inv = s.clone().try_inverse()?;
        let nis = (y.transpose() * &s_inv * y)[0];
        if !nis.is_finite() || nis > nis_gate {
            return Some(DenseUpdate {
                nis,
                applied: false,
            });
        }
        let k = &ph * &s_inv;
        if let Some(c) = self.consider.as_mut() {
            c.dense_update(h, &k, &(&s - h * &ph));
        }
        let dp = &k * &s * k.transpose();
        let dx_all = &k * y;
        for bi in 0..5 {
            for bj in 0..5 {
                for (a, b) in (0..3).flat_map(|a| (0..3).map(move |b| (a, b))) {
                    let (r, c) = (3 * bi + a, 3 * bj + b);
                    self.p[bi][bj][(a, b)] = p[(r, c)] - 0.5 * (dp[(r, c)] + dp[(c, r)]);
                }
            }
        }
        let dx: [Vector3<f64>; 5] = std::array::from_fn(|b| {
            Vector3::new(dx_all[3 * b], dx_all[3 * b + 1], dx_all[3 * b + 2])
        });
        inject(nav, &dx);
        Some(DenseUpdate { nis, applied: true })
    }
}

/// Feed the error estimate back into the nominal state (closed loop); δx is then zero.
pub fn inject(nav: &mut NavState, dx: &[Vector3<f64>; 5]) {
    // C⁺ = exp([δφ]×) C
    nav.nav_from_body = quat_exp(&dx[B_ATT]) * nav.nav_from_body;
    nav.gyro_bias_radps += dx[B_GYRO_BIAS];
    nav.pos_in_nav_m += dx[B_POS];
    nav.vel_in_nav_mps += dx[B_VEL];
    nav.accel_bias_mps2 += dx[B_ACCEL_BIAS];
}

/// [v]× X, column by column: v × x_j.
fn skew_mul(v: &Vector3<f64>, x: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::from_columns(&[
        v.cross(&x.column(0)),
        v.cross(&x.column(1)),
        v.cross(&x.column(2)),
    ])
}

/// P⁺ = Φ P Φᵀ + Σ Q through the deferred transitions `w`, on F's or Φ's non-zero blocks only.
fn propagate(p: &mut Blocks, w: &Deferred) {
    if w.steps == 1 {
        // One step: Φ = F, whose ∂δv/∂δφ = −dt [f]× is applied as cross products. The VEL row reads the mean
        // of the old and new ATT rows (δv' = δv + B ½(δφ + δφ') + D δa), and the VEL column likewise.
        let (a, neg_f_dt, d, dt) = w.single;
        for j in 0..5 {
            let turn = a * p[B_GYRO_BIAS][j];
            let mid = p[B_ATT][j] + turn * 0.5;
            p[B_ATT][j] += turn;
            p[B_POS][j] += p[B_VEL][j] * dt;
            p[B_VEL][j] += skew_mul(&neg_f_dt, &mid) + d * p[B_ACCEL_BIAS][j];
        }
        let (dtr, atr) = (d.transpose(), a.transpose());
        for i in 0..=B_VEL {
            let turn = p[i][B_GYRO_BIAS] * atr;
            let mid = p[i][B_ATT] + turn * 0.5;
            if i <= B_POS {
                let vel = p[i][B_VEL];
                p[i][B_POS] += vel * dt;
            }
            // G Bᵀ with Bᵀ = dt [f]× = −[−dt f]×
            p[i][B_VEL] += p[i][B_ACCEL_BIAS] * dtr - mul_skew(&mid, &neg_f_dt);
            if i == B_ATT {
                p[i][B_ATT] += turn;
            }
        }
    } else {
        // G = Φ P (rows ATT, POS, VEL change), from the old P.
        let mut g_att = [Matrix3::zeros(); 5];
        let mut g_pos = [Matrix3::zeros(); 5];
        let mut g_vel = [Matrix3::zeros(); 5];
        for j in 0..5 {
            let (pa, pg, pp, pv, pb) = (
                p[B_ATT][j],
                p[B_GYRO_BIAS][j],
                p[B_POS][j],
                p[B_VEL][j],
                p[B_ACCEL_BIAS][j],
            );
            g_att[j] = pa + w.att_gb * pg;
            g_pos[j] = pp + w.pos_att * pa + w.pos_gb * pg + pv * w.pos_vel + w.pos_ab * pb;
            g_vel[j] = pv + w.vel_att * pa + w.vel_gb * pg + w.vel_ab * pb;
        }
        p[B_ATT] = g_att;
        p[B_POS] = g_pos;
        p[B_VEL] = g_vel;
        // P⁺ = G Φᵀ on the upper triangle; the ATT column last, as the others read it.
        let (pos_att, pos_gb, pos_ab) = (
            w.pos_att.transpose(),
            w.pos_gb.transpose(),
            w.pos_ab.transpose(),
        );
        let (vel_att, vel_gb, vel_ab) = (
            w.vel_att.transpose(),
            w.vel_gb.transpose(),
            w.vel_ab.transpose(),
        );
        for i in 0..=B_VEL {
            let (ga, gg, gv, gb) = (
                p[i][B_ATT],
                p[i][B_GYRO_BIAS],
                p[i][B_VEL],
                p[i][B_ACCEL_BIAS],
            );
            if i <= B_POS {
                p[i][B_POS] += ga * pos_att + gg * pos_gb + gv * w.pos_vel + gb * pos_ab;
            }
            p[i][B_VEL] += ga * vel_att + gg * vel_gb + gb * vel_ab;
            if i == B_ATT {
                p[i][B_ATT] = ga + gg * w.att_gb.transpose();
            }
        }
    }
    p[B_ATT][B_ATT] += w.q_att;
    p[B_VEL][B_VEL] += w.q_vel;
    p[B_GYRO_BIAS][B_GYRO_BIAS] += diag(w.q_gyro_bias);
    p[B_ACCEL_BIAS][B_ACCEL_BIAS] += diag(w.q_accel_bias);
    mirror(p);
}

/// Q += C diag(v) Cᵀ, computed on the upper triangle (the result is symmetric) and mirrored.
#[inline]
fn add_rotated_diagonal(q: &mut Matrix3<f64>, c: &Matrix3<f64>, v: &Vector3<f64>) {
    add_rotated_diagonal_rows::<3>(q, c, v);
}

/// The first `ROWS` nav rows and columns of Q += C diag(v) Cᵀ: all of it at 3; at 2, P_h C diag(v) Cᵀ P_h
/// (nav x and y, the vertical row and column untouched).
#[inline]
fn add_rotated_diagonal_rows<const ROWS: usize>(
    q: &mut Matrix3<f64>,
    c: &Matrix3<f64>,
    v: &Vector3<f64>,
) {
    for j in 0..ROWS {
        for i in 0..=j {
            let e = c[(i, 0)] * v.x * c[(j, 0)]
                + c[(i, 1)] * v.y * c[(j, 1)]
                + c[(i, 2)] * v.z * c[(j, 2)];
            q[(i, j)] += e;
            if i != j {
                q[(j, i)] += e;
            }
        }
    }
}

/// X [v]×, row by row: x_iᵀ [v]× = (x_i × v)ᵀ.
fn mul_skew(x: &Matrix3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
    let row = |i: usize| -> Vector3<f64> { x.row(i).transpose().cross(v) };
    Matrix3::from_rows(&[row(0).transpose(), row(1).transpose(), row(2).transpose()])
}

/// Copy the upper block triangle to the lower one and symmetrise the diagonal blocks.
fn mirror(p: &mut Blocks) {
    for i in 0..5 {
        p[i][i] = (p[i][i] + p[i][i].transpose()) * 0.5;
        for j in 0..i {
            p[i][j] = p[j][i].transpose();
        }
    }
}

#[cfg(test)]
pub(crate) mod test_support {
    //! Fixtures for the filter's tests and the aiding measurements' tests.
    use super::*;
    use nalgebra::UnitQuaternion;

    pub(crate) fn nav() -> NavState {
        NavState {
            nav_from_body: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
            pos_in_nav_m: Vector3::new(1.0, -2.0, 0.1),
            vel_in_nav_mps: Vector3::new(0.8, 0.3, -0.1),
            gyro_bias_radps: Vector3::new(0.01, -0.02, 0.005),
            accel_bias_mps2: Vector3::new(0.05, -0.03, 0.02),
        }
    }

    pub(crate) fn split(dx: &ErrorState) -> [Vector3<f64>; 5] {
        std::array::from_fn(|b| Vector3::new(dx[3 * b], dx[3 * b + 1], dx[3 * b + 2]))
    }

    /// δx between a perturbed state and the estimate, inverting `inject`.
    pub(crate) fn difference(truth: &NavState, est: &NavState) -> ErrorState {
        let dq = truth.nav_from_body * est.nav_from_body.inverse();
        let parts = [
            dq.scaled_axis(),
            truth.gyro_bias_radps - est.gyro_bias_radps,
            truth.pos_in_nav_m - est.pos_in_nav_m,
            truth.vel_in_nav_mps - est.vel_in_nav_mps,
            truth.accel_bias_mps2 - est.accel_bias_mps2,
        ];
        ErrorState::from_fn(|i, _| parts[i / 3][i % 3])
    }

    pub(crate) fn random_spd(seed: u64) -> SMatrix<f64, N, N> {
        let mut x = seed;
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        });
        a * a.transpose() * 0.01 + SMatrix::<f64, N, N>::identity() * 1e-3
    }

    pub(crate) fn assert_close(got: &SMatrix<f64, N, N>, want: &SMatrix<f64, N, N>) {
        let diff = (got - want).abs().max();
        assert!(diff < 1e-12, "max diff {diff}");
    }

    pub(crate) fn with_covariance(p: &SMatrix<f64, N, N>) -> ErrorStateEkf {
        let mut ekf = ErrorStateEkf::new(&EkfSettings::default());
        for (bi, row) in ekf.p.iter_mut().enumerate() {
            for (bj, blk) in row.iter_mut().enumerate() {
                *blk = p.fixed_view::<3, 3>(3 * bi, 3 * bj).into_owned();
            }
        }
        ekf
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;

    #[test]
    fn transition_matches_finite_differences() {
        let accel = Vector3::new(2.0, -1.0, 11.0);
        let gyro = Vector3::new(3.0, -1.5, 0.7);
        let dt = 0.005;
        let est0 = nav();
        let mut est1 = est0;
        let lin = est1.propagate(&accel, &gyro, dt, 9.81);
        let f = ErrorStateEkf::transition(&lin);
        let eps = 1e-6;
        for j in 0..N {
            let mut dx = ErrorState::zeros();
            dx[j] = eps;
            let mut truth0 = est0;
            inject(&mut truth0, &split(&dx));
            let mut truth1 = truth0;
            truth1.propagate(&accel, &gyro, dt, 9.81);
            let numeric = difference(&truth1, &est1) / eps;
            let analytic = f.column(j);
            for i in 0..N {
                let tol = 1e-5 + 2e-3 * analytic[i].abs();
                assert!(
                    (numeric[i] - analytic[i]).abs() < tol,
                    "F[{i},{j}]: analytic {} numeric {}",
                    analytic[i],
                    numeric[i]
                );
            }
        }
    }

    #[test]
    fn block_prediction_equals_dense_f_p_ft() {
        let p0 = random_spd(7);
        let mut ekf = with_covariance(&p0);
        let mut est = nav();
        let lin = est.propagate(
            &Vector3::new(1.0, 2.0, 9.0),
            &Vector3::new(0.5, -2.0, 1.0),
            0.005,
            9.81,
        );
        ekf.predict(&lin);
        let f = ErrorStateEkf::transition(&lin);
        let mut zero_q = with_covariance(&SMatrix::zeros());
        zero_q.predict(&lin); // Q alone
        let dense = f * p0 * f.transpose() + zero_q.covariance();
        assert_close(&ekf.covariance(), &dense);
    }

    #[test]
    fn motion_error_grows_with_the_acceleration_less_gravity() {
        let q_vel = |k: f64, accel: Vector3<f64>| {
            let mut ekf = with_covariance(&SMatrix::zeros());
            ekf.settings.accel_motion_error_std = k;
            let mut est = nav();
            let lin = est.propagate(&accel, &Vector3::new(0.5, -2.0, 1.0), 0.005, 9.81);
            ekf.predict(&lin);
            let p = ekf.covariance();
            (p.fixed_view::<3, 3>(VEL.start, VEL.start).into_owned(), lin)
        };
        // A foot that accelerates: the extra variance is P_h C diag((k a_i)²) Cᵀ P_h dt², a = f − Cᵀ (0, 0, g),
        // P_h keeping nav x and y.
        let accel = Vector3::new(3.0, -20.0, 25.0);
        let (with, lin) = q_vel(0.1, accel);
        let (without, _) = q_vel(0.0, accel);
        let c = lin.nav_from_body_mid;
        let gravity = Vector3::new(0.0, 0.0, EkfSettings::default().gravity_mps2);
        let a = lin.accel_in_body_mps2 - c.transpose() * gravity;
        let p_h = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
        let expected = p_h
            * c
            * Matrix3::from_diagonal(&a.map(|v| (0.1 * v).powi(2) * 0.005 * 0.005))
            * c.transpose()
            * p_h;
        assert!((with - without - expected).abs().max() < 1e-15);
        assert!(expected.norm() > 1e-6, "the test exercises the term");
        // The height's channel keeps its prior: nothing is added to the vertical row or column.
        assert!((with - without).row(2).abs().max() == 0.0);
        assert!((with - without).column(2).abs().max() == 0.0);
        // A foot whose specific force is gravity alone gets (almost) none: a level body at rest.
        let mut est = nav();
        est.nav_from_body = nalgebra::UnitQuaternion::identity();
        est.accel_bias_mps2 = Vector3::zeros();
        est.gyro_bias_radps = Vector3::zeros();
        let mut ekf = with_covariance(&SMatrix::zeros());
        let still = Vector3::new(0.0, 0.0, EkfSettings::default().gravity_mps2);
        let lin = est.propagate(&still, &Vector3::zeros(), 0.005, 9.81);
        let before = {
            let mut e = with_covariance(&SMatrix::zeros());
            e.settings.accel_motion_error_std = 0.0;
            e.predict(&lin);
            e.covariance()
        };
        ekf.predict(&lin);
        assert!((ekf.covariance() - before).abs().max() < 1e-18);
    }

    #[test]
    fn deferred_window_equals_dense_product_with_summed_q() {
        let p0 = random_spd(5);
        let settings = EkfSettings {
            covariance_window_samples: 100,
            ..Default::default()
        };
        let mut ekf = with_covariance(&p0);
        ekf.settings = settings.clone();
        let mut est = nav();
        let mut phi = SMatrix::<f64, N, N>::identity();
        let mut q_sum = SMatrix::<f64, N, N>::zeros();
        for k in 0..6 {
            let x = k as f64;
            let accel = Vector3::new(1.0 + x, 2.0 - x, 9.0 + 0.5 * x);
            let gyro = Vector3::new(0.5 * x, -2.0, 1.0 + x);
            let lin = est.propagate(&accel, &gyro, 0.005 + 0.001 * x, 9.81);
            ekf.predict(&lin);
            phi = ErrorStateEkf::transition(&lin) * phi;
            let mut q_only = with_covariance(&SMatrix::zeros());
            q_only.predict(&lin);
            q_sum += q_only.covariance();
        }
        let dense = phi * p0 * phi.transpose() + q_sum;
        assert_close(&ekf.covariance(), &dense);
    }
}
