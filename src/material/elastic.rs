//! Isotropic linear elasticity (`*Elastic`), as an incremental (hypoelastic) update so
//! that it composes with the plastic laws.

/// Isotropic elastic constants, with the Lamé parameters precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    pub young: f64,
    pub poisson: f64,
    /// Lamé's first parameter lambda.
    pub lambda: f64,
    /// Shear modulus mu = G.
    pub shear: f64,
    /// Bulk modulus K.
    pub bulk: f64,
}

impl Elastic {
    pub fn new(young: f64, poisson: f64) -> Self {
        let shear = young / (2.0 * (1.0 + poisson));
        let lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
        let bulk = young / (3.0 * (1.0 - 2.0 * poisson));
        Elastic {
            young,
            poisson,
            lambda,
            shear,
            bulk,
        }
    }

    /// P-wave (constrained) modulus lambda + 2 mu: rho c_d^2 in 3D.
    pub fn dilatational_modulus(&self) -> f64 {
        self.lambda + 2.0 * self.shear
    }

    /// Plane-stress dilatational modulus E / (1 - nu^2): rho c_d^2 for CPS elements.
    pub fn plane_stress_modulus(&self) -> f64 {
        self.young / (1.0 - self.poisson * self.poisson)
    }

    /// The elastic strain of a stress, C^-1 : sigma (engineering shears gamma = tau / mu):
    /// eps_11 = (sigma_11 - nu (sigma_22 + sigma_33)) / E and its permutations.
    pub fn compliance(&self, s: &[f64; 6]) -> [f64; 6] {
        let (e, nu) = (self.young, self.poisson);
        [
            (s[0] - nu * (s[1] + s[2])) / e,
            (s[1] - nu * (s[0] + s[2])) / e,
            (s[2] - nu * (s[0] + s[1])) / e,
            s[3] / self.shear,
            s[4] / self.shear,
            s[5] / self.shear,
        ]
    }

    /// sigma += lambda tr(d_eps) I + 2 mu d_eps (engineering shear: d_tau = mu d_gamma).
    #[inline]
    pub fn update_3d(&self, stress: &mut [f64; 6], de: &[f64; 6]) {
        let lv = self.lambda * (de[0] + de[1] + de[2]);
        let two_mu = 2.0 * self.shear;
        stress[0] += lv + two_mu * de[0];
        stress[1] += lv + two_mu * de[1];
        stress[2] += lv + two_mu * de[2];
        stress[3] += self.shear * de[3];
        stress[4] += self.shear * de[4];
        stress[5] += self.shear * de[5];
    }

    /// Plane-stress update from (d_eps11, d_eps22, d_gamma12); returns d_eps33, the
    /// out-of-plane strain increment that keeps sigma_33 = 0.
    #[inline]
    pub fn update_plane_stress(&self, stress: &mut [f64; 6], de: &[f64; 3]) -> f64 {
        let c = self.plane_stress_modulus();
        let nu = self.poisson;
        stress[0] += c * (de[0] + nu * de[1]);
        stress[1] += c * (nu * de[0] + de[1]);
        stress[3] += self.shear * de[2];
        -nu / (1.0 - nu) * (de[0] + de[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniaxial_stress_state_recovers_young_and_poisson() {
        // Hooke's law: eps = (1/E) [sigma - nu (tr sigma - sigma)]; apply the strain of a
        // uniaxial stress of 1 MPa and expect exactly that stress back (round-off only).
        let m = Elastic::new(210e9, 0.3);
        let s = 1e6;
        let e11 = s / m.young;
        let e22 = -m.poisson * s / m.young;
        let mut stress = [0.0; 6];
        m.update_3d(&mut stress, &[e11, e22, e22, 0.0, 0.0, 0.0]);
        assert!((stress[0] - s).abs() < 1e-6 * s);
        assert!(stress[1].abs() < 1e-6 * s && stress[2].abs() < 1e-6 * s);

        let mut ps = [0.0; 6];
        let e33 = m.update_plane_stress(&mut ps, &[e11, e22, 0.0]);
        assert!((ps[0] - s).abs() < 1e-6 * s && ps[1].abs() < 1e-6 * s);
        assert!((e33 - e22).abs() < 1e-12);
    }
}
