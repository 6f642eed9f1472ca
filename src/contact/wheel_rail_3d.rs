//! A rigid wheel on the running surface of a solid (C3D8R) rail: Hertz normal contact at one
//! point, Coulomb friction by penalty, rail irregularities and height steps. Pure kernel: the
//! engine keeps a [`RailTopGrid`], a [`Wheel`] and a [`WheelRailState`] per pair and calls
//! [`evaluate`] every increment.
//!
//! Axes: x lateral, y vertical up, z along the rail. Forces are those acting ON the body
//! (the wheel's reference node, the rail nodes): add them to the external side (the 2D
//! solver's `Sink` subtracts them from f_int).
//!
//! Geometry:
//! - The rail top is the parametric surface P(xi) = sum_i w_i(xi) p_i of `rail_surface`
//!   (xi = (X, Z), the reference coordinates of its material points; C1 Hermite or C0
//!   bilinear).
//! - The wheel is a body of revolution about the axle a = rotation x axle_ref through its
//!   centre c, with radius r(s) at the axial coordinate s = (x - c) . a from the tape
//!   circle (`Tread`: cylinder, cone r = R - gamma s with a towards the field side, or a C1
//!   table). Its gap function at a point x is the normal distance to the tread,
//!   g(x) = (rho - r(s)) / sqrt(1 + r'(s)^2), rho the distance from the axle.
//! - Contact point: the material point xi* minimising g(P(xi)) over the cells under the
//!   wheel (a node scan within sqrt(2 R x 5 mm) of the centre and the tread's lateral range
//!   picks the start; a box-constrained Newton per cell, moving to a neighbouring cell while
//!   the minimum sits on a cell edge). Geometric approach delta_g = -g(P(xi*)).
//!
//! Energy consistency (the point of this design): at the minimiser dg/dxi = 0, so
//! d delta_g / d p_i = -w_i grad g and d delta_g / dc = grad g exactly (the contact point's
//! own motion drops out). With n = -grad g (unit, from the rail to the wheel, normal to the
//! rail top at the contact), the Hertz energy E = 0.4 C_H delta^2.5 gives the wheel F n at
//! the contact point and each rail node -w_i F n: the nodal forces do exactly the work
//! -F d(delta) (tested by finite differences), sum to -F n, and their moment is that of -F n
//! at the contact point (sum_i w_i p_i = P). That is the `Deformed` search; the default
//! `Reference` search (see `ContactSearch`: the point is not the deformed top's minimiser,
//! so its motion does not drop out) adds that motion's share to the same forces.
//!
//! Irregularity (`RailProfile`):
//! - The smooth profile r(Z) (elevation, slope; negative below nominal: the
//!   `irregularity` module's convention) is added to the approach at the contact point's
//!   material coordinate Z*: delta = delta_g + r(Z*), as the 2D wheel and the lumped
//!   mass-Hertz models (Zhai) do: the wheel follows the profile vertically. (Moving the
//!   contact point by the profile's slope, as true geometry would, adds R r'^2 / 2 to the
//!   approach, which for a dip of depth d = 0.9 mm over l = 0.35 m changes the effective
//!   profile's curvature by R d (pi / l)^2 = 3 % (Mandal's V-shaped dip) to twice that
//!   (a full cosine), while the V7 check compares with the lumped model to 3 %.)
//! - Its slope tilts the force: Z* advances by m_Z . dc when the wheel moves by dc (m_Z the
//!   dual tangent, m_Z . P_Z = 1, m_Z . P_X = 0) and by -w_i m_Z . dp_i when the rail moves,
//!   so the wheel takes -F r' m_Z through its CENTRE and the rail nodes w_i F r' m_Z (a
//!   downhill slope pushes the wheel on). Applied at the centre, spinning the wheel does no
//!   work against it, as the energy says (it does not depend on the spin); the 2D wheel
//!   applies it at the contact point instead. Exact for a flat rail; for a rail bent to
//!   curvature kappa the contact point follows the wheel to 1 - R kappa (~1e-3), and the
//!   couple R F r' that a moving contact point would put on the rail is left out.
//! - Height steps (`HeightStep`, e.g. across the end-post) are geometric: the rail top
//!   beyond z_s is raised by `rise` and the cells are split at z_s, so a wheel meets a step
//!   up at its corner (normal from the corner to the centre: it is pushed back and lifted)
//!   and rolls off a step down over the corner. A step in the vertical convention would
//!   make delta jump.
//!
//! Friction: `friction::coulomb_update` with the Hertz tangent 1.5 C_H delta^0.5 as the
//! penalty stiffness (as the 2D wheel); slip = the wheel material point's increment at the
//! contact point, dc + dtheta x (q - c) (first order in the rotation increment), minus the
//! rail material point's, sum_i w_i du_i. The state is the tangential force (source 004
//! Eqs. 6-7: the trial force f* = f - k de; the elastic slip is f / k).

use serde::{Deserialize, Serialize};

use super::rail_surface::{
    cell_of, hermite_basis, GeometryError, Patch, RailTopGrid, SurfacePoint, Tangents, MAX_PATCH,
};
use super::{friction, hertz};

/// The node scan looks at rows within sqrt(2 R WINDOW_DEPTH) of the wheel centre: the
/// footprint where the tread is within 5 mm of its lowest point (an approach or a step up to
/// 5 mm).
const WINDOW_DEPTH: f64 = 5e-3;
/// Newton iterations per cell (converges in a handful; the cap only guards degenerate cases).
const MAX_ITERATIONS: usize = 60;
/// Cells a search may visit (4 around the best node, the rest by walking).
const MAX_CELLS: usize = 16;
/// Steps handled inside one rail-top cell.
const MAX_STEPS_PER_CELL: usize = 8;
/// A gap slope (dimensionless) below this is treated as zero: a flat direction (a cylinder
/// on a flat rail has a line of minima) does not move the point on rounding noise.
const GRAD_FLOOR: f64 = 1e-14;

/// The tread profile: radius as a function of the axial coordinate s from the tape circle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Tread {
    Cylinder {
        radius: f64,
    },
    /// r(s) = radius - conicity s: the axle direction points to the field side.
    Cone {
        radius: f64,
        conicity: f64,
    },
    Profile(TreadProfile),
}

/// A measured tread: (s, radius) points, C1 (three-point Hermite) between them, extended
/// linearly (with the end slopes) beyond.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TreadProfile {
    s: Vec<f64>,
    r: Vec<f64>,
}

impl TreadProfile {
    pub fn new(points: &[(f64, f64)]) -> Result<TreadProfile, GeometryError> {
        if points.len() < 2 {
            return Err(GeometryError(format!(
                "tread profile: {} point(s), at least 2 (s, radius) pairs expected",
                points.len()
            )));
        }
        for (i, w) in points.windows(2).enumerate() {
            if !above(w[1].0, w[0].0) {
                return Err(GeometryError(format!(
                    "tread profile: point {} at s = {} does not follow s = {} (s must increase)",
                    i + 1,
                    w[1].0,
                    w[0].0
                )));
            }
        }
        if let Some((i, p)) = points.iter().enumerate().find(|(_, p)| !above(p.1, 0.0)) {
            return Err(GeometryError(format!(
                "tread profile: point {i} has radius {}, a positive radius expected",
                p.1
            )));
        }
        Ok(TreadProfile {
            s: points.iter().map(|p| p.0).collect(),
            r: points.iter().map(|p| p.1).collect(),
        })
    }

    /// (r, dr/ds, d2r/ds2) at s.
    fn radius(&self, s: f64) -> (f64, f64, f64) {
        let n = self.s.len();
        let at = |j: usize, x: f64| {
            let b = hermite_basis(&self.s, 0, n - 1, j, x, Tangents::ThreePoint);
            let mut v = (0.0, 0.0, 0.0);
            for k in 0..b.count {
                let r = self.r[b.first + k];
                v.0 += b.w[k] * r;
                v.1 += b.d1[k] * r;
                v.2 += b.d2[k] * r;
            }
            v
        };
        let (first, last) = (self.s[0], self.s[n - 1]);
        if s < first || s > last {
            let (edge, j) = if s < first { (first, 0) } else { (last, n - 2) };
            let (r, dr, _) = at(j, edge);
            return (r + dr * (s - edge), dr, 0.0);
        }
        at(cell_of(&self.s, s), s)
    }
}

impl Tread {
    /// (r, dr/ds, d2r/ds2) at the axial coordinate s.
    #[inline]
    pub fn radius(&self, s: f64) -> (f64, f64, f64) {
        match self {
            Tread::Cylinder { radius } => (*radius, 0.0, 0.0),
            Tread::Cone { radius, conicity } => (radius - conicity * s, -conicity, 0.0),
            Tread::Profile(p) => p.radius(s),
        }
    }
}

/// A rigid wheel, built once: tread, reference axle direction (unit; the direction of
/// increasing s) and the tread's lateral extent [s_min, s_max] (where the node scan looks).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wheel {
    tread: Tread,
    axle: [f64; 3],
    lateral: [f64; 2],
}

impl Wheel {
    pub fn new(tread: Tread, axle: [f64; 3], lateral: [f64; 2]) -> Result<Wheel, GeometryError> {
        let l = norm(axle);
        if !above(l, 0.0) || !l.is_finite() {
            return Err(GeometryError(format!(
                "wheel: axle direction {axle:?} has no length"
            )));
        }
        if !above(lateral[1], lateral[0]) {
            return Err(GeometryError(format!(
                "wheel: tread range [{}, {}] is empty (s_min < s_max expected)",
                lateral[0], lateral[1]
            )));
        }
        if let Tread::Cylinder { radius } | Tread::Cone { radius, .. } = tread {
            if !above(radius, 0.0) {
                return Err(GeometryError(format!(
                    "wheel: radius {radius}, a positive radius expected"
                )));
            }
        }
        Ok(Wheel {
            tread,
            axle: scale(axle, 1.0 / l),
            lateral,
        })
    }

    /// Radius at the tape circle (s = 0).
    pub fn tape_radius(&self) -> f64 {
        self.tread.radius(0.0).0
    }

    pub fn tread(&self) -> &Tread {
        &self.tread
    }
}

/// The wheel's rigid-body state for one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelPose {
    /// Current position of the reference node (the wheel centre on the axle).
    pub centre: [f64; 3],
    /// Current rotation, reference -> current (row-major, as the rigid-body state).
    pub rotation: [[f64; 3]; 3],
    /// Displacement increment of the centre over the last increment.
    pub centre_increment: [f64; 3],
    /// Rotation increment over the last increment as a rotation vector (omega dt).
    pub rotation_increment: [f64; 3],
}

/// A rail-top height step: beyond `z` (reference) the rail top is `rise` higher (negative:
/// a step down in +z).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeightStep {
    pub z: f64,
    pub rise: f64,
}

/// Rail-top irregularity along the rail: a smooth (C0 at least) profile giving (elevation,
/// slope) at reference z, negative below nominal, and geometric height steps.
#[derive(Clone, Copy)]
pub struct RailProfile<'a> {
    pub elevation: &'a dyn Fn(f64) -> (f64, f64),
    pub steps: &'a [HeightStep],
}

fn no_irregularity(_z: f64) -> (f64, f64) {
    (0.0, 0.0)
}

impl RailProfile<'static> {
    /// The nominal rail top: no profile, no steps.
    pub const FLAT: RailProfile<'static> = RailProfile {
        elevation: &no_irregularity,
        steps: &[],
    };
}

impl RailProfile<'_> {
    /// Height of the steps passed at z (z strictly beyond the step).
    fn step_offset(&self, z: f64) -> f64 {
        self.steps.iter().filter(|s| s.z < z).map(|s| s.rise).sum()
    }

    /// A node row exactly at a step belongs to both sides: the higher one (the scan only
    /// picks a starting point).
    fn node_offset(&self, z: f64) -> f64 {
        let at: f64 = self
            .steps
            .iter()
            .filter(|s| s.z == z)
            .map(|s| s.rise.max(0.0))
            .sum();
        self.step_offset(z) + at
    }
}

/// Normal law and friction of the pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WheelRailLaw {
    /// Hertz constant C_H in F = C_H delta^1.5 (N/m^1.5), e.g. `hertz::zhai_constant(R)`.
    pub c_h: f64,
    /// Coulomb friction coefficient (0: frictionless).
    pub mu: f64,
    /// Half-widths [across x, along z] of the patch over which the rail's displacement is
    /// averaged and the force spread (`rail_surface::Patch`; capped at the grid's smallest
    /// spacing); [0, 0]: a point contact on the deformed surface.
    pub window: [f64; 2],
    /// Where the contact point is looked for.
    pub search: ContactSearch,
}

/// Where the contact point is looked for.
///
/// - `Reference` (the default): the material point deepest inside the wheel on the
///   undeformed rail top (irregularity and steps included) moved rigidly by the rail's
///   patch-averaged displacement at that same point (a fixed point, `following_point`): a
///   function of the wheel's pose relative to the rail there; the approach and the force
///   are taken at that material point of the deformed (patch-averaged) surface. A steel
///   rail meshed at 5-10 mm dents under the wheel's force by about F / (E h) = 60 um over
///   one node spacing, which is more than the crown's sag over that spacing (47 um at
///   5.3 mm on a 300 mm crown): the deformed top then has several minima round the loaded
///   nodes, the deepest point wanders between them, and the run gains energy (the CI
///   joint's settle: 7.8e-3 of the work in 3 ms, against 2.5e-4 with this search) and
///   stick friction winds up (8.8 against 1.4 kN). The point
///   moves with the wheel and the rail as `Following` says, and the forces carry that
///   motion: the approach's slope along the deformed top under the point (the deflection
///   bowl's and the dent's relative to the wheel, the profile's) times the point's advance,
///   a force through the centre and a moment on the wheel, -W_i times the force on the rail
///   nodes. So the forces are the exact gradient of the Hertz energy for a wheel at rest and
///   rolling (finite differences, unit test), and the energy depends on the relative
///   position of wheel and rail only (momentum is conserved; the point is not moved by the
///   rail's rotation, a rotation of the whole changes the energy at second order).
/// - `Deformed`: the exact minimiser on the deformed surface (energy-consistent for a
///   rolling wheel too, module doc), for rails stiff or coarse enough not to dent between
///   nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactSearch {
    #[default]
    Reference,
    Deformed,
}

/// What the engine keeps per wheel-rail pair between increments (plain data).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelRailState {
    /// Tangential (friction) force on the wheel at the end of the last increment (N).
    pub friction: [f64; 3],
    /// The bodies overlapped (delta > 0) at the last evaluation.
    pub closed: bool,
}

/// One evaluation's forces, geometry, energies and the state to commit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactResult {
    /// The wheel is over the grid and a closest point was found (even if not touching).
    pub found: bool,
    /// Rail nodes carrying the force (the first `rail_count`), the forces on them and their
    /// weights w_i (for the point's effective mass sum_i w_i^2 / m_i).
    pub rail_count: usize,
    pub rail_nodes: [usize; MAX_PATCH],
    pub rail_forces: [[f64; 3]; MAX_PATCH],
    pub weights: [f64; MAX_PATCH],
    /// Force and moment (about the centre) on the wheel's reference node.
    pub wheel_force: [f64; 3],
    pub wheel_moment: [f64; 3],
    /// Normal (Hertz) force magnitude and tangential (friction) force magnitude.
    pub cfn: f64,
    pub cfs: f64,
    /// Contact point (current position on the rail top, steps included), its reference
    /// (X, Z), the unit normal from the rail to the wheel and the tread coordinate s there.
    pub point: [f64; 3],
    pub material_point: [f64; 2],
    pub normal: [f64; 3],
    pub tread_offset: f64,
    /// Approach delta (irregularity included; negative: clearance).
    pub delta: f64,
    /// Stored energy now: Hertz 0.4 C_H delta^2.5 plus the friction spring |f|^2 / (2 k).
    pub energy: f64,
    /// Frictional work dissipated over this increment.
    pub dissipation: f64,
    /// Hertz tangent dF/d delta = 1.5 C_H delta^0.5 (also the friction penalty stiffness).
    pub stiffness: f64,
    /// The state to commit for the next increment.
    pub state: WheelRailState,
}

impl ContactResult {
    fn none() -> ContactResult {
        ContactResult {
            found: false,
            rail_count: 0,
            rail_nodes: [0; MAX_PATCH],
            rail_forces: [[0.0; 3]; MAX_PATCH],
            weights: [0.0; MAX_PATCH],
            wheel_force: [0.0; 3],
            wheel_moment: [0.0; 3],
            cfn: 0.0,
            cfs: 0.0,
            point: [0.0; 3],
            material_point: [0.0; 2],
            normal: [0.0; 3],
            tread_offset: 0.0,
            delta: f64::NEG_INFINITY,
            energy: 0.0,
            dissipation: 0.0,
            stiffness: 0.0,
            state: WheelRailState::default(),
        }
    }

    /// The (node, force) pairs on the rail.
    pub fn rail_loads(&self) -> impl Iterator<Item = (usize, [f64; 3])> + '_ {
        (0..self.rail_count).map(|k| (self.rail_nodes[k], self.rail_forces[k]))
    }

    /// Stable increment of the Hertz spring between the wheel (inverse mass `wheel_inv_mass`)
    /// and the rail point (sum_i w_i^2 / m_i), 2 / sqrt(k (1/m_w + 1/m_r)); infinite while
    /// open.
    pub fn stable_increment(
        &self,
        wheel_inv_mass: f64,
        node_inv_mass: &dyn Fn(usize) -> f64,
    ) -> f64 {
        let rail: f64 = (0..self.rail_count)
            .map(|k| self.weights[k] * self.weights[k] * node_inv_mass(self.rail_nodes[k]))
            .sum();
        let s = self.stiffness * (wheel_inv_mass + rail);
        if s > 0.0 {
            2.0 / s.sqrt()
        } else {
            f64::INFINITY
        }
    }
}

/// One increment of the wheel-rail contact: the contact point on the current rail top
/// (`x0 + u`), the Hertz and friction forces and the new state. `du` is the increment of
/// every node's displacement over the last increment (the rail side of the slip).
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    grid: &RailTopGrid,
    wheel: &Wheel,
    pose: &WheelPose,
    state: &WheelRailState,
    law: &WheelRailLaw,
    profile: &RailProfile,
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    du: &[[f64; 3]],
) -> ContactResult {
    let mut out = ContactResult::none();
    let frame = WheelFrame {
        c: pose.centre,
        a: unit(apply(&pose.rotation, wheel.axle)),
        tread: &wheel.tread,
    };
    let patch = Patch::new(grid, law.window);
    let deformed = Search {
        grid,
        frame: &frame,
        profile,
        patch: &patch,
        x0,
        u: Some(u),
        shift: [0.0; 3],
        floor: 1e-9 / wheel.tape_radius(),
        noise: 8.0 * f64::EPSILON * (norm(pose.centre) + wheel.tape_radius()),
    };
    let searched = match law.search {
        ContactSearch::Deformed => deformed.closest(wheel),
        ContactSearch::Reference => following_point(&deformed, wheel, u),
    };
    let Some(best) = searched else {
        return out;
    };
    let sp = deformed.surface(best.kc, best.jr, best.sigma, best.xi);
    let q = sp.p;
    let Some(gap) = frame.gap(q) else {
        return out;
    };
    let (elevation, slope) = (profile.elevation)(best.xi[1]);
    let delta = -gap.value + elevation;
    let n = unit(scale(gap.grad, -1.0));
    out.found = true;
    out.point = q;
    out.material_point = best.xi;
    out.normal = n;
    out.tread_offset = gap.s;
    out.delta = delta;
    let force = hertz::hertz_force(law.c_h, delta);
    if force <= 0.0 {
        return out;
    }
    let k = hertz::hertz_stiffness(law.c_h, delta);
    let support = patch.support(grid, best.xi);
    // Normal force: F (-grad g), the exact energy gradient (grad g is unit up to O(delta r'')).
    let f_normal = scale(gap.grad, -force);
    // The point's own motion: the profile's slope (and, for the reference search, the
    // deformed top's slope under the wheel) times the point's advance (module doc).
    let (tilt, tilt_moment) = match law.search {
        ContactSearch::Deformed => (scale(dual_z(&sp), -force * slope), [0.0; 3]),
        ContactSearch::Reference => {
            let reference = Search {
                u: None,
                ..deformed
            }
            .surface(best.kc, best.jr, best.sigma, best.xi);
            let follow = Following::at(&reference, &sp, &gap, sub(q, pose.centre), best.held);
            let slopes = [-dot(gap.grad, sp.p_x), -dot(gap.grad, sp.p_z) + slope];
            follow.forces(slopes, force, deformed.floor)
        }
    };
    let mut f_t = [0.0; 3];
    let mut dissipation = 0.0;
    if law.mu > 0.0 {
        let arm = sub(q, pose.centre);
        let wheel_du = add(pose.centre_increment, cross(pose.rotation_increment, arm));
        let slip = sub(wheel_du, support.combine(du));
        let upd = friction::coulomb_update(state.friction, slip, n, force, k, law.mu);
        f_t = upd.force;
        dissipation = upd.dissipation;
    }
    let on_wheel = add(add(f_normal, tilt), f_t);
    out.wheel_force = on_wheel;
    // The tilt acts through the centre, its moment is that of the point's turning with the
    // wheel (zero for the deformed search): see the module doc.
    out.wheel_moment = add(cross(sub(q, pose.centre), add(f_normal, f_t)), tilt_moment);
    out.rail_count = support.count;
    for i in 0..support.count {
        out.rail_nodes[i] = support.nodes[i];
        out.weights[i] = support.w[i];
        out.rail_forces[i] = scale(on_wheel, -support.w[i]);
    }
    out.cfn = force;
    out.cfs = norm(f_t);
    out.energy = hertz::hertz_energy(law.c_h, delta) + friction::tangential_elastic_energy(f_t, k);
    out.dissipation = dissipation;
    out.stiffness = k;
    out.state = WheelRailState {
        friction: f_t,
        closed: true,
    };
    out
}

/// Fixed-point iterations of the reference search (each a search on the reference top moved
/// by the rail's displacement at the last point; the point moves by the rail's slope, ~1e-3,
/// times its last move, so three digits per iteration: 3-5 in practice).
const FOLLOW_ITERATIONS: usize = 12;
/// The fixed point is reached when the material point moves less than this (m): its error
/// then changes the approach by the slope times it, ~1e-15 m.
const FOLLOW_TOLERANCE: f64 = 1e-12;

/// The reference search's contact point: the material point nearest the wheel on the
/// undeformed rail top moved rigidly by the patch's mean displacement at that same point,
/// xi = argmin g(X(.) + U_bar(xi)) (module doc), by fixed-point iteration from the undeformed
/// top.
fn following_point(deformed: &Search, wheel: &Wheel, u: &[[f64; 3]]) -> Option<Closest> {
    let mut search = Search {
        u: None,
        shift: [0.0; 3],
        ..*deformed
    };
    let mut best = search.closest(wheel)?;
    for _ in 0..FOLLOW_ITERATIONS {
        search.shift = deformed.patch.mean(deformed.grid, best.xi, u).p;
        let next = search.closest(wheel)?;
        let moved = (0..2).any(|d| (next.xi[d] - best.xi[d]).abs() > FOLLOW_TOLERANCE);
        best = next;
        if !moved {
            break;
        }
    }
    Some(best)
}

/// How the reference search's material point xi moves with the wheel and the rail.
///
/// xi solves Phi = X_xi^T grad g(X(xi) + U_bar) = 0 with U_bar frozen at the point (X the
/// undeformed top, Q = X + U_bar the deformed one, H the gap's Hessian, r = Q - c). Its
/// differential is J dxi = X_xi^T H (dc - sum W_i du_i) - X_xi^T (H [r]x - [grad g]x) dtheta
/// with J_ij = grad g . X_ij + X_i . H Q_j; a coordinate held by a box edge, or without
/// curvature (a cylinder across a flat top), does not move.
struct Following {
    /// H X_X, H X_Z.
    h_tangents: [[f64; 3]; 2],
    /// grad g x X_i - r x (H X_i): the rows of X_xi^T (H [r]x - [grad g]x), transposed.
    turns: [[f64; 3]; 2],
    jacobian: [[f64; 2]; 2],
    free: [bool; 2],
}

impl Following {
    fn at(
        reference: &SurfacePoint,
        deformed: &SurfacePoint,
        gap: &Gap,
        r: [f64; 3],
        held: [i8; 2],
    ) -> Following {
        let tangents = [reference.p_x, reference.p_z];
        let second = [
            [reference.p_xx, reference.p_xz],
            [reference.p_xz, reference.p_zz],
        ];
        let q_xi = [deformed.p_x, deformed.p_z];
        let h_tangents = tangents.map(|t| mat_vec(&gap.hess, t));
        let turns = [0, 1].map(|i| sub(cross(gap.grad, tangents[i]), cross(r, h_tangents[i])));
        let mut jacobian = [[0.0; 2]; 2];
        for (i, row) in jacobian.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = dot(gap.grad, second[i][j]) + dot(h_tangents[i], q_xi[j]);
            }
        }
        Following {
            h_tangents,
            turns,
            jacobian,
            free: held.map(|h| h == 0),
        }
    }

    /// The wheel's force and moment from the approach's dependence on xi: with
    /// d delta / d xi = `slopes` and v = J^-T slopes, the force -F sum_i v_i H X_i (through the
    /// centre) and the moment F sum_i v_i (grad g x X_i - r x H X_i); the rail nodes take
    /// -W_i times the force (the point moves with the rail's rigid motion).
    fn forces(&self, slopes: [f64; 2], force: f64, floor: f64) -> ([f64; 3], [f64; 3]) {
        let v = self.adjoint(slopes, floor);
        let mut f = [0.0; 3];
        let mut m = [0.0; 3];
        for i in 0..2 {
            f = add(f, scale(self.h_tangents[i], -force * v[i]));
            m = add(m, scale(self.turns[i], force * v[i]));
        }
        (f, m)
    }

    /// v solving J^T v = s over the free, curved coordinates (0 on the others).
    fn adjoint(&self, s: [f64; 2], floor: f64) -> [f64; 2] {
        let j = self.jacobian;
        let curved = [0, 1].map(|d| self.free[d] && j[d][d].abs() > floor);
        if curved[0] && curved[1] {
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det.abs() > 1e-12 * (j[0][0] * j[1][1]).abs() {
                return [
                    (j[1][1] * s[0] - j[1][0] * s[1]) / det,
                    (j[0][0] * s[1] - j[0][1] * s[0]) / det,
                ];
            }
        }
        [0, 1].map(|d| if curved[d] { s[d] / j[d][d] } else { 0.0 })
    }
}

/// The dual tangent m_Z of the surface at a point: m_Z . P_X = 0, m_Z . P_Z = 1 (the change
/// of the material coordinate Z per displacement along the surface).
fn dual_z(sp: &SurfacePoint) -> [f64; 3] {
    let (gxx, gxz, gzz) = (
        dot(sp.p_x, sp.p_x),
        dot(sp.p_x, sp.p_z),
        dot(sp.p_z, sp.p_z),
    );
    let det = gxx * gzz - gxz * gxz;
    if !above(det, 0.0) {
        return [0.0; 3];
    }
    add(scale(sp.p_x, -gxz / det), scale(sp.p_z, gxx / det))
}

/// The wheel placed for one evaluation: centre, current axle, tread.
struct WheelFrame<'a> {
    c: [f64; 3],
    a: [f64; 3],
    tread: &'a Tread,
}

/// The gap function at a point: value (normal distance to the tread, negative inside), its
/// gradient, its Hessian without the O(gap) term (g (k'/k^2)' a a: a relative ~1e-4 of the
/// rest at the contact; exact for cylinders and cones) and s.
struct Gap {
    value: f64,
    grad: [f64; 3],
    hess: [[f64; 3]; 3],
    s: f64,
}

impl WheelFrame<'_> {
    fn gap(&self, x: [f64; 3]) -> Option<Gap> {
        let d = sub(x, self.c);
        let s = dot(d, self.a);
        let v = sub(d, scale(self.a, s));
        let rho = norm(v);
        if !above(rho, 0.0) || !rho.is_finite() {
            return None;
        }
        let e = scale(v, 1.0 / rho);
        let (r, dr, ddr) = self.tread.radius(s);
        let k = (1.0 + dr * dr).sqrt();
        let g = rho - r;
        // grad of (rho - r(s)) / k(s), k = sqrt(1 + r'^2), dk/ds = r' r'' / k.
        let grad = sub(
            scale(sub(e, scale(self.a, dr)), 1.0 / k),
            scale(self.a, g * dr * ddr / (k * k * k)),
        );
        // Hessian of (rho - r) / k: grad grad (rho - r) / k - (k' / k^2) (grad(rho - r) a + a
        // grad(rho - r)), k' = r' r'' / k.
        let grad_rho_r = sub(e, scale(self.a, dr));
        let kk = dr * ddr / (k * k * k);
        let mut hess = [[0.0; 3]; 3];
        for (i, row) in hess.iter_mut().enumerate() {
            for (j, h) in row.iter_mut().enumerate() {
                let id = if i == j { 1.0 } else { 0.0 };
                let aa = self.a[i] * self.a[j];
                *h = ((id - aa - e[i] * e[j]) / rho - ddr * aa) / k
                    - kk * (grad_rho_r[i] * self.a[j] + self.a[i] * grad_rho_r[j]);
            }
        }
        Some(Gap {
            value: g / k,
            grad,
            hess,
            s,
        })
    }
}

/// A box of one rail-top cell (split at steps) with its step offset.
#[derive(Clone, Copy, Debug)]
struct CellBox {
    kc: usize,
    jr: usize,
    lo: [f64; 2],
    hi: [f64; 2],
    sigma: f64,
}

/// The gap at a material point of a box: value, gradient and Hessian in (X, Z).
#[derive(Clone, Copy, Debug)]
struct Trial {
    phi: f64,
    grad: [f64; 2],
    hess: [[f64; 2]; 2],
}

/// The minimum found in a box, and whether it is held by one of its edges (-1 lower, +1
/// upper, per coordinate).
#[derive(Clone, Copy, Debug)]
struct BoxMin {
    b: CellBox,
    xi: [f64; 2],
    phi: f64,
    held: [i8; 2],
}

/// The closest point found: cell, material point, step offset, and the coordinates held by
/// an edge of its box (-1 lower, +1 upper; 0 free).
struct Closest {
    kc: usize,
    jr: usize,
    xi: [f64; 2],
    sigma: f64,
    held: [i8; 2],
}

struct Search<'a> {
    grid: &'a RailTopGrid,
    frame: &'a WheelFrame<'a>,
    profile: &'a RailProfile<'a>,
    patch: &'a Patch,
    x0: &'a [[f64; 3]],
    /// The displacement of the surface searched (None: the undeformed one, moved rigidly by
    /// `shift`).
    u: Option<&'a [[f64; 3]]>,
    shift: [f64; 3],
    /// Hessian entries below this (1/m) count as flat.
    floor: f64,
    /// Rounding of the gap: a few ulps of the coordinates' magnitude. The line search
    /// accepts a step that does not raise the gap by more, so Newton reaches the minimiser
    /// to rounding instead of stopping where the gap's decrease drowns in its noise (there
    /// the position error would be sqrt(noise / curvature), 6e-8 m at z = 21 m).
    noise: f64,
}

impl Search<'_> {
    /// The rail top the wheel meets at material point xi of cell (kc, jr): the reference
    /// surface (with the step offset sigma) moved by the patch's mean displacement there,
    /// X(xi) + U_bar(xi) (see the module doc); the reference surface moved rigidly,
    /// X(xi) + shift, when `u` is None.
    fn surface(&self, kc: usize, jr: usize, sigma: f64, xi: [f64; 2]) -> SurfacePoint {
        let mut sp = self.grid.support(kc, jr, xi).field(self.x0);
        sp.p[1] += sigma;
        let Some(u) = self.u else {
            sp.p = add(sp.p, self.shift);
            return sp;
        };
        let m = self.patch.mean(self.grid, xi, u);
        for d in 0..3 {
            sp.p[d] += m.p[d];
            sp.p_x[d] += m.p_x[d];
            sp.p_z[d] += m.p_z[d];
            sp.p_xx[d] += m.p_xx[d];
            sp.p_xz[d] += m.p_xz[d];
            sp.p_zz[d] += m.p_zz[d];
        }
        sp
    }

    fn trial(&self, b: &CellBox, xi: [f64; 2]) -> Option<Trial> {
        let sp = self.surface(b.kc, b.jr, b.sigma, xi);
        let g = self.frame.gap(sp.p)?;
        let t = [sp.p_x, sp.p_z];
        let second = [[sp.p_xx, sp.p_xz], [sp.p_xz, sp.p_zz]];
        let mut hess = [[0.0; 2]; 2];
        for (i, row) in hess.iter_mut().enumerate() {
            for (j, h) in row.iter_mut().enumerate() {
                *h = dot(t[i], mat_vec(&g.hess, t[j])) + dot(g.grad, second[i][j]);
            }
        }
        Some(Trial {
            phi: g.value,
            grad: [dot(g.grad, t[0]), dot(g.grad, t[1])],
            hess,
        })
    }

    /// Box-constrained Newton with an active set and a backtracking line search.
    fn minimise(&self, b: CellBox, start: [f64; 2]) -> Option<BoxMin> {
        let width = [b.hi[0] - b.lo[0], b.hi[1] - b.lo[1]];
        let clamp = |v: [f64; 2]| [v[0].clamp(b.lo[0], b.hi[0]), v[1].clamp(b.lo[1], b.hi[1])];
        let mut xi = clamp(start);
        let mut t = self.trial(&b, xi)?;
        for _ in 0..MAX_ITERATIONS {
            let free = [0, 1].map(|d| {
                !((xi[d] <= b.lo[d] && t.grad[d] > 0.0) || (xi[d] >= b.hi[d] && t.grad[d] < 0.0))
            });
            let mut step = newton_step(&t, free, width, self.floor);
            let first = clamp([xi[0] + step[0], xi[1] + step[1]]);
            if (0..2).all(|d| (first[d] - xi[d]).abs() <= 1e-12 * width[d]) {
                break;
            }
            let mut accepted = None;
            for _ in 0..40 {
                let cand = clamp([xi[0] + step[0], xi[1] + step[1]]);
                if let Some(tc) = self.trial(&b, cand) {
                    if tc.phi <= t.phi + self.noise {
                        accepted = Some((cand, tc));
                        break;
                    }
                }
                step = [0.5 * step[0], 0.5 * step[1]];
            }
            let Some((cand, tc)) = accepted else {
                break;
            };
            xi = cand;
            t = tc;
        }
        let held = [0, 1].map(|d| {
            if xi[d] <= b.lo[d] && t.grad[d] > GRAD_FLOOR {
                -1
            } else if xi[d] >= b.hi[d] && t.grad[d] < -GRAD_FLOOR {
                1
            } else {
                0
            }
        });
        Some(BoxMin {
            b,
            xi,
            phi: t.phi,
            held,
        })
    }

    /// The boxes of cell (kc, jr): the cell split at the steps inside it.
    fn boxes(&self, kc: usize, jr: usize, out: &mut [CellBox; MAX_STEPS_PER_CELL + 1]) -> usize {
        let (x, z) = (self.grid.col_x(), self.grid.row_z());
        let (za, zb) = (z[jr], z[jr + 1]);
        let mut cuts = [0.0; MAX_STEPS_PER_CELL];
        let mut n = 0;
        for s in self.profile.steps {
            if s.z > za && s.z < zb && n < MAX_STEPS_PER_CELL {
                cuts[n] = s.z;
                n += 1;
            }
        }
        cuts[..n].sort_by(f64::total_cmp);
        let mut lo = za;
        for (i, slot) in out.iter_mut().enumerate().take(n + 1) {
            let hi = if i < n { cuts[i] } else { zb };
            *slot = CellBox {
                kc,
                jr,
                lo: [x[kc], lo],
                hi: [x[kc + 1], hi],
                sigma: self.profile.step_offset(0.5 * (lo + hi)),
            };
            lo = hi;
        }
        n + 1
    }

    /// The node under the wheel with the smallest gap (ties: nearest the tape circle), as
    /// (row, column).
    fn best_node(&self, wheel: &Wheel) -> Option<(usize, usize)> {
        let g = self.grid;
        let z = g.row_z();
        let reach = (2.0 * wheel.tape_radius() * WINDOW_DEPTH).sqrt();
        let zc = self.frame.c[2];
        if zc + reach < z[0] || zc - reach > z[g.rows() - 1] {
            return None;
        }
        let first = g.row_cell(zc - reach);
        let last = (g.row_cell(zc + reach) + 1).min(g.rows() - 1);
        let mut best: Option<(f64, f64, usize, usize)> = None;
        for r in first..=last {
            let sigma = self.profile.node_offset(z[r]);
            for c in 0..g.cols() {
                let n = g.node(r, c);
                let u = self.u.map_or(self.shift, |u| u[n]);
                let p = [
                    self.x0[n][0] + u[0],
                    self.x0[n][1] + u[1] + sigma,
                    self.x0[n][2] + u[2],
                ];
                let Some(gap) = self.frame.gap(p) else {
                    continue;
                };
                if gap.s < wheel.lateral[0] || gap.s > wheel.lateral[1] {
                    continue;
                }
                let better = match best {
                    None => true,
                    Some((phi, s, _, _)) => {
                        gap.value < phi || (gap.value == phi && gap.s.abs() < s.abs())
                    }
                };
                if better {
                    best = Some((gap.value, gap.s, r, c));
                }
            }
        }
        best.map(|(_, _, r, c)| (r, c))
    }

    /// The closest point: minimise over the cells around the best node, then walk to a
    /// neighbouring cell while the best minimum is held by an edge shared with it.
    fn closest(&self, wheel: &Wheel) -> Option<Closest> {
        let g = self.grid;
        let (r, c) = self.best_node(wheel)?;
        let mut cells = [(0usize, 0usize); MAX_CELLS];
        let mut n_cells = 0;
        for jr in [r.wrapping_sub(1), r] {
            for kc in [c.wrapping_sub(1), c] {
                if jr < g.rows() - 1 && kc < g.cols() - 1 {
                    cells[n_cells] = (kc, jr);
                    n_cells += 1;
                }
            }
        }
        let mut start = [g.col_x()[c], g.row_z()[r]];
        let mut done = 0;
        let mut best: Option<BoxMin> = None;
        let mut boxes = [CellBox {
            kc: 0,
            jr: 0,
            lo: [0.0; 2],
            hi: [0.0; 2],
            sigma: 0.0,
        }; MAX_STEPS_PER_CELL + 1];
        loop {
            while done < n_cells {
                let (kc, jr) = cells[done];
                done += 1;
                let nb = self.boxes(kc, jr, &mut boxes);
                for b in &boxes[..nb] {
                    if let Some(m) = self.minimise(*b, start) {
                        if best.is_none_or(|bm| m.phi < bm.phi) {
                            best = Some(m);
                        }
                    }
                }
            }
            let m = best?;
            start = m.xi;
            let next = self.neighbour(&m);
            match next {
                Some(cell) if n_cells < MAX_CELLS && !cells[..n_cells].contains(&cell) => {
                    cells[n_cells] = cell;
                    n_cells += 1;
                }
                _ => break,
            }
        }
        best.map(|m| Closest {
            kc: m.b.kc,
            jr: m.b.jr,
            xi: m.xi,
            sigma: m.b.sigma,
            held: m.held,
        })
    }

    /// The cell across the edge holding a box minimum, if that edge is a cell edge inside
    /// the grid (not a step cut, not the grid's boundary).
    fn neighbour(&self, m: &BoxMin) -> Option<(usize, usize)> {
        let g = self.grid;
        let (kc, jr) = (m.b.kc, m.b.jr);
        match m.held[0] {
            -1 if kc > 0 => return Some((kc - 1, jr)),
            1 if kc + 2 < g.cols() => return Some((kc + 1, jr)),
            _ => {}
        }
        let z = g.row_z();
        match m.held[1] {
            -1 if jr > 0 && m.b.lo[1] == z[jr] => Some((kc, jr - 1)),
            1 if jr + 2 < g.rows() && m.b.hi[1] == z[jr + 1] => Some((kc, jr + 1)),
            _ => None,
        }
    }
}

/// Newton step on the free coordinates; a flat or non-convex direction steps to its box
/// edge downhill (the line search then shortens it).
fn newton_step(t: &Trial, free: [bool; 2], width: [f64; 2], floor: f64) -> [f64; 2] {
    let (g, h) = (t.grad, t.hess);
    if free[0] && free[1] {
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        if h[0][0] > floor && h[1][1] > floor && det > 1e-12 * h[0][0] * h[1][1] {
            return [
                -(h[1][1] * g[0] - h[0][1] * g[1]) / det,
                -(h[0][0] * g[1] - h[1][0] * g[0]) / det,
            ];
        }
    }
    [0, 1].map(|d| {
        if !free[d] || g[d].abs() <= GRAD_FLOOR {
            0.0
        } else if h[d][d] > floor {
            -g[d] / h[d][d]
        } else {
            -g[d].signum() * width[d]
        }
    })
}

/// a > b, false when either is NaN (so `!above(..)` also refuses NaN input).
#[inline]
fn above(a: f64, b: f64) -> bool {
    a > b
}

#[inline]
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[inline]
fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = norm(a);
    if l > 0.0 {
        scale(a, 1.0 / l)
    } else {
        a
    }
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
fn apply(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [dot(r[0], v), dot(r[1], v), dot(r[2], v)]
}

#[inline]
fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    apply(m, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::irregularity;
    use crate::contact::rail_surface::SurfaceScheme;

    /// Xiao's wheel (IRJ3D.md §1.4): R = 0.42 m.
    const R: f64 = 0.42;
    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// Rail top height in the reference configuration (a rail on sleepers on ballast).
    const TOP: f64 = 0.7;

    struct Rail {
        x0: Vec<[f64; 3]>,
        grid: RailTopGrid,
    }

    /// A rail top with rows at `z`, columns at `xs`, flat (crown None) or crowned with the
    /// given radius about x = 0.
    fn rail(z: &[f64], xs: &[f64], crown: Option<f64>, scheme: SurfaceScheme) -> Rail {
        let mut x0 = Vec::new();
        for &zr in z {
            for &x in xs {
                let y = match crown {
                    Some(rc) => TOP - (rc - (rc * rc - x * x).sqrt()),
                    None => TOP,
                };
                x0.push([x, y, zr]);
            }
        }
        let ids = (0..x0.len()).collect();
        let grid = RailTopGrid::new(ids, xs.len(), &x0, &[], scheme).unwrap();
        Rail { x0, grid }
    }

    fn uniform(start: f64, h: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| start + h * i as f64).collect()
    }

    /// Head columns: 9 at 8 mm, -32..32 mm.
    fn head() -> Vec<f64> {
        uniform(-0.032, 0.008, 9)
    }

    fn cylinder() -> Wheel {
        Wheel::new(
            Tread::Cylinder { radius: R },
            [1.0, 0.0, 0.0],
            [-0.07, 0.07],
        )
        .unwrap()
    }

    fn pose(c: [f64; 3]) -> WheelPose {
        WheelPose {
            centre: c,
            rotation: IDENTITY,
            centre_increment: [0.0; 3],
            rotation_increment: [0.0; 3],
        }
    }

    fn law(mu: f64) -> WheelRailLaw {
        WheelRailLaw {
            c_h: hertz::zhai_constant(R),
            mu,
            window: [0.0; 2],
            search: ContactSearch::Deformed,
        }
    }

    fn eval(r: &Rail, w: &Wheel, p: &WheelPose, l: &WheelRailLaw, u: &[[f64; 3]]) -> ContactResult {
        let du = vec![[0.0; 3]; r.x0.len()];
        evaluate(
            &r.grid,
            w,
            p,
            &WheelRailState::default(),
            l,
            &RailProfile::FLAT,
            &r.x0,
            u,
            &du,
        )
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn a_wheel_pressed_on_a_flat_rail_gets_the_hertz_force_and_the_rail_the_opposite() {
        // Cylinder over a flat rail top, centre above a node column (x = 0) between rows, at
        // R - delta: the approach is delta, F = C_H delta^1.5 up on the wheel, the rail
        // nodes' forces sum to -F (partition of unity) and act at the contact point (their
        // moment about the centre balances the wheel's). Tolerances: delta is R - (c_y - TOP)
        // from coordinates of order 1 (rounding 1e-16 / 1e-4 = 1e-12 relative; 1e-10 allowed,
        // 1.5e-10 on F ~ delta^1.5); sums of 16 weights 1e-14.
        let delta = 1e-4;
        for scheme in [SurfaceScheme::Hermite, SurfaceScheme::Linear] {
            let r = rail(&uniform(21.0, 0.008, 12), &head(), None, scheme);
            let c = [0.0, TOP + R - delta, 21.0437];
            let u = vec![[0.0; 3]; r.x0.len()];
            let l = law(0.0);
            let res = eval(&r, &cylinder(), &pose(c), &l, &u);
            let f = l.c_h * delta.powf(1.5);
            assert!(res.found && res.state.closed);
            assert!(rel(res.delta, delta) < 1e-10, "{}", res.delta);
            assert!(rel(res.cfn, f) < 1.5e-10 && rel(res.wheel_force[1], f) < 1.5e-10);
            assert!(res.wheel_force[0].abs() < 1e-12 * f && res.wheel_force[2].abs() < 1e-12 * f);
            let mut sum = [0.0; 3];
            let mut moment = [0.0; 3];
            for (n, fi) in res.rail_loads() {
                sum = add(sum, fi);
                moment = add(moment, cross(sub(r.x0[n], c), fi));
            }
            assert!(rel(-sum[1], f) < 1e-12, "{sum:?}");
            assert!(sum[0].abs() < 1e-12 * f && sum[2].abs() < 1e-12 * f);
            for d in 0..3 {
                assert!((moment[d] + res.wheel_moment[d]).abs() < 1e-12 * f * R);
            }
            // Contact point straight under the centre, on the rail top.
            assert!((res.point[2] - c[2]).abs() < 1e-12 && (res.point[1] - TOP).abs() < 1e-15);
            assert!(rel(res.normal[1], 1.0) < 1e-15);
            assert!(rel(res.energy, 0.4 * l.c_h * delta.powf(2.5)) < 3e-10);
            assert!(rel(res.stiffness, 1.5 * l.c_h * delta.sqrt()) < 1e-10);
            assert_eq!((res.cfs, res.dissipation), (0.0, 0.0));
        }
    }

    /// A crowned rail (R 300 mm, 8 mm columns) whose node under the wheel is dented 0.2 mm,
    /// more than the crown's sag at the next column, 8^2 / (2 x 300) = 0.107 mm (on the
    /// 3D joint's 10 mm steel mesh the centre columns are 5.3 mm apart, a sag of 47 um, and
    /// a 121 kN point force dents by about F / (E h) = 58 um): the deepest point of the
    /// deformed top leaves the dented node. The REFERENCE search keeps the point where the
    /// undeformed crown is highest (the centre column under the axle) and measures the
    /// approach to the deformed node there (overlap - dent); DEFORMED finds a deeper point
    /// off it.
    #[test]
    fn the_reference_search_keeps_the_contact_point_under_a_dented_node() {
        let r = rail(
            &uniform(21.0, 0.008, 12),
            &head(),
            Some(0.3),
            SurfaceScheme::Hermite,
        );
        let (zc, overlap, dent) = (21.0 + 5.0 * 0.008, 3e-4, 2e-4);
        let c = [0.0, TOP + R - overlap, zc];
        let mut u = vec![[0.0; 3]; r.x0.len()];
        let centre =
            r.x0.iter()
                .position(|x| x[0].abs() < 1e-12 && (x[2] - zc).abs() < 1e-12)
                .unwrap();
        u[centre][1] = -dent;
        let reference = WheelRailLaw {
            search: ContactSearch::Reference,
            ..law(0.0)
        };
        let at_reference = eval(&r, &cylinder(), &pose(c), &reference, &u);
        let at_deformed = eval(&r, &cylinder(), &pose(c), &law(0.0), &u);
        // Reference: the material point is the centre node's (to Newton's 1e-12 m on the
        // flat-in-z, symmetric-in-x crown), the approach the overlap less the dent (the
        // Hermite surface passes through the node: exact to rounding, 1e-9 relative).
        assert!(at_reference.found);
        let xi = at_reference.material_point;
        assert!(xi[0].abs() < 1e-9 && (xi[1] - zc).abs() < 1e-9, "{xi:?}");
        assert!(
            rel(at_reference.delta, overlap - dent) < 1e-9,
            "{}",
            at_reference.delta
        );
        // Deformed: a deeper point off the dented node, which moves with the dent.
        assert!(at_deformed.found && at_deformed.delta > at_reference.delta * (1.0 + 1e-6));
        let xd = at_deformed.material_point;
        assert!(xd[0].abs() > 1e-4 || (xd[1] - zc).abs() > 1e-4, "{xd:?}");
        // A wheel at rest: the reference point does not depend on the rail's motion, so the
        // rail forces are the exact gradient of the Hertz energy: a central difference of
        // the energy over the dented node's height gives its force (h = 1e-9 m: the energy
        // is smooth in u there; 1e-5 relative).
        let h = 1e-9;
        let energy = |du: f64| {
            let mut v = u.clone();
            v[centre][1] += du;
            eval(&r, &cylinder(), &pose(c), &reference, &v).energy
        };
        let fd = -(energy(h) - energy(-h)) / (2.0 * h);
        let f_node = at_reference
            .rail_loads()
            .find(|(n, _)| *n == centre)
            .map(|(_, f)| f[1])
            .unwrap();
        assert!(rel(f_node, fd) < 1e-5, "{f_node} vs {fd}");
    }

    #[test]
    fn a_static_load_settles_at_the_closed_form_approach() {
        // Zhai's C_H for R = 0.42 m is 1.1353e11 N/m^1.5 and the wheel load 121.3 kN gives
        // delta0 = 104.5 um (IRJ3D.md §1.4; half a unit in the last quoted digit: 4.4e-5 and
        // 4.8e-4 relative). Newton on the wheel height with the kernel's own stiffness finds
        // the height where F = P: the approach is (P / C_H)^(2/3) to 1e-10 (converged Newton,
        // coordinates of order 1 over delta 1e-4). Crowned rail (R 300 mm): the contact is
        // on the crown top, a node column.
        let l = law(0.0);
        assert!(rel(l.c_h, 1.1353e11) < 4.4e-5, "{:e}", l.c_h);
        let p = 121.3e3;
        let r = rail(
            &uniform(5.0, 0.01, 10),
            &head(),
            Some(0.3),
            SurfaceScheme::Hermite,
        );
        let u = vec![[0.0; 3]; r.x0.len()];
        // From an approach of 0.1 mm (F convex in delta: Newton converges monotonically
        // after its first step).
        let mut y = TOP + R - 1e-4;
        for _ in 0..30 {
            let res = eval(&r, &cylinder(), &pose([0.0, y, 5.043]), &l, &u);
            y += (res.cfn - p) / res.stiffness;
        }
        let res = eval(&r, &cylinder(), &pose([0.0, y, 5.043]), &l, &u);
        let closed = (p / l.c_h).powf(2.0 / 3.0);
        assert!(rel(res.delta, closed) < 1e-10, "{} vs {closed}", res.delta);
        assert!(rel(res.delta, 104.5e-6) < 4.8e-4, "{}", res.delta);
        assert!(rel(res.cfn, p) < 1e-10);
    }

    /// A smooth deformation of the rail top: a bending bowl with lateral and longitudinal
    /// displacements, so that the surface is curved in both directions.
    fn bowl(x0: &[[f64; 3]], z0: f64) -> Vec<[f64; 3]> {
        x0.iter()
            .map(|p| {
                let s = (p[2] - z0) / 0.4;
                let e = (-s * s).exp();
                [
                    2e-5 * e + 1e-3 * p[0] * s,
                    -6e-4 * e * (1.0 + 0.1 * p[0] / 0.03),
                    -1e-4 * s * e,
                ]
            })
            .collect()
    }

    /// A deterministic pseudo-random sequence in [-1, 1).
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

    /// Rotation by the rotation vector v (Rodrigues).
    fn rotation(v: [f64; 3]) -> [[f64; 3]; 3] {
        let t = norm(v);
        if t == 0.0 {
            return IDENTITY;
        }
        let k = scale(v, 1.0 / t);
        let (s, c) = t.sin_cos();
        let mut m = [[0.0; 3]; 3];
        let kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                m[i][j] = c * id + s * kx[i][j] + (1.0 - c) * k[i] * k[j];
            }
        }
        m
    }

    fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        m
    }

    /// Fourth-order central difference of f at 0 with step h.
    fn derivative(f: impl Fn(f64) -> f64, h: f64) -> f64 {
        (f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h)
    }

    #[test]
    fn the_forces_do_the_virtual_work_of_the_hertz_energy() {
        // A cone (1:20) with its axle yawed 2 mrad and rolled 1 mrad, on a crowned rail top
        // (R 300 mm, graded rows 8 to 20 mm) deformed by a bending bowl: for virtual
        // displacements of the rail nodes and of the wheel (translation, rotation) the work
        // of the returned forces equals minus the change of the stored energy (finite
        // differences, fourth-order stencil, step 1e-6 m or rad: a node's virtual
        // displacement turns the surface by ~1/h per metre and moves the contact point by
        // R / h per metre, so delta(e) bends on a scale of ~h / R x delta ~ 2e-5 m, and the
        // truncation (step / scale)^4 is ~1e-5 at 1e-5 but ~1e-9 at 1e-6; rounding, F x 2e-15
        // m over the step, ~4e-9 relative; 1e-8 allowed, the brief's figure).
        let z: Vec<f64> = [0.0, 0.008, 0.016, 0.024, 0.032, 0.044, 0.06, 0.08, 0.1]
            .iter()
            .map(|v| 21.55 + v)
            .collect();
        // The point contact and the patch of the deck (half-widths the smallest spacing, 8
        // mm: the rail's displacement averaged over 8 x 4 samples, W_i for w_i).
        // Both searches: the deformed top's minimiser and the reference search's following
        // point (whose forces carry the point's motion over the bowl's slope, ~1e-3 F).
        let cases = [
            (SurfaceScheme::Hermite, [0.0; 2]),
            (SurfaceScheme::Linear, [0.0; 2]),
            (SurfaceScheme::Hermite, [0.008; 2]),
            (SurfaceScheme::Linear, [0.008; 2]),
        ];
        let searches = [ContactSearch::Deformed, ContactSearch::Reference];
        for (search, (scheme, window)) in searches
            .iter()
            .flat_map(|s| cases.iter().map(move |c| (*s, *c)))
        {
            // Columns offset by half a cell so the cone's contact (x ~ -15 mm) is mid-cell.
            let r = rail(&z, &uniform(-0.036, 0.008, 10), Some(0.3), scheme);
            let u = bowl(&r.x0, 21.6);
            let cone = Wheel::new(
                Tread::Cone {
                    radius: R,
                    conicity: 0.05,
                },
                [1.0, 0.0, 0.0],
                [-0.07, 0.07],
            )
            .unwrap();
            let rot = rotation([0.0, 0.002, 0.001]);
            let l = WheelRailLaw {
                window,
                search,
                ..law(0.0)
            };
            let mut p = pose([0.004, TOP + R, 21.5893]);
            p.rotation = rot;
            // Lower the wheel to an approach of about 1e-4 (delta is linear in the height).
            for _ in 0..3 {
                let res = eval(&r, &cone, &p, &l, &u);
                p.centre[1] += res.delta - 1e-4;
            }
            let res = eval(&r, &cone, &p, &l, &u);
            assert!(res.cfn > 5e4, "{}", res.cfn);
            // The contact sits inside a cell (not on an edge), where delta is smooth.
            let [xi, zi] = res.material_point;
            assert!(
                z.windows(2).any(|w| zi > w[0] + 3e-3 && zi < w[1] - 3e-3),
                "{zi}"
            );
            // Laterally: inside a cell on the C1 crown; on the C0 crown (chords) the cone
            // sits on the ridge of the node column nearest its tangency point, an edge
            // minimum that stays there under small perturbations (delta smooth again).
            let inside = |w: &[f64]| xi > w[0] + 2e-3 && xi < w[1] - 2e-3;
            match scheme {
                SurfaceScheme::Hermite => assert!(r.grid.col_x().windows(2).any(inside), "{xi}"),
                SurfaceScheme::Linear => assert!(r.grid.col_x().contains(&xi), "{xi}"),
            }
            let h = 1e-6;
            let mut rng = Lcg(7);
            for trial in 0..3 {
                let v: Vec<[f64; 3]> = (0..r.x0.len())
                    .map(|_| [rng.next(), 1.0 + 0.5 * rng.next(), rng.next()])
                    .collect();
                let energy = |e: f64| {
                    let ue: Vec<[f64; 3]> = u
                        .iter()
                        .zip(&v)
                        .map(|(a, b)| add(*a, scale(*b, e)))
                        .collect();
                    eval(&r, &cone, &p, &l, &ue).energy
                };
                let work: f64 = res.rail_loads().map(|(n, f)| dot(f, v[n])).sum();
                let fd = -derivative(energy, h);
                assert!(
                    rel(work, fd) < 1e-8,
                    "{search:?} {scheme:?} {trial}: {work} vs {fd}"
                );
                assert!(work.abs() > 0.1 * res.cfn, "a test that can fail: {work}");
            }
            // Wheel and rail moved together: nothing changes (the energy is that of their
            // relative position; rounding F x 1e-15 m is 1e-11 of it; the reference search
            // without its shift would move the point by 0.5 mm over a top sloping ~1e-3:
            // 1e-2), and the forces sum to zero (momentum).
            let d = [3e-4, -2e-4, 5e-4];
            let moved: Vec<[f64; 3]> = u.iter().map(|a| add(*a, d)).collect();
            let mut q = p;
            q.centre = add(p.centre, d);
            let e_moved = eval(&r, &cone, &q, &l, &moved).energy;
            assert!(
                rel(e_moved, res.energy) < 1e-9,
                "{search:?} {scheme:?}: {e_moved} vs {}",
                res.energy
            );
            let total = res
                .rail_loads()
                .fold(res.wheel_force, |t, (_, f)| add(t, f));
            assert!(norm(total) < 1e-9 * res.cfn, "{total:?}");
            for d in 0..3 {
                let mut dir = [0.0; 3];
                dir[d] = 1.0;
                let translate = |e: f64| {
                    let mut q = p;
                    q.centre = add(p.centre, scale(dir, e));
                    eval(&r, &cone, &q, &l, &u).energy
                };
                let fd = -derivative(translate, h);
                assert!(
                    (res.wheel_force[d] - fd).abs() < 1e-8 * res.cfn,
                    "{search:?} {scheme:?} force {d}: {} vs {fd}",
                    res.wheel_force[d]
                );
                let turn = |e: f64| {
                    let mut q = p;
                    q.rotation = matmul(&rotation(scale(dir, e)), &rot);
                    eval(&r, &cone, &q, &l, &u).energy
                };
                let fd = -derivative(turn, h);
                assert!(
                    (res.wheel_moment[d] - fd).abs() < 1e-8 * res.cfn * R,
                    "{search:?} {scheme:?} moment {d}: {} vs {fd}",
                    res.wheel_moment[d]
                );
            }
        }
    }

    fn eval_profile(
        r: &Rail,
        w: &Wheel,
        p: &WheelPose,
        l: &WheelRailLaw,
        profile: &RailProfile,
    ) -> ContactResult {
        let zero = vec![[0.0; 3]; r.x0.len()];
        evaluate(
            &r.grid,
            w,
            p,
            &WheelRailState::default(),
            l,
            profile,
            &r.x0,
            &zero,
            &zero,
        )
    }

    #[test]
    fn a_cosine_dip_reduces_the_approach_by_its_depth_there() {
        // Mandal's dip (irregularity.rs) of depth 0.43 mm over 1 m centred at z = 21.6 (Xiao's
        // joint): on a flat rail the contact point is under the centre (Z* = c_z), so the
        // approach is delta0 + r(c_z) with r <= 0 (the vertical convention of the lumped
        // models), and the wheel is pushed along by -F r'(c_z). Tolerances: 1e-10 relative
        // on delta (coordinates of order 20 over 1e-4: 2e-11), F r' to 1e-9 of F.
        let (depth, wavelength, start) = (0.43e-3, 2.0, 21.6 - 0.5);
        let dip = move |z: f64| {
            (
                irregularity::cosine_dip(z, depth, wavelength, start),
                irregularity::cosine_dip_slope(z, depth, wavelength, start),
            )
        };
        let profile = RailProfile {
            elevation: &dip,
            steps: &[],
        };
        let r = rail(
            &uniform(21.0, 0.008, 151),
            &head(),
            None,
            SurfaceScheme::Hermite,
        );
        let l = law(0.0);
        let delta0 = 6e-4;
        // (Not at the joint itself, where the slope jumps.)
        for zc in [21.3, 21.45, 21.75, 21.9] {
            let res = eval_profile(
                &r,
                &cylinder(),
                &pose([0.0, TOP + R - delta0, zc]),
                &l,
                &profile,
            );
            let (e, s) = dip(zc);
            let expected = delta0 + e;
            assert!(
                rel(res.delta, expected) < 1e-10,
                "{zc}: {} vs {expected}",
                res.delta
            );
            let f = l.c_h * expected.powf(1.5);
            assert!(rel(res.cfn, f) < 2e-10);
            assert!((res.wheel_force[2] + f * s).abs() < 1e-9 * f, "{zc}");
            assert!(rel(res.wheel_force[1], f) < 2e-10);
        }
        // At the joint the rail top is the full depth lower.
        let res = eval_profile(
            &r,
            &cylinder(),
            &pose([0.0, TOP + R - delta0, 21.6]),
            &l,
            &profile,
        );
        assert!(rel(res.delta, delta0 - depth) < 1e-10);
        // A dip deeper than the approach opens the contact: no force, state reset.
        let res = eval_profile(
            &r,
            &cylinder(),
            &pose([0.0, TOP + R - 3e-4, 21.6]),
            &l,
            &profile,
        );
        assert!(res.found && res.delta < 0.0 && res.cfn == 0.0 && res.rail_count == 0);
        assert_eq!(res.state, WheelRailState::default());
    }

    #[test]
    fn a_sloping_rail_top_pushes_the_wheel_along_it() {
        // The 2D test's profile (solver/contact.rs): a table falling 2 mm/m, -1e-5 at z = 0.33
        // to -4.1e-4 at 0.53, elevation -2.1e-4 under the centre at z = 0.43: F = C_H (delta
        // - 2.1e-4)^1.5 and the wheel is pushed downhill by 2e-3 F through its centre (no
        // moment about the axle: the energy does not depend on the spin). The rail takes
        // the opposite force. Energy consistency along the rail: -dE/dc_z = F_z and, moving
        // every rail node by dz, sum f_z = -dE/dz (finite differences, 1e-8 of F; exact for a
        // flat rail, where the contact point follows the wheel).
        let table = [(0.33, -1e-5), (0.53, -4.1e-4)];
        let slope_fn = move |z: f64| {
            (
                irregularity::table_profile(&table, z),
                irregularity::table_slope(&table, z),
            )
        };
        let profile = RailProfile {
            elevation: &slope_fn,
            steps: &[],
        };
        let r = rail(
            &uniform(0.3, 0.008, 30),
            &head(),
            Some(0.3),
            SurfaceScheme::Hermite,
        );
        let l = law(0.0);
        let delta = 4e-4;
        let c = [0.0, TOP + R - delta, 0.43];
        let res = eval_profile(&r, &cylinder(), &pose(c), &l, &profile);
        let f = l.c_h * (delta - 2.1e-4_f64).powf(1.5);
        assert!(rel(res.cfn, f) < 1e-9, "{} vs {f}", res.cfn);
        assert!(
            rel(res.wheel_force[2], 2e-3 * f) < 1e-6,
            "{:?}",
            res.wheel_force
        );
        assert!(
            res.wheel_moment[0].abs() < 1e-12 * f * R,
            "{:?}",
            res.wheel_moment
        );
        let sum = res.rail_loads().fold([0.0; 3], |s, (_, fi)| add(s, fi));
        for d in 0..3 {
            assert!((sum[d] + res.wheel_force[d]).abs() < 1e-12 * f);
        }
        let h = 1e-5;
        let along = |e: f64| {
            let mut p = pose(c);
            p.centre[2] += e;
            eval_profile(&r, &cylinder(), &p, &l, &profile).energy
        };
        let fd = -derivative(along, h);
        assert!(
            (res.wheel_force[2] - fd).abs() < 1e-8 * f,
            "{} vs {fd}",
            res.wheel_force[2]
        );
        let rail_along = |e: f64| {
            let ue = vec![[0.0, 0.0, e]; r.x0.len()];
            evaluate(
                &r.grid,
                &cylinder(),
                &pose(c),
                &WheelRailState::default(),
                &l,
                &profile,
                &r.x0,
                &ue,
                &ue,
            )
            .energy
        };
        let fd = -derivative(rail_along, h);
        assert!((sum[2] - fd).abs() < 1e-8 * f, "{} vs {fd}", sum[2]);
    }

    #[test]
    fn a_sliding_wheel_gets_mu_n_and_dissipates_mu_n_per_metre() {
        // A locked wheel (no spin) pushed along the rail by 1 um per increment, mu = 0.3,
        // Hertz approach 1e-4 on a crowned rail: the elastic slip mu N / k builds the force,
        // then it slides with CFS = mu CFN (to rounding, 1e-12) against the motion, and each
        // sliding increment dissipates mu N x 1 um (friction.rs's return map is exact on a
        // straight path: 1e-9). A wheel rolling without slip (dtheta x (q - c) = -dc) keeps
        // no friction force.
        let r = rail(
            &uniform(3.0, 0.008, 40),
            &head(),
            Some(0.3),
            SurfaceScheme::Hermite,
        );
        let l = law(0.3);
        let zero = vec![[0.0; 3]; r.x0.len()];
        let delta = 1e-4;
        let mut p = pose([0.0, TOP + R - delta, 3.1]);
        p.centre_increment = [0.0, 0.0, 1e-6];
        let mut state = WheelRailState::default();
        let mut slid = 0;
        for _ in 0..400 {
            p.centre[2] += 1e-6;
            let res = evaluate(
                &r.grid,
                &cylinder(),
                &p,
                &state,
                &l,
                &RailProfile::FLAT,
                &r.x0,
                &zero,
                &zero,
            );
            state = res.state;
            if res.dissipation > 0.0 {
                slid += 1;
                let expected = l.mu * res.cfn * 1e-6;
                if slid > 1 {
                    assert!(
                        rel(res.dissipation, expected) < 1e-9,
                        "{} vs {expected}",
                        res.dissipation
                    );
                }
                assert!(rel(res.cfs, l.mu * res.cfn) < 1e-12);
                assert!(res.state.friction[2] < 0.0);
                assert!(rel(-res.state.friction[2], l.mu * res.cfn) < 1e-12);
                // The rail is dragged along, the wheel held back.
                let sum = res.rail_loads().fold([0.0; 3], |s, (_, fi)| add(s, fi));
                assert!(rel(sum[2], l.mu * res.cfn) < 1e-9);
            }
        }
        // Onset after mu N / k = 0.3 x C_H delta^1.5 / (1.5 C_H delta^0.5) = 0.2 delta
        // = 20 um of slip: about 380 sliding increments out of 400.
        assert!((379..=381).contains(&slid), "{slid}");
        // Rolling: the rim point at the contact has no increment.
        let mut p = pose([0.0, TOP + R - delta, 3.1]);
        p.centre_increment = [0.0, 0.0, 1e-6];
        p.rotation_increment = [1e-6 / (R - delta), 0.0, 0.0];
        let res = evaluate(
            &r.grid,
            &cylinder(),
            &p,
            &WheelRailState::default(),
            &l,
            &RailProfile::FLAT,
            &r.x0,
            &zero,
            &zero,
        );
        assert!(res.cfs < 1e-9 * res.cfn, "{}", res.cfs);
    }

    #[test]
    fn a_conical_tread_touches_the_crown_where_its_slope_is_the_conicity() {
        // A 1:20 cone (radius falling towards +x, the field side) on a crown of radius
        // R_c = 0.3 m: the contact is where the crown's slope equals the cone's generator
        // slope, x = -R_c sin(atan 1/20) = -14.98 mm whatever the wheel's lateral offset; on
        // the wheel the tread coordinate moves by minus the offset and the rolling radius by
        // conicity x offset; the normal tilts by atan(1/20) towards -x. Tolerance: the Hermite
        // crown's slope error between 8 mm knots, about h^2 |y'''| / 6 = 1.8e-5 (y''' =
        // 3x / R_c^3 at 15 mm), moves the point by that times R_c, 5 um; 20 um allowed on
        // the point, 4e-5 on the normal's tilt and on the tread coordinate's change.
        let gamma = 0.05;
        let cone = Wheel::new(
            Tread::Cone {
                radius: R,
                conicity: gamma,
            },
            [1.0, 0.0, 0.0],
            [-0.07, 0.07],
        )
        .unwrap();
        let r = rail(
            &uniform(8.0, 0.008, 20),
            &head(),
            Some(0.3),
            SurfaceScheme::Hermite,
        );
        let l = law(0.0);
        let u = vec![[0.0; 3]; r.x0.len()];
        let x_contact = -0.3 * gamma.atan().sin();
        let mut s_prev = None;
        for offset in [-0.005, 0.0, 0.005] {
            // Height: the cone's generator touches the crown with about 1e-4 approach.
            let mut p = pose([offset, TOP + R, 8.0731]);
            for _ in 0..3 {
                let res = eval(&r, &cone, &p, &l, &u);
                p.centre[1] += res.delta - 1e-4;
            }
            let res = eval(&r, &cone, &p, &l, &u);
            assert!(res.cfn > 0.0);
            assert!(
                (res.point[0] - x_contact).abs() < 2e-5,
                "{offset}: {}",
                res.point[0]
            );
            assert!((res.tread_offset - (res.point[0] - offset)).abs() < 1e-12);
            assert!(
                (res.normal[0] / res.normal[1] + gamma).abs() < 4e-5,
                "{:?}",
                res.normal
            );
            if let Some(s0) = s_prev {
                // 5 mm further out: the tread point 5 mm further in, the radius 0.25 mm larger.
                let ds: f64 = res.tread_offset - s0;
                assert!((ds + 0.005).abs() < 4e-5, "{ds}");
                let dr = -gamma * ds;
                assert!((dr - 0.25e-3).abs() < 2e-6, "{dr}");
            }
            s_prev = Some(res.tread_offset);
        }
    }

    #[test]
    fn the_search_walks_to_the_cell_holding_the_minimum() {
        // The cone of the test above with its node scan restricted to s in [-4, 4] mm finds
        // the crown top column (x = 0) as its best node, 15 mm from the tangency point: the
        // cells next to it have their minima on their outer edges, and the search walks two
        // cells on to the same contact point as the wide scan (to the Newton tolerance).
        let tread = Tread::Cone {
            radius: R,
            conicity: 0.05,
        };
        let wide = Wheel::new(tread.clone(), [1.0, 0.0, 0.0], [-0.07, 0.07]).unwrap();
        let narrow = Wheel::new(tread, [1.0, 0.0, 0.0], [-0.004, 0.004]).unwrap();
        let r = rail(
            &uniform(8.0, 0.008, 20),
            &head(),
            Some(0.3),
            SurfaceScheme::Hermite,
        );
        let l = law(0.0);
        let u = vec![[0.0; 3]; r.x0.len()];
        // Approach about 0.1 mm at the tangency: tread radius R + 0.05 x 15 mm there, crown
        // 0.375 mm below its top.
        let p = pose([0.0, TOP + R + 0.75e-3 - 0.375e-3 - 1e-4, 8.0731]);
        let a = eval(&r, &wide, &p, &l, &u);
        let b = eval(&r, &narrow, &p, &l, &u);
        assert!(
            a.cfn > 0.0 && (a.point[0] + 0.015).abs() < 1e-3,
            "{:?}",
            a.point
        );
        assert!(
            (a.point[0] - b.point[0]).abs() < 1e-12,
            "{:?} vs {:?}",
            a.point,
            b.point
        );
        assert!((a.delta - b.delta).abs() < 1e-15);
    }

    #[test]
    fn a_step_up_is_met_at_its_corner_and_a_step_down_rolled_off_over_it() {
        // A 0.5 mm step up at z_s = 2.0 (mid-cell) on a flat rail, wheel centre 0.2 mm
        // above touching height, 10 mm before the step: the lower rail is clear but the
        // corner (y = TOP + 0.5 mm, z_s) is inside the wheel by R - |c - corner|; the normal
        // runs from the corner to the centre (pushing the wheel back and up). delta is a
        // difference of lengths ~0.4 m: 1e-9 relative of its 1e-5 m.
        let zs = 2.0;
        let steps = [HeightStep {
            z: zs,
            rise: 0.5e-3,
        }];
        let profile = RailProfile {
            elevation: &no_irregularity,
            steps: &steps,
        };
        let r = rail(
            &uniform(1.9, 0.008, 30),
            &head(),
            None,
            SurfaceScheme::Hermite,
        );
        let l = law(0.0);
        let c = [0.0, TOP + R + 0.2e-3, zs - 0.01];
        let res = eval_profile(&r, &cylinder(), &pose(c), &l, &profile);
        let corner = [0.0, TOP + 0.5e-3, zs];
        let d = sub(c, corner);
        let expected = R - norm(d);
        assert!(expected > 0.0);
        assert!(
            rel(res.delta, expected) < 1e-9,
            "{} vs {expected}",
            res.delta
        );
        assert!((res.material_point[1] - zs).abs() < 1e-15);
        let n = scale(d, 1.0 / norm(d));
        for k in 0..3 {
            assert!(
                (res.normal[k] - n[k]).abs() < 1e-9,
                "{:?} vs {n:?}",
                res.normal
            );
        }
        assert!(res.wheel_force[2] < 0.0, "pushed back");
        // The same energy consistency at the corner: -dE/dc = force (1e-8 of F).
        for k in [1, 2] {
            let along = |e: f64| {
                let mut p = pose(c);
                p.centre[k] += e;
                eval_profile(&r, &cylinder(), &p, &l, &profile).energy
            };
            let fd = -derivative(along, 1e-6);
            assert!(
                (res.wheel_force[k] - fd).abs() < 1e-8 * res.cfn,
                "{k}: {} vs {fd}",
                res.wheel_force[k]
            );
        }
        // A step down (rise -0.5 mm): the wheel 8 mm past it, resting on the upper rail's
        // corner, 0.1 mm clear of the lower rail: the corner carries it.
        let down = [HeightStep {
            z: zs,
            rise: -0.5e-3,
        }];
        let profile = RailProfile {
            elevation: &no_irregularity,
            steps: &down,
        };
        let c = [0.0, TOP - 0.5e-3 + R + 0.1e-3, zs + 0.008];
        let res = eval_profile(&r, &cylinder(), &pose(c), &l, &profile);
        let corner = [0.0, TOP, zs];
        let expected = R - norm(sub(c, corner));
        assert!(expected > 0.0, "{expected}");
        assert!(
            rel(res.delta, expected) < 1e-9,
            "{} vs {expected}",
            res.delta
        );
        assert!(res.wheel_force[2] > 0.0, "pushed on");
    }

    #[test]
    fn off_the_grid_or_off_the_tread_there_is_no_contact() {
        let r = rail(
            &uniform(0.0, 0.01, 10),
            &head(),
            None,
            SurfaceScheme::Hermite,
        );
        let l = law(0.3);
        let u = vec![[0.0; 3]; r.x0.len()];
        // Beyond the last row by more than the window: nothing found.
        let res = eval(&r, &cylinder(), &pose([0.0, TOP + R - 1e-4, 0.3]), &l, &u);
        assert!(!res.found && res.rail_count == 0 && res.cfn == 0.0);
        // Laterally beyond the rail head by more than the tread's range.
        let res = eval(&r, &cylinder(), &pose([0.2, TOP + R - 1e-4, 0.05]), &l, &u);
        assert!(!res.found);
        // Lifted clear: found, negative approach, no force.
        let res = eval(&r, &cylinder(), &pose([0.0, TOP + R + 1e-3, 0.05]), &l, &u);
        assert!(res.found && rel(res.delta, -1e-3) < 1e-9 && res.cfn == 0.0);
        assert_eq!(res.stable_increment(1e-3, &|_| 1.0), f64::INFINITY);
    }

    #[test]
    fn the_stable_increment_uses_the_point_mass_of_the_weights() {
        // 2 / sqrt(k (1/m_w + sum w_i^2 / m_i)) with k = 1.5 C_H delta^0.5: at a node the
        // weight is 1 on that node only, so the rail point has the node's mass.
        let r = rail(
            &uniform(0.0, 0.01, 10),
            &head(),
            None,
            SurfaceScheme::Hermite,
        );
        let l = law(0.0);
        let u = vec![[0.0; 3]; r.x0.len()];
        let res = eval(&r, &cylinder(), &pose([0.0, TOP + R - 1e-4, 0.05]), &l, &u);
        let k = 1.5 * l.c_h * 1e-4_f64.sqrt();
        let dt = res.stable_increment(1.0 / 600.0, &|_| 1.0 / 4e-3);
        let expected = 2.0 / (k * (1.0 / 600.0 + 1.0 / 4e-3)).sqrt();
        assert!(rel(dt, expected) < 1e-9, "{dt} vs {expected}");
    }

    #[test]
    fn state_and_tread_round_trip_through_json() {
        let s = WheelRailState {
            friction: [1.5, -2.0, 3.25],
            closed: true,
        };
        let text = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<WheelRailState>(&text).unwrap(), s);
        let table = [(-0.05, 0.4225), (0.0, 0.42), (0.05, 0.4175)];
        let t = Tread::Profile(TreadProfile::new(&table).unwrap());
        let text = serde_json::to_string(&t).unwrap();
        assert_eq!(serde_json::from_str::<Tread>(&text).unwrap(), t);
    }

    #[test]
    fn a_tread_table_sampled_from_a_cone_is_that_cone_and_bad_tables_are_refused() {
        // Hermite with three-point tangents reproduces linear data exactly: the table's
        // radius and slope equal the cone's (rounding), also extrapolated beyond its ends.
        let pts: Vec<(f64, f64)> = (0..7)
            .map(|i| {
                let s = -0.06 + 0.02 * i as f64;
                (s, R - 0.05 * s)
            })
            .collect();
        let t = Tread::Profile(TreadProfile::new(&pts).unwrap());
        for s in [-0.08, -0.05, 0.0, 0.013, 0.07] {
            let (r, dr, ddr) = t.radius(s);
            assert!((r - (R - 0.05 * s)).abs() < 1e-15, "{s}: {r}");
            assert!(
                (dr + 0.05).abs() < 1e-12 && ddr.abs() < 1e-9,
                "{s}: {dr} {ddr}"
            );
        }
        assert!(TreadProfile::new(&[(0.0, R)]).is_err());
        let e = TreadProfile::new(&[(0.0, R), (0.0, R)]).unwrap_err();
        assert!(e.0.contains("increase"));
        let e = TreadProfile::new(&[(0.0, R), (0.1, -1.0)]).unwrap_err();
        assert!(e.0.contains("positive"));
        let cyl = Tread::Cylinder { radius: R };
        assert!(Wheel::new(cyl.clone(), [0.0; 3], [-0.1, 0.1]).is_err());
        assert!(Wheel::new(cyl, [1.0, 0.0, 0.0], [0.1, -0.1]).is_err());
    }
}
