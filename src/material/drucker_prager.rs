//! Linear Drucker-Prager plasticity as ABAQUS defines it (`*Drucker Prager`,
//! `shear criterion=LINEAR`, with `*Drucker Prager Hardening`), for ballast.
//!
//! Definitions (ABAQUS Theory Manual, "Models for granular or polymer behavior"; the same
//! as the Z-set and ABAQUS user documentation of the linear model):
//! - p = -tr(sigma)/3, S = sigma + p I, q = sqrt(3/2 S:S), r = (9/2 S:S.S)^(1/3);
//! - t = q/2 [1 + 1/K - (1 - 1/K)(r/q)^3]: t = q on the compression meridian (r = -q),
//!   t = q/K on the tension meridian (r = q);
//! - yield F = t - p tan(beta) - d, flow potential G = t - p tan(psi);
//! - plastic flow d_eps_pl = d_lambda dG/dsigma, with the equivalent plastic strain
//!   d_eps_bar = c d_lambda chosen so that eps_bar is the plastic strain of the test the
//!   hardening table describes:
//!
//! | `type=`     | d (from the table value)          | c (d_eps_bar / d_lambda) | eps_bar is   |
//! |-------------|-----------------------------------|--------------------------|--------------|
//! | COMPRESSION | (1 - tan(beta)/3) sigma_c         | 1 - tan(psi)/3           | abs(eps11_pl)  |
//! | TENSION     | (1/K + tan(beta)/3) sigma_t       | 1/K + tan(psi)/3         | eps11_pl     |
//! | SHEAR       | sqrt(3)/2 (1 + 1/K) tau           | (1 + 1/K)/2              | gamma_pl/sqrt(3) |
//!
//! Derivation of the table: in uniaxial compression sigma_11 = -sigma_c, p = sigma_c/3,
//! q = sigma_c, r = -q so t = q, and F = 0 gives d; dG/dsigma_11 = dt/dsigma_11 + tan(psi)/3
//! = -1 + tan(psi)/3 (dt/dsigma = dq/dsigma on the meridian), so abs(d eps11_pl) =
//! (1 - tan(psi)/3) d_lambda. In tension r = q, t = q/K, dt/dsigma_11 = 1/K. In pure shear
//! r = 0, q = sqrt(3) tau, dt/d tau = sqrt(3)(1 + 1/K)/2 and gamma_pl = sqrt(3)(1 + 1/K)/2
//! d_lambda. These are ABAQUS's definitions (its tension entry reads 1/K + tan(beta)/3).
//!
//! Return mapping (backward Euler, sigma = sigma_tr - d_lambda C : dG/dsigma(sigma)):
//! - K = 1 (circular section): the deviator scales radially and the return is a scalar
//!   equation in d_lambda, linear on each table segment, solved exactly:
//!   q = q_tr - 3G d_lambda, p = p_tr + K_bulk tan(psi) d_lambda.
//! - K < 1: the return keeps the principal axes of the trial stress (isotropic law) but
//!   not its Lode angle; Newton on the three principal stresses and d_lambda with the exact
//!   Hessian of t(q, r) (quadratic convergence), started from the radial return with the
//!   trial's t/q ratio frozen.
//! - Apex (tension cut-off): when the cone return would need q < 0, the stress goes to
//!   the apex p = -d / tan(beta), S = 0. The volumetric plastic strain then fixes
//!   d_lambda = d_eps_v_pl / tan(psi) (dG/dsigma has volumetric part tan(psi)/3 I, any
//!   deviatoric part of the apex normal cone). With psi = 0 the flow rule cannot dilate and
//!   the apex acts as a pure cut-off: d_lambda = q_tr/(3G), the least multiplier that
//!   takes up the trial deviator.

// Index loops mirror the index notation of the formulas (sigma_i, C_ij g_j).
#![allow(clippy::needless_range_loop)]

use super::plane_stress;
use super::table::YieldTable;
use super::{Elastic, PlasticState};
use crate::model::DruckerPragerHardeningKind;
use nalgebra::{Matrix3, SymmetricEigen};

/// Relative tolerance of the K < 1 Newton iteration, on stresses and on F, against the
/// largest trial principal stress or d: round-off of the residual is ~1e-15 of that, and
/// 1e-12 keeps F two orders below the 1e-10 the return must meet.
const NEWTON_TOLERANCE: f64 = 1e-12;
const NEWTON_MAX_ITERATIONS: usize = 40;

#[derive(Clone, Debug, PartialEq)]
pub struct DruckerPrager {
    pub elastic: Elastic,
    /// Flow stress ratio K (triaxial tension / triaxial compression yield), 0.778..=1.
    pub flow_stress_ratio: f64,
    pub tan_beta: f64,
    pub tan_psi: f64,
    pub hardening: DruckerPragerHardeningKind,
    table: YieldTable,
    /// d = cohesion_factor * table value (see the module table).
    cohesion_factor: f64,
    /// d_eps_bar = flow_factor * d_lambda.
    flow_factor: f64,
}

/// Invariants of a stress: pressure p, deviator S, q^2 and r^3.
struct Invariants {
    p: f64,
    s: [f64; 6],
    q2: f64,
}

impl Invariants {
    #[inline]
    fn of(stress: &[f64; 6]) -> Self {
        let p = -(stress[0] + stress[1] + stress[2]) / 3.0;
        let s = [
            stress[0] + p,
            stress[1] + p,
            stress[2] + p,
            stress[3],
            stress[4],
            stress[5],
        ];
        let q2 = 1.5
            * (s[0] * s[0]
                + s[1] * s[1]
                + s[2] * s[2]
                + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
        Invariants { p, s, q2 }
    }

    /// r^3 = (9/2) tr(S^3) = (27/2) det S for a deviator.
    #[inline]
    fn r3(&self) -> f64 {
        let s = &self.s;
        let det = s[0] * s[1] * s[2] + 2.0 * s[3] * s[4] * s[5]
            - s[0] * s[5] * s[5]
            - s[1] * s[4] * s[4]
            - s[2] * s[3] * s[3];
        13.5 * det
    }
}

impl DruckerPrager {
    /// Builds the law from `*Drucker Prager` (angles in degrees) and the hardening table
    /// `(yield stress, equivalent plastic strain)`.
    pub fn new(
        elastic: Elastic,
        friction_angle: f64,
        flow_stress_ratio: f64,
        dilation_angle: f64,
        hardening: DruckerPragerHardeningKind,
        table: &[(f64, f64)],
    ) -> Result<Self, String> {
        let k = flow_stress_ratio;
        if !(0.778..=1.0).contains(&k) {
            return Err(format!(
                "*Drucker Prager: flow stress ratio K = {k} is outside [0.778, 1]"
            ));
        }
        for (name, angle) in [("friction", friction_angle), ("dilation", dilation_angle)] {
            if !(0.0..90.0).contains(&angle) {
                return Err(format!(
                    "*Drucker Prager: {name} angle {angle} deg is outside [0, 90)"
                ));
            }
        }
        let tan_beta = friction_angle.to_radians().tan();
        let tan_psi = dilation_angle.to_radians().tan();
        let table =
            YieldTable::new(table).map_err(|e| format!("*Drucker Prager Hardening: {e}"))?;
        let (cohesion_factor, flow_factor) = match hardening {
            DruckerPragerHardeningKind::Compression => (1.0 - tan_beta / 3.0, 1.0 - tan_psi / 3.0),
            DruckerPragerHardeningKind::Tension => {
                (1.0 / k + tan_beta / 3.0, 1.0 / k + tan_psi / 3.0)
            }
            DruckerPragerHardeningKind::Shear => {
                (3f64.sqrt() * 0.5 * (1.0 + 1.0 / k), 0.5 * (1.0 + 1.0 / k))
            }
        };
        if cohesion_factor <= 0.0 {
            return Err(format!(
                "*Drucker Prager: friction angle {friction_angle} deg gives a non-positive \
                 cohesion d = (1 - tan(beta)/3) sigma_c with compression hardening"
            ));
        }
        if flow_factor <= 0.0 {
            return Err(format!(
                "*Drucker Prager: dilation angle {dilation_angle} deg gives a non-positive \
                 compression plastic strain (1 - tan(psi)/3 <= 0)"
            ));
        }
        // Consistency with softening needs 3G + K_bulk tan(psi) tan(beta) + m c h > 0.
        let stiffness = 3.0 * elastic.shear + elastic.bulk * tan_psi * tan_beta;
        if stiffness + cohesion_factor * flow_factor * table.min_slope() <= 0.0 {
            return Err(
                "*Drucker Prager Hardening: softening is steeper than the elastic \
                        stiffness allows"
                    .into(),
            );
        }
        Ok(DruckerPrager {
            elastic,
            flow_stress_ratio: k,
            tan_beta,
            tan_psi,
            hardening,
            table,
            cohesion_factor,
            flow_factor,
        })
    }

    /// Cohesion d at the given equivalent plastic strain.
    #[inline]
    /// tr(eps_pl) / eps_bar = tan(psi) / c (see `Law::plastic_dilatancy`).
    pub fn dilatancy(&self) -> f64 {
        self.tan_psi / self.flow_factor
    }

    pub fn cohesion(&self, peeq: f64) -> f64 {
        self.cohesion_factor * self.table.value(peeq)
    }

    #[inline]
    fn circular(&self) -> bool {
        self.flow_stress_ratio == 1.0
    }

    /// Deviatoric measure t(q, r^3).
    #[inline]
    fn t(&self, q: f64, r3: f64) -> f64 {
        if q <= 0.0 {
            return 0.0;
        }
        let inv_k = 1.0 / self.flow_stress_ratio;
        0.5 * q * (1.0 + inv_k) - 0.5 * (1.0 - inv_k) * r3 / (q * q)
    }

    /// F = t - p tan(beta) - d.
    pub fn yield_function(&self, stress: &[f64; 6], state: &PlasticState) -> f64 {
        let inv = Invariants::of(stress);
        self.t(inv.q2.sqrt(), inv.r3()) - inv.p * self.tan_beta - self.cohesion(state.peeq)
    }

    /// Inside or on the yield surface. Cheap first: t <= q/K, so q^2 <= (K (p tan(beta) + d))^2
    /// proves elasticity without a square root or the third invariant.
    #[inline]
    fn admissible_invariants(&self, inv: &Invariants, state: &PlasticState) -> bool {
        let strength = inv.p * self.tan_beta + self.cohesion(state.peeq);
        if strength < 0.0 {
            return false;
        }
        let bound = self.flow_stress_ratio * strength;
        if inv.q2 <= bound * bound {
            return true;
        }
        !self.circular() && self.t(inv.q2.sqrt(), inv.r3()) <= strength
    }

    #[inline]
    fn admissible(&self, trial: &[f64; 6], state: &PlasticState) -> bool {
        self.admissible_invariants(&Invariants::of(trial), state)
    }

    /// Three-dimensional update; returns sigma_{n+1} : d_eps_pl per unit volume.
    #[inline]
    pub fn update_3d(&self, stress: &mut [f64; 6], state: &mut PlasticState, de: &[f64; 6]) -> f64 {
        self.elastic.update_3d(stress, de);
        let inv = Invariants::of(stress);
        if self.admissible_invariants(&inv, state) {
            return 0.0;
        }
        if self.circular() {
            self.return_circular(stress, state, &inv)
        } else {
            self.return_principal(stress, state, &inv)
        }
    }

    /// K = 1: radial return in the (p, q) plane, exact on each table segment.
    fn return_circular(
        &self,
        stress: &mut [f64; 6],
        state: &mut PlasticState,
        inv: &Invariants,
    ) -> f64 {
        let g3 = 3.0 * self.elastic.shear;
        let kb = self.elastic.bulk;
        let q = inv.q2.sqrt();
        // F(d_lambda) = q - 3G dl - (p + K tan(psi) dl) tan(beta) - m Y(eps_bar + c dl).
        let dl = self.table.solve_linear_return(
            q - inv.p * self.tan_beta,
            g3 + kb * self.tan_psi * self.tan_beta,
            self.cohesion_factor,
            self.flow_factor,
            state.peeq,
        );
        let q_new = q - g3 * dl;
        if q_new <= 0.0 {
            return self.return_apex(stress, state, inv.p, q);
        }
        let p_new = inv.p + kb * self.tan_psi * dl;
        let scale = q_new / q;
        for i in 0..3 {
            stress[i] = inv.s[i] * scale - p_new;
        }
        for i in 3..6 {
            stress[i] = inv.s[i] * scale;
        }
        state.peeq += self.flow_factor * dl;
        // sigma : dG/dsigma = t - p tan(psi) (t is homogeneous of degree 1 in S).
        dl * (q_new - p_new * self.tan_psi)
    }

    /// Return to the apex p = -d/tan(beta), S = 0 (see the module notes).
    fn return_apex(&self, stress: &mut [f64; 6], state: &mut PlasticState, p: f64, q: f64) -> f64 {
        let kb = self.elastic.bulk;
        let (dl, p_new) = if self.tan_beta == 0.0 {
            // Mises-like cone: no apex in tension; only reached for d = 0 and q = 0.
            (q / (3.0 * self.elastic.shear), p)
        } else if self.tan_psi > 0.0 {
            // -p_new tan(beta) = d(eps_bar + c dl), p_new = p + K tan(psi) dl.
            let dl = self
                .table
                .solve_linear_return(
                    -p * self.tan_beta,
                    kb * self.tan_psi * self.tan_beta,
                    self.cohesion_factor,
                    self.flow_factor,
                    state.peeq,
                )
                .max(0.0);
            (dl, p + kb * self.tan_psi * dl)
        } else {
            let dl = q / (3.0 * self.elastic.shear);
            let d = self.cohesion(state.peeq + self.flow_factor * dl);
            (dl, -d / self.tan_beta)
        };
        *stress = [-p_new, -p_new, -p_new, 0.0, 0.0, 0.0];
        state.peeq += self.flow_factor * dl;
        // sigma : d_eps_pl = -p_new tr(d_eps_pl); tr(d_eps_pl) = (p_new - p)/K.
        -p_new * (p_new - p) / kb
    }

    /// K < 1: Newton on the principal stresses and d_lambda.
    fn return_principal(
        &self,
        stress: &mut [f64; 6],
        state: &mut PlasticState,
        inv: &Invariants,
    ) -> f64 {
        let g = self.elastic.shear;
        let lambda = self.elastic.lambda;
        let kb = self.elastic.bulk;
        let q_tr = inv.q2.sqrt();
        if q_tr == 0.0 {
            // Hydrostatic trial outside the cone: only the apex is reachable.
            return self.return_apex(stress, state, inv.p, q_tr);
        }
        let t_tr = self.t(q_tr, inv.r3());
        let (trial, axes) = principal(stress);

        // Start: radial return with t = ratio q, the ratio frozen at the trial's Lode angle.
        let ratio = t_tr / q_tr;
        let mut dl = self.table.solve_linear_return(
            t_tr - inv.p * self.tan_beta,
            3.0 * g * ratio * ratio + kb * self.tan_psi * self.tan_beta,
            self.cohesion_factor,
            self.flow_factor,
            state.peeq,
        );
        let shrink = 1.0 - 3.0 * g * ratio * dl / q_tr;
        if shrink <= 0.0 {
            return self.return_apex(stress, state, inv.p, q_tr);
        }
        let p0 = inv.p + kb * self.tan_psi * dl;
        let mut sig = [0.0; 3];
        for i in 0..3 {
            sig[i] = (trial[i] + inv.p) * shrink - p0;
        }

        let scale = trial
            .iter()
            .fold(self.cohesion(state.peeq), |m, v| m.max(v.abs()));
        let tol = NEWTON_TOLERANCE * scale;
        let mut converged = None;
        for _ in 0..NEWTON_MAX_ITERATIONS {
            let Some(d) = self.t_derivatives(&sig, tol) else {
                return self.return_apex(stress, state, inv.p, q_tr);
            };
            let peeq = state.peeq + self.flow_factor * dl;
            let mut grad_g = d.grad;
            let mut grad_f = d.grad;
            for i in 0..3 {
                grad_g[i] += self.tan_psi / 3.0;
                grad_f[i] += self.tan_beta / 3.0;
            }
            let sum_g = grad_g[0] + grad_g[1] + grad_g[2];
            let mut residual = [0.0; 4];
            let mut c_grad_g = [0.0; 3];
            for i in 0..3 {
                c_grad_g[i] = lambda * sum_g + 2.0 * g * grad_g[i];
                residual[i] = sig[i] - trial[i] + dl * c_grad_g[i];
            }
            residual[3] = d.t - d.p * self.tan_beta - self.cohesion(peeq);
            if residual.iter().all(|r| r.abs() <= tol) {
                converged = Some(d.t - d.p * self.tan_psi);
                break;
            }
            // Jacobian of (R_sigma, R_F) with respect to (sigma, d_lambda).
            let mut jac = [[0.0; 4]; 4];
            for k in 0..3 {
                let col_sum = d.hess[0][k] + d.hess[1][k] + d.hess[2][k];
                for i in 0..3 {
                    let c_h = lambda * col_sum + 2.0 * g * d.hess[i][k];
                    jac[i][k] = if i == k { 1.0 } else { 0.0 } + dl * c_h;
                }
                jac[k][3] = c_grad_g[k];
                jac[3][k] = grad_f[k];
            }
            jac[3][3] = -self.cohesion_factor * self.flow_factor * self.table.slope(peeq);
            let Some(step) = solve4(jac, residual) else {
                break;
            };
            for i in 0..3 {
                sig[i] -= step[i];
            }
            dl -= step[3];
        }
        // Not converged (not met in the tests): the apex is the safe admissible state.
        let Some(t_minus_p_tan_psi) = converged.filter(|_| dl >= 0.0) else {
            return self.return_apex(stress, state, inv.p, q_tr);
        };

        // Back to components: sigma = sum sigma_i v_i v_i^T; d_eps_pl is coaxial.
        let mut out = [0.0; 6];
        for i in 0..3 {
            let [a, b, c] = axes[i];
            out[0] += sig[i] * a * a;
            out[1] += sig[i] * b * b;
            out[2] += sig[i] * c * c;
            out[3] += sig[i] * a * b;
            out[4] += sig[i] * a * c;
            out[5] += sig[i] * b * c;
        }
        *stress = out;
        state.peeq += self.flow_factor * dl;
        // sigma : d_eps_pl = d_lambda (t - p tan(psi)) by Euler's theorem on t.
        dl * t_minus_p_tan_psi
    }

    /// t, its gradient and Hessian in principal stresses; None when q <= `q_min` (apex).
    fn t_derivatives(&self, sig: &[f64; 3], q_min: f64) -> Option<Derivatives> {
        let p = -(sig[0] + sig[1] + sig[2]) / 3.0;
        let s = [sig[0] + p, sig[1] + p, sig[2] + p];
        let ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
        let q = (1.5 * ss).sqrt();
        if q <= q_min || q == 0.0 {
            return None;
        }
        let r3 = 4.5 * (s[0] * s[0] * s[0] + s[1] * s[1] * s[1] + s[2] * s[2] * s[2]);
        let inv_k = 1.0 / self.flow_stress_ratio;
        let a = 0.5 * (1.0 + inv_k);
        let b = 0.5 * (1.0 - inv_k);
        // Reciprocal powers once: divisions dominate the cost of this function.
        let inv_q = 1.0 / q;
        let inv_q2 = inv_q * inv_q;
        let inv_q3 = inv_q2 * inv_q;
        let w = r3 * inv_q2;
        // dq/dsigma_i = 3 s_i / (2q); d(r^3)/dsigma_i = 27/2 (s_i^2 - S:S/3).
        let mut n = [0.0; 3];
        let mut h = [0.0; 3];
        let mut grad = [0.0; 3];
        for i in 0..3 {
            n[i] = 1.5 * s[i] * inv_q;
            h[i] = 13.5 * (s[i] * s[i] - ss / 3.0);
            let dw = h[i] * inv_q2 - 2.0 * r3 * n[i] * inv_q3;
            grad[i] = a * n[i] - b * dw;
        }
        // d2q = 3/(2q) P - n n^T / q; d2(r^3) = 27 (s_i delta_ij - (s_i + s_j)/3);
        // d2w = d2(r^3)/q^2 - 2 (h n^T + n h^T)/q^3 + 6 r^3 n n^T/q^4 - 2 r^3 d2q / q^3.
        let mut hess = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in i..3 {
                let delta = if i == j { 1.0 } else { 0.0 };
                let hq = (1.5 * (delta - 1.0 / 3.0) - n[i] * n[j]) * inv_q;
                let hr = 27.0 * (s[i] * delta - (s[i] + s[j]) / 3.0);
                let hw = hr * inv_q2 - 2.0 * (h[i] * n[j] + n[i] * h[j]) * inv_q3
                    + 6.0 * r3 * n[i] * n[j] * inv_q2 * inv_q2
                    - 2.0 * r3 * hq * inv_q3;
                hess[i][j] = a * hq - b * hw;
                hess[j][i] = hess[i][j];
            }
        }
        Some(Derivatives {
            t: a * q - b * w,
            p,
            grad,
            hess,
        })
    }

    /// Plane-stress update (sigma_33 = 0 by iteration on eps33); returns (dissipation, d_eps33).
    #[inline]
    pub fn update_plane_stress(
        &self,
        stress: &mut [f64; 6],
        state: &mut PlasticState,
        de: &[f64; 3],
    ) -> (f64, f64) {
        plane_stress::update(
            &self.elastic,
            stress,
            state,
            de,
            |trial, st| self.admissible(trial, st),
            |s, st, d| self.update_3d(s, st, d),
        )
    }
}

/// Principal stresses and unit principal axes (`axes[i]` belongs to value i).
/// Without transverse shear (plane stress, and the 2D case in general) the in-plane 2x2
/// problem is solved in closed form; otherwise by nalgebra's symmetric eigen-solver.
fn principal(stress: &[f64; 6]) -> ([f64; 3], [[f64; 3]; 3]) {
    if stress[4] == 0.0 && stress[5] == 0.0 {
        let mean = 0.5 * (stress[0] + stress[1]);
        let half_diff = 0.5 * (stress[0] - stress[1]);
        let radius = half_diff.hypot(stress[3]);
        let angle = 0.5 * stress[3].atan2(half_diff);
        let (sin, cos) = angle.sin_cos();
        return (
            [mean + radius, mean - radius, stress[2]],
            [[cos, sin, 0.0], [-sin, cos, 0.0], [0.0, 0.0, 1.0]],
        );
    }
    let tensor = Matrix3::new(
        stress[0], stress[3], stress[4], stress[3], stress[1], stress[5], stress[4], stress[5],
        stress[2],
    );
    let eigen = SymmetricEigen::new(tensor);
    let v = &eigen.eigenvectors;
    (
        [
            eigen.eigenvalues[0],
            eigen.eigenvalues[1],
            eigen.eigenvalues[2],
        ],
        std::array::from_fn(|i| [v[(0, i)], v[(1, i)], v[(2, i)]]),
    )
}

struct Derivatives {
    t: f64,
    p: f64,
    grad: [f64; 3],
    hess: [[f64; 3]; 3],
}

/// Solves the 4x4 system a x = b by Gaussian elimination with partial pivoting.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let mut pivot = col;
        for row in col + 1..4 {
            if a[row][col].abs() > a[pivot][col].abs() {
                pivot = row;
            }
        }
        if a[pivot][col] == 0.0 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let inv = 1.0 / a[col][col];
        for row in col + 1..4 {
            let f = a[row][col] * inv;
            for k in col..4 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        let mut sum = b[row];
        for k in row + 1..4 {
            sum -= a[row][k] * x[k];
        }
        x[row] = sum / a[row][row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::test_support::{axial_3d, axial_plane_stress, plastic_strain};
    use crate::material::Law;
    use DruckerPragerHardeningKind::{Compression, Shear, Tension};

    /// Ballast of the 2D jointed-rail deck (003_883036112c3b6746.txt): *Elastic 2.1e8, 0.3;
    /// *Drucker Prager 45, K, 15; *Drucker Prager Hardening 400000, 0.
    fn ballast(
        k: f64,
        psi: f64,
        kind: DruckerPragerHardeningKind,
        table: &[(f64, f64)],
    ) -> DruckerPrager {
        DruckerPrager::new(Elastic::new(2.1e8, 0.3), 45.0, k, psi, kind, table).unwrap()
    }

    /// Relative size of F for the consistency checks: the terms of F.
    fn f_scale(dp: &DruckerPrager, stress: &[f64; 6], state: &PlasticState) -> f64 {
        let inv = Invariants::of(stress);
        inv.q2.sqrt() + (inv.p * dp.tan_beta).abs() + dp.cohesion(state.peeq)
    }

    /// Drives uniaxial stress along axis 1 (3D or plane stress) to total strain `strain` in
    /// `steps` increments, checking F = 0 after every plastic step and sigma_33 = 0 in plane
    /// stress. Returns the final stress, state and summed dissipation.
    fn uniaxial(
        dp: &DruckerPrager,
        strain: f64,
        steps: usize,
        plane: bool,
    ) -> ([f64; 6], PlasticState, f64) {
        let law = Law::DruckerPrager(dp.clone());
        let (mut s, mut st) = ([0.0; 6], PlasticState::default());
        let mut dissipation = 0.0;
        for _ in 0..steps {
            let before = st.peeq;
            let step = if plane {
                axial_plane_stress(&law, &mut s, &mut st, strain / steps as f64)
            } else {
                axial_3d(&law, &mut s, &mut st, strain / steps as f64, 0.0)
            };
            dissipation += step.dissipation;
            if st.peeq > before {
                // Consistency after a plastic update: F = 0 to 1e-8 of its terms.
                let f = dp.yield_function(&s, &st);
                assert!(f.abs() <= 1e-8 * f_scale(dp, &s, &st), "F = {f:e}");
            }
            if plane {
                // Plane stress honoured: sigma_33 below 1e-6 of the Mises stress (issue 3).
                assert!(s[2].abs() <= 1e-6 * crate::material::mises(&s));
            }
        }
        (s, st, dissipation)
    }

    #[test]
    fn t_derivatives_match_finite_differences() {
        // Central differences of t(sigma) with step h: truncation O(h^2), round-off
        // O(eps t / h); h = 1e-4 |sigma| leaves ~1e-7 relative, so 1e-5 is a safe bound.
        let dp = ballast(0.8, 15.0, Compression, &[(4e5, 0.0)]);
        let sig = [-3.0e5, 1.2e5, -0.7e5];
        let d = dp.t_derivatives(&sig, 0.0).unwrap();
        let h = 30.0;
        let eval = |x: &[f64; 3]| dp.t_derivatives(x, 0.0).unwrap();
        for k in 0..3 {
            let (mut up, mut dn) = (sig, sig);
            up[k] += h;
            dn[k] -= h;
            let (du, dd) = (eval(&up), eval(&dn));
            let fd = (du.t - dd.t) / (2.0 * h);
            assert!(
                (fd - d.grad[k]).abs() <= 1e-5 * d.grad[k].abs().max(1.0),
                "grad {k}"
            );
            for i in 0..3 {
                let fd = (du.grad[i] - dd.grad[i]) / (2.0 * h);
                let scale = d.hess[i][k].abs().max(1e-6 / 3e5);
                assert!((fd - d.hess[i][k]).abs() <= 1e-5 * scale, "hess {i}{k}");
            }
        }
        // And t itself against the component form (q, r^3 from the determinant).
        let inv = Invariants::of(&[sig[0], sig[1], sig[2], 0.0, 0.0, 0.0]);
        assert!((dp.t(inv.q2.sqrt(), inv.r3()) - d.t).abs() <= 1e-9 * d.t);
    }

    #[test]
    fn uniaxial_compression_yields_at_sigma_c() {
        // Compression meridian: t = q = sigma, p = sigma/3, so F = 0 at
        // sigma (1 - tan(beta)/3) = d = (1 - tan(beta)/3) sigma_c -> sigma = sigma_c.
        // Perfect plasticity: PEEQ = |eps11_pl| = |eps| - sigma_c/E (ABAQUS's definition of
        // the equivalent plastic strain for compression hardening).
        for k in [1.0, 0.8] {
            for plane in [false, true] {
                let dp = ballast(k, 15.0, Compression, &[(4e5, 0.0)]);
                let strain = -5.0 * 4e5 / 2.1e8;
                let (s, st, _) = uniaxial(&dp, strain, 200, plane);
                // Tolerance 0.5 % (issue 3).
                assert!(
                    (s[0] + 4e5).abs() <= 0.005 * 4e5,
                    "K {k} plane {plane}: {}",
                    s[0]
                );
                let peeq = strain.abs() - 4e5 / 2.1e8;
                assert!(
                    (st.peeq - peeq).abs() <= 0.005 * peeq,
                    "K {k}: peeq {}",
                    st.peeq
                );
            }
        }
    }

    #[test]
    fn uniaxial_tension_yields_at_d_over_tension_factor() {
        // Tension meridian: r = q, t = q/K; F = 0 at sigma (1/K + tan(beta)/3) = d.
        for k in [1.0, 0.8] {
            for plane in [false, true] {
                let dp = ballast(k, 15.0, Compression, &[(4e5, 0.0)]);
                let d = dp.cohesion(0.0);
                let sigma_t = d / (1.0 / k + dp.tan_beta / 3.0);
                let (s, _, _) = uniaxial(&dp, 5.0 * sigma_t / 2.1e8, 200, plane);
                // Tolerance 0.5 % (issue 3).
                assert!(
                    (s[0] - sigma_t).abs() <= 0.005 * sigma_t,
                    "K {k} plane {plane}: {}",
                    s[0]
                );
            }
        }
    }

    #[test]
    fn tension_and_shear_hardening_types_follow_abaqus_definitions() {
        // type=TENSION: d = (1/K + tan(beta)/3) sigma_t, so uniaxial tension yields at the
        // table value; PEEQ = eps11_pl = eps - sigma_t/E.
        let dp = ballast(0.8, 15.0, Tension, &[(1e5, 0.0)]);
        let strain = 5.0 * 1e5 / 2.1e8;
        let (s, st, _) = uniaxial(&dp, strain, 200, false);
        assert!((s[0] - 1e5).abs() <= 0.005 * 1e5, "{}", s[0]);
        let peeq = strain - 1e5 / 2.1e8;
        assert!((st.peeq - peeq).abs() <= 0.005 * peeq, "{}", st.peeq);

        // type=SHEAR, K = 1, psi = 0 (no dilation, so p stays 0 under simple shear):
        // d = sqrt(3) tau (1 + 1/K)/2 = sqrt(3) tau and F = sqrt(3) sigma_12 - d -> the
        // shear stress saturates at tau; PEEQ = gamma_pl/sqrt(3) = (gamma - tau/G)/sqrt(3).
        let dp = DruckerPrager::new(
            Elastic::new(2.1e8, 0.3),
            45.0,
            1.0,
            0.0,
            Shear,
            &[(1e5, 0.0)],
        )
        .unwrap();
        let g = dp.elastic.shear;
        let gamma = 5.0 * 1e5 / g;
        let (mut s, mut st) = ([0.0; 6], PlasticState::default());
        for _ in 0..100 {
            dp.update_3d(&mut s, &mut st, &[0.0, 0.0, 0.0, gamma / 100.0, 0.0, 0.0]);
        }
        assert!((s[3] - 1e5).abs() <= 0.005 * 1e5, "{}", s[3]);
        let peeq = (gamma - 1e5 / g) / 3f64.sqrt();
        assert!((st.peeq - peeq).abs() <= 0.005 * peeq, "{}", st.peeq);
    }

    #[test]
    fn compression_hardening_matches_linear_closed_form() {
        // d = (1 - tan(beta)/3) (sigma_c0 + H eps_bar), eps_bar = |eps11_pl|: the uniaxial
        // compression curve is sigma = sigma_c0 + H eps_p with eps = sigma/E + eps_p, so
        // eps_p = (|eps| - sigma_c0/E) E / (E + H). K = 0.8 exercises the Newton return.
        let (sc, h, e) = (4e5, 2e7, 2.1e8);
        for k in [1.0, 0.8] {
            let dp = ballast(k, 15.0, Compression, &[(sc, 0.0), (sc + h * 0.1, 0.1)]);
            let strain = -0.01;
            let (s, st, dissipation) = uniaxial(&dp, strain, 400, false);
            let eps_p = (strain.abs() - sc / e) * e / (e + h);
            let sigma = sc + h * eps_p;
            // Tolerance 0.5 % (issue 3).
            assert!((s[0] + sigma).abs() <= 0.005 * sigma, "K {k}: {}", s[0]);
            assert!(
                (st.peeq - eps_p).abs() <= 0.005 * eps_p,
                "K {k}: {}",
                st.peeq
            );
            // Plastic work of the uniaxial curve: int sigma d eps_p = sc eps_p + H eps_p^2/2;
            // the backward-Euler sum exceeds it by H eps_p d_eps_p / 2 only (0.1 % here).
            let work = sc * eps_p + 0.5 * h * eps_p * eps_p;
            assert!(
                (dissipation - work).abs() <= 0.005 * work,
                "{dissipation} vs {work}"
            );
        }
    }

    #[test]
    fn triaxial_compression_axial_stress_and_dilatancy() {
        // Confining pressure pc, axial compression: sigma_11 = -(pc + ds), sigma_22 = sigma_33
        // = -pc. Compression meridian (t = q = ds), p = pc + ds/3:
        // F = ds - (pc + ds/3) tan(beta) - d = 0 -> ds = (d + pc tan(beta)) / (1 - tan(beta)/3).
        // Flow on the meridian: dt/dsigma = dq/dsigma, so d_eps_pl = dl (3/2 S/q + tan(psi)/3 I):
        // d_eps_v_pl = tr = dl tan(psi), d_eps_q_pl = sqrt(2/3 e_pl:e_pl) = dl, and the
        // dilatancy ratio d_eps_v_pl / d_eps_q_pl = tan(psi).
        let pc = 1e5;
        for k in [1.0, 0.8] {
            let dp = ballast(k, 15.0, Compression, &[(4e5, 0.0)]);
            let law = Law::DruckerPrager(dp.clone());
            let d = dp.cohesion(0.0);
            let ds = (d + pc * dp.tan_beta) / (1.0 - dp.tan_beta / 3.0);
            let (mut s, mut st) = ([-pc, -pc, -pc, 0.0, 0.0, 0.0], PlasticState::default());
            let (mut ev, mut eq) = (0.0, 0.0);
            for i in 0..300 {
                let before = s;
                let step = axial_3d(&law, &mut s, &mut st, -1e-5, -pc);
                if i >= 250 {
                    // Steady perfectly plastic flow: accumulate the plastic strain rates.
                    let ep = plastic_strain(&dp.elastic, &step.strain, &before, &s);
                    let v = ep[0] + ep[1] + ep[2];
                    let dev = [ep[0] - v / 3.0, ep[1] - v / 3.0, ep[2] - v / 3.0];
                    ev += v;
                    eq +=
                        (2.0 / 3.0 * (dev[0] * dev[0] + dev[1] * dev[1] + dev[2] * dev[2])).sqrt();
                }
            }
            // Tolerance 0.5 % on the axial stress, 2 % on the ratio (issue 3).
            assert!(
                (s[0] + pc + ds).abs() <= 0.005 * (pc + ds),
                "K {k}: {}",
                s[0]
            );
            assert!(st.peeq > 0.0 && ev > 0.0, "dilatant flow expected");
            let ratio = ev / eq;
            assert!(
                (ratio - dp.tan_psi).abs() <= 0.02 * dp.tan_psi,
                "K {k}: ratio {ratio}"
            );
        }
    }

    #[test]
    fn hydrostatic_tension_returns_to_the_apex() {
        // Beyond the apex no cone point is reachable; the stress goes to p = -d/tan(beta),
        // S = 0 (F = -p tan(beta) - d = 0), for any K and with or without dilation.
        for k in [1.0, 0.8] {
            for psi in [15.0, 0.0] {
                let dp = ballast(k, psi, Compression, &[(4e5, 0.0)]);
                let apex = -dp.cohesion(0.0) / dp.tan_beta;
                // Trial pressure three times past the apex: p_tr = -3 K_bulk eps_v.
                let ev = 3.0 * apex.abs() / dp.elastic.bulk / 3.0;
                let (mut s, mut st) = ([0.0; 6], PlasticState::default());
                let dissipation = dp.update_3d(&mut s, &mut st, &[ev, ev, ev, 0.0, 0.0, 0.0]);
                for i in 0..3 {
                    // Exact by construction; 1e-12 covers round-off.
                    assert!(
                        (s[i] + apex).abs() <= 1e-12 * apex.abs(),
                        "K {k} psi {psi}: {s:?}"
                    );
                }
                assert!(s[3..].iter().all(|&v| v == 0.0));
                // Dissipation -p tr(d_eps_pl) > 0 in tension. PEEQ grows through
                // d_lambda = tr(d_eps_pl)/tan(psi); with psi = 0 and no deviator the
                // cut-off takes no multiplier (module notes).
                assert!(dissipation > 0.0);
                assert_eq!(st.peeq > 0.0, psi > 0.0);
                // A trial with some shear beyond the apex goes there too (K = 1: q_tr small
                // against the volumetric excess; the cone return would need q < 0).
                let (mut s, mut st) = ([0.0; 6], PlasticState::default());
                dp.update_3d(&mut s, &mut st, &[ev, ev, ev, 1e-4, 0.0, 0.0]);
                assert!(
                    (s[0] + apex).abs() <= 1e-12 * apex.abs() && s[3] == 0.0,
                    "{s:?}"
                );
            }
        }
    }

    #[test]
    fn principal_axes_reconstruct_the_stress() {
        // sigma = sum_i sigma_i v_i v_i^T for both branches (closed-form 2x2 and general);
        // round-off only, 1e-12 of the largest component.
        for stress in [
            [3.0, -1.0, 0.5, 2.0, 0.0, 0.0],
            [3.0, -1.0, 0.5, 2.0, -0.7, 1.1],
        ] {
            let (values, axes) = principal(&stress);
            let mut back = [0.0; 6];
            for i in 0..3 {
                let [a, b, c] = axes[i];
                let v = values[i];
                back = [
                    back[0] + v * a * a,
                    back[1] + v * b * b,
                    back[2] + v * c * c,
                    back[3] + v * a * b,
                    back[4] + v * a * c,
                    back[5] + v * b * c,
                ];
            }
            for k in 0..6 {
                assert!((back[k] - stress[k]).abs() <= 1e-12 * 3.0, "{back:?}");
            }
        }
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let e = Elastic::new(2.1e8, 0.3);
        assert!(DruckerPrager::new(e, 45.0, 0.7, 15.0, Compression, &[(4e5, 0.0)]).is_err());
        assert!(DruckerPrager::new(e, 45.0, 1.1, 15.0, Compression, &[(4e5, 0.0)]).is_err());
        assert!(DruckerPrager::new(e, -1.0, 0.8, 15.0, Compression, &[(4e5, 0.0)]).is_err());
        assert!(DruckerPrager::new(e, 45.0, 0.8, 15.0, Compression, &[]).is_err());
        // beta < psi is allowed (ABAQUS accepts it; the deck reader warns).
        assert!(DruckerPrager::new(e, 10.0, 0.8, 15.0, Compression, &[(4e5, 0.0)]).is_ok());
    }
}
