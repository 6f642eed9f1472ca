//! The running surface of a solid rail as a smooth parametric surface of its nodes.
//!
//! The rail-top nodes of a swept section mesh form a structured grid: rows at z stations
//! (increasing z, any spacing), each row the same chain of nodes across x (the section's top
//! boundary, increasing x). The surface is parametrised by the reference coordinates
//! xi = (X, Z) of its material points,
//!
//! ```text
//! P(X, Z) = sum_i w_i(X, Z) p_i,      p_i = x0_i + u_i (current nodal positions),
//! ```
//!
//! so position, tangents and curvatures are LINEAR combinations of the nodal positions with
//! weights that depend on the material point only. That is what makes the contact force
//! distribution energy-consistent: if a gap depends on the nodes only through P at a fixed
//! xi, its derivative with respect to p_i is w_i times its derivative with respect to P, so
//! nodal forces f_i = w_i F do exactly the work F . dP (`wheel_rail_3d` relies on this).
//!
//! Two schemes, tensor products of 1D bases in X and Z:
//! - `Linear`: the hex faces' bilinear shape functions (C0; 4 nodes). A point contact rolling
//!   over it feels a kink at every node row: a rail bent to curvature kappa is represented
//!   by chords, higher than the arc by up to kappa h^2 / 8 at mid-element (IRJ3D.md §5.1).
//! - `Hermite`: piecewise cubic Hermite, C1 everywhere and interpolating (the surface passes
//!   through the nodes). Along the rail the tangents are those of the parabola through each
//!   knot and its two neighbours (the three-point derivative), exact for quadratics (so for
//!   a circular bend to O(kappa^3 h^4)); across the crown they are chords (Catmull-Rom),
//!   which do not make humps where graded columns meet a change of arc (`Tangents`);
//!   one-sided three-point tangents at the ends of a chain; the two agree on uniform
//!   spacing. Up to 4 x 4 = 16 nodes. Some
//!   weights are negative (-1/16 for the outer rows at mid-cell on uniform spacing): a small
//!   share of the contact force pulls on the neighbouring rows.
//!
//! Breaks: rows across which the surface is only C0 (rail ends, the end-post faces): the
//! tangents there are one-sided, so each side is interpolated from its own rows only.

use serde::{Deserialize, Serialize};

/// Largest number of nodes carrying weight at one surface point (4 x 4 for Hermite).
pub const MAX_SUPPORT: usize = 16;
/// Largest number of nodes carrying weight over a patch (`Patch`): a window of at most the
/// smallest spacing either side spans at most 3 cells per direction, whose Hermite supports
/// (clamped at chain ends and breaks) cover at most 8 rows and 8 columns.
pub const MAX_PATCH: usize = 64;
/// Sample points of a patch: along z and across x (midpoints of equal sub-intervals).
const PATCH_SAMPLES_Z: usize = 8;
const PATCH_SAMPLES_X: usize = 4;
const MAX_SAMPLES: usize = PATCH_SAMPLES_Z * PATCH_SAMPLES_X;

/// A malformed rail-top grid or wheel: the message names the row, column or value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct GeometryError(pub String);

/// Interpolation of the rail top between its nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SurfaceScheme {
    /// Bilinear face shape functions (C0).
    Linear,
    /// Bicubic Hermite with three-point tangents (C1).
    Hermite,
}

/// A 1D basis at one parameter value: weights of up to 4 consecutive knots from `first`,
/// with their first and second derivatives with respect to the parameter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Basis1 {
    pub first: usize,
    pub count: usize,
    pub w: [f64; 4],
    pub d1: [f64; 4],
    pub d2: [f64; 4],
}

impl Basis1 {
    #[inline]
    fn add(&mut self, knot: usize, w: f64, d1: f64, d2: f64) {
        let k = knot - self.first;
        self.w[k] += w;
        self.d1[k] += d1;
        self.d2[k] += d2;
    }
}

/// How a Hermite chain takes its tangents at the interior knots (the ends are one-sided
/// three-point derivatives in both).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tangents {
    /// The derivative of the parabola through the knot and its two neighbours: exact for
    /// quadratics on any spacing. Where the spacing changes it weights each side's secant by
    /// the OTHER side's length, so a short steep cell next to a long flat one gives the long
    /// cell a tangent above three times its secant and its cubic overshoots (a crown sampled
    /// at 9.5 then 15.9 mm: a hump 2 um above the top node, 2.75 mm off it, on each side).
    ThreePoint,
    /// The chord (p_{k+1} - p_{k-1}) / (t_{k+1} - t_{k-1}): each secant weighted by its own
    /// length, exact for linear functions only (on uniform spacing the same as ThreePoint),
    /// and no overshoot where the secants change by less than the spacing's ratio allows
    /// (the crown above: none).
    Chord,
}

/// Tangent at knot k of the chain t[lo..=hi] as weights of three consecutive knots from the
/// returned index: at an interior knot as `tangents` says, one-sided three-point at the
/// chain's ends, the secant of a two-knot chain (third weight 0).
#[inline]
fn tangent_weights(
    t: &[f64],
    lo: usize,
    hi: usize,
    k: usize,
    tangents: Tangents,
) -> (usize, [f64; 3]) {
    if hi - lo < 2 {
        let h = t[hi] - t[lo];
        return (lo, [-1.0 / h, 1.0 / h, 0.0]);
    }
    if k == lo {
        let (h0, h1) = (t[k + 1] - t[k], t[k + 2] - t[k + 1]);
        let s = h0 + h1;
        (
            k,
            [-(2.0 * h0 + h1) / (h0 * s), s / (h0 * h1), -h0 / (h1 * s)],
        )
    } else if k == hi {
        let (h0, h1) = (t[k - 1] - t[k - 2], t[k] - t[k - 1]);
        let s = h0 + h1;
        (
            k - 2,
            [h1 / (h0 * s), -s / (h0 * h1), (2.0 * h1 + h0) / (h1 * s)],
        )
    } else if tangents == Tangents::Chord {
        let s = t[k + 1] - t[k - 1];
        (k - 1, [-1.0 / s, 0.0, 1.0 / s])
    } else {
        let (h0, h1) = (t[k] - t[k - 1], t[k + 1] - t[k]);
        let s = h0 + h1;
        (
            k - 1,
            [-h1 / (h0 * s), (h1 - h0) / (h0 * h1), h0 / (h1 * s)],
        )
    }
}

/// Cubic Hermite basis at `x` in the interval [t[j], t[j+1]] of the chain t[lo..=hi]
/// (lo <= j < hi) with the given interior tangents; `x` may lie slightly outside (the cubic
/// is extended).
pub fn hermite_basis(
    t: &[f64],
    lo: usize,
    hi: usize,
    j: usize,
    x: f64,
    tangents: Tangents,
) -> Basis1 {
    let first = if hi - lo >= 3 {
        (j.saturating_sub(1)).clamp(lo, hi - 3)
    } else {
        lo
    };
    let mut b = Basis1 {
        first,
        count: (hi - lo + 1).min(4),
        ..Basis1::default()
    };
    let h = t[j + 1] - t[j];
    let u = (x - t[j]) / h;
    let (u2, u3) = (u * u, u * u * u);
    // Values and u-derivatives of h00, h10, h01, h11.
    let h00 = [
        2.0 * u3 - 3.0 * u2 + 1.0,
        6.0 * u2 - 6.0 * u,
        12.0 * u - 6.0,
    ];
    let h10 = [u3 - 2.0 * u2 + u, 3.0 * u2 - 4.0 * u + 1.0, 6.0 * u - 4.0];
    let h01 = [-2.0 * u3 + 3.0 * u2, -6.0 * u2 + 6.0 * u, -12.0 * u + 6.0];
    let h11 = [u3 - u2, 3.0 * u2 - 2.0 * u, 6.0 * u - 2.0];
    let (ih, ih2) = (1.0 / h, 1.0 / (h * h));
    b.add(j, h00[0], h00[1] * ih, h00[2] * ih2);
    b.add(j + 1, h01[0], h01[1] * ih, h01[2] * ih2);
    // The tangent terms h m_k h1k(u): m_k is in parameter units, so h h1k(u) m_k.
    for (k, hk) in [(j, h10), (j + 1, h11)] {
        let (s, m) = tangent_weights(t, lo, hi, k, tangents);
        for (a, &mw) in m.iter().enumerate() {
            if mw != 0.0 {
                b.add(s + a, h * hk[0] * mw, hk[1] * mw, hk[2] * ih * mw);
            }
        }
    }
    b
}

/// Linear (hat function) basis at `x` in [t[j], t[j+1]].
pub fn linear_basis(t: &[f64], j: usize, x: f64) -> Basis1 {
    let h = t[j + 1] - t[j];
    let u = (x - t[j]) / h;
    Basis1 {
        first: j,
        count: 2,
        w: [1.0 - u, u, 0.0, 0.0],
        d1: [-1.0 / h, 1.0 / h, 0.0, 0.0],
        d2: [0.0; 4],
    }
}

/// The nodes carrying weight at one surface point, their weights and the weights'
/// derivatives with respect to the material coordinates X and Z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Support {
    pub count: usize,
    pub nodes: [usize; MAX_SUPPORT],
    pub w: [f64; MAX_SUPPORT],
    pub w_x: [f64; MAX_SUPPORT],
    pub w_z: [f64; MAX_SUPPORT],
    pub w_xx: [f64; MAX_SUPPORT],
    pub w_xz: [f64; MAX_SUPPORT],
    pub w_zz: [f64; MAX_SUPPORT],
}

/// Position, tangents and second derivatives of the current surface at one material point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfacePoint {
    pub p: [f64; 3],
    pub p_x: [f64; 3],
    pub p_z: [f64; 3],
    pub p_xx: [f64; 3],
    pub p_xz: [f64; 3],
    pub p_zz: [f64; 3],
}

impl SurfacePoint {
    /// self += s v, with the derivatives along X (Z) dropped when `fixed[0]` (`fixed[1]`):
    /// a sample clamped to the grid's edge does not move with the material point there.
    fn add_scaled(&mut self, v: &SurfacePoint, s: f64, fixed: [bool; 2]) {
        let (kx, kz) = (
            if fixed[0] { 0.0 } else { s },
            if fixed[1] { 0.0 } else { s },
        );
        let kxz = if fixed[0] || fixed[1] { 0.0 } else { s };
        for d in 0..3 {
            self.p[d] += s * v.p[d];
            self.p_x[d] += kx * v.p_x[d];
            self.p_z[d] += kz * v.p_z[d];
            self.p_xx[d] += kx * v.p_xx[d];
            self.p_xz[d] += kxz * v.p_xz[d];
            self.p_zz[d] += kz * v.p_zz[d];
        }
    }
}

impl Support {
    /// The interpolant of one nodal field (reference positions, displacements) and its
    /// derivatives at this point.
    pub fn field(&self, v: &[[f64; 3]]) -> SurfacePoint {
        let mut s = SurfacePoint::default();
        for k in 0..self.count {
            let p = v[self.nodes[k]];
            for d in 0..3 {
                s.p[d] += self.w[k] * p[d];
                s.p_x[d] += self.w_x[k] * p[d];
                s.p_z[d] += self.w_z[k] * p[d];
                s.p_xx[d] += self.w_xx[k] * p[d];
                s.p_xz[d] += self.w_xz[k] * p[d];
                s.p_zz[d] += self.w_zz[k] * p[d];
            }
        }
        s
    }

    /// sum_i w_i v_i: the material point's share of a nodal field (e.g. the increment).
    pub fn combine(&self, v: &[[f64; 3]]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..self.count {
            let n = self.nodes[k];
            for d in 0..3 {
                out[d] += self.w[k] * v[n][d];
            }
        }
        out
    }
}

/// The rail-top grid, built once from the node ids and the reference coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RailTopGrid {
    rows: usize,
    cols: usize,
    /// Row-major: node of (row r, column c) is `nodes[r * cols + c]`.
    nodes: Vec<usize>,
    /// Reference z of each row, strictly increasing.
    z: Vec<f64>,
    /// Reference x of each column, strictly increasing.
    x: Vec<f64>,
    /// 0, the break rows in increasing order, rows - 1: the chains of C1 interpolation.
    chain_ends: Vec<usize>,
    scheme: SurfaceScheme,
}

impl RailTopGrid {
    /// A grid of `nodes.len() / cols` rows: `nodes` row by row (increasing z), each row the
    /// same chain of `cols` nodes by increasing x, as indices into `x0`. Every node of a row
    /// must share the row's z and every node of a column the column's x, within 1e-6 of the
    /// smallest spacing (a swept mesh). `breaks` are interior row indices across which the
    /// surface is only C0.
    pub fn new(
        nodes: Vec<usize>,
        cols: usize,
        x0: &[[f64; 3]],
        breaks: &[usize],
        scheme: SurfaceScheme,
    ) -> Result<RailTopGrid, GeometryError> {
        let err = |m: String| Err(GeometryError(m));
        if cols < 2 || nodes.len() < 2 * cols || !nodes.len().is_multiple_of(cols) {
            return err(format!(
                "rail-top grid: {} nodes do not make rows of {cols} columns (at least 2 x 2)",
                nodes.len()
            ));
        }
        if let Some(&n) = nodes.iter().find(|&&n| n >= x0.len()) {
            return err(format!(
                "rail-top grid: node index {n} beyond the {} nodes",
                x0.len()
            ));
        }
        let rows = nodes.len() / cols;
        let x: Vec<f64> = (0..cols).map(|c| x0[nodes[c]][0]).collect();
        let z: Vec<f64> = (0..rows).map(|r| x0[nodes[r * cols]][2]).collect();
        for c in 1..cols {
            if !above(x[c], x[c - 1]) {
                return err(format!(
                    "rail-top grid: column {c} at x = {} does not follow column {} at x = {} \
                     (columns must increase in x)",
                    x[c],
                    c - 1,
                    x[c - 1]
                ));
            }
        }
        for r in 1..rows {
            if !above(z[r], z[r - 1]) {
                return err(format!(
                    "rail-top grid: row {r} at z = {} does not follow row {} at z = {} \
                     (rows must increase in z)",
                    z[r],
                    r - 1,
                    z[r - 1]
                ));
            }
        }
        let spacing = |t: &[f64]| t.windows(2).map(|w| w[1] - w[0]).fold(f64::MAX, f64::min);
        let tol = 1e-6 * spacing(&x).min(spacing(&z));
        for r in 0..rows {
            for c in 0..cols {
                let p = x0[nodes[r * cols + c]];
                if (p[0] - x[c]).abs() > tol || (p[2] - z[r]).abs() > tol {
                    return err(format!(
                        "rail-top grid: node {} (row {r}, column {c}) at x = {}, z = {} is off \
                         its column x = {} or row z = {}",
                        nodes[r * cols + c],
                        p[0],
                        p[2],
                        x[c],
                        z[r]
                    ));
                }
            }
        }
        let mut chain_ends = vec![0];
        let mut sorted = breaks.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        for b in sorted {
            if b == 0 || b >= rows - 1 {
                return err(format!(
                    "rail-top grid: break at row {b} is not an interior row (1..{})",
                    rows - 2
                ));
            }
            chain_ends.push(b);
        }
        chain_ends.push(rows - 1);
        Ok(RailTopGrid {
            rows,
            cols,
            nodes,
            z,
            x,
            chain_ends,
            scheme,
        })
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    pub fn scheme(&self) -> SurfaceScheme {
        self.scheme
    }

    /// Node of row `r`, column `c`.
    pub fn node(&self, r: usize, c: usize) -> usize {
        self.nodes[r * self.cols + c]
    }

    /// The smallest column spacing (x) and row spacing (z).
    pub fn min_spacing(&self) -> [f64; 2] {
        let spacing = |t: &[f64]| t.windows(2).map(|w| w[1] - w[0]).fold(f64::MAX, f64::min);
        [spacing(&self.x), spacing(&self.z)]
    }

    /// Reference z of the rows.
    pub fn row_z(&self) -> &[f64] {
        &self.z
    }

    /// Reference x of the columns.
    pub fn col_x(&self) -> &[f64] {
        &self.x
    }

    /// The row cell j (rows j, j+1) holding reference z, clamped to the grid.
    pub fn row_cell(&self, z: f64) -> usize {
        cell_of(&self.z, z)
    }

    /// The column cell k (columns k, k+1) holding reference x, clamped to the grid.
    pub fn col_cell(&self, x: f64) -> usize {
        cell_of(&self.x, x)
    }

    /// The chain (lo, hi rows) of C1 interpolation containing row cell j.
    fn chain(&self, j: usize) -> (usize, usize) {
        let i = self.chain_ends.partition_point(|&e| e <= j);
        (self.chain_ends[i - 1], self.chain_ends[i])
    }

    /// The weights at material point (X, Z) = `xi` evaluated with the polynomials of column
    /// cell `kc` and row cell `jr` (so a point on a cell edge is unambiguous).
    pub fn support(&self, kc: usize, jr: usize, xi: [f64; 2]) -> Support {
        let (bx, bz) = match self.scheme {
            SurfaceScheme::Linear => (
                linear_basis(&self.x, kc, xi[0]),
                linear_basis(&self.z, jr, xi[1]),
            ),
            SurfaceScheme::Hermite => {
                let (lo, hi) = self.chain(jr);
                // Across the crown, chords: its columns are often graded (a fine centre
                // beside coarser flanks) and its curvature changes from arc to arc, where
                // three-point tangents make humps beside the top node, and the contact
                // point of a wheel at rest hops between them (`Tangents`). Along the rail,
                // three-point: the reference top is straight there (both exact), and the
                // deflection's smooth bowl over graded rows is reproduced to O(h^3).
                (
                    hermite_basis(&self.x, 0, self.cols - 1, kc, xi[0], Tangents::Chord),
                    hermite_basis(&self.z, lo, hi, jr, xi[1], Tangents::ThreePoint),
                )
            }
        };
        let mut s = Support {
            count: 0,
            nodes: [0; MAX_SUPPORT],
            w: [0.0; MAX_SUPPORT],
            w_x: [0.0; MAX_SUPPORT],
            w_z: [0.0; MAX_SUPPORT],
            w_xx: [0.0; MAX_SUPPORT],
            w_xz: [0.0; MAX_SUPPORT],
            w_zz: [0.0; MAX_SUPPORT],
        };
        for b in 0..bz.count {
            for a in 0..bx.count {
                let k = s.count;
                s.nodes[k] = self.node(bz.first + b, bx.first + a);
                s.w[k] = bx.w[a] * bz.w[b];
                s.w_x[k] = bx.d1[a] * bz.w[b];
                s.w_z[k] = bx.w[a] * bz.d1[b];
                s.w_xx[k] = bx.d2[a] * bz.w[b];
                s.w_xz[k] = bx.d1[a] * bz.d1[b];
                s.w_zz[k] = bx.w[a] * bz.d2[b];
                s.count += 1;
            }
        }
        s
    }
}

/// A fixed-weight average over a contact patch: sample points at fixed material offsets
/// o_k from a centre xi with fixed weights omega_k (sum 1),
///
/// ```text
/// U_bar(xi) = sum_k omega_k U(xi + o_k) = sum_i W_i(xi) u_i,   W_i = sum_k omega_k w_i(xi + o_k),
/// ```
///
/// so the average is still a linear combination of the nodal values with weights that
/// depend on the material point only (the energy argument of the module doc holds with
/// W_i for w_i). The window is the semi-axes (half-width across x, half-length along z) of
/// an ellipse, the weights the Hertz pressure sqrt(1 - (x/b)^2 - (z/a)^2) at the midpoints
/// of 8 x 4 equal sub-intervals of its bounding box (those inside it). Samples beyond the
/// grid are clamped onto its edge. The half-widths are capped at the grid's smallest
/// spacing (so the patch's nodes fit `MAX_PATCH`); a zero window is the point itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    count: usize,
    offsets: [[f64; 2]; MAX_SAMPLES],
    weights: [f64; MAX_SAMPLES],
}

/// The nodes carrying weight over a patch and their weights W_i.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchSupport {
    pub count: usize,
    pub nodes: [usize; MAX_PATCH],
    pub w: [f64; MAX_PATCH],
}

impl PatchSupport {
    /// sum_i W_i v_i.
    pub fn combine(&self, v: &[[f64; 3]]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..self.count {
            for d in 0..3 {
                out[d] += self.w[k] * v[self.nodes[k]][d];
            }
        }
        out
    }
}

impl Patch {
    /// The patch of half-widths `window` = [across x, along z] on `grid`.
    pub fn new(grid: &RailTopGrid, window: [f64; 2]) -> Patch {
        let cap = grid.min_spacing();
        let half = [0, 1].map(|d| window[d].clamp(0.0, cap[d]));
        let mut p = Patch {
            count: 0,
            offsets: [[0.0; 2]; MAX_SAMPLES],
            weights: [0.0; MAX_SAMPLES],
        };
        if !(half[0] > 0.0 && half[1] > 0.0) {
            p.count = 1;
            p.weights[0] = 1.0;
            return p;
        }
        let mid = |i: usize, n: usize| (2.0 * i as f64 + 1.0) / n as f64 - 1.0;
        let mut sum = 0.0;
        for iz in 0..PATCH_SAMPLES_Z {
            for ix in 0..PATCH_SAMPLES_X {
                let (tx, tz) = (mid(ix, PATCH_SAMPLES_X), mid(iz, PATCH_SAMPLES_Z));
                let r = 1.0 - tx * tx - tz * tz;
                if r > 0.0 {
                    p.offsets[p.count] = [tx * half[0], tz * half[1]];
                    p.weights[p.count] = r.sqrt();
                    sum += r.sqrt();
                    p.count += 1;
                }
            }
        }
        for w in &mut p.weights[..p.count] {
            *w /= sum;
        }
        p
    }

    /// Sample k at centre xi: its material point (clamped to the grid), cell and which
    /// coordinates were clamped.
    #[inline]
    fn sample(&self, grid: &RailTopGrid, xi: [f64; 2], k: usize) -> (Support, [bool; 2]) {
        let (x, z) = (grid.col_x(), grid.row_z());
        let raw = [xi[0] + self.offsets[k][0], xi[1] + self.offsets[k][1]];
        let at = [
            raw[0].clamp(x[0], x[x.len() - 1]),
            raw[1].clamp(z[0], z[z.len() - 1]),
        ];
        let fixed = [at[0] != raw[0], at[1] != raw[1]];
        let s = grid.support(grid.col_cell(at[0]), grid.row_cell(at[1]), at);
        (s, fixed)
    }

    /// The patch average of the nodal field `v` at centre xi, with its derivatives in xi.
    pub fn mean(&self, grid: &RailTopGrid, xi: [f64; 2], v: &[[f64; 3]]) -> SurfacePoint {
        let mut out = SurfacePoint::default();
        for k in 0..self.count {
            let (s, fixed) = self.sample(grid, xi, k);
            out.add_scaled(&s.field(v), self.weights[k], fixed);
        }
        out
    }

    /// The nodes and weights W_i of the patch at centre xi (first appearance order).
    pub fn support(&self, grid: &RailTopGrid, xi: [f64; 2]) -> PatchSupport {
        let mut out = PatchSupport {
            count: 0,
            nodes: [0; MAX_PATCH],
            w: [0.0; MAX_PATCH],
        };
        for k in 0..self.count {
            let (s, _) = self.sample(grid, xi, k);
            for j in 0..s.count {
                let n = s.nodes[j];
                let i = match out.nodes[..out.count].iter().position(|&m| m == n) {
                    Some(i) => i,
                    None => {
                        // MAX_PATCH bounds the nodes of a capped window (see there).
                        out.nodes[out.count] = n;
                        out.count += 1;
                        out.count - 1
                    }
                };
                out.w[i] += self.weights[k] * s.w[j];
            }
        }
        out
    }
}

/// a > b, false when either is NaN (so `!above(..)` also refuses NaN input).
#[inline]
fn above(a: f64, b: f64) -> bool {
    a > b
}

/// Interval j with t[j] <= v < t[j+1] of increasing knots t, clamped to 0..=len-2.
#[inline]
pub fn cell_of(t: &[f64], v: f64) -> usize {
    t.partition_point(|&k| k <= v)
        .saturating_sub(1)
        .min(t.len() - 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Non-uniform knots (ratios up to 4 between neighbours, as a fine-to-coarse grading).
    const T: [f64; 7] = [0.0, 0.008, 0.016, 0.03, 0.06, 0.12, 0.15];

    fn eval(b: &Basis1, y: impl Fn(f64) -> f64) -> (f64, f64, f64) {
        let mut v = (0.0, 0.0, 0.0);
        for k in 0..b.count {
            let yk = y(T[b.first + k]);
            v.0 += b.w[k] * yk;
            v.1 += b.d1[k] * yk;
            v.2 += b.d2[k] * yk;
        }
        v
    }

    #[test]
    fn hermite_reproduces_quadratics_on_non_uniform_knots() {
        // Three-point tangents are exact for a parabola and the cubic Hermite reproduces
        // any cubic with exact tangents, so value, slope and curvature of y = 3 - 2t + 5t^2
        // come out to rounding (1e-12 of their scale) in every cell, chain ends included.
        let y = |t: f64| 3.0 - 2.0 * t + 5.0 * t * t;
        for j in 0..T.len() - 1 {
            for i in 0..=10 {
                let x = T[j] + (T[j + 1] - T[j]) * i as f64 / 10.0;
                let b = hermite_basis(&T, 0, T.len() - 1, j, x, Tangents::ThreePoint);
                let (v, d, dd) = eval(&b, y);
                assert!((v - y(x)).abs() < 1e-12, "{j} {x}: {v}");
                assert!((d - (-2.0 + 10.0 * x)).abs() < 1e-10, "{j} {x}: {d}");
                assert!((dd - 10.0).abs() < 1e-8, "{j} {x}: {dd}");
                // Partition of unity: constants are reproduced, so sum w = 1, sum w' = 0.
                let sw: f64 = b.w.iter().sum();
                let sd: f64 = b.d1.iter().sum();
                assert!((sw - 1.0).abs() < 1e-14 && sd.abs() < 1e-9);
            }
        }
        // The linear basis reproduces linear functions exactly.
        let b = linear_basis(&T, 3, 0.05);
        let (v, d, _) = eval(&b, |t| 1.0 + 4.0 * t);
        assert!((v - 1.2).abs() < 1e-15 && (d - 4.0).abs() < 1e-12);
    }

    #[test]
    fn hermite_is_c1_across_knots_and_only_c0_across_a_break() {
        // A non-polynomial function (sin 40 t): value and slope from the cell on either side
        // of each interior knot agree to rounding (the tangent at a knot is shared); the
        // curvature does not (C1, not C2). With a break at knot 3 the two chains use
        // one-sided tangents there: the slopes differ by the difference of the two one-sided
        // parabola derivatives, here far above rounding.
        let y = |t: f64| (40.0 * t).sin();
        let n = T.len() - 1;
        for (tangents, k) in [Tangents::ThreePoint, Tangents::Chord]
            .into_iter()
            .flat_map(|t| (1..n).map(move |k| (t, k)))
        {
            let l = eval(&hermite_basis(&T, 0, n, k - 1, T[k], tangents), y);
            let r = eval(&hermite_basis(&T, 0, n, k, T[k], tangents), y);
            assert!((l.0 - y(T[k])).abs() < 1e-14 && (r.0 - y(T[k])).abs() < 1e-14);
            assert!((l.1 - r.1).abs() < 1e-12, "knot {k}: {} vs {}", l.1, r.1);
        }
        let l = eval(&hermite_basis(&T, 0, 3, 2, T[3], Tangents::ThreePoint), y);
        let r = eval(&hermite_basis(&T, 3, n, 3, T[3], Tangents::ThreePoint), y);
        assert!((l.0 - r.0).abs() < 1e-14);
        assert!((l.1 - r.1).abs() > 1e-3, "{} vs {}", l.1, r.1);
    }

    #[test]
    fn chord_tangents_reproduce_lines_and_keep_a_graded_crown_single_topped() {
        // Chords are exact for linear functions on any spacing (1e-12 of the scale), and for
        // quadratics on uniform spacing, where they are the three-point tangents.
        let n = T.len() - 1;
        for j in 0..n {
            let x = 0.3 * T[j] + 0.7 * T[j + 1];
            let (v, d, dd) = eval(&hermite_basis(&T, 0, n, j, x, Tangents::Chord), |t| {
                1.0 + 4.0 * t
            });
            assert!(
                (v - (1.0 + 4.0 * x)).abs() < 1e-12 && (d - 4.0).abs() < 1e-10,
                "{j}"
            );
            assert!(dd.abs() < 1e-7, "{j}: {dd}");
        }
        let u: Vec<f64> = (0..6).map(|i| 0.01 * i as f64).collect();
        let q = |t: f64| 3.0 - 2.0 * t + 5.0 * t * t;
        for j in 0..5 {
            let x = u[j] + 0.004;
            let c = eval(&hermite_basis(&u, 0, 5, j, x, Tangents::Chord), q);
            let p = eval(&hermite_basis(&u, 0, 5, j, x, Tangents::ThreePoint), q);
            assert!(
                (c.0 - p.0).abs() < 1e-14 && (c.1 - p.1).abs() < 1e-11,
                "{j}"
            );
        }
        // The top of the CI deck's rail section (60E1 at 10 mm, tests/mesh_irj_3d.rs):
        // columns 8.5, 9.5, 15.9, 15.9, 9.5, 8.5 mm apart, heights below the top node. With
        // three-point tangents the cells beside the top bulge 1.99 um above it 2.75 mm off
        // it (two maxima: the point of a wheel at rest hops between them); with chords the
        // top node is the highest point of the chain (sampled every 0.1 % of a cell, to
        // rounding 1e-15 m).
        let xs = [-0.03386, -0.02537, -0.0159, 0.0, 0.0159, 0.02537, 0.03386];
        let ys = [
            -6.176e-3, -2.059e-3, -0.537e-3, 0.0, -0.537e-3, -2.059e-3, -6.176e-3,
        ];
        let highest = |tangents: Tangents| {
            let mut top = (f64::NEG_INFINITY, 0.0);
            for j in 0..xs.len() - 1 {
                for i in 0..=1000 {
                    let x = xs[j] + (xs[j + 1] - xs[j]) * i as f64 / 1000.0;
                    let b = hermite_basis(&xs, 0, xs.len() - 1, j, x, tangents);
                    let v: f64 = (0..b.count).map(|k| b.w[k] * ys[b.first + k]).sum();
                    if v > top.0 {
                        top = (v, x);
                    }
                }
            }
            top
        };
        let (bulge, at) = highest(Tangents::ThreePoint);
        assert!(
            bulge > 1.9e-6 && (at.abs() - 2.75e-3).abs() < 0.1e-3,
            "{bulge} at {at}"
        );
        let (top, at) = highest(Tangents::Chord);
        assert!(top < 1e-15 && at.abs() < 1e-15, "{top} at {at}");
    }

    fn grid_nodes(rows: usize, cols: usize) -> Vec<[f64; 3]> {
        let mut x0 = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                x0.push([0.01 * c as f64, 0.0, T[r]]);
            }
        }
        x0
    }

    #[test]
    fn support_weights_sum_to_one_and_interpolate_the_nodes() {
        let x0 = grid_nodes(7, 5);
        let ids: Vec<usize> = (0..35).collect();
        for scheme in [SurfaceScheme::Linear, SurfaceScheme::Hermite] {
            let g = RailTopGrid::new(ids.clone(), 5, &x0, &[3], scheme).unwrap();
            assert_eq!((g.rows(), g.cols()), (7, 5));
            assert_eq!(g.row_cell(0.02), 2);
            assert_eq!(g.row_cell(-1.0), 0);
            assert_eq!(g.row_cell(1.0), 5);
            assert_eq!(g.col_cell(0.025), 2);
            let s = g.support(2, 4, [0.023, 0.07]);
            let sw: f64 = s.w[..s.count].iter().sum();
            assert!((sw - 1.0).abs() < 1e-14);
            // The surface through the flat reference nodes is the plane y = 0 at (x, z).
            let p = s.field(&x0);
            assert!((p.p[0] - 0.023).abs() < 1e-15 && (p.p[2] - 0.07).abs() < 1e-15);
            assert!((p.p_x[0] - 1.0).abs() < 1e-12 && (p.p_z[2] - 1.0).abs() < 1e-12);
            // At a node the weight is 1 on that node only.
            let s = g.support(1, 3, [0.01, T[3]]);
            for k in 0..s.count {
                let expect = if s.nodes[k] == 3 * 5 + 1 { 1.0 } else { 0.0 };
                assert!((s.w[k] - expect).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn a_break_row_separates_the_supports_of_its_two_sides() {
        // With a break at row 3 the Hermite weights of a point in cell 2 (rows 2-3) use rows
        // 0..=3 only and those of cell 3 rows 3..=6 only: each side of a rail end is
        // interpolated from its own rows, and the surface is C0 across.
        let x0 = grid_nodes(7, 5);
        let ids: Vec<usize> = (0..35).collect();
        let g = RailTopGrid::new(ids, 5, &x0, &[3], SurfaceScheme::Hermite).unwrap();
        let rows = |s: &Support| {
            let mut r: Vec<usize> = (0..s.count)
                .filter(|&k| s.w[k] != 0.0)
                .map(|k| s.nodes[k] / 5)
                .collect();
            r.dedup();
            r
        };
        let below = g.support(2, 2, [0.02, 0.025]);
        assert!(rows(&below).iter().all(|&r| r <= 3), "{:?}", rows(&below));
        let above = g.support(2, 3, [0.02, 0.035]);
        assert!(rows(&above).iter().all(|&r| r >= 3), "{:?}", rows(&above));
        // Without the break the point below the row sees row 4 too.
        let g = RailTopGrid::new((0..35).collect(), 5, &x0, &[], SurfaceScheme::Hermite).unwrap();
        assert!(rows(&g.support(2, 2, [0.02, 0.025])).contains(&4));
    }

    #[test]
    fn malformed_grids_are_refused_with_the_place() {
        let x0 = grid_nodes(7, 5);
        let ids: Vec<usize> = (0..35).collect();
        let e = RailTopGrid::new(ids[..33].to_vec(), 5, &x0, &[], SurfaceScheme::Hermite);
        assert!(e.unwrap_err().0.contains("rows of 5"));
        let mut swapped = ids.clone();
        swapped.swap(0, 5); // rows 0 and 1 exchange their first node
        let e = RailTopGrid::new(swapped, 5, &x0, &[], SurfaceScheme::Hermite).unwrap_err();
        assert!(e.0.contains("off its column") || e.0.contains("row"), "{e}");
        let mut reversed = ids.clone();
        reversed[..5].reverse();
        let e = RailTopGrid::new(reversed, 5, &x0, &[], SurfaceScheme::Hermite).unwrap_err();
        assert!(e.0.contains("increase in x"), "{e}");
        let e = RailTopGrid::new(ids.clone(), 5, &x0, &[6], SurfaceScheme::Hermite).unwrap_err();
        assert!(e.0.contains("break at row 6"), "{e}");
        let e = RailTopGrid::new(vec![0, 1, 2, 99], 2, &x0, &[], SurfaceScheme::Linear);
        assert!(e.unwrap_err().0.contains("beyond"));
    }
}
