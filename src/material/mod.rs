//! Materials as pure stress updates: `(state, strain increment) -> (stress, state)`.
//!
//! Stress and strain use ABAQUS component order 11, 22, 33, 12, 13, 23 with engineering
//! shear strains. Every update works on the Cauchy stress of one integration point and
//! returns the plastic dissipation per unit volume of the increment (zero for elastic).
//! The solver owns the loops; nothing here allocates.

pub mod drucker_prager;
pub mod elastic;
mod plane_stress;
pub mod table;
#[cfg(test)]
mod test_support;
pub mod von_mises;

pub use drucker_prager::DruckerPrager;
pub use elastic::Elastic;
pub use table::YieldTable;
pub use von_mises::Mises;

use crate::model;

/// Internal variables of a plastic integration point (plain `f64`s: element states are
/// viewed as flat arrays, see `engine::block`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PlasticState {
    /// Equivalent plastic strain PEEQ.
    pub peeq: f64,
    /// Back stress (kinematic hardening), component order as the stress.
    pub back_stress: [f64; 6],
}

/// A material law prepared for the time loop.
#[derive(Clone, Debug, PartialEq)]
pub enum Law {
    Elastic(Elastic),
    Mises(Mises),
    DruckerPrager(DruckerPrager),
}

impl Law {
    /// Builds the law of a deck material (`*Elastic` with optional `*Plastic` or
    /// `*Drucker Prager`). The deck reader reports bad data with file and line; this guards
    /// again so that no invalid law reaches the time loop.
    pub fn from_model(material: &model::Material) -> Result<Law, String> {
        let name = &material.name;
        let Some(e) = material.elastic else {
            return Err(format!("material {name}: *Elastic is missing"));
        };
        if !(e.young > 0.0 && e.young.is_finite()) {
            return Err(format!(
                "material {name}: Young's modulus {} must be > 0",
                e.young
            ));
        }
        if !(e.poisson > -1.0 && e.poisson < 0.5) {
            return Err(format!(
                "material {name}: Poisson's ratio {} must lie in (-1, 0.5)",
                e.poisson
            ));
        }
        let elastic = Elastic::new(e.young, e.poisson);
        let law = match &material.plasticity {
            None => Law::Elastic(elastic),
            Some(model::Plasticity::Mises { table, hardening }) => {
                Law::Mises(Mises::new(elastic, table, *hardening)?)
            }
            Some(model::Plasticity::DruckerPrager {
                friction_angle,
                flow_stress_ratio,
                dilation_angle,
                hardening,
            }) => Law::DruckerPrager(DruckerPrager::new(
                elastic,
                *friction_angle,
                *flow_stress_ratio,
                *dilation_angle,
                hardening.kind,
                &hardening.table,
            )?),
        };
        Ok(law)
    }

    /// The elastic constants (wave speed, hourglass stiffness; plasticity does not change
    /// the stable increment).
    pub fn elastic(&self) -> &Elastic {
        match self {
            Law::Elastic(e) => e,
            Law::Mises(m) => &m.elastic,
            Law::DruckerPrager(d) => &d.elastic,
        }
    }

    /// The plastic volume strain per unit of PEEQ, tr(eps_pl) / eps_bar: 0 for Mises
    /// (isochoric flow), tan(psi) / c for Drucker-Prager (tr(dG/dsigma) = tan(psi), d_eps_bar
    /// = c d_lambda; not at the apex cut-off of psi = 0, where the stress is moved to the
    /// apex without the flow rule).
    pub fn plastic_dilatancy(&self) -> f64 {
        match self {
            Law::Elastic(_) | Law::Mises(_) => 0.0,
            Law::DruckerPrager(d) => d.dilatancy(),
        }
    }

    /// True when the law carries plastic internal variables.
    pub fn is_plastic(&self) -> bool {
        !matches!(self, Law::Elastic(_))
    }

    /// Three-dimensional stress update; returns the plastic dissipation per unit volume,
    /// sigma_{n+1} : d_eps_pl (ABAQUS ALLPD; with kinematic hardening it includes the energy
    /// stored by the back stress and an increment may be negative on reversed loading).
    #[inline]
    pub fn update_3d(
        &self,
        stress: &mut [f64; 6],
        state: &mut PlasticState,
        strain_increment: &[f64; 6],
    ) -> f64 {
        match self {
            Law::Elastic(e) => {
                e.update_3d(stress, strain_increment);
                0.0
            }
            Law::Mises(m) => m.update_3d(stress, state, strain_increment),
            Law::DruckerPrager(d) => d.update_3d(stress, state, strain_increment),
        }
    }

    /// Plane-stress update (sigma_33 = sigma_13 = sigma_23 = 0) from the in-plane strain
    /// increment (eps11, eps22, gamma12). Returns (plastic dissipation per unit volume,
    /// out-of-plane strain increment eps33).
    #[inline]
    pub fn update_plane_stress(
        &self,
        stress: &mut [f64; 6],
        state: &mut PlasticState,
        strain_increment: &[f64; 3],
    ) -> (f64, f64) {
        match self {
            Law::Elastic(e) => (0.0, e.update_plane_stress(stress, strain_increment)),
            Law::Mises(m) => m.update_plane_stress(stress, state, strain_increment),
            Law::DruckerPrager(d) => d.update_plane_stress(stress, state, strain_increment),
        }
    }
}

/// Von Mises equivalent stress of a 6-component stress (11, 22, 33, 12, 13, 23).
#[inline]
pub fn mises(s: &[f64; 6]) -> f64 {
    let d1 = s[0] - s[1];
    let d2 = s[1] - s[2];
    let d3 = s[2] - s[0];
    (0.5 * (d1 * d1 + d2 * d2 + d3 * d3) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])).sqrt()
}

#[cfg(test)]
mod tests {
    use super::test_support::{plastic_strain, Rng};
    use super::*;
    use crate::model::{DruckerPragerHardening, DruckerPragerHardeningKind, MisesHardening};
    use std::hint::black_box;

    #[test]
    fn mises_of_uniaxial_and_pure_shear() {
        // Uniaxial: q = |sigma|; pure shear: q = sqrt(3) tau (definition of q).
        assert!((mises(&[100.0, 0.0, 0.0, 0.0, 0.0, 0.0]) - 100.0).abs() < 1e-12);
        assert!((mises(&[0.0, 0.0, 0.0, 10.0, 0.0, 0.0]) - 10.0 * 3f64.sqrt()).abs() < 1e-12);
    }

    fn material(plasticity: Option<model::Plasticity>) -> model::Material {
        model::Material {
            name: "Ballast".into(),
            density: Some(1600.0),
            elastic: Some(model::Elastic {
                young: 2.1e8,
                poisson: 0.3,
            }),
            damping_alpha: 0.0,
            plasticity,
            origin: model::Origin::default(),
        }
    }

    fn deck_ballast(k: f64) -> model::Plasticity {
        // The source deck's *Drucker Prager 45, 0.8, 15 / *Drucker Prager Hardening 400000, 0.
        model::Plasticity::DruckerPrager {
            friction_angle: 45.0,
            flow_stress_ratio: k,
            dilation_angle: 15.0,
            hardening: DruckerPragerHardening {
                kind: DruckerPragerHardeningKind::Compression,
                table: vec![(4e5, 0.0)],
            },
        }
    }

    #[test]
    fn from_model_builds_each_law_and_guards_bad_data() {
        let mut m = material(None);
        assert!(matches!(Law::from_model(&m), Ok(Law::Elastic(_))));
        m.elastic = None;
        let err = Law::from_model(&m).unwrap_err();
        assert!(
            err.contains("*Elastic is missing") && err.contains("Ballast"),
            "{err}"
        );

        let law = Law::from_model(&material(Some(deck_ballast(0.8)))).unwrap();
        let Law::DruckerPrager(dp) = &law else {
            panic!("Drucker-Prager expected")
        };
        // Compression hardening: d = (1 - tan(45 deg)/3) 400 kPa = 266.7 kPa.
        assert!((dp.cohesion(0.0) - 4e5 * 2.0 / 3.0).abs() < 1e-6);
        assert!(law.is_plastic());
        assert_eq!(law.elastic().young, 2.1e8);
        assert!(Law::from_model(&material(Some(deck_ballast(0.7)))).is_err());

        let mises_law = Law::from_model(&material(Some(model::Plasticity::Mises {
            table: vec![(520e6, 0.0)],
            hardening: MisesHardening::Isotropic,
        })))
        .unwrap();
        assert!(matches!(mises_law, Law::Mises(_)));
        let mut bad = material(None);
        bad.elastic = Some(model::Elastic {
            young: 1.0,
            poisson: 0.5,
        });
        assert!(Law::from_model(&bad).is_err());
    }

    /// The laws of the property tests: Mises isotropic and kinematic (steel), and
    /// Drucker-Prager K = 1 and 0.8, with and without dilation, with hardening (ballast).
    fn laws() -> Vec<(Law, f64)> {
        let steel = Elastic::new(210e9, 0.3);
        let ballast = Elastic::new(2.1e8, 0.3);
        let hardening = [(5e8, 0.0), (6e8, 0.01), (6.5e8, 0.05)];
        let dp_table = [(4e5, 0.0), (5e5, 0.01)];
        let dp = |k, psi, table: &[(f64, f64)]| {
            Law::DruckerPrager(
                DruckerPrager::new(
                    ballast,
                    45.0,
                    k,
                    psi,
                    DruckerPragerHardeningKind::Compression,
                    table,
                )
                .unwrap(),
            )
        };
        vec![
            (
                Law::Mises(Mises::new(steel, &hardening, MisesHardening::Isotropic).unwrap()),
                5e8,
            ),
            (
                Law::Mises(Mises::new(steel, &hardening, MisesHardening::Kinematic).unwrap()),
                5e8,
            ),
            (dp(1.0, 15.0, &dp_table), 4e5),
            (dp(0.8, 15.0, &dp_table), 4e5),
            (dp(0.8, 0.0, &[(4e5, 0.0)]), 4e5),
            (dp(0.9, 45.0, &dp_table), 4e5),
        ]
    }

    fn yield_function(law: &Law, stress: &[f64; 6], state: &PlasticState) -> f64 {
        match law {
            Law::Elastic(_) => f64::NEG_INFINITY,
            Law::Mises(m) => m.yield_function(stress, state),
            Law::DruckerPrager(d) => d.yield_function(stress, state),
        }
    }

    #[test]
    fn random_paths_are_consistent_elastic_exact_and_dissipative() {
        // Property test over random strain paths (fixed seed): after every plastic update
        // F = 0 to 1e-8 of the yield stress; an increment whose elastic trial is inside the
        // surface returns exactly the elastic update; sigma_33 = 0 in plane stress; the
        // returned dissipation equals sigma_{n+1} : d_eps_pl recovered from Hooke's law and
        // is >= 0 (for kinematic hardening the part (sigma - alpha) : d_eps_pl is, the rest
        // is energy stored by the back stress).
        let mut rng = Rng::new(20240611);
        for (law, sy) in laws() {
            let e = *law.elastic();
            let yield_strain = sy / e.young;
            for plane in [false, true] {
                let (mut s, mut st) = ([0.0; 6], PlasticState::default());
                let (mut plastic_steps, mut elastic_steps) = (0, 0);
                for i in 0..3000 {
                    // Mostly small steps, a drift that changes with the block of steps, and
                    // an occasional large jump (apex, large returns).
                    let size = if i % 97 == 0 { 3.0 } else { 0.3 };
                    let drift = ((i / 200) as f64 * 1.7).sin();
                    let mut de = [0.0; 6];
                    for (k, v) in de.iter_mut().enumerate() {
                        let bias = if k < 3 { 0.2 * drift } else { 0.0 };
                        *v = yield_strain * size * (rng.symmetric() + bias);
                    }
                    if plane {
                        de[2] = 0.0;
                        de[4] = 0.0;
                        de[5] = 0.0;
                    }
                    let (before, state_before) = (s, st);
                    let mut trial = s;
                    let (dissipation, strain) = if plane {
                        let e33 = e.update_plane_stress(&mut trial, &[de[0], de[1], de[3]]);
                        let (d, e33_law) =
                            law.update_plane_stress(&mut s, &mut st, &[de[0], de[1], de[3]]);
                        if st.peeq == state_before.peeq
                            && st.back_stress == state_before.back_stress
                        {
                            assert_eq!(e33, e33_law);
                        }
                        (d, [de[0], de[1], e33_law, de[3], 0.0, 0.0])
                    } else {
                        e.update_3d(&mut trial, &de);
                        (law.update_3d(&mut s, &mut st, &de), de)
                    };
                    let f_trial = yield_function(&law, &trial, &state_before);
                    if f_trial <= 0.0 {
                        elastic_steps += 1;
                        assert_eq!(s, trial, "elastic increment must be the elastic update");
                        assert_eq!(dissipation, 0.0);
                        continue;
                    }
                    plastic_steps += 1;
                    let f = yield_function(&law, &s, &st);
                    assert!(f.abs() <= 1e-8 * sy, "step {i}: F = {f:e} ({law:?})");
                    if plane {
                        assert!(s[2].abs() <= 1e-6 * mises(&s), "sigma_33 = {}", s[2]);
                    }
                    let ep = plastic_strain(&e, &strain, &before, &s);
                    let work: f64 = (0..6).map(|k| s[k] * ep[k]).sum();
                    let norm: f64 = (0..6).map(|k| (s[k] * ep[k]).abs()).sum();
                    // Round-off of the strain recovery: ~1e-16 E |eps| per component.
                    let tol = 1e-7 * norm + 1e-12 * sy * yield_strain;
                    assert!(
                        (dissipation - work).abs() <= tol,
                        "{dissipation:e} vs {work:e}"
                    );
                    let stored: f64 = match &law {
                        Law::Mises(m) if m.hardening == MisesHardening::Kinematic => {
                            let a = &st.back_stress;
                            (0..6).map(|k| a[k] * ep[k]).sum()
                        }
                        _ => 0.0,
                    };
                    assert!(dissipation - stored >= -tol, "step {i} plane {plane}: negative dissipation {dissipation:e}, F_trial {f_trial:e}, {s:?} {st:?} before {before:?} {state_before:?} de {de:?}");
                }
                // The path must exercise both branches for the test to mean anything.
                assert!(
                    plastic_steps > 100 && elastic_steps > 100,
                    "{plastic_steps} {elastic_steps}"
                );
            }
        }
    }

    /// ns per call of `update` over `n` calls, each from the same start state.
    fn time_updates(n: usize, mut update: impl FnMut() -> f64) -> f64 {
        let start = std::time::Instant::now();
        let mut sink = 0.0;
        for _ in 0..n {
            sink += update();
        }
        black_box(sink);
        start.elapsed().as_nanos() as f64 / n as f64
    }

    #[test]
    #[ignore = "micro-benchmark: run with --ignored --nocapture"]
    fn bench_material_updates() {
        let n = 2_000_000;
        let ballast = Elastic::new(2.1e8, 0.3);
        let dp = |k| {
            Law::DruckerPrager(
                DruckerPrager::new(
                    ballast,
                    45.0,
                    k,
                    15.0,
                    DruckerPragerHardeningKind::Compression,
                    &[(4e5, 0.0)],
                )
                .unwrap(),
            )
        };
        let steel = Law::Mises(
            Mises::new(
                Elastic::new(210e9, 0.3),
                &[(5e8, 0.0), (6e8, 0.01)],
                MisesHardening::Isotropic,
            )
            .unwrap(),
        );
        let cases: Vec<(&str, Law, [f64; 6], [f64; 6])> = vec![
            // (name, law, start stress, strain increment)
            (
                "elastic",
                Law::Elastic(ballast),
                [-1e5, -1e5, -1e5, 1e4, 0.0, 0.0],
                [1e-6, -2e-6, 0.0, 1e-6, 0.0, 0.0],
            ),
            (
                "DP K=1 elastic range",
                dp(1.0),
                [-1e5, -1e5, -1e5, 1e4, 0.0, 0.0],
                [1e-6, -2e-6, 0.0, 1e-6, 0.0, 0.0],
            ),
            (
                "DP K=0.8 elastic range",
                dp(0.8),
                [-1e5, -1e5, -1e5, 1e4, 0.0, 0.0],
                [1e-6, -2e-6, 0.0, 1e-6, 0.0, 0.0],
            ),
            (
                "DP K=1 plastic",
                dp(1.0),
                [-4e5, 0.0, 0.0, 0.0, 0.0, 0.0],
                [-1e-4, 3e-5, 3e-5, 1e-5, 0.0, 0.0],
            ),
            (
                "DP K=0.8 plastic",
                dp(0.8),
                [-4e5, 0.0, 0.0, 0.0, 0.0, 0.0],
                [-1e-4, 3e-5, 3e-5, 1e-5, 0.0, 0.0],
            ),
            (
                "Mises elastic range",
                steel.clone(),
                [1e8, 0.0, 0.0, 0.0, 0.0, 0.0],
                [1e-6, 0.0, 0.0, 0.0, 0.0, 0.0],
            ),
            (
                "Mises plastic",
                steel,
                [5e8, 0.0, 0.0, 0.0, 0.0, 0.0],
                [1e-4, -3e-5, -3e-5, 0.0, 0.0, 0.0],
            ),
        ];
        for (name, law, start, de) in &cases {
            let ns = time_updates(n, || {
                let (mut s, mut st) = (black_box(*start), PlasticState::default());
                law.update_3d(&mut s, &mut st, black_box(de)) + s[0]
            });
            let ns_ps = time_updates(n / 4, || {
                let (mut s, mut st) = (black_box(*start), PlasticState::default());
                s[2] = 0.0;
                let (d, e33) =
                    law.update_plane_stress(&mut s, &mut st, black_box(&[de[0], de[1], de[3]]));
                d + e33 + s[0]
            });
            println!("{name:>24}: 3D {ns:6.1} ns/update, plane stress {ns_ps:6.1} ns/update");
        }
    }
}
