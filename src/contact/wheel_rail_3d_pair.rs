//! The engine side of the 3D wheel-rail kernel (`wheel_rail_3d`): what `pair` builds from a
//! deck (the wheel's tread and axle from its R3D4 facets, the `RailTopGrid` from the rail's
//! C3D8R running-surface faces, the height steps) and what `coupling` calls every increment
//! (the wheel's pose from its nodes, the kernel, the forces into the sink, the state).
//!
//! The wheel: the nodes of a rigid body's R3D4 slave surface lie on a body of revolution
//! about an axle through the body's reference node: every node at distance
//! rho = R - gamma s from the axle, s its axial coordinate from the reference node's plane
//! (the tape circle), to 1e-6 of R. The axle is the principal axis of the nodes' arms that
//! fits (an eigenvector of sum r r^T: for full rings of nodes the axle is one, the other two
//! span the rings' plane); gamma = 0 (to 1e-6 of R over the tread width) is a cylinder,
//! otherwise a cone with the axle turned towards its smaller radius (the kernel's field
//! side). The kernel uses the exact tread, not the facets' chords (as the 2D wheel uses the
//! exact circle).
//!
//! The rail top: the nodes of the master faces, in plan (x, z), must form a structured grid:
//! rows at the distinct z (to 1e-6 of the shortest face edge), columns at the distinct x,
//! one node per (row, column), every face one cell (rows r, r+1, columns c, c+1), every row
//! cell either fully covered across the crown or empty. An empty row cell is a gap between
//! two rails (the end-post left out of the surface): it is bridged (linear in z across) and
//! the surface is only C0 at its two rows; so it is at a row where the faces on the two
//! sides belong to elements of different sections (a rail end against the end-post).
//!
//! The pose: the rotation is measured from two tread nodes whose arms are furthest from
//! parallel (frame F of the two arms: R = F_now F_ref^T; the increment from the positions
//! before the last increment), as the 2D wheel measures it from one rim node.

use super::assembly::Sink;
use super::geometry::{cross, dot, norm, scale, sub, Motion};
use super::hertz;
use super::laws::ContactEnergy;
use super::pair::Pair;
use super::rail_surface::{RailTopGrid, SurfaceScheme};
use super::state::{delta_value, stored_delta, PairOutput, PairState, RailSupport};
use super::wheel_rail_3d::{
    self, ContactSearch, HeightStep, RailProfile, Tread, Wheel, WheelPose, WheelRailLaw,
    WheelRailState,
};

/// Relative spread of the radii about the fitted tread below which the nodes lie on a body
/// of revolution (as the 2D wheel's circle).
const REVOLUTION_TOLERANCE: f64 = 1e-6;

/// A 3D wheel-rail pair's configuration.
#[derive(Clone, Debug)]
pub(super) struct WheelRail3d {
    pub grid: RailTopGrid,
    pub wheel: Wheel,
    /// The rigid body's reference node (the wheel centre on the axle).
    pub centre: usize,
    /// Two tread nodes and their frame in the reference configuration (rows e1, e2, e3).
    frame_nodes: [usize; 2],
    frame_ref: [[f64; 3]; 3],
    pub c_h: f64,
    pub steps: Vec<HeightStep>,
    /// Half-widths [x, z] of the contact patch the rail's displacement is averaged over
    /// (see `new`).
    pub window: [f64; 2],
    /// Where the contact point is looked for (`*Surface Behavior, contact point=`).
    pub search: ContactSearch,
    /// Mean cell size of the grid (the initial-overclosure tolerance's scale).
    pub cell: f64,
}

// ---------- build ----------

/// A wheel found in a rigid body's nodes: tread, axle (unit, s increasing), lateral range
/// [s_min, s_max] and the two frame nodes of the pose.
pub(super) type WheelShape = (Tread, [f64; 3], [f64; 2], [usize; 2]);

/// The wheel a set of rigid-body nodes is; Err says why not.
pub(super) fn wheel_geometry(
    c: [f64; 3],
    nodes: &[usize],
    x: &dyn Fn(usize) -> [f64; 3],
) -> Result<WheelShape, String> {
    if nodes.len() < 6 {
        return Err(format!(
            "{} tread nodes, at least two rings of 3 expected",
            nodes.len()
        ));
    }
    let arms: Vec<[f64; 3]> = nodes.iter().map(|&n| sub(x(n), c)).collect();
    let mut s_mat = [[0.0; 3]; 3];
    for r in &arms {
        for i in 0..3 {
            for j in 0..3 {
                s_mat[i][j] += r[i] * r[j];
            }
        }
    }
    let axes = symmetric_eigenvectors(s_mat);
    let mut best: Option<(f64, Fit)> = None;
    for a in axes {
        let fit = fit_revolution(&arms, a);
        if best.as_ref().is_none_or(|(e, _)| fit.error < *e) {
            best = Some((fit.error, fit));
        }
    }
    let Some((_, fit)) = best else {
        return Err("no axle found".into());
    };
    if !above(fit.radius, 0.0) || fit.error > REVOLUTION_TOLERANCE {
        return Err(format!(
            "its nodes are not on a cylinder or cone about an axle through the reference \
             node (best fit: radius {:.6} m, axle {:?}, radii off by {:.2e} of it; railfe \
             finds the axle from full rings of tread nodes)",
            fit.radius, fit.axle, fit.error
        ));
    }
    let width = fit.lateral[1] - fit.lateral[0];
    if !above(width, 0.0) {
        return Err("its nodes lie on one ring (a tread needs a width)".into());
    }
    let cylinder = fit.conicity.abs() * width <= REVOLUTION_TOLERANCE * fit.radius;
    let (tread, axle, lateral) = if cylinder {
        // A cylinder has no field side: orient the axle by its largest component, positive.
        let a = fit.axle;
        let k = (0..3)
            .max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
            .unwrap_or(0);
        let sign = if a[k] < 0.0 { -1.0 } else { 1.0 };
        let lateral = if sign > 0.0 {
            fit.lateral
        } else {
            [-fit.lateral[1], -fit.lateral[0]]
        };
        (
            Tread::Cylinder { radius: fit.radius },
            scale(a, sign),
            lateral,
        )
    } else if fit.conicity > 0.0 {
        (
            Tread::Cone {
                radius: fit.radius,
                conicity: fit.conicity,
            },
            fit.axle,
            fit.lateral,
        )
    } else {
        (
            Tread::Cone {
                radius: fit.radius,
                conicity: -fit.conicity,
            },
            scale(fit.axle, -1.0),
            [-fit.lateral[1], -fit.lateral[0]],
        )
    };
    // The frame nodes: the pair of arms furthest from parallel (rings of >= 3 nodes give
    // at least 60 degrees).
    let (mut pick, mut best_sin) = ([nodes[0], nodes[1]], -1.0);
    let first = arms
        .iter()
        .enumerate()
        .max_by(|a, b| norm(*a.1).total_cmp(&norm(*b.1)))
        .map_or(0, |(i, _)| i);
    for (j, r) in arms.iter().enumerate() {
        let s = norm(cross(arms[first], *r)) / (norm(arms[first]) * norm(*r));
        if s > best_sin {
            best_sin = s;
            pick = [nodes[first], nodes[j]];
        }
    }
    if !above(best_sin, 0.1) {
        return Err("its nodes do not span a plane about the reference node".into());
    }
    Ok((tread, axle, lateral, pick))
}

/// a > b, false when either is NaN (so `!above(..)` also refuses NaN).
#[inline]
fn above(a: f64, b: f64) -> bool {
    a > b
}

/// A tread fitted about one candidate axle: radius at s = 0, conicity (r = R - gamma s),
/// largest radius residual over R, lateral range.
struct Fit {
    axle: [f64; 3],
    radius: f64,
    conicity: f64,
    error: f64,
    lateral: [f64; 2],
}

fn fit_revolution(arms: &[[f64; 3]], a: [f64; 3]) -> Fit {
    let a = scale(a, 1.0 / norm(a));
    let pts: Vec<(f64, f64)> = arms
        .iter()
        .map(|&r| {
            let s = dot(r, a);
            (s, norm(sub(r, scale(a, s))))
        })
        .collect();
    let n = pts.len() as f64;
    let (ms, mr) = pts
        .iter()
        .fold((0.0, 0.0), |(s, r), p| (s + p.0 / n, r + p.1 / n));
    let (mut sss, mut ssr) = (0.0, 0.0);
    for p in &pts {
        sss += (p.0 - ms) * (p.0 - ms);
        ssr += (p.0 - ms) * (p.1 - mr);
    }
    let slope = if sss > 0.0 { ssr / sss } else { 0.0 };
    let radius = mr - slope * ms;
    let error = pts
        .iter()
        .map(|p| (p.1 - (radius + slope * p.0)).abs())
        .fold(0.0, f64::max)
        / radius.abs().max(f64::MIN_POSITIVE);
    let lateral = pts.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |l, p| {
        [l[0].min(p.0), l[1].max(p.0)]
    });
    Fit {
        axle: a,
        radius,
        conicity: -slope,
        error,
        lateral,
    }
}

/// Eigenvectors of a symmetric 3x3 matrix (cyclic Jacobi rotations).
fn symmetric_eigenvectors(mut m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = m[0][1].abs() + m[0][2].abs() + m[1][2].abs();
        let diag = m[0][0].abs() + m[1][1].abs() + m[2][2].abs();
        if off <= 1e-18 * diag {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q] == 0.0 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // m <- J^T m J, v <- v J with J the rotation in the (p, q) plane.
            for k in 0..3 {
                let (mkp, mkq) = (m[k][p], m[k][q]);
                m[k][p] = c * mkp - s * mkq;
                m[k][q] = s * mkp + c * mkq;
            }
            for k in 0..3 {
                let (mpk, mqk) = (m[p][k], m[q][k]);
                m[p][k] = c * mpk - s * mqk;
                m[q][k] = s * mpk + c * mqk;
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    // Columns of v are the eigenvectors.
    [0, 1, 2].map(|k| [v[0][k], v[1][k], v[2][k]])
}

/// One master face: its element's section (for the breaks) and its four nodes.
pub(super) struct RailFace {
    pub section: Option<usize>,
    pub nodes: [usize; 4],
    /// How the deck names it, for the errors (`element 12 face S2`).
    pub name: String,
}

/// The rail-top grid of the master faces (see the module docs), Err says why not.
pub(super) fn rail_top_grid(
    faces: &[RailFace],
    x: &dyn Fn(usize) -> [f64; 3],
    node_name: &dyn Fn(usize) -> String,
    x0: &[[f64; 3]],
    scheme: SurfaceScheme,
) -> Result<RailTopGrid, String> {
    if faces.is_empty() {
        return Err("the master surface has no faces".into());
    }
    let mut edge = f64::INFINITY;
    for f in faces {
        for k in 0..4 {
            edge = edge.min(norm(sub(x(f.nodes[(k + 1) % 4]), x(f.nodes[k]))));
        }
    }
    let tol = 1e-6 * edge;
    let mut nodes: Vec<usize> = faces.iter().flat_map(|f| f.nodes).collect();
    nodes.sort_unstable();
    nodes.dedup();
    let levels = |d: usize| {
        let mut v: Vec<f64> = nodes.iter().map(|&n| x(n)[d]).collect();
        v.sort_by(f64::total_cmp);
        let mut out: Vec<f64> = Vec::new();
        for t in v {
            if out.last().is_none_or(|&l| t - l > tol) {
                out.push(t);
            }
        }
        out
    };
    let (xs, zs) = (levels(0), levels(2));
    let (rows, cols) = (zs.len(), xs.len());
    let level = |v: &[f64], t: f64| v.partition_point(|&l| l < t - tol).min(v.len() - 1);
    let mut slot: Vec<Option<usize>> = vec![None; rows * cols];
    for &n in &nodes {
        let p = x(n);
        let (r, c) = (level(&zs, p[2]), level(&xs, p[0]));
        if let Some(other) = slot[r * cols + c] {
            return Err(format!(
                "the master surface is not a structured grid in plan: nodes {} and {} both \
                 sit at x = {}, z = {} (one layer of faces seen from above expected: no \
                 side faces, no tied interface inside the surface)",
                node_name(other),
                node_name(n),
                p[0],
                p[2]
            ));
        }
        slot[r * cols + c] = Some(n);
    }
    if let Some(i) = slot.iter().position(|s| s.is_none()) {
        return Err(format!(
            "the master surface is not a structured grid: its nodes make {rows} rows (z) and \
             {cols} columns (x) but row {} (z = {}) has no node at column {} (x = {}) (every \
             row the same chain across the crown expected, as a swept section gives)",
            i / cols,
            zs[i / cols],
            i % cols,
            xs[i % cols]
        ));
    }
    // Every face one cell; each row cell covered across the whole crown or not at all.
    let mut cell_section: Vec<Option<Option<usize>>> = vec![None; rows.saturating_sub(1)];
    let mut covered = vec![0usize; rows.saturating_sub(1)];
    let mut seen = vec![false; rows.saturating_sub(1) * cols.saturating_sub(1)];
    for f in faces {
        let rc: Vec<(usize, usize)> = f
            .nodes
            .iter()
            .map(|&n| {
                let p = x(n);
                (level(&zs, p[2]), level(&xs, p[0]))
            })
            .collect();
        let (r0, c0) = rc.iter().fold((usize::MAX, usize::MAX), |a, b| {
            (a.0.min(b.0), a.1.min(b.1))
        });
        let mut want = [(r0, c0), (r0, c0 + 1), (r0 + 1, c0), (r0 + 1, c0 + 1)];
        let mut have = [rc[0], rc[1], rc[2], rc[3]];
        want.sort_unstable();
        have.sort_unstable();
        if want != have || r0 + 1 >= rows || c0 + 1 >= cols {
            return Err(format!(
                "the master surface is not a structured grid: {} does not span one cell of \
                 the rows (z) and columns (x) of its nodes",
                f.name
            ));
        }
        let cell = r0 * (cols - 1) + c0;
        if seen[cell] {
            return Err(format!(
                "the master surface is not a structured grid: {} covers a cell another face \
                 covers",
                f.name
            ));
        }
        seen[cell] = true;
        covered[r0] += 1;
        match cell_section[r0] {
            None => cell_section[r0] = Some(f.section),
            Some(s) if s != f.section => {
                return Err(format!(
                    "the master surface is not a structured grid: {} has another section \
                     than the faces beside it across the crown",
                    f.name
                ))
            }
            _ => {}
        }
    }
    let mut breaks = Vec::new();
    for r in 0..rows - 1 {
        match covered[r] {
            0 => {
                // A gap between two rails: bridged, C0 at both its rows.
                breaks.extend([r, r + 1]);
            }
            k if k == cols - 1 => {
                if r > 0 {
                    if let (Some(a), Some(b)) = (cell_section[r - 1], cell_section[r]) {
                        if a != b {
                            breaks.push(r);
                        }
                    }
                }
            }
            k => {
                return Err(format!(
                    "the master surface is not a structured grid: between z = {} and z = {} \
                     it has faces in {k} of the {} cells across the crown",
                    zs[r],
                    zs[r + 1],
                    cols - 1
                ))
            }
        }
    }
    breaks.retain(|&b| b > 0 && b + 1 < rows);
    let ids: Vec<usize> = slot.into_iter().flatten().collect();
    RailTopGrid::new(ids, cols, x0, &breaks, scheme).map_err(|e| e.0)
}

impl WheelRail3d {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        grid: RailTopGrid,
        tread: Tread,
        axle: [f64; 3],
        lateral: [f64; 2],
        centre: usize,
        frame_nodes: [usize; 2],
        x0: &[[f64; 3]],
        c_h: f64,
        steps: Vec<HeightStep>,
    ) -> Result<WheelRail3d, String> {
        let wheel = Wheel::new(tread, axle, lateral).map_err(|e| e.0)?;
        let c = x0[centre];
        let frame_ref = frame(sub(x0[frame_nodes[0]], c), sub(x0[frame_nodes[1]], c));
        let (xs, zs) = (grid.col_x(), grid.row_z());
        let cell = 0.5
            * ((xs[xs.len() - 1] - xs[0]) / (xs.len() - 1) as f64
                + (zs[zs.len() - 1] - zs[0]) / (zs.len() - 1) as f64);
        let window = grid.min_spacing();
        Ok(WheelRail3d {
            window,
            search: ContactSearch::default(),
            grid,
            wheel,
            centre,
            frame_nodes,
            frame_ref,
            c_h,
            steps,
            cell,
        })
    }

    /// The wheel's pose at x0 + u, with the increment du.
    fn pose(&self, x0: &[[f64; 3]], u: &[[f64; 3]], du: &[[f64; 3]]) -> WheelPose {
        let at = |n: usize, back: bool| {
            let b = if back { 1.0 } else { 0.0 };
            std::array::from_fn::<f64, 3, _>(|k| x0[n][k] + u[n][k] - b * du[n][k])
        };
        let frame_at = |back: bool| {
            let c = at(self.centre, back);
            frame(
                sub(at(self.frame_nodes[0], back), c),
                sub(at(self.frame_nodes[1], back), c),
            )
        };
        let (now, before) = (frame_at(false), frame_at(true));
        WheelPose {
            centre: at(self.centre, false),
            rotation: rotation_between(&now, &self.frame_ref),
            centre_increment: du[self.centre],
            rotation_increment: rotation_vector(&rotation_between(&now, &before)),
        }
    }

    fn law(&self, pair: &Pair) -> WheelRailLaw {
        WheelRailLaw {
            c_h: self.c_h,
            mu: pair.mu,
            window: self.window,
            search: self.search,
        }
    }
}

/// Orthonormal frame of two arms as rows: e1 along a, e3 along a x b, e2 = e3 x e1.
fn frame(a: [f64; 3], b: [f64; 3]) -> [[f64; 3]; 3] {
    let e1 = scale(a, 1.0 / norm(a));
    let n = cross(a, b);
    let e3 = scale(n, 1.0 / norm(n));
    [e1, cross(e3, e1), e3]
}

/// The rotation taking frame `b`'s vectors onto frame `a`'s (both as rows):
/// R = sum_k a_k b_k^T, so R b_k = a_k.
fn rotation_between(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[k][i] * b[k][j]).sum();
        }
    }
    r
}

/// The rotation vector (axis times angle) of a rotation matrix, for angles below pi.
fn rotation_vector(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let axial = [
        0.5 * (r[2][1] - r[1][2]),
        0.5 * (r[0][2] - r[2][0]),
        0.5 * (r[1][0] - r[0][1]),
    ];
    let sin = norm(axial);
    let cos = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0);
    let angle = sin.atan2(cos);
    if sin > 1e-300 {
        scale(axial, angle / sin)
    } else {
        axial
    }
}

// ---------- the time loop ----------

/// One increment of a 3D wheel-rail pair: the kernel at x0 + u, its forces on the rail
/// nodes (by the surface weights) and on the wheel's reference node (force and moment about
/// it), the state (friction, closed, Hertz history, rail support) and the outputs.
pub(super) fn evaluate(
    pair: &Pair,
    w: &WheelRail3d,
    state: &mut PairState,
    m: Motion,
    sink: &mut Sink,
) -> ContactEnergy {
    let Motion { x0, u, du } = m;
    let pose = w.pose(x0, u, du);
    let point = &mut state.points[0];
    let previous = WheelRailState {
        friction: point.friction,
        closed: point.closed,
    };
    let elevation = |z: f64| pair.profile_with_slope(z);
    let profile = RailProfile {
        elevation: &elevation,
        steps: &w.steps,
    };
    let res = wheel_rail_3d::evaluate(
        &w.grid,
        &w.wheel,
        &pose,
        &previous,
        &w.law(pair),
        &profile,
        x0,
        u,
        du,
    );
    state.delta_prev = state.delta;
    state.delta = stored_delta(if res.found {
        res.delta
    } else {
        f64::NEG_INFINITY
    });
    state.k_hertz = res.stiffness;
    point.friction = res.state.friction;
    point.closed |= res.state.closed;
    state.out = PairOutput {
        copen: if res.found { -res.delta } else { 0.0 },
        ..PairOutput::default()
    };
    let mut energy = ContactEnergy::default();
    if res.rail_count == 0 {
        return energy;
    }
    let support = state.rail_support.get_or_insert_with(RailSupport::default);
    support.nodes.clear();
    support
        .nodes
        .extend_from_slice(&res.rail_nodes[..res.rail_count]);
    support.weights.clear();
    support
        .weights
        .extend_from_slice(&res.weights[..res.rail_count]);
    sink.add_wrench(w.centre, res.wheel_force, res.wheel_moment);
    for (n, f) in res.rail_loads() {
        sink.add(n, f, [0.0; 3]);
    }
    energy.elastic += res.energy;
    energy.friction_dissipation += res.dissipation;
    state.out = PairOutput {
        cfn: res.cfn,
        cfs: res.cfs,
        // As the 2D wheel: the Hertz mean pressure of a sphere of the tape radius on a
        // plane, F / (pi R delta).
        cpress: res.cfn / (std::f64::consts::PI * w.wheel.tape_radius() * res.delta),
        copen: -res.delta,
    };
    energy
}

/// Stable increment of the Hertz spring between the wheel and the rail point,
/// 2 / sqrt(k (1/m_wheel + sum_i w_i^2 / m_i)) with k the stiffness `k_ahead` foresees
/// and the weights of the last contact point (before the first contact: the lightest rail
/// node, an upper bound since sum_i w_i^2 <= 1 for both schemes' weights).
pub(super) fn stable_increment(
    pair: &Pair,
    w: &WheelRail3d,
    st: &PairState,
    node_mass: &dyn Fn(usize) -> f64,
    k_ahead: f64,
) -> f64 {
    if k_ahead <= 0.0 {
        return f64::INFINITY;
    }
    let rail = match &st.rail_support {
        Some(s) => s
            .nodes
            .iter()
            .zip(&s.weights)
            .map(|(&n, &w)| w * w / node_mass(n))
            .sum(),
        None => pair
            .master_nodes
            .iter()
            .map(|&n| 1.0 / node_mass(n))
            .fold(0.0, f64::max),
    };
    let inv = 1.0 / node_mass(w.centre) + rail;
    if inv > 0.0 {
        2.0 / (k_ahead * inv).sqrt()
    } else {
        f64::INFINITY
    }
}

/// The Hertz stiffness the last two evaluations foresee two increments ahead (as the 2D
/// wheel, `coupling::stable_increment`).
pub(super) fn k_ahead(c_h: f64, st: &PairState) -> f64 {
    let (delta, delta_prev) = (delta_value(st.delta), delta_value(st.delta_prev));
    let closing = if delta_prev.is_finite() {
        (delta - delta_prev).max(0.0)
    } else {
        0.0
    };
    st.k_hertz
        .max(hertz::hertz_stiffness(c_h, delta + 2.0 * closing))
}

/// The wheel's approach into the rail at x0 + u (`u` at rest: it is also the increment) if
/// deeper than `tolerance` x the rail's cell size, irregularity and steps included, as
/// (reference node, approach).
pub(super) fn overclosures(
    pair: &Pair,
    w: &WheelRail3d,
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    tolerance: f64,
) -> Vec<(usize, f64)> {
    let elevation = |z: f64| pair.profile_with_slope(z);
    let profile = RailProfile {
        elevation: &elevation,
        steps: &w.steps,
    };
    let pose = w.pose(x0, u, u);
    let res = wheel_rail_3d::evaluate(
        &w.grid,
        &w.wheel,
        &pose,
        &WheelRailState::default(),
        &w.law(pair),
        &profile,
        x0,
        u,
        u,
    );
    if res.found && res.delta > tolerance * w.cell {
        vec![(w.centre, res.delta)]
    } else {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rings of `n` nodes at axial positions `s` with radii `r(s)` about the axle `a`
    /// through c (the plane spanned by u, v = a x u).
    fn rings(
        c: [f64; 3],
        a: [f64; 3],
        s: &[f64],
        r: &dyn Fn(f64) -> f64,
        n: usize,
    ) -> Vec<[f64; 3]> {
        let a = scale(a, 1.0 / norm(a));
        let t = if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = {
            let p = sub(t, scale(a, dot(t, a)));
            scale(p, 1.0 / norm(p))
        };
        let v = cross(a, u);
        let mut out = Vec::new();
        for &si in s {
            for k in 0..n {
                let th = 2.0 * std::f64::consts::PI * k as f64 / n as f64 + 0.1;
                let (sn, cs) = th.sin_cos();
                let p = (0..3)
                    .map(|d| c[d] + si * a[d] + r(si) * (cs * u[d] + sn * v[d]))
                    .collect::<Vec<_>>();
                out.push([p[0], p[1], p[2]]);
            }
        }
        out
    }

    #[test]
    fn a_cone_of_nodes_gives_its_radius_conicity_and_field_side() {
        // A 1:40 cone (R = 0.42 at the reference node's plane, r = R - s / 40 along a)
        // about a tilted axle, sampled by three rings of 24 nodes; the nodes carry the
        // coordinates to rounding (1e-16 m), so radius, conicity and axle come back to
        // 1e-12. The axle is returned towards the smaller radius (the field side), whichever
        // way the rings are listed.
        let c = [0.3, 1.1, 21.0];
        let a = [0.96, 0.28, 0.0];
        let cone = |s: f64| 0.42 - s / 40.0;
        for sign in [1.0, -1.0] {
            let pts = rings(
                c,
                scale(a, sign),
                &[-0.03, 0.0, 0.04],
                &|s| cone(sign * s),
                24,
            );
            let ids: Vec<usize> = (0..pts.len()).collect();
            let (tread, axle, lateral, _) = wheel_geometry(c, &ids, &|n| pts[n]).unwrap();
            let Tread::Cone { radius, conicity } = tread else {
                panic!("{tread:?}");
            };
            assert!((radius - 0.42).abs() < 1e-12 && (conicity - 0.025).abs() < 1e-12);
            let an = scale(a, 1.0 / norm(a));
            assert!((dot(axle, an) - 1.0).abs() < 1e-12, "{axle:?}");
            // The rings listed along -a sit at s = 0.03, 0, -0.04 along a.
            let expect = if sign > 0.0 {
                [-0.03, 0.04]
            } else {
                [-0.04, 0.03]
            };
            assert!((lateral[0] - expect[0]).abs() < 1e-12, "{lateral:?}");
            assert!((lateral[1] - expect[1]).abs() < 1e-12, "{lateral:?}");
        }
        // A cylinder: radius and axle (oriented by its largest component, positive).
        let pts = rings(c, [0.0, 0.0, -1.0], &[-0.035, 0.035], &|_| 0.46, 36);
        let ids: Vec<usize> = (0..pts.len()).collect();
        let (tread, axle, _, _) = wheel_geometry(c, &ids, &|n| pts[n]).unwrap();
        assert_eq!(
            tread,
            Tread::Cylinder {
                radius: tread.radius(0.0).0
            }
        );
        assert!((tread.radius(0.0).0 - 0.46).abs() < 1e-12 && (axle[2] - 1.0).abs() < 1e-12);
        // A torus-like profile (radius quadratic in s) is not a cylinder or cone.
        let pts = rings(c, a, &[-0.03, 0.0, 0.03], &|s| 0.42 - 2.0 * s * s, 24);
        let ids: Vec<usize> = (0..pts.len()).collect();
        let e = wheel_geometry(c, &ids, &|n| pts[n]).unwrap_err();
        assert!(e.contains("not on a cylinder or cone"), "{e}");
    }

    #[test]
    fn a_gap_between_two_rails_and_a_change_of_section_are_c0_rows() {
        // Two rails of 3 cells each along z (rows 0..=3 and 4..=7), 2 cells across, the
        // second rail's cells of another section from row 5: the gap cell (rows 3-4) is
        // bridged with breaks at rows 3 and 4, the section change is a break at row 5.
        let xs = [-0.008, 0.0, 0.008];
        let zs = [0.0, 0.01, 0.02, 0.03, 0.036, 0.046, 0.056, 0.066];
        let mut x0 = Vec::new();
        for &z in &zs {
            for &x in &xs {
                x0.push([x, 0.7, z]);
            }
        }
        let node = |r: usize, c: usize| r * 3 + c;
        let mut faces = Vec::new();
        for r in (0..7).filter(|&r| r != 3) {
            for c in 0..2 {
                faces.push(RailFace {
                    section: Some(if r >= 5 { 1 } else { 0 }),
                    nodes: [
                        node(r, c),
                        node(r + 1, c),
                        node(r + 1, c + 1),
                        node(r, c + 1),
                    ],
                    name: format!("face {r} {c}"),
                });
            }
        }
        let g = rail_top_grid(
            &faces,
            &|n| x0[n],
            &|n| n.to_string(),
            &x0,
            SurfaceScheme::Hermite,
        )
        .unwrap();
        assert_eq!((g.rows(), g.cols()), (8, 3));
        // The bridged gap is linear in z: at its middle the weights are 1/2 on rows 3, 4.
        let s = g.support(0, 3, [0.0, 0.033]);
        for k in 0..s.count {
            let row = s.nodes[k] / 3;
            let expect = if (row == 3 || row == 4) && s.nodes[k] % 3 == 1 {
                0.5
            } else {
                0.0
            };
            assert!((s.w[k] - expect).abs() < 1e-12, "{} {}", s.nodes[k], s.w[k]);
        }
        // Row 5 is a break: cell 4's support does not reach row 6, cell 5's not row 4.
        let rows = |jr: usize, z: f64| {
            let s = g.support(0, jr, [0.0, z]);
            (0..s.count)
                .filter(|&k| s.w[k] != 0.0)
                .map(|k| s.nodes[k] / 3)
                .collect::<Vec<_>>()
        };
        assert!(
            rows(4, 0.041).iter().all(|&r| r == 4 || r == 5),
            "{:?}",
            rows(4, 0.041)
        );
        assert!(
            rows(5, 0.051).iter().all(|&r| r >= 5),
            "{:?}",
            rows(5, 0.051)
        );
    }
}
