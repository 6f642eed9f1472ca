//! What the continuum families (C3D8R, C3D8, CPS4R) share: the state of one material
//! point, its stress update with bulk viscosity, and the stable increment of an element
//! from its highest frequency, damped by the bulk viscosity.

use crate::element::hex8_pack::{ElementEnergy, Step};
use crate::energy::EnergyIncrement;
use crate::engine::block::{ChunkResult, MaterialConstants, PassInput};
use crate::engine::bulk_viscosity::{self, damping_ratio, stability_factor};
use crate::material::{Law, PlasticState};
use bytemuck::{Pod, Zeroable};

/// State of one continuum material point.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct PointState {
    pub stress: [f64; 6],
    pub plastic: PlasticState,
    /// Last volumetric strain rate (for the bulk-viscosity term of the stable increment).
    pub vol_rate: f64,
}

/// Total and plastic strain (E, PE) of a 3D point from its total small strain `e` = B u
/// (the kernels' strain increments are linear in the increments of u on the reference
/// geometry, so they sum to B u) and its stress: PE = E - C^-1 sigma, the additive split of
/// small-strain plasticity; exactly zero for elastic laws.
pub fn strains_3d(law: &Law, e: [f64; 6], stress: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
    if !law.is_plastic() {
        return (e, [0.0; 6]);
    }
    let el = law.elastic().compliance(stress);
    (e, std::array::from_fn(|k| e[k] - el[k]))
}

/// (E, PE) of a plane-stress point from its in-plane strain (e11, e22, gamma12) = B u, its
/// stress (sigma_33 = 0) and PEEQ. E_33 is the elastic -nu (sigma_11 + sigma_22) / E plus
/// PE_33 = tr(eps_pl) - PE_11 - PE_22, tr(eps_pl) = `Law::plastic_dilatancy` x PEEQ (zero for
/// Mises); for an elastic law E_33 = -nu / (1 - nu) (e11 + e22), the kernel's own.
pub fn strains_plane_stress(
    law: &Law,
    e: [f64; 3],
    stress: &[f64; 6],
    peeq: f64,
) -> ([f64; 6], [f64; 6]) {
    let nu = law.elastic().poisson;
    if !law.is_plastic() {
        let e33 = -nu / (1.0 - nu) * (e[0] + e[1]);
        return ([e[0], e[1], e33, e[2], 0.0, 0.0], [0.0; 6]);
    }
    let el = law.elastic().compliance(stress);
    let (p11, p22, p12) = (e[0] - el[0], e[1] - el[1], e[2] - el[3]);
    let p33 = law.plastic_dilatancy() * peeq - p11 - p22;
    (
        [e[0], e[1], el[2] + p33, e[2], 0.0, 0.0],
        [p11, p22, p33, p12, 0.0, 0.0],
    )
}

#[inline]
fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// Stress update of one continuum point with bulk viscosity: returns the stress for the
/// nodal forces (material + viscous) and the energy increment per unit volume.
#[inline(always)]
pub fn update_point_3d(
    law: &Law,
    mat: &MaterialConstants,
    p: &mut PointState,
    de: &[f64; 6],
    length: f64,
    input: &PassInput,
) -> ([f64; 6], EnergyIncrement) {
    let old = p.stress;
    let plastic = law.update_3d(&mut p.stress, &mut p.plastic, de);
    let dvol = de[0] + de[1] + de[2];
    p.vol_rate = dvol / input.dt;
    let sv = bulk_viscosity::viscous_stress(
        input.bulk_viscosity,
        mat.density,
        mat.wave_speed_3d,
        length,
        p.vol_rate,
    );
    let mid: [f64; 6] = std::array::from_fn(|k| 0.5 * (old[k] + p.stress[k]));
    let mut s = p.stress;
    s[0] += sv;
    s[1] += sv;
    s[2] += sv;
    let e = EnergyIncrement {
        strain: dot6(&mid, de) - plastic,
        plastic,
        hourglass: 0.0,
        viscous: sv * dvol,
        friction: 0.0,
        work: 0.0,
    };
    (s, e)
}

/// The increment's constants as the element packs take them.
pub fn pack_step(input: &PassInput) -> Step {
    Step {
        dt: input.dt,
        bulk_viscosity: input.bulk_viscosity,
    }
}

/// Runs `pack` on the chunk's energy accumulator in the packs' form: the four energies
/// the continuum families produce continue their element-by-element sums in `acc` (the
/// others receive only zeros from these families, so they are left as they are).
pub fn with_pack_energy(acc: &mut ChunkResult, pack: impl FnOnce(&mut ElementEnergy)) {
    let e = &mut acc.energy;
    let mut sum = ElementEnergy {
        strain: e.strain,
        plastic: e.plastic,
        hourglass: e.hourglass,
        viscous: e.viscous,
    };
    pack(&mut sum);
    e.strain = sum.strain;
    e.plastic = sum.plastic;
    e.hourglass = sum.hourglass;
    e.viscous = sum.viscous;
}

/// An energy increment per unit volume times a volume.
pub fn scale(e: EnergyIncrement, v: f64) -> EnergyIncrement {
    EnergyIncrement {
        strain: e.strain * v,
        plastic: e.plastic * v,
        hourglass: e.hourglass * v,
        viscous: e.viscous * v,
        friction: e.friction * v,
        work: e.work * v,
    }
}

/// factor x L / c reduced by the bulk viscosity's damping of the element's highest mode.
/// That mode (breathing, in a free element) strains the volume in every direction
/// (`dims`), so it is damped about dims x factor times more than a plane wave; never
/// less than the plane wave's b1.
pub fn wave_limit(
    length: f64,
    c: f64,
    factor: f64,
    dims: f64,
    vol_rate: f64,
    bulk: (f64, f64),
) -> f64 {
    let xi = damping_ratio(bulk, c, length, vol_rate) * (dims * factor).max(1.0);
    factor * length / c * stability_factor(xi)
}

/// Highest eigenfrequency (rad/s) of one C3D8R element with its lumped mass (rho V / 8 per
/// node). The uniform-strain stiffness V B^T C B and the hourglass stiffness
/// k sum_alpha gamma_alpha gamma_alpha^T act on orthogonal subspaces (the hourglass vectors
/// are orthogonal to the linear fields), so omega_max^2 is the larger of
/// (8 / rho) lambda_max(B^T C B) and 8 k lambda_max(G) / (rho V), G the Gram matrix of the
/// gammas. For a free cube the first is the breathing mode, (2 / L) sqrt((3 lambda + 2 mu)
/// / rho): 1.36 times 2 c_d / L for nu = 0.3, which is why L / c_d alone is not a stable
/// estimate for a lone element with free faces.
pub fn hex_max_frequency(
    g: &crate::element::hex8::Hex8Geometry,
    lambda: f64,
    mu: f64,
    k_hg: f64,
    rho: f64,
) -> f64 {
    let w2_strain = hex_max_frequency_uniform(&g.grad, lambda, mu, rho).powi(2);
    let mut gram = nalgebra::Matrix4::zeros();
    for a in 0..4 {
        for b in 0..4 {
            gram[(a, b)] = (0..8).map(|i| g.gamma[a][i] * g.gamma[b][i]).sum::<f64>();
        }
    }
    let w2_hg = 8.0 * k_hg * gram.symmetric_eigenvalues().max() / (rho * g.volume);
    w2_strain.max(w2_hg).sqrt()
}

/// The uniform-strain part of [`hex_max_frequency`] alone.
pub fn hex_max_frequency_uniform(grad: &[[f64; 3]; 8], lambda: f64, mu: f64, rho: f64) -> f64 {
    (8.0 / rho * strain_eigen_3d(grad, lambda, mu)).sqrt()
}

/// lambda_max(B^T C B) for uniform gradients `grad` (3D, engineering shear), through the
/// 6 x 6 form L^T (B B^T) L with C = L L^T.
fn strain_eigen_3d(grad: &[[f64; 3]; 8], lambda: f64, mu: f64) -> f64 {
    let mut bbt = nalgebra::Matrix6::<f64>::zeros();
    for gr in grad {
        let [x, y, z] = *gr;
        let b = nalgebra::SMatrix::<f64, 6, 3>::from_row_slice(&[
            x, 0.0, 0.0, 0.0, y, 0.0, 0.0, 0.0, z, y, x, 0.0, z, 0.0, x, 0.0, z, y,
        ]);
        bbt += b * b.transpose();
    }
    let mut c = nalgebra::Matrix6::<f64>::zeros();
    for i in 0..3 {
        for j in 0..3 {
            c[(i, j)] = lambda;
        }
        c[(i, i)] = lambda + 2.0 * mu;
        c[(3 + i, 3 + i)] = mu;
    }
    match c.cholesky() {
        Some(ch) => {
            let l = ch.l();
            (l.transpose() * bbt * l).symmetric_eigenvalues().max()
        }
        None => f64::INFINITY,
    }
}

/// Highest eigenfrequency of one CPS4R (plane stress, lumped rho A t / 4 per node): the
/// uniform-strain part (4 / rho) lambda_max(B^T C B) with the plane-stress C, and the
/// hourglass part 4 k |gamma|^2 / (rho A t).
pub fn quad_max_frequency(
    g: &crate::element::quad4::Quad4Geometry,
    young: f64,
    nu: f64,
    k_hg: f64,
    thickness: f64,
    rho: f64,
) -> f64 {
    let mut bbt = nalgebra::Matrix3::<f64>::zeros();
    for gr in &g.grad {
        let [x, y] = *gr;
        let b = nalgebra::Matrix3x2::new(x, 0.0, 0.0, y, y, x);
        bbt += b * b.transpose();
    }
    let e = young / (1.0 - nu * nu);
    let c = nalgebra::Matrix3::new(
        e,
        e * nu,
        0.0,
        e * nu,
        e,
        0.0,
        0.0,
        0.0,
        young / (2.0 * (1.0 + nu)),
    );
    let w2_strain = match c.cholesky() {
        Some(ch) => {
            let l = ch.l();
            4.0 / rho * (l.transpose() * bbt * l).symmetric_eigenvalues().max()
        }
        None => f64::INFINITY,
    };
    let gg: f64 = g.gamma.iter().map(|x| x * x).sum();
    let w2_hg = 4.0 * k_hg * gg / (rho * g.area * thickness);
    w2_strain.max(w2_hg).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::{hex8, quad4};

    #[test]
    fn a_free_cube_breathes_faster_than_two_c_d_over_l() {
        // Breathing mode of one uniform-strain cube (derivation above): omega =
        // (2 / L) sqrt((3 lambda + 2 mu) / rho); hourglass control (10 % of the exact
        // hourglass stiffness) stays below it.
        let l = 0.1;
        let x: [[f64; 3]; 8] = [
            [0.0, 0.0, 0.0],
            [l, 0.0, 0.0],
            [l, l, 0.0],
            [0.0, l, 0.0],
            [0.0, 0.0, l],
            [l, 0.0, l],
            [l, l, l],
            [0.0, l, l],
        ];
        let g = hex8::geometry(&x).unwrap();
        let e = crate::material::Elastic::new(2.1e11, 0.3);
        let k = hex8::hourglass_stiffness(&g, e.dilatational_modulus(), e.shear);
        let w = hex_max_frequency(&g, e.lambda, e.shear, k, 7800.0);
        let exact = 2.0 / l * ((3.0 * e.lambda + 2.0 * e.shear) / 7800.0).sqrt();
        assert!((w - exact).abs() < 1e-9 * exact, "{w} vs {exact}");
    }

    #[test]
    fn a_free_square_breathes_at_the_plane_stress_bulk_speed() {
        // Plane-stress breathing of one square: omega = (2 / L) sqrt(E / ((1 - nu) rho)).
        let l = 0.1;
        let g = quad4::geometry(&[[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]]).unwrap();
        let e = crate::material::Elastic::new(2.1e11, 0.3);
        let k = quad4::hourglass_stiffness(&g, e.plane_stress_modulus(), e.shear, 1.0);
        let w = quad_max_frequency(&g, e.young, e.poisson, k, 1.0, 7800.0);
        let exact = 2.0 / l * (e.young / ((1.0 - e.poisson) * 7800.0)).sqrt();
        assert!((w - exact).abs() < 1e-9 * exact, "{w} vs {exact}");
    }

    /// The element packs against the element-by-element loop through the engine's own
    /// driver, on distorted meshes of elastic, Mises (isotropic and kinematic) and
    /// Drucker-Prager elements driven far into yield, with the in-pass stable increment
    /// every other increment: forces, chunk energies and increments, and element states
    /// must be the same bits for every exact backend, on 1 and 2 threads. Blocks span two
    /// chunks with a partial last pack (tails of 6 and 2 elements in 3D, 4 in 2D).
    mod pack_path {
        /// Each block's force slots and chunk results of one pass.
        type PassResult = (Vec<Vec<[f64; 3]>>, Vec<Vec<ChunkResult>>);

        use crate::element::lanes::Backend;
        use crate::engine::block::{ChunkResult, KernelPath, PassInput};

        const MATERIALS: &str = "*Material, name=EL\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n\
*Material, name=ISO\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n*Plastic\n5e8, 0.\n6e8, 0.01\n6.5e8, 0.05\n\
*Material, name=DP\n*Density\n1600.\n*Elastic\n2.1e8, 0.3\n*Drucker Prager\n45., 0.8, 15.\n*Drucker Prager Hardening\n4e5, 0.\n5e5, 0.01\n\
*Material, name=KIN\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n*Plastic, hardening=KINEMATIC\n5e8, 0.\n6e8, 0.01\n";
        const NAMES: [&str; 4] = ["EL", "ISO", "DP", "KIN"];

        /// Deterministic numbers in [-1, 1).
        struct Lcg(u64);
        impl Lcg {
            fn next(&mut self) -> f64 {
                self.0 = self
                    .0
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            }
        }

        /// A grid of n elements of about 0.1 m with every node moved by up to 0.025 m in
        /// each direction; element e (from 0) has material (e / 3) % 4, type `etype(e)`.
        fn deck(n: [usize; 3], etype: impl Fn(usize) -> &'static str) -> String {
            use std::fmt::Write;
            let planar = n[2] == 0;
            let mut r = Lcg(17);
            let id = |i: usize, j: usize, k: usize| 1 + i + (n[0] + 1) * (j + (n[1] + 1) * k);
            let mut d = String::from("*Heading\npacks\n*Node\n");
            for k in 0..=n[2] {
                for j in 0..=n[1] {
                    for i in 0..=n[0] {
                        let x = [i, j, k].map(|m| 0.1 * m as f64 + 0.025 * r.next());
                        let z = if planar { 0.0 } else { x[2] };
                        let _ = writeln!(d, "{}, {:e}, {:e}, {:e}", id(i, j, k), x[0], x[1], z);
                    }
                }
            }
            let mut sets: Vec<Vec<usize>> = vec![vec![]; 4];
            let mut e = 0;
            for k in 0..n[2].max(1) {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c: Vec<usize> = if planar {
                            vec![
                                id(i, j, 0),
                                id(i + 1, j, 0),
                                id(i + 1, j + 1, 0),
                                id(i, j + 1, 0),
                            ]
                        } else {
                            let b = [
                                id(i, j, k),
                                id(i + 1, j, k),
                                id(i + 1, j + 1, k),
                                id(i, j + 1, k),
                            ];
                            let t = [
                                id(i, j, k + 1),
                                id(i + 1, j, k + 1),
                                id(i + 1, j + 1, k + 1),
                                id(i, j + 1, k + 1),
                            ];
                            b.into_iter().chain(t).collect()
                        };
                        let c: Vec<String> = c.iter().map(|x| x.to_string()).collect();
                        let _ = writeln!(
                            d,
                            "*Element, type={}\n{}, {}",
                            etype(e),
                            e + 1,
                            c.join(", ")
                        );
                        sets[(e / 3) % 4].push(e + 1);
                        e += 1;
                    }
                }
            }
            for (m, set) in sets.iter().enumerate() {
                let _ = writeln!(d, "*Elset, elset=S{m}");
                for line in set.chunks(16) {
                    let l: Vec<String> = line.iter().map(|x| x.to_string()).collect();
                    let _ = writeln!(d, "{}", l.join(", "));
                }
                let thickness = if planar {
                    format!("{}\n", 0.5 + 0.3 * m as f64)
                } else {
                    String::new()
                };
                let _ = write!(
                    d,
                    "*Solid Section, elset=S{m}, material={}\n{thickness}",
                    NAMES[m]
                );
            }
            d + MATERIALS + "*Step\n*Dynamic, Explicit\n, 1e-3\n*End Step\n"
        }

        /// Both paths over `steps` increments of a drift strain of 8e-4 per increment that
        /// turns every 5 increments, plus random node increments of up to 1.5e-5 m.
        fn compare(deck: &str, steps: usize) {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("packs.inp");
            std::fs::write(&path, deck).unwrap();
            let model = crate::deck::read(&path).unwrap();
            let (engine, state0) = crate::engine::prepare(&model).unwrap();
            assert!(engine.blocks.iter().any(|b| b.chunks() > 1));
            let pool = |t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap()
            };
            let mut paths = vec![(KernelPath::Scalar, pool(1))];
            for b in Backend::all_available().into_iter().filter(|b| !b.fused()) {
                paths.push((KernelPath::Packs(b), pool(1)));
                paths.push((KernelPath::Packs(b), pool(2)));
            }
            assert!(
                paths.len() >= 5,
                "at least the scalar-lane packs on 1 and 2 threads"
            );
            let mut states = vec![state0.blocks.clone(); paths.len()];
            let n = engine.node_count();
            let (mut u, zero) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
            let mut r = Lcg(5);
            let mut yielded = false;
            for k in 0..steps {
                let sign = if (k / 5) % 2 == 0 { 1.0 } else { -1.0 };
                let du: Vec<[f64; 3]> = engine
                    .x0
                    .iter()
                    .map(|x| {
                        let drift = [
                            8e-4 * x[0] - 3e-4 * x[1],
                            6e-4 * x[1] + 2e-4 * x[2],
                            -5e-4 * x[2] + 1e-4 * x[0],
                        ];
                        std::array::from_fn(|d| sign * drift[d] + 1.5e-5 * r.next())
                    })
                    .collect();
                for (a, b) in u.iter_mut().zip(&du) {
                    for d in 0..3 {
                        a[d] += b[d];
                    }
                }
                let input = PassInput {
                    du: &du,
                    dur: &zero,
                    u: &u,
                    ur: &zero,
                    v: &zero,
                    x0: &engine.x0,
                    dt: 1e-4,
                    bulk_viscosity: (0.06, 1.2),
                    laws: &engine.laws,
                    materials: &engine.materials,
                    stable_increment: k % 2 == 1,
                    dt_scale: &[],
                };
                let mut reference: Option<PassResult> = None;
                for ((path, pool), st) in paths.iter().zip(states.iter_mut()) {
                    let mut slabs = vec![];
                    let mut chunks = vec![];
                    for (b, block) in engine.blocks.iter().enumerate() {
                        let mut f = vec![[f64::NAN; 3]; block.force_slots()];
                        let mut c = vec![ChunkResult::default(); block.chunks()];
                        pool.install(|| {
                            block.internal_force_with(
                                *path,
                                &input,
                                &mut st[b],
                                &mut f,
                                &mut [],
                                &mut c,
                            )
                        });
                        slabs.push(f);
                        chunks.push(c);
                    }
                    match &reference {
                        None => reference = Some((slabs, chunks)),
                        Some((rf, rc)) => {
                            let got = slabs.iter().flatten().flatten();
                            let want = rf.iter().flatten().flatten();
                            if let Some(i) =
                                got.zip(want).position(|(a, b)| a.to_bits() != b.to_bits())
                            {
                                panic!("{path:?} increment {k}: force component {i} differs");
                            }
                            for (c, w) in chunks.iter().flatten().zip(rc.iter().flatten()) {
                                let e = |c: &ChunkResult| {
                                    let e = c.energy;
                                    [
                                        e.strain,
                                        e.plastic,
                                        e.hourglass,
                                        e.viscous,
                                        e.friction,
                                        e.work,
                                        c.dt.dt,
                                    ]
                                    .map(f64::to_bits)
                                };
                                assert_eq!(e(c), e(w), "{path:?} increment {k}: chunk energies");
                                assert_eq!(c.dt.element, w.dt.element);
                            }
                        }
                    }
                }
                for (p, st) in states.iter().enumerate().skip(1) {
                    let got = st.iter().flatten();
                    if let Some(i) = got
                        .zip(states[0].iter().flatten())
                        .position(|(a, b)| a.to_bits() != b.to_bits())
                    {
                        panic!("{:?} increment {k}: state value {i} differs", paths[p].0);
                    }
                }
                yielded |= engine.blocks.iter().enumerate().any(|(b, block)| {
                    (0..block.len()).any(|i| {
                        let v = block.values(
                            i,
                            &states[0][b],
                            &crate::engine::block::OutputInput {
                                x0: &engine.x0,
                                u: &u,
                                ur: &zero,
                                laws: &engine.laws,
                            },
                        );
                        v.peeq > 0.0
                    })
                });
            }
            // The comparison must have passed through the plastic laws' return mappings.
            assert!(yielded, "no element yielded");
        }

        #[test]
        fn hex_packs_are_bitwise_the_element_loop() {
            // 8 x 7 x 7 = 392 elements: 294 C3D8R (2 chunks, last pack of 6), 98 C3D8
            // (last pack of 2).
            compare(
                &deck([8, 7, 7], |e| if e % 4 == 3 { "C3D8" } else { "C3D8R" }),
                24,
            );
        }

        #[test]
        fn quad_packs_are_bitwise_the_element_loop() {
            // 20 x 15 = 300 CPS4R (2 chunks, last pack of 4).
            compare(&deck([20, 15, 0], |_| "CPS4R"), 24);
        }
    }
}
