//! B21 (planar: ux, uy, rz) and B31 (spatial: 3 translations, 3 rotations) two-node linear
//! Timoshenko beams, as ABAQUS: linear interpolation of displacements and rotations, one
//! integration point (the midpoint) for stretching, bending, torsion and shear, so the shear
//! strain is sampled where it does not lock. Small strain: the element frame is fixed at the
//! initial geometry and the nodal forces are f = K u in that frame.
//!
//! Local axes (ABAQUS): t along the element (node 1 to node 2), n1 the first section axis,
//! n2 = t x n1. Local dofs per node: u (along t), v1, v2, the twist about t and the rotations
//! theta1, theta2 about n1, n2. Generalised strains at the midpoint:
//! - stretch of the centroidal fibre eps_c = u' + c2 theta1' (c2: centroid offset along n2;
//!   a fibre at x2 stretches by u' + x2 theta1' - x1 theta2'),
//! - curvatures kappa1 = theta1', kappa2 = theta2', twist theta_t',
//! - shear strains gamma2 = v2' + theta1 and gamma1 = v1' - theta2 (theta at the midpoint).
//!
//! Section resultants (about the centroid, as ABAQUS): N = EA eps_c, M1 = EI11 kappa1,
//! M2 = EI22 kappa2, T = GJ theta_t', V2 = K2 gamma2, V1 = K1 gamma1. The shear stiffness is
//! ABAQUS's effective one for first-order beams, K = f_p k G A with the slenderness
//! compensation f_p = 1 / (1 + 0.25 l^2 A / (12 I)) (Abaqus Analysis User's Guide, "Choosing a
//! beam element", transverse shear stiffness; ABAQUS pairs the factor with "I_alpha alpha",
//! here with the bending moment of inertia of the same plane). It restores most of the
//! l^2/(12 EI) bending flexibility that one-point shear loses, so coarse meshes of slender
//! beams are not too stiff.
//!
//! For planar beams n1 = (0, 0, -1) (ABAQUS fixes it), so n2 is the in-plane normal, v2 the
//! in-plane deflection and theta1 = -rz.

use super::section::SectionProperties;
use crate::geom::{cross, norm, scale};
use nalgebra::{SMatrix, SymmetricEigen};

/// ABAQUS's default slenderness compensation factor.
pub const SLENDERNESS_COMPENSATION: f64 = 0.25;

/// Section stiffness of an elastic beam.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamStiffness {
    pub ea: f64,
    /// EI11 about the 1-axis through the centroid (in-plane bending of planar beams).
    pub ei11: f64,
    pub ei22: f64,
    pub gj: f64,
    /// k G A for shear along n2 (before the slenderness compensation).
    pub kga2: f64,
    /// k G A for shear along n1 (before the slenderness compensation).
    pub kga1: f64,
    /// Centroid offset c2 from the beam's node line along n2.
    pub offset: f64,
    pub slenderness_compensation: f64,
}

pub fn beam_stiffness(
    section: &SectionProperties,
    young: f64,
    shear_modulus: f64,
) -> BeamStiffness {
    BeamStiffness {
        ea: young * section.area,
        ei11: young * section.i11,
        ei22: young * section.i22,
        gj: shear_modulus * section.torsion,
        kga2: section.shear_factor_2 * shear_modulus * section.area,
        kga1: section.shear_factor_3 * shear_modulus * section.area,
        offset: section.centroid[1],
        slenderness_compensation: SLENDERNESS_COMPENSATION,
    }
}

impl BeamStiffness {
    /// Effective shear stiffness (along n1, along n2) of an element of this length.
    #[inline]
    pub fn effective_shear(&self, length: f64) -> (f64, f64) {
        let c = self.slenderness_compensation * length * length * self.ea / 12.0;
        (
            self.kga1 / (1.0 + c / self.ei22),
            self.kga2 / (1.0 + c / self.ei11),
        )
    }
}

/// Section resultants of one element, ABAQUS's sign conventions (see the module comment).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionForces {
    pub axial: f64,
    /// Per element end (node 1, node 2): [M1, M2] about the centroid. The moment varies
    /// linearly along the element (dM1/ds = V2, dM2/ds = -V1); the curvature, constant.
    pub moment: [[f64; 2]; 2],
    /// [V1 (along n1), V2 (along n2)].
    pub shear: [f64; 2],
    pub torque: f64,
}

/// Bending in one plane with gamma = v' + theta, kappa = theta' (the n2 plane with theta1,
/// or the n1 plane with -theta2).
struct Bending {
    /// Transverse force on node 2 (node 1 gets minus).
    force: f64,
    /// Nodal moments on nodes 1 and 2.
    moments: [f64; 2],
    /// Moment at the midpoint and shear force.
    moment: f64,
    shear: f64,
}

#[inline]
fn bending(length: f64, ei: f64, kga: f64, v: [f64; 2], theta: [f64; 2]) -> Bending {
    let moment = ei * (theta[1] - theta[0]) / length;
    let shear = kga * ((v[1] - v[0]) / length + 0.5 * (theta[0] + theta[1]));
    let half = 0.5 * shear * length;
    Bending {
        force: shear,
        moments: [half - moment, half + moment],
        moment,
        shear,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct B21Geometry {
    pub length: f64,
    pub cos: f64,
    pub sin: f64,
}

pub fn b21_geometry(x: &[[f64; 2]; 2]) -> Result<B21Geometry, String> {
    let (dx, dy) = (x[1][0] - x[0][0], x[1][1] - x[0][1]);
    let length = dx.hypot(dy);
    if !(length.is_finite() && length > 0.0) {
        return Err(format!(
            "beam element has zero or invalid length ({length})"
        ));
    }
    Ok(B21Geometry {
        length,
        cos: dx / length,
        sin: dy / length,
    })
}

/// Nodal forces (fx, fy, mz) of a B21 element for nodal displacements (ux, uy, rz).
#[inline]
pub fn b21_internal_force(
    g: &B21Geometry,
    k: &BeamStiffness,
    u: &[[f64; 3]; 2],
) -> ([[f64; 3]; 2], SectionForces) {
    let (c, s, l) = (g.cos, g.sin, g.length);
    let along = |d: &[f64; 3]| c * d[0] + s * d[1];
    let across = |d: &[f64; 3]| -s * d[0] + c * d[1];
    let theta1 = [-u[0][2], -u[1][2]];
    let (_, kga2) = k.effective_shear(l);
    let p = bending(l, k.ei11, kga2, [across(&u[0]), across(&u[1])], theta1);
    let axial = k.ea * ((along(&u[1]) - along(&u[0])) / l + k.offset * (theta1[1] - theta1[0]) / l);
    let m1 = [
        p.moments[0] - axial * k.offset,
        p.moments[1] + axial * k.offset,
    ];
    let (fu, fv) = ([-axial, axial], [-p.force, p.force]);
    let mut f = [[0.0; 3]; 2];
    for n in 0..2 {
        f[n] = [c * fu[n] - s * fv[n], s * fu[n] + c * fv[n], -m1[n]];
    }
    let half = 0.5 * p.shear * l;
    let forces = SectionForces {
        axial,
        moment: [[p.moment - half, 0.0], [p.moment + half, 0.0]],
        shear: [0.0, p.shear],
        torque: 0.0,
    };
    (f, forces)
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct B31Geometry {
    pub length: f64,
    /// Rows: the local axes t, n1, n2 in global components.
    pub rotation: [[f64; 3]; 3],
}

/// Local frame as ABAQUS builds it: n2 = t x n1 normalised, then n1 = n2 x t, so the given
/// n1 is only an approximate direction.
pub fn b31_geometry(x: &[[f64; 3]; 2], n1: [f64; 3]) -> Result<B31Geometry, String> {
    let d = [x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]];
    let length = norm(d);
    if !(length.is_finite() && length > 0.0) {
        return Err(format!(
            "beam element has zero or invalid length ({length})"
        ));
    }
    let t = scale(d, 1.0 / length);
    let n1_len = norm(n1);
    let n2 = cross(t, n1);
    let n2_len = norm(n2);
    if !(n1_len.is_finite() && n2_len > 1e-6 * n1_len) {
        return Err(format!(
            "beam section direction n1 = {n1:?} is zero or parallel to the element axis {t:?}"
        ));
    }
    let n2 = scale(n2, 1.0 / n2_len);
    Ok(B31Geometry {
        length,
        rotation: [t, cross(n2, t), n2],
    })
}

#[inline]
fn rotate(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

#[inline]
fn rotate_back(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

/// Nodal forces (3 forces, 3 moments, global) of a B31 element for nodal displacements
/// (3 translations, 3 rotations, global).
#[inline]
pub fn b31_internal_force(
    g: &B31Geometry,
    k: &BeamStiffness,
    u: &[[f64; 6]; 2],
) -> ([[f64; 6]; 2], SectionForces) {
    let (r, l) = (&g.rotation, g.length);
    let d = [
        rotate(r, [u[0][0], u[0][1], u[0][2]]),
        rotate(r, [u[1][0], u[1][1], u[1][2]]),
    ];
    let th = [
        rotate(r, [u[0][3], u[0][4], u[0][5]]),
        rotate(r, [u[1][3], u[1][4], u[1][5]]),
    ];
    let (kga1, kga2) = k.effective_shear(l);
    // n2 plane: v2 with theta1; n1 plane: v1 with -theta2 (so that gamma1 = v1' - theta2).
    let p2 = bending(l, k.ei11, kga2, [d[0][2], d[1][2]], [th[0][1], th[1][1]]);
    let p1 = bending(l, k.ei22, kga1, [d[0][1], d[1][1]], [-th[0][2], -th[1][2]]);
    let axial = k.ea * ((d[1][0] - d[0][0]) / l + k.offset * (th[1][1] - th[0][1]) / l);
    let torque = k.gj * (th[1][0] - th[0][0]) / l;
    let off = axial * k.offset;
    let force = [[-axial, -p1.force, -p2.force], [axial, p1.force, p2.force]];
    let moment = [
        [-torque, p2.moments[0] - off, -p1.moments[0]],
        [torque, p2.moments[1] + off, -p1.moments[1]],
    ];
    let mut f = [[0.0; 6]; 2];
    for n in 0..2 {
        let fg = rotate_back(r, force[n]);
        let mg = rotate_back(r, moment[n]);
        f[n] = [fg[0], fg[1], fg[2], mg[0], mg[1], mg[2]];
    }
    let (h2, h1) = (0.5 * p2.shear * l, 0.5 * p1.shear * l);
    // M2 = -(moment of the (v1, -theta2) plane), V1 its shear.
    let forces = SectionForces {
        axial,
        moment: [
            [p2.moment - h2, -(p1.moment - h1)],
            [p2.moment + h2, -(p1.moment + h1)],
        ],
        shear: [p1.shear, p2.shear],
        torque,
    };
    (f, forces)
}

/// Where along the element the section points are read.
///
/// ABAQUS reports B21/B31 stresses at the element's integration point: these linear
/// Timoshenko elements have ONE, the midpoint (Abaqus Analysis User's Guide, "Choosing a
/// beam element": B21, B31 "use linear interpolation ... one integration point"), and at the
/// section points of that one cross-section. That is railfe's `S` and `MISES`. Because the
/// moment varies linearly along the element (dM1/ds = V2), the midpoint holds the average of
/// the two end moments: in an element where the moment changes sign or peaks at an end
/// (a joint bar at a bolt) the end value is larger by |V| L / 2. The end values are a
/// separate, railfe-only request (`MISESEND`), never the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StressAt {
    /// The element's single integration point, the midpoint (ABAQUS's output location).
    IntegrationPoint,
    /// The larger of the two element ends (moment extrapolated by +-V L / 2).
    Ends,
}

/// Largest von Mises stress over the section points of one cross-section (or the larger of
/// two, see [`StressAt`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BeamStress {
    pub max_mises: f64,
    /// Axial stress at the point of maximum Mises stress.
    pub s11_at_max: f64,
    /// Magnitude of the shear stress there.
    pub s12_at_max: f64,
}

impl SectionForces {
    /// [M1, M2] at the midpoint, the element's integration point: the mean of the end
    /// values (the moment is linear along the element).
    pub fn midpoint_moment(&self) -> [f64; 2] {
        [
            0.5 * (self.moment[0][0] + self.moment[1][0]),
            0.5 * (self.moment[0][1] + self.moment[1][1]),
        ]
    }
}

/// Stresses at the section points (`SectionProperties::section_points`: RECT its four
/// corners and four mid-sides, I its four flange tips, the two web-flange junctions, the
/// centroid and the two flange centres, CIRC 16 rim points; ABAQUS's defaults are Simpson
/// points, 5 through a RECT's depth for B21, 5 x 5 for B31, which include the same extreme
/// fibres, so the largest bending stress is the same): sigma = N/A + M1 (x2 - c2)/I11 -
/// M2 x1/I22 (the fibre strain eps_c + (x2 - c2) kappa1 - x1 kappa2), |tau| = |s1 V1 + s2
/// V2| + |st T|, Mises = sqrt(sigma^2 + 3 tau^2), at the cross-section(s) `at` names.
pub fn section_stress(
    section: &SectionProperties,
    forces: &SectionForces,
    at: StressAt,
) -> BeamStress {
    let mid = [forces.midpoint_moment()];
    let moments: &[[f64; 2]] = match at {
        StressAt::IntegrationPoint => &mid,
        StressAt::Ends => &forces.moment,
    };
    let mut best = BeamStress::default();
    let c2 = section.centroid[1];
    for p in section.section_points() {
        let tau = (p.shear_1 * forces.shear[0] + p.shear_2 * forces.shear[1]).abs()
            + (p.torsion * forces.torque).abs();
        for m in moments {
            let sigma = forces.axial / section.area + m[0] * (p.x[1] - c2) / section.i11
                - m[1] * p.x[0] / section.i22;
            let mises = (sigma * sigma + 3.0 * tau * tau).sqrt();
            if mises > best.max_mises {
                best = BeamStress {
                    max_mises: mises,
                    s11_at_max: sigma,
                    s12_at_max: tau,
                };
            }
        }
    }
    best
}

/// Nodal rotary inertia of a lumped beam: rho (L/2) max(I, A L^2/12).
///
/// Half the element's section rotary inertia rho I L at each node, as long as the element is
/// short compared with its depth (the usual rail mesh). For long elements it is raised to
/// rho A L^3/24 so that the rotational modes of one element (the shear mode in particular,
/// omega^2 ~ K (4/L^2 + A/I) / (rho A)) do not govern the stable increment; the extra inertia
/// only touches modes of wavelength comparable to the element: a cantilever's first mode
/// changes by about (lambda L_e / L)^2 / 24, 0.01 % with 20 elements. With this rule the
/// element's stable increment stays within 5 % of the axial L/c at any length (tested).
fn rotary_inertia(length: f64, area: f64, inertia: f64, density: f64) -> f64 {
    density * 0.5 * length * inertia.max(area * length * length / 12.0)
}

/// Lumped mass of a B21: rho A L/2 per node for ux, uy and the rotary inertia for rz, about
/// the node line (the offset's translation-rotation coupling is dropped, as lumping does).
pub fn b21_lumped_mass(
    g: &B21Geometry,
    section: &SectionProperties,
    density: f64,
) -> [[f64; 3]; 2] {
    let m = 0.5 * density * section.area * g.length;
    let c2 = section.centroid[1];
    let r = rotary_inertia(
        g.length,
        section.area,
        section.i11 + section.area * c2 * c2,
        density,
    );
    [[m, m, r]; 2]
}

/// Lumped mass of a B31: rho A L/2 per node for the translations and one rotary inertia for
/// all three rotations (a diagonal global matrix must be isotropic): the polar value
/// I11 + I22 (+ A c2^2), which bounds both bending ones.
pub fn b31_lumped_mass(
    g: &B31Geometry,
    section: &SectionProperties,
    density: f64,
) -> [[f64; 6]; 2] {
    let m = 0.5 * density * section.area * g.length;
    let c2 = section.centroid[1];
    let polar = section.i11 + section.i22 + section.area * c2 * c2;
    let r = rotary_inertia(g.length, section.area, polar, density);
    [[m, m, m, r, r, r]; 2]
}

/// 2 / omega_max of (K_e, M_e): the element's highest frequency bounds the mesh's (Irons), so
/// this is a rigorous stable increment for the central difference method. Dofs without mass
/// are treated as constrained.
fn stable_increment_12(stiffness: &SMatrix<f64, 12, 12>, mass: &[f64; 12]) -> f64 {
    let inv_sqrt: [f64; 12] = std::array::from_fn(|i| {
        if mass[i] > 0.0 && mass[i].is_finite() {
            1.0 / mass[i].sqrt()
        } else {
            0.0
        }
    });
    let a = SMatrix::<f64, 12, 12>::from_fn(|i, j| {
        0.5 * (stiffness[(i, j)] + stiffness[(j, i)]) * inv_sqrt[i] * inv_sqrt[j]
    });
    let omega2 = SymmetricEigen::new(a).eigenvalues.max();
    if omega2 > 0.0 {
        2.0 / omega2.sqrt()
    } else {
        f64::INFINITY
    }
}

pub fn b21_stable_time_increment(g: &B21Geometry, k: &BeamStiffness, mass: &[[f64; 3]; 2]) -> f64 {
    let mut kmat = SMatrix::<f64, 12, 12>::zeros();
    let mut m = [0.0; 12];
    for j in 0..6 {
        let mut u = [[0.0; 3]; 2];
        u[j / 3][j % 3] = 1.0;
        let (f, _) = b21_internal_force(g, k, &u);
        for i in 0..6 {
            kmat[(i, j)] = f[i / 3][i % 3];
        }
        m[j] = mass[j / 3][j % 3];
    }
    stable_increment_12(&kmat, &m)
}

pub fn b31_stable_time_increment(g: &B31Geometry, k: &BeamStiffness, mass: &[[f64; 6]; 2]) -> f64 {
    let mut kmat = SMatrix::<f64, 12, 12>::zeros();
    let mut m = [0.0; 12];
    for j in 0..12 {
        let mut u = [[0.0; 6]; 2];
        u[j / 6][j % 6] = 1.0;
        let (f, _) = b31_internal_force(g, k, &u);
        for i in 0..12 {
            kmat[(i, j)] = f[i / 6][i % 6];
        }
        m[j] = mass[j / 6][j % 6];
    }
    stable_increment_12(&kmat, &m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::section::properties;
    use crate::model::BeamShape;
    use nalgebra::{DMatrix, DVector};

    const E: f64 = 210e9;
    const NU: f64 = 0.3;
    const RHO: f64 = 7850.0;

    fn g_mod() -> f64 {
        E / (2.0 * (1.0 + NU))
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
    }

    fn rail() -> SectionProperties {
        let shape = BeamShape::I {
            l: 0.07401,
            h: 0.17,
            b1: 0.146,
            b2: 0.07,
            t1: 0.028,
            t2: 0.049,
            t3: 0.0165,
        };
        properties(&shape, NU).unwrap()
    }

    fn rect(a: f64, b: f64) -> SectionProperties {
        properties(&BeamShape::Rect { a, b }, NU).unwrap()
    }

    /// Deterministic pseudo-random numbers in [-1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    // ---------------------------------------------------------------- patch tests

    #[test]
    fn b21_rigid_body_motion_is_force_free() {
        let k = beam_stiffness(&rail(), E, g_mod());
        let x = [[0.3, -0.2], [0.5, 0.1]];
        let g = b21_geometry(&x).unwrap();
        // Translation (a, b) plus a small rotation theta about the origin: u = theta x (-y, x).
        let (a, b, theta) = (1e-3, -2e-3, 1e-4);
        let u = [
            [a - theta * x[0][1], b + theta * x[0][0], theta],
            [a - theta * x[1][1], b + theta * x[1][0], theta],
        ];
        let (f, _) = b21_internal_force(&g, &k, &u);
        // Zero to round-off of the stretch force scale EA * 1e-3.
        let scale = k.ea * 1e-3;
        assert!(f.iter().flatten().all(|v| v.abs() < 1e-12 * scale), "{f:?}");
    }

    #[test]
    fn b21_stretch_and_constant_moment() {
        let sec = rect(0.05, 0.1);
        let k = beam_stiffness(&sec, E, g_mod());
        let (c, s) = (0.6, 0.8);
        let l = 0.5;
        let g = b21_geometry(&[[0.0, 0.0], [l * c, l * s]]).unwrap();
        // Pure stretch du along the axis: N = EA du / L.
        let du = 1e-4;
        let (f, sf) = b21_internal_force(&g, &k, &[[0.0; 3], [du * c, du * s, 0.0]]);
        assert!(close(sf.axial, k.ea * du / l, 1e-12));
        assert!(
            close(f[1][0], k.ea * du / l * c, 1e-12) && close(f[1][1], k.ea * du / l * s, 1e-12)
        );
        // Constant moment: rz = -phi/2, +phi/2 (no shear strain): |M| = EI phi / L at both
        // ends, end moments -M and +M; ABAQUS M1 is about n1 = -z: M1 = -EI d(rz)/ds.
        let phi = 1e-3;
        let (f, sf) = b21_internal_force(&g, &k, &[[0.0, 0.0, -0.5 * phi], [0.0, 0.0, 0.5 * phi]]);
        let m = k.ei11 * phi / l;
        assert!(close(sf.moment[0][0], -m, 1e-12) && close(sf.moment[1][0], -m, 1e-12));
        assert!(sf.shear[1].abs() < 1e-9 * m && sf.axial.abs() < 1e-9 * m);
        assert!(close(f[0][2], -m, 1e-12) && close(f[1][2], m, 1e-12));
    }

    #[test]
    fn b31_rigid_body_motion_is_force_free() {
        let k = beam_stiffness(&rail(), E, g_mod());
        let x = [[0.1, 0.2, -0.3], [0.4, -0.1, 0.2]];
        let g = b31_geometry(&x, [0.0, 0.0, -1.0]).unwrap();
        let (a, w) = ([1e-3, -2e-3, 5e-4], [1e-4, -3e-4, 2e-4]);
        let mut u = [[0.0; 6]; 2];
        for n in 0..2 {
            let r = cross(w, x[n]);
            u[n] = [a[0] + r[0], a[1] + r[1], a[2] + r[2], w[0], w[1], w[2]];
        }
        let (f, _) = b31_internal_force(&g, &k, &u);
        let scale = k.ea * 1e-3;
        assert!(f.iter().flatten().all(|v| v.abs() < 1e-12 * scale), "{f:?}");
    }

    #[test]
    fn b31_stretch_bending_and_twist() {
        let sec = rect(0.05, 0.1);
        let k = beam_stiffness(&sec, E, g_mod());
        let l = 0.75;
        let t = [2.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0];
        let g = b31_geometry(&[[0.0; 3], scale(t, l)], [0.0, 0.0, -1.0]).unwrap();
        let [_, n1, n2] = g.rotation;
        let six = |d: [f64; 3], r: [f64; 3]| [d[0], d[1], d[2], r[0], r[1], r[2]];
        // Stretch: N = EA du / L.
        let (_, sf) = b31_internal_force(&g, &k, &[[0.0; 6], six(scale(t, 1e-4), [0.0; 3])]);
        assert!(close(sf.axial, k.ea * 1e-4 / l, 1e-12));
        // Rotation difference phi about n1: M1 = EI11 phi / L; about n2: M2 = EI22 phi / L;
        // about t: T = GJ phi / L. Each alone, the others zero.
        let phi = 1e-3;
        let (_, sf) = b31_internal_force(
            &g,
            &k,
            &[
                six([0.0; 3], scale(n1, -0.5 * phi)),
                six([0.0; 3], scale(n1, 0.5 * phi)),
            ],
        );
        let m = k.ei11 * phi / l;
        assert!(close(sf.moment[0][0], m, 1e-12) && close(sf.moment[1][0], m, 1e-12));
        assert!(sf.moment[0][1].abs() < 1e-9 * m && sf.torque.abs() < 1e-9 * m);
        let (_, sf) = b31_internal_force(
            &g,
            &k,
            &[
                six([0.0; 3], scale(n2, -0.5 * phi)),
                six([0.0; 3], scale(n2, 0.5 * phi)),
            ],
        );
        let m = k.ei22 * phi / l;
        assert!(close(sf.moment[0][1], m, 1e-12) && close(sf.moment[1][1], m, 1e-12));
        assert!(sf.moment[0][0].abs() < 1e-9 * m);
        let (_, sf) = b31_internal_force(&g, &k, &[[0.0; 6], six([0.0; 3], scale(t, phi))]);
        assert!(close(sf.torque, k.gj * phi / l, 1e-12));
        // n1 parallel to the axis, or a zero-length element: errors.
        assert!(b31_geometry(&[[0.0; 3], [0.0, 0.0, 1.0]], [0.0, 0.0, -1.0]).is_err());
        assert!(b31_geometry(&[[1.0; 3], [1.0; 3]], [0.0, 0.0, -1.0]).is_err());
        assert!(b21_geometry(&[[1.0; 2], [1.0; 2]]).is_err());
    }

    /// Column j of K from the kernel (it is linear, so a unit displacement gives column j).
    fn b31_matrix(g: &B31Geometry, k: &BeamStiffness) -> [[f64; 12]; 12] {
        let mut kmat = [[0.0; 12]; 12];
        for j in 0..12 {
            let mut u = [[0.0; 6]; 2];
            u[j / 6][j % 6] = 1.0;
            let (f, _) = b31_internal_force(g, k, &u);
            for (i, row) in kmat.iter_mut().enumerate() {
                row[j] = f[i / 6][i % 6];
            }
        }
        kmat
    }

    #[test]
    fn b31_offset_section_is_symmetric_and_in_equilibrium() {
        // The rail's origin sits 0.07 mm below the centroid; exaggerate it to l = 0.03 so the
        // stretch-bending coupling is large.
        let shape = BeamShape::I {
            l: 0.03,
            h: 0.17,
            b1: 0.146,
            b2: 0.07,
            t1: 0.028,
            t2: 0.049,
            t3: 0.0165,
        };
        let sec = properties(&shape, NU).unwrap();
        let k = beam_stiffness(&sec, E, g_mod());
        let x = [[0.1, 0.2, -0.3], [0.4, -0.1, 0.2]];
        let g = b31_geometry(&x, [0.3, 1.0, -1.0]).unwrap();
        let kmat = b31_matrix(&g, &k);
        let big = kmat.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        // Betti: K symmetric, to round-off.
        for (i, row) in kmat.iter().enumerate() {
            for (j, kij) in row.iter().enumerate() {
                assert!((kij - kmat[j][i]).abs() < 1e-12 * big, "{i} {j}");
            }
        }
        // Any displacement: sum of forces and of moments about the origin vanish.
        let mut rng = Lcg(7);
        let u: [[f64; 6]; 2] = std::array::from_fn(|_| std::array::from_fn(|_| 1e-4 * rng.next()));
        let (f, sf) = b31_internal_force(&g, &k, &u);
        let mut force = [0.0; 3];
        let mut moment = [0.0; 3];
        for n in 0..2 {
            let r = cross(x[n], [f[n][0], f[n][1], f[n][2]]);
            for i in 0..3 {
                force[i] += f[n][i];
                moment[i] += f[n][3 + i] + r[i];
            }
        }
        let fs = f.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(force.iter().chain(&moment).all(|v| v.abs() < 1e-12 * fs));
        // A pure stretch of the node line strains the centroid too: N = EA du/L, M1 = 0 about
        // the centroid, and the nodes carry the offset moments -+ N c2.
        let t = g.rotation[0];
        let du = 1e-4;
        let stretch = [[0.0; 6], [du * t[0], du * t[1], du * t[2], 0.0, 0.0, 0.0]];
        let (f, sf2) = b31_internal_force(&g, &k, &stretch);
        assert!(close(sf2.axial, k.ea * du / g.length, 1e-12));
        assert!(sf2.moment[0][0].abs() < 1e-9 * sf2.axial * sec.centroid[1]);
        let n1 = g.rotation[1];
        let m1_node2 = f[1][3] * n1[0] + f[1][4] * n1[1] + f[1][5] * n1[2];
        assert!(close(m1_node2, sf2.axial * sec.centroid[1], 1e-10));
        let _ = sf;
    }

    #[test]
    fn b21_matches_b31_in_the_plane_with_offset() {
        // A B21 is a B31 with n1 = (0, 0, -1) restricted to ux, uy, rz: same forces to
        // round-off, including the stretch-bending coupling of an offset section (l = 0.03).
        let shape = BeamShape::I {
            l: 0.03,
            h: 0.17,
            b1: 0.146,
            b2: 0.07,
            t1: 0.028,
            t2: 0.049,
            t3: 0.0165,
        };
        let sec = properties(&shape, NU).unwrap();
        let k = beam_stiffness(&sec, E, g_mod());
        let x = [[0.1, 0.2], [0.4, -0.1]];
        let g2 = b21_geometry(&x).unwrap();
        let g3 = b31_geometry(
            &[[x[0][0], x[0][1], 0.0], [x[1][0], x[1][1], 0.0]],
            [0.0, 0.0, -1.0],
        )
        .unwrap();
        let mut rng = Lcg(11);
        for _ in 0..5 {
            let u2: [[f64; 3]; 2] =
                std::array::from_fn(|_| std::array::from_fn(|_| 1e-4 * rng.next()));
            let u3 = [0, 1].map(|n| [u2[n][0], u2[n][1], 0.0, 0.0, 0.0, u2[n][2]]);
            let (f2, s2) = b21_internal_force(&g2, &k, &u2);
            let (f3, s3) = b31_internal_force(&g3, &k, &u3);
            let scale = f3.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for n in 0..2 {
                for (i, j) in [(0, 0), (1, 1), (2, 5)] {
                    assert!((f2[n][i] - f3[n][j]).abs() < 1e-12 * scale);
                }
                assert!(
                    f3[n][2].abs() < 1e-12 * scale
                        && f3[n][3].abs() < 1e-12 * scale
                        && f3[n][4].abs() < 1e-12 * scale
                );
                assert!((s2.moment[n][0] - s3.moment[n][0]).abs() < 1e-12 * scale);
            }
            assert!(
                (s2.axial - s3.axial).abs() < 1e-12 * scale
                    && (s2.shear[1] - s3.shear[1]).abs() < 1e-12 * scale
            );
            // Global equilibrium of the planar element: forces and moment about the origin.
            let moment: f64 = (0..2)
                .map(|n| f2[n][2] + x[n][0] * f2[n][1] - x[n][1] * f2[n][0])
                .sum();
            assert!((f2[0][0] + f2[1][0]).abs() < 1e-12 * scale && moment.abs() < 1e-12 * scale);
        }
    }

    // ---------------------------------------------------------------- assembled beams

    /// A straight beam of n elements from the origin along `axis`, as dense K and lumped M
    /// (6 dofs per node for B31, 3 for B21).
    struct Assembly {
        k: DMatrix<f64>,
        m: DVector<f64>,
        dofs: usize,
    }

    fn assemble_b21(n: usize, length: f64, angle: f64, sec: &SectionProperties) -> Assembly {
        let k = beam_stiffness(sec, E, g_mod());
        let (c, s) = (angle.cos(), angle.sin());
        let node = |i: usize| {
            [
                c * length * i as f64 / n as f64,
                s * length * i as f64 / n as f64,
            ]
        };
        let size = 3 * (n + 1);
        let (mut kg, mut mg) = (DMatrix::zeros(size, size), DVector::zeros(size));
        for e in 0..n {
            let g = b21_geometry(&[node(e), node(e + 1)]).unwrap();
            let mass = b21_lumped_mass(&g, sec, RHO);
            for j in 0..6 {
                let mut u = [[0.0; 3]; 2];
                u[j / 3][j % 3] = 1.0;
                let (f, _) = b21_internal_force(&g, &k, &u);
                for i in 0..6 {
                    kg[(3 * e + i, 3 * e + j)] += f[i / 3][i % 3];
                }
                mg[3 * e + j] += mass[j / 3][j % 3];
            }
        }
        Assembly {
            k: kg,
            m: mg,
            dofs: 3,
        }
    }

    fn assemble_b31(
        n: usize,
        length: f64,
        axis: [f64; 3],
        n1: [f64; 3],
        sec: &SectionProperties,
    ) -> (Assembly, B31Geometry) {
        let k = beam_stiffness(sec, E, g_mod());
        let node = |i: usize| scale(axis, length * i as f64 / n as f64);
        let size = 6 * (n + 1);
        let (mut kg, mut mg) = (DMatrix::zeros(size, size), DVector::zeros(size));
        let mut first = None;
        for e in 0..n {
            let g = b31_geometry(&[node(e), node(e + 1)], n1).unwrap();
            let mass = b31_lumped_mass(&g, sec, RHO);
            let ke = b31_matrix(&g, &k);
            for i in 0..12 {
                for j in 0..12 {
                    kg[(6 * e + i, 6 * e + j)] += ke[i][j];
                }
                mg[6 * e + i] += mass[i / 6][i % 6];
            }
            first.get_or_insert(g);
        }
        (
            Assembly {
                k: kg,
                m: mg,
                dofs: 6,
            },
            first.unwrap(),
        )
    }

    impl Assembly {
        /// Free dofs: all but the ones listed as fixed.
        fn free(&self, fixed: &[usize]) -> Vec<usize> {
            (0..self.m.len()).filter(|d| !fixed.contains(d)).collect()
        }

        fn solve(&self, fixed: &[usize], load: &[(usize, f64)]) -> DVector<f64> {
            let free = self.free(fixed);
            let kr = DMatrix::from_fn(free.len(), free.len(), |i, j| self.k[(free[i], free[j])]);
            let mut f = DVector::zeros(free.len());
            for &(d, p) in load {
                f[free.iter().position(|&x| x == d).unwrap()] = p;
            }
            let ur = kr.lu().solve(&f).unwrap();
            let mut u = DVector::zeros(self.m.len());
            for (i, &d) in free.iter().enumerate() {
                u[d] = ur[i];
            }
            u
        }

        /// Natural frequencies (Hz, ascending) and mass-normalised-free mode shapes of the
        /// generalised problem K x = omega^2 M x with lumped (diagonal) M.
        fn modes(&self, fixed: &[usize]) -> Vec<(f64, DVector<f64>)> {
            let free = self.free(fixed);
            let w: Vec<f64> = free.iter().map(|&d| 1.0 / self.m[d].sqrt()).collect();
            let a = DMatrix::from_fn(free.len(), free.len(), |i, j| {
                self.k[(free[i], free[j])] * w[i] * w[j]
            });
            let a = 0.5 * (&a + a.transpose());
            let eig = a.symmetric_eigen();
            let mut out: Vec<(f64, DVector<f64>)> = (0..free.len())
                .map(|i| {
                    let mut x = DVector::zeros(self.m.len());
                    for (r, &d) in free.iter().enumerate() {
                        x[d] = eig.eigenvectors[(r, i)] * w[r];
                    }
                    (
                        eig.eigenvalues[i].max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
                        x,
                    )
                })
                .collect();
            out.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
            out
        }
    }

    /// Cantilever tip deflection of Timoshenko theory: P L^3/(3EI) + P L/(kGA).
    fn timoshenko_tip(p: f64, l: f64, ei: f64, kga: f64) -> f64 {
        p * l.powi(3) / (3.0 * ei) + p * l / kga
    }

    #[test]
    fn b21_cantilever_tip_deflection() {
        // One-point shear drops the l^2/(12 EI) bending flexibility per element: at most
        // 1/(4 N^2) = 0.25 % stiff with 10 elements, of which the slenderness compensation
        // restores about 0.25 E/(kG) = 76 %. Tolerance 0.3 %, slender (L/h = 20) and stocky
        // (L/h = 2, shear 25 % of the deflection), inclined 30 degrees.
        for (length, n) in [(2.0, 10), (0.2, 10), (2.0, 40)] {
            let sec = rect(0.05, 0.1);
            let k = beam_stiffness(&sec, E, g_mod());
            let angle = 30f64.to_radians();
            let asm = assemble_b21(n, length, angle, &sec);
            let p = 1000.0;
            let tip = 3 * n;
            let (c, s) = (angle.cos(), angle.sin());
            let u = asm.solve(&[0, 1, 2], &[(tip, -s * p), (tip + 1, c * p)]);
            let w = -s * u[tip] + c * u[tip + 1];
            let expect = timoshenko_tip(p, length, k.ei11, k.kga2);
            assert!(
                close(w, expect, 3e-3),
                "L = {length}, N = {n}: {w} vs {expect}"
            );
        }
    }

    #[test]
    fn b21_coarse_cantilever_is_exact_for_the_effective_shear_stiffness() {
        // The one-point-shear element equals the exact Timoshenko element with the shear
        // flexibility reduced by the residual bending term l^2/(12 EI) (MacNeal 1978), and
        // the exact element gives exact nodal values; so with ABAQUS's K = f_p kGA the tip of
        // N elements is exactly PL^3/(3EI) + PL (1/K - l^2/(12 EI)). Round-off only (1e-9),
        // N = 2 where the slenderness compensation changes the tip by 5 %.
        let sec = rect(0.05, 0.1);
        let k = beam_stiffness(&sec, E, g_mod());
        let (length, n, p) = (2.0, 2, 1000.0);
        let le = length / n as f64;
        let asm = assemble_b21(n, length, 0.0, &sec);
        let w = asm.solve(&[0, 1, 2], &[(3 * n + 1, p)])[3 * n + 1];
        let (_, kga) = k.effective_shear(le);
        let expect = p * length.powi(3) / (3.0 * k.ei11)
            + p * length * (1.0 / kga - le * le / (12.0 * k.ei11));
        assert!(close(w, expect, 1e-9), "{w} vs {expect}");
        // ABAQUS's factor itself: f_p = 1 / (1 + 0.25 l^2 A / (12 I)).
        assert!(close(
            kga,
            k.kga2 / (1.0 + 0.25 * le * le * sec.area / (12.0 * sec.i11)),
            1e-14
        ));
    }

    #[test]
    fn b31_cantilever_tip_deflection_both_planes() {
        // Load along n2 bends about n1 (EI11 = E a b^3/12); along n1 about n2 (EI22 = E b a^3/12).
        // Same 0.3 % bound as the B21 case (10 elements).
        let sec = rect(0.05, 0.1);
        let k = beam_stiffness(&sec, E, g_mod());
        let axis = [2.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0];
        let (asm, g) = assemble_b31(10, 1.0, axis, [0.0, 0.0, -1.0], &sec);
        let [_, n1, n2] = g.rotation;
        let tip = 6 * 10;
        let fixed: Vec<usize> = (0..6).collect();
        for (dir, ei, kga) in [(n2, k.ei11, k.kga2), (n1, k.ei22, k.kga1)] {
            let p = 1000.0;
            let u = asm.solve(
                &fixed,
                &[
                    (tip, p * dir[0]),
                    (tip + 1, p * dir[1]),
                    (tip + 2, p * dir[2]),
                ],
            );
            let w = u[tip] * dir[0] + u[tip + 1] * dir[1] + u[tip + 2] * dir[2];
            let expect = timoshenko_tip(p, 1.0, ei, kga);
            assert!(close(w, expect, 3e-3), "{w} vs {expect}");
        }
    }

    /// Euler-Bernoulli cantilever: f1 = 1.8751^2 / (2 pi L^2) sqrt(EI / (rho A)).
    fn euler_cantilever(l: f64, ei: f64, area: f64) -> f64 {
        1.875_104_068_7f64.powi(2) / (2.0 * std::f64::consts::PI * l * l)
            * (ei / (RHO * area)).sqrt()
    }

    #[test]
    fn b21_cantilever_first_frequency() {
        // Slender (L/h = 100), 40 elements: shear and rotary inertia shift f1 by ~1e-4 and the
        // lumped linear element's dispersion by ~(k l)^2/24 ~ 1e-4; tolerance 1 %.
        let sec = rect(0.02, 0.02);
        let asm = assemble_b21(40, 2.0, 0.4, &sec);
        let f1 = asm.modes(&[0, 1, 2])[0].0;
        let expect = euler_cantilever(2.0, E * sec.i11, sec.area);
        assert!(close(f1, expect, 1e-2), "{f1} vs {expect}");
    }

    /// Timoshenko simply supported beam, mode n: the lower root in omega^2 of
    /// (K k^2 - rho A w2)(EI k^2 + K - rho I w2) - (K k)^2 = 0, k = n pi / L, K = kGA
    /// (shear deformation and rotary inertia, Timoshenko 1921).
    fn timoshenko_simply_supported(n: f64, l: f64, ei: f64, kga: f64, area: f64, i: f64) -> f64 {
        let q = n * std::f64::consts::PI / l;
        let (a2, a1, a0) = (
            RHO * area * RHO * i,
            -(RHO * area * (ei * q * q + kga) + RHO * i * kga * q * q),
            kga * q * q * ei * q * q,
        );
        let w2 = (-a1 - (a1 * a1 - 4.0 * a2 * a0).sqrt()) / (2.0 * a2);
        w2.sqrt() / (2.0 * std::f64::consts::PI)
    }

    #[test]
    fn b21_stocky_simply_supported_frequency_against_timoshenko() {
        // L/h = 5: Timoshenko theory sits 8 % below Euler-Bernoulli for mode 1 and 24 % for
        // mode 2. The element carries both effects (kGA, rotary inertia rho I L/2 per node,
        // since L_e^2 A / 12 < I here). 40 elements; discretisation and the slenderness factor
        // (f_p = 0.999) stay below 0.5 %: tolerance 1 %.
        let (h, l, n) = (0.1, 0.5, 40);
        let sec = rect(0.05, h);
        let k = beam_stiffness(&sec, E, g_mod());
        let asm = assemble_b21(n, l, 0.0, &sec);
        // Pinned at both ends: ux, uy at node 0, uy at the last node.
        let modes = asm.modes(&[0, 1, 3 * n + 1]);
        // Skip axial modes: take the first two with transverse motion.
        let bending: Vec<f64> = modes
            .iter()
            .filter(|(_, x)| {
                (0..=n).map(|i| x[3 * i + 1].abs()).sum::<f64>()
                    > (0..=n).map(|i| x[3 * i].abs()).sum::<f64>()
            })
            .map(|m| m.0)
            .take(2)
            .collect();
        for (mode, f) in bending.iter().enumerate() {
            let nn = (mode + 1) as f64;
            let expect = timoshenko_simply_supported(nn, l, k.ei11, k.kga2, sec.area, sec.i11);
            let euler = (nn * std::f64::consts::PI / l).powi(2)
                * (k.ei11 / (RHO * sec.area)).sqrt()
                / (2.0 * std::f64::consts::PI);
            assert!(
                close(*f, expect, 1e-2),
                "mode {}: {f} vs Timoshenko {expect} (Euler {euler})",
                mode + 1
            );
            assert!(expect < 0.95 * euler);
        }
    }

    #[test]
    fn b31_cantilever_frequencies_in_both_planes() {
        // a = 0.02 along n1, b = 0.04 along n2, L = 2 (L/b = 50), 30 elements, inclined axis.
        // Mode 1 bends about the 2-axis (motion along n1, I22 = b a^3/12), mode 2 about the
        // 1-axis (motion along n2, I11 = a b^3/12, twice the frequency). Tolerance 1 %.
        let sec = rect(0.02, 0.04);
        let axis = [0.0, 0.6, 0.8];
        let (asm, g) = assemble_b31(30, 2.0, axis, [1.0, 0.0, 0.0], &sec);
        let [_, n1, n2] = g.rotation;
        let modes = asm.modes(&(0..6).collect::<Vec<_>>());
        let tip = 6 * 30;
        let along = |x: &DVector<f64>, d: [f64; 3]| {
            (x[tip] * d[0] + x[tip + 1] * d[1] + x[tip + 2] * d[2]).abs()
        };
        let (f_a, x_a) = &modes[0];
        let (f_b, x_b) = &modes[1];
        assert!(
            along(x_a, n1) > 100.0 * along(x_a, n2),
            "mode 1 moves along n1"
        );
        assert!(
            along(x_b, n2) > 100.0 * along(x_b, n1),
            "mode 2 moves along n2"
        );
        assert!(
            close(*f_a, euler_cantilever(2.0, E * sec.i22, sec.area), 1e-2),
            "{f_a}"
        );
        assert!(
            close(*f_b, euler_cantilever(2.0, E * sec.i11, sec.area), 1e-2),
            "{f_b}"
        );
        let _ = asm.dofs;
    }

    // ---------------------------------------------------------------- stable increment

    #[test]
    fn stable_increment_of_one_bar() {
        // Rotations without mass (constrained): the axial mode of two lumped masses governs,
        // omega = 2c/L, so dt = L/c (c = sqrt(E/rho)); 1e-6 relative as asked, round-off only.
        let sec = rect(0.05, 0.1);
        let k = beam_stiffness(&sec, E, g_mod());
        let l = 0.3;
        let c = (E / RHO).sqrt();
        let g = b21_geometry(&[[0.0, 0.0], [0.0, l]]).unwrap();
        let mut mass = b21_lumped_mass(&g, &sec, RHO);
        mass[0][2] = 0.0;
        mass[1][2] = 0.0;
        assert!(close(b21_stable_time_increment(&g, &k, &mass), l / c, 1e-6));
        let g3 = b31_geometry(&[[0.0; 3], [l, 0.0, 0.0]], [0.0, 0.0, -1.0]).unwrap();
        let mut mass3 = b31_lumped_mass(&g3, &sec, RHO);
        for m in mass3.iter_mut() {
            m[3..].fill(0.0);
        }
        assert!(close(
            b31_stable_time_increment(&g3, &k, &mass3),
            l / c,
            1e-6
        ));
    }

    #[test]
    fn stable_increment_with_rotary_inertia_against_element_modes() {
        // The B21 element's modes with lumped masses m (translation) and R (rotation), by hand:
        //  axial            omega^2 = 4 E / (rho L^2)
        //  bending          omega^2 = 2 EI / (L R)            (theta1 = -theta2, gamma = 0)
        //  shear            omega^2 = K L/2 (4/(m L^2) + 1/R) (theta1 = theta2, v1 = -v2)
        // dt = 2 / max omega; the eigen-solution must agree to round-off (1e-9).
        for (l, h) in [(0.05, 0.1), (0.3, 0.1), (1.0, 0.1)] {
            let sec = rect(0.05, h);
            let k = beam_stiffness(&sec, E, g_mod());
            let g = b21_geometry(&[[0.0, 0.0], [l, 0.0]]).unwrap();
            let mass = b21_lumped_mass(&g, &sec, RHO);
            let (m, r) = (mass[0][0], mass[0][2]);
            let (_, kga) = k.effective_shear(l);
            let omega2 = [
                4.0 * E / (RHO * l * l),
                2.0 * k.ei11 / (l * r),
                0.5 * kga * l * (4.0 / (m * l * l) + 1.0 / r),
            ];
            let expect = 2.0 / omega2.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
            let dt = b21_stable_time_increment(&g, &k, &mass);
            assert!(close(dt, expect, 1e-9), "L = {l}: {dt} vs {expect}");
        }
    }

    #[test]
    fn rotary_inertia_rule_keeps_the_axial_increment() {
        // With R = rho (L/2) max(I, A L^2/12) the rotational modes stay near or below the
        // axial one for any element length: swept over L = 0.005 ... 12 m (L/h 0.03 to 120)
        // for the rectangle, the rail I and a circle, B21 and B31, dt stays within 5 % of
        // L/c (the worst found is 3.8 %, the circle at L = 1.8 r).
        let c = (E / RHO).sqrt();
        let shapes = [
            BeamShape::Rect { a: 0.05, b: 0.1 },
            BeamShape::I {
                l: 0.07401,
                h: 0.17,
                b1: 0.146,
                b2: 0.07,
                t1: 0.028,
                t2: 0.049,
                t3: 0.0165,
            },
            BeamShape::Circ { r: 0.02 },
        ];
        for shape in shapes {
            let sec = properties(&shape, NU).unwrap();
            let k = beam_stiffness(&sec, E, g_mod());
            for i in 0..200 {
                let l = 0.005 * 1.04f64.powi(i);
                let g = b21_geometry(&[[0.0, 0.0], [l, 0.0]]).unwrap();
                let dt = b21_stable_time_increment(&g, &k, &b21_lumped_mass(&g, &sec, RHO));
                let g3 = b31_geometry(&[[0.0; 3], [l, 0.0, 0.0]], [0.0, 0.0, -1.0]).unwrap();
                let dt3 = b31_stable_time_increment(&g3, &k, &b31_lumped_mass(&g3, &sec, RHO));
                // Never above L/c either: the axial mode is always present.
                for d in [dt, dt3] {
                    assert!(
                        d > 0.95 * l / c && d <= (1.0 + 1e-9) * l / c,
                        "{shape:?} L = {l}: {d}"
                    );
                }
            }
        }
    }

    // ---------------------------------------------------------------- stresses

    #[test]
    fn pure_bending_stress_of_the_rail_section() {
        // M1 alone: max Mises = M c_max / I11 at the farthest fibre, the top (0.17 - ybar =
        // 0.0959 m from the centroid, against ybar = 0.0741 to the bottom); S11 there is
        // +M c / I (x2 above the centroid, positive M1), no shear. Round-off only.
        let sec = rail();
        let m = 50e3;
        let forces = SectionForces {
            moment: [[m, 0.0], [m, 0.0]],
            ..Default::default()
        };
        let s = section_stress(&sec, &forces, StressAt::Ends);
        let c_top = 0.17 - (0.07401 + sec.centroid[1]);
        assert!(close(s.max_mises, m * c_top / sec.i11, 1e-12));
        assert!(close(s.s11_at_max, m * c_top / sec.i11, 1e-12) && s.s12_at_max == 0.0);
        // Negative moment: the top is in compression, still the farthest fibre.
        let forces = SectionForces {
            moment: [[-m, 0.0], [-m, 0.0]],
            ..Default::default()
        };
        assert!(close(
            section_stress(&sec, &forces, StressAt::Ends).s11_at_max,
            -m * c_top / sec.i11,
            1e-12
        ));
    }

    #[test]
    fn shear_and_axial_stress_of_a_rectangle() {
        let sec = rect(0.05, 0.1);
        // V2 alone: tau_max = 3V/(2A) (elementary), Mises sqrt(3) tau.
        let v = 1e4;
        let forces = SectionForces {
            shear: [0.0, v],
            ..Default::default()
        };
        let s = section_stress(&sec, &forces, StressAt::Ends);
        assert!(close(s.s12_at_max, 1.5 * v / sec.area, 1e-12));
        assert!(close(s.max_mises, 3f64.sqrt() * 1.5 * v / sec.area, 1e-12));
        // N with M2: sigma_max = N/A + M2 (a/2)/I22 at the x1 = -a/2 corners (M2 = -int sigma x1).
        let (n, m2) = (1e5, 2e3);
        let forces = SectionForces {
            axial: n,
            moment: [[0.0, m2], [0.0, m2]],
            ..Default::default()
        };
        let s = section_stress(&sec, &forces, StressAt::Ends);
        assert!(close(
            s.s11_at_max,
            n / sec.area + m2 * 0.025 / sec.i22,
            1e-12
        ));
    }

    #[test]
    fn section_forces_of_a_cantilever_element_follow_equilibrium() {
        // One element, tip load P across: the shear is P and the moment grows by P L from the
        // tip to the root (dM1/ds = V2); root moment magnitude P L. Round-off only.
        let sec = rect(0.05, 0.1);
        let asm = assemble_b21(1, 0.5, 0.0, &sec);
        let p = 1000.0;
        let u = asm.solve(&[0, 1, 2], &[(4, p)]);
        let k = beam_stiffness(&sec, E, g_mod());
        let g = b21_geometry(&[[0.0, 0.0], [0.5, 0.0]]).unwrap();
        let (_, sf) = b21_internal_force(&g, &k, &[[u[0], u[1], u[2]], [u[3], u[4], u[5]]]);
        assert!(close(sf.shear[1], p, 1e-9));
        assert!(sf.moment[1][0].abs() < 1e-9 * p);
        assert!(close(sf.moment[0][0].abs(), p * 0.5, 1e-9));
    }

    #[test]
    fn cantilever_stress_at_the_integration_point_is_m_c_over_i_at_the_midpoint() {
        // A 1 m cantilever of 8 elements (RECT 0.034 x 0.087, the joint bar), tip load P
        // across. Statically determinate: every element's section forces are the statics'
        // exactly, M(x) = P (L - x), V = P, so the stresses are exact to round-off (1e-9).
        // At the integration point (the midpoint x_m) the largest Mises stress is the larger
        // of the extreme-fibre bending stress M(x_m) c / I (corners, no shear there) and the
        // mid-side shear sqrt(3) 3P / (2A) (where the bending stress is zero); at the element
        // ends it is M at the root-side node, larger by P (L/n) / 2 c / I.
        let sec = rect(0.034, 0.087);
        let (n, l, p) = (8, 1.0, 2e4);
        let asm = assemble_b21(n, l, 0.0, &sec);
        let u = asm.solve(&[0, 1, 2], &[(3 * n + 1, p)]);
        let k = beam_stiffness(&sec, E, g_mod());
        let (c, i) = (0.5 * 0.087, sec.i11);
        let shear = 3f64.sqrt() * 1.5 * p / sec.area;
        let le = l / n as f64;
        for e in 0..n {
            let (x0, x1) = (e as f64 * le, (e + 1) as f64 * le);
            let g = b21_geometry(&[[x0, 0.0], [x1, 0.0]]).unwrap();
            let ue = [
                [u[3 * e], u[3 * e + 1], u[3 * e + 2]],
                [u[3 * e + 3], u[3 * e + 4], u[3 * e + 5]],
            ];
            let (_, sf) = b21_internal_force(&g, &k, &ue);
            let mid = section_stress(&sec, &sf, StressAt::IntegrationPoint);
            let m_mid = p * (l - 0.5 * (x0 + x1));
            let expected = (m_mid * c / i).max(shear);
            assert!(
                close(mid.max_mises, expected, 1e-9),
                "element {e}: {} vs M c / I = {expected}",
                mid.max_mises
            );
            if m_mid * c / i > shear {
                assert!(close(mid.s11_at_max.abs(), m_mid * c / i, 1e-9));
            }
            let ends = section_stress(&sec, &sf, StressAt::Ends);
            let m_root = p * (l - x0);
            assert!(close(ends.max_mises, (m_root * c / i).max(shear), 1e-9));
            // The two differ by the shear lever V L / 2.
            assert!(close(
                ends.max_mises - mid.max_mises,
                p * 0.5 * le * c / i,
                1e-6
            ));
        }
    }
}
