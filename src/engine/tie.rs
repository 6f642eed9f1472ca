//! `*Tie`: slave nodes bound to a master surface, kinematically (as ABAQUS/Explicit ties).
//!
//! Each slave node is projected once, in the reference configuration, on the master facet
//! that holds it; it then moves as the shape-function interpolation of that facet's nodes,
//! u_s = sum_i w_i u_i. Explicit integration of the constraint: the slave's mass and net
//! force are handed to the master nodes by the same weights (so momentum is exact), the
//! masters are integrated, and the slave takes the interpolated velocity. Translations are
//! tied; rotations of tied beam nodes stay free.
//!
//! With `adjust=YES` (the default) slave nodes are moved onto the master surface in the
//! reference configuration, strain-free. A slave node farther than the position tolerance
//! from every master facet is left untied, and reported as a warning.

use super::prepare::surface_nodes;
use crate::contact::geometry::{project_on_quad, project_on_segment};
use crate::element::{hex8, quad4};
use crate::error::DeckError;
use crate::model::{ElementType, Model, SurfaceKind};

/// Default position tolerance as a fraction of the master facet size (ABAQUS uses 5 % of
/// a typical master facet diagonal).
const DEFAULT_TOLERANCE: f64 = 0.05;

#[derive(Clone, Debug, Default)]
pub struct TieSet {
    pub slaves: Vec<u32>,
    /// Master nodes of each slave (unused entries have weight 0).
    pub masters: Vec<[u32; 4]>,
    pub weights: Vec<[f64; 4]>,
}

impl TieSet {
    pub fn is_empty(&self) -> bool {
        self.slaves.is_empty()
    }

    /// Project every tie's slave nodes on its master surface. Moves adjusted slave nodes in
    /// `x0`; returns the set and warnings (untied nodes).
    pub fn build(model: &Model, x0: &mut [[f64; 3]]) -> Result<(TieSet, Vec<String>), DeckError> {
        let mut set = TieSet::default();
        let mut warnings = Vec::new();
        let mut tied = vec![false; x0.len()];
        for tie in &model.ties {
            let fail = |msg: String| DeckError::new(tie.origin.clone(), Some("*Tie"), msg);
            let surface = |name: &str| {
                model
                    .surfaces
                    .get(&name.to_ascii_uppercase())
                    .ok_or_else(|| fail(format!("surface {name} is not defined")))
            };
            let master = surface(&tie.master)?;
            let SurfaceKind::Element(faces) = &master.kind else {
                return Err(fail(format!(
                    "master surface {} must be element-based",
                    tie.master
                )));
            };
            let facets: Vec<Vec<usize>> = faces
                .iter()
                .map(|&(e, face)| facet_nodes(model, e, face))
                .collect::<Option<_>>()
                .ok_or_else(|| {
                    fail(format!(
                        "master surface {}: a face railfe cannot tie to",
                        tie.master
                    ))
                })?;
            let master_nodes: Vec<usize> = facets.iter().flatten().copied().collect();
            let mut untied = Vec::new();
            for s in surface_nodes(model, surface(&tie.slave)?) {
                if master_nodes.contains(&s) {
                    continue; // a node shared by both surfaces is already continuous
                }
                if tied[s] {
                    return Err(fail(format!("node {} is tied twice", model.node_name(s))));
                }
                match best_projection(x0, &facets, x0[s], tie.position_tolerance) {
                    Some((facet, weights, point)) => {
                        tied[s] = true;
                        let mut m = [0u32; 4];
                        let mut w = [0.0; 4];
                        for (k, &n) in facets[facet].iter().enumerate() {
                            m[k] = n as u32;
                            w[k] = weights[k];
                        }
                        if tie.adjust {
                            x0[s] = point;
                        }
                        set.slaves.push(s as u32);
                        set.masters.push(m);
                        set.weights.push(w);
                    }
                    None => untied.push(s),
                }
            }
            if !untied.is_empty() {
                // Name the first few: a user finds them in the deck or in ParaView.
                let names: Vec<String> =
                    untied.iter().take(5).map(|&n| model.node_name(n)).collect();
                warnings.push(format!(
                    "{}: *Tie {}: {} slave node(s) farther than the position tolerance from the master surface {} are not tied ({}{})",
                    tie.origin,
                    tie.name,
                    untied.len(),
                    tie.master,
                    names.join(", "),
                    if untied.len() > 5 { ", ..." } else { "" }
                ));
            }
        }
        Ok((set, warnings))
    }

    /// Hand the slaves' mass to their masters (done once, before rigid bodies gather
    /// theirs).
    pub fn transfer_mass(&self, mass: &mut [f64]) {
        for (k, &s) in self.slaves.iter().enumerate() {
            let m = std::mem::take(&mut mass[s as usize]);
            for i in 0..4 {
                mass[self.masters[k][i] as usize] += self.weights[k][i] * m;
            }
        }
    }

    /// Hand the slaves' net force (f_ext - f_int) to their masters, through f_int.
    pub fn transfer_force(&self, f_ext: &[[f64; 3]], f_int: &mut [[f64; 3]]) {
        for (k, &s) in self.slaves.iter().enumerate() {
            let s = s as usize;
            let net: [f64; 3] = std::array::from_fn(|d| f_ext[s][d] - f_int[s][d]);
            f_int[s] = f_ext[s];
            for i in 0..4 {
                let (m, w) = (self.masters[k][i] as usize, self.weights[k][i]);
                for d in 0..3 {
                    f_int[m][d] -= w * net[d];
                }
            }
        }
    }

    /// Slave velocity and acceleration from the masters'.
    pub fn interpolate(&self, v: &mut [[f64; 3]], a: &mut [[f64; 3]]) {
        for (k, &s) in self.slaves.iter().enumerate() {
            let mut vs = [0.0; 3];
            let mut as_ = [0.0; 3];
            for i in 0..4 {
                let (m, w) = (self.masters[k][i] as usize, self.weights[k][i]);
                for d in 0..3 {
                    vs[d] += w * v[m][d];
                    as_[d] += w * a[m][d];
                }
            }
            v[s as usize] = vs;
            a[s as usize] = as_;
        }
    }
}

/// Node indices of a master facet: a hex face, a quad or rigid edge, an R3D4.
pub fn facet_nodes(model: &Model, e: usize, face: u8) -> Option<Vec<usize>> {
    let el = &model.elements[e];
    let local: Vec<usize> = match el.etype {
        ElementType::C3D8R | ElementType::C3D8 => hex8::face_nodes(face)?.to_vec(),
        ElementType::CPS4R => quad4::edge_nodes(face)?.to_vec(),
        ElementType::R3D4 => vec![0, 1, 2, 3],
        ElementType::R2D2 | ElementType::B21 | ElementType::B31 => vec![0, 1],
        _ => return None,
    };
    Some(local.into_iter().map(|i| el.nodes[i]).collect())
}

/// The facet nearest to `p` within the tolerance: (facet, weights, projected point).
fn best_projection(
    x0: &[[f64; 3]],
    facets: &[Vec<usize>],
    p: [f64; 3],
    tolerance: Option<f64>,
) -> Option<(usize, [f64; 4], [f64; 3])> {
    let mut best: Option<(f64, usize, [f64; 4], [f64; 3])> = None;
    for (f, nodes) in facets.iter().enumerate() {
        let (gap, weights, size) = if nodes.len() == 4 {
            let x: [[f64; 3]; 4] = std::array::from_fn(|k| x0[nodes[k]]);
            let Some(q) = project_on_quad(p, &x) else {
                continue;
            };
            let diag = dist(x[0], x[2]).max(dist(x[1], x[3]));
            (q.gap, q.weights, diag)
        } else {
            let (a, b) = (x0[nodes[0]], x0[nodes[1]]);
            let Some(s) = project_on_segment([p[0], p[1]], [a[0], a[1]], [b[0], b[1]]) else {
                continue;
            };
            (s.gap, [1.0 - s.xi, s.xi, 0.0, 0.0], dist(a, b))
        };
        let tol = tolerance.unwrap_or(DEFAULT_TOLERANCE * size);
        if gap.abs() > tol {
            continue;
        }
        let mut point = [0.0; 3];
        for (k, &n) in nodes.iter().enumerate() {
            for d in 0..3 {
                point[d] += weights[k] * x0[n][d];
            }
        }
        // Ranked by the distance to the projected point, not by the normal gap: a node
        // just beyond a face's edge projects onto it (within PROJECTION_TOLERANCE) and is
        // clamped to the edge with the same gap as on the face it lies on, and adjusting it
        // there would move it along the surface (a sleeper node 3 mm past a ballast face
        // edge moved onto it and collapsed its element).
        let distance = dist(p, point);
        if best.as_ref().is_none_or(|b| distance < b.0) {
            best = Some((distance, f, weights, point));
        }
    }
    best.map(|(_, f, w, p)| (f, w, p))
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 150 mm faces of a flat surface side by side (z 0-0.15, 0.15-0.30), a slave node
    /// on the plane 3 mm into the second: within PROJECTION_TOLERANCE of the first face's
    /// edge (xi = 1.04), where that face's clamped projection has the same zero gap. The
    /// node must project onto the second face at its own position, not onto the edge.
    #[test]
    fn a_node_past_a_face_edge_projects_onto_the_face_it_lies_on() {
        let x0 = [
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.1, 0.0, 0.15],
            [0.0, 0.0, 0.15],
            [0.1, 0.0, 0.30],
            [0.0, 0.0, 0.30],
        ];
        // Normals +y: (x, z) ordered so that (x1 - x0) x (x3 - x0) points up.
        let facets = vec![vec![0, 3, 2, 1], vec![3, 5, 4, 2]];
        let p = [0.05, 0.0, 0.153];
        let (facet, weights, point) = best_projection(&x0, &facets, p, None).unwrap();
        assert_eq!(facet, 1);
        assert!(dist(point, p) < 1e-15, "{point:?}");
        assert!((weights.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        // Either face order: the same answer.
        let swapped = vec![facets[1].clone(), facets[0].clone()];
        let (facet, _, point) = best_projection(&x0, &swapped, p, None).unwrap();
        assert_eq!(facet, 0);
        assert!(dist(point, p) < 1e-15, "{point:?}");
    }
}
