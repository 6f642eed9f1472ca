//! Beams drawn with their sections, as ABAQUS/Viewer's "render beam profiles": beside
//! every field frame `<job>_NNNNN.vtu`, `<job>_profiles_NNNNN.vtu` (listed in
//! `<job>_profiles.pvd`) holds every B21/B31 element as a solid, its `*Beam Section` shape
//! swept from one end node to the other. The frames draw beams as lines at their axes,
//! which in the 2D track leaves the wheel floating a rail head above the rail and the
//! sleepers half their depth above the ballast; the profiles put the rail's top, the
//! sleepers' bottoms and the bars' faces where they are.
//!
//! # Geometry
//! - Each element's section lies in its reference frame (t, n1, n2) as the beam kernel
//!   builds it (`element::beam::b31_geometry`: n2 = t x n1 normalised, n1 = n2 x t; planar
//!   B21 beams have n1 = (0, 0, -1), so n2 is the in-plane normal and the section's width
//!   is out of the plane). A section point (x1, x2) is at x1 n1 + x2 n2 from the node:
//!   from the section origin, so the I section's offset `l` (origin above the bottom) puts
//!   the rail's top at `h - l` above its axis, as the kernel's contact sees it
//!   (`section::top_fibre`).
//! - Shapes: RECT is one hexahedron per element (exact); I is its two flanges and web, one
//!   hexahedron each (exact: the fillets the section ignores are not drawn either); CIRC
//!   is [`CIRCLE_SIDES`] wedges around the axis, an inscribed polygon whose area is
//!   `N sin(2 pi / N) / (2 pi)` = 0.9936 of pi r^2 (0.64 % less) and whose top vertex is
//!   at r. These are every shape `*Beam Section` reads (`model::BeamShape`): there are no
//!   general sections to approximate.
//! - Points are the reference positions, as in every frame. The point array `U` of a
//!   vertex is its displacement as a rigid section turned by its node's rotation:
//!   `u + R(UR) d - d` with `d` the vertex's reference offset and `R` the rotation by the
//!   vector `UR` (Rodrigues; B21: the angle UR3 about z); `U_DEFORMABLE` likewise. Warp By
//!   Vector with `U` therefore draws each section at its deformed node, turned with it.
//!   Each element has its own vertices: at a kink between two elements their end sections
//!   overlap or open by the kink angle times the section depth.
//! - Other point arrays (V, A, RF, CFORCE, NODE_ID, PART) are the node's; cell arrays
//!   (S, MISES, ... , ELEMENT_ID, PART, SET_) are the element's, on each of its cells.

use super::frame_data::{Array, FrameData};
use super::vtk::{CellKind, Mesh, VtkSeries};
use crate::engine::Engine;
use crate::error::Error;
use crate::model::{BeamShape, ElementType, Model, Property};
use std::path::Path;

/// Sides of the polygon a circular section is drawn as.
pub const CIRCLE_SIDES: usize = 32;

/// A section drawn as cells: vertices (x1, x2) from the section origin, quadrilaterals and
/// triangles ordered counter-clockwise in (x1, x2) (their normal n1 x n2 = t).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SectionCells {
    pub vertices: Vec<[f64; 2]>,
    pub quads: Vec<[usize; 4]>,
    pub triangles: Vec<[usize; 3]>,
}

impl SectionCells {
    /// The area of the cells (shoelace formula).
    pub fn area(&self) -> f64 {
        let v = &self.vertices;
        let polygon = |ids: &[usize]| -> f64 {
            let n = ids.len();
            0.5 * (0..n)
                .map(|k| {
                    let (a, b) = (v[ids[k]], v[ids[(k + 1) % n]]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum::<f64>()
        };
        self.quads.iter().map(|q| polygon(q)).sum::<f64>()
            + self.triangles.iter().map(|t| polygon(t)).sum::<f64>()
    }

    fn rectangle(&mut self, x1: [f64; 2], x2: [f64; 2]) {
        let k = self.vertices.len();
        self.vertices.extend([
            [x1[0], x2[0]],
            [x1[1], x2[0]],
            [x1[1], x2[1]],
            [x1[0], x2[1]],
        ]);
        self.quads.push([k, k + 1, k + 2, k + 3]);
    }
}

/// The cells of a `*Beam Section` shape.
pub fn section_cells(shape: &BeamShape) -> SectionCells {
    let mut s = SectionCells::default();
    match *shape {
        BeamShape::Rect { a, b } => s.rectangle([-0.5 * a, 0.5 * a], [-0.5 * b, 0.5 * b]),
        BeamShape::I {
            l,
            h,
            b1,
            b2,
            t1,
            t2,
            t3,
        } => {
            let (bottom, top) = (-l, h - l);
            s.rectangle([-0.5 * b1, 0.5 * b1], [bottom, bottom + t1]);
            s.rectangle([-0.5 * t3, 0.5 * t3], [bottom + t1, top - t2]);
            s.rectangle([-0.5 * b2, 0.5 * b2], [top - t2, top]);
        }
        BeamShape::Circ { r } => {
            s.vertices.push([0.0, 0.0]);
            for k in 0..CIRCLE_SIDES {
                let phi = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SIDES as f64;
                s.vertices.push([r * phi.cos(), r * phi.sin()]);
            }
            for k in 0..CIRCLE_SIDES {
                s.triangles.push([0, 1 + k, 1 + (k + 1) % CIRCLE_SIDES]);
            }
        }
    }
    s
}

/// The solids of a model's beams: the VTK mesh and, per vertex, its node and reference
/// offset from it; per cell, its element.
#[derive(Clone, Debug, Default)]
pub struct ProfileMesh {
    pub mesh: Mesh,
    pub vertex_node: Vec<usize>,
    pub vertex_offset: Vec<[f64; 3]>,
    pub cell_element: Vec<usize>,
}

impl ProfileMesh {
    /// Every B21/B31 element of `model` with a `*Beam Section`, on `engine`'s reference
    /// coordinates, tagged with the part and sets `frames` (the frames' mesh) gives it.
    pub fn of(engine: &Engine, model: &Model, frames: &Mesh) -> Result<ProfileMesh, String> {
        let coordinates = &engine.mesh.coordinates;
        let mut p = ProfileMesh::default();
        let mut points = Vec::new();
        let mut node_ids = Vec::new();
        let mut cells: Vec<(CellKind, Vec<usize>, usize)> = Vec::new();
        for (e, element) in model.elements.iter().enumerate() {
            if !matches!(element.etype, ElementType::B21 | ElementType::B31) {
                continue;
            }
            let Some(Property::Beam { shape, n1, .. }) =
                element.property.map(|i| &model.properties[i])
            else {
                continue;
            };
            let ends = [
                engine.mesh.element_nodes(e)[0] as usize,
                engine.mesh.element_nodes(e)[1] as usize,
            ];
            let x = [coordinates[ends[0]], coordinates[ends[1]]];
            let frame = crate::element::beam::b31_geometry(&x, *n1)
                .map_err(|m| format!("beam element {}: {m}", element.label))?;
            let [_, n1, n2] = frame.rotation;
            let section = section_cells(shape);
            let first = points.len();
            let count = section.vertices.len();
            for (end, &node) in ends.iter().enumerate() {
                for v in &section.vertices {
                    let d = std::array::from_fn(|i| v[0] * n1[i] + v[1] * n2[i]);
                    points.push(std::array::from_fn(|i| x[end][i] + d[i]));
                    node_ids.push(engine.mesh.node_label[node]);
                    p.vertex_node.push(node);
                    p.vertex_offset.push(d);
                }
            }
            let (a, b) = (first, first + count);
            for q in &section.quads {
                // The base at end A, counter-clockwise about t: its normal points to end B.
                let c = [
                    a + q[0],
                    a + q[1],
                    a + q[2],
                    a + q[3],
                    b + q[0],
                    b + q[1],
                    b + q[2],
                    b + q[3],
                ];
                cells.push((CellKind::Hexahedron, c.to_vec(), e));
            }
            for t in &section.triangles {
                // VTK's wedge: the first triangle's normal points away from the second.
                let c = [a + t[0], a + t[2], a + t[1], b + t[0], b + t[2], b + t[1]];
                cells.push((CellKind::Wedge, c.to_vec(), e));
            }
        }
        let mut mesh = Mesh::new(points, node_ids);
        for (kind, nodes, e) in cells {
            mesh.push_cell(kind, &nodes, frames.element_ids[e]);
            p.cell_element.push(e);
        }
        let g = &frames.groups;
        if !g.is_empty() {
            mesh.groups.part_names = g.part_names.clone();
            mesh.groups.part = p.cell_element.iter().map(|&e| g.part[e]).collect();
            mesh.groups.sets = g
                .sets
                .iter()
                .map(|(name, flags)| {
                    let f = p.cell_element.iter().map(|&e| flags[e]).collect();
                    (name.clone(), f)
                })
                .collect();
            if !g.point_part.is_empty() {
                mesh.groups.point_part = p.vertex_node.iter().map(|&n| g.point_part[n]).collect();
            }
        }
        p.mesh = mesh;
        Ok(p)
    }

    /// The profiles' arrays from a frame's: point arrays per vertex from its node (U and
    /// U_DEFORMABLE with the section's turn, from `data`'s U and UR), cell arrays per cell
    /// from its element.
    pub fn arrays(
        &self,
        points: &[Array],
        cells: &[Array],
        data: &FrameData,
        structure: &[bool],
    ) -> (Vec<Array>, Vec<Array>) {
        let turn: Vec<[f64; 3]> = self
            .vertex_node
            .iter()
            .zip(&self.vertex_offset)
            .map(|(&n, d)| {
                let r = data.ur.get(n).copied().unwrap_or([0.0; 3]);
                let turned = rotate(r, *d);
                std::array::from_fn(|i| turned[i] - d[i])
            })
            .collect();
        let point_arrays = points
            .iter()
            .map(|(name, c, values)| {
                let rigid_turn = match *name {
                    "U" => Some(false),
                    "U_DEFORMABLE" => Some(true),
                    _ => None,
                };
                let mut out = Vec::with_capacity(self.vertex_node.len() * c);
                for (k, &n) in self.vertex_node.iter().enumerate() {
                    let node = &values[n * c..(n + 1) * c];
                    match rigid_turn {
                        Some(only_structure) if *c == 3 => {
                            let on = !only_structure || structure.get(n).copied().unwrap_or(true);
                            let t = if on { turn[k] } else { [0.0; 3] };
                            out.extend((0..3).map(|i| node[i] + t[i]));
                        }
                        _ => out.extend_from_slice(node),
                    }
                }
                (*name, *c, out)
            })
            .collect();
        let cell_arrays = cells
            .iter()
            .map(|(name, c, values)| {
                let mut out = Vec::with_capacity(self.cell_element.len() * c);
                for &e in &self.cell_element {
                    out.extend_from_slice(&values[e * c..(e + 1) * c]);
                }
                (*name, *c, out)
            })
            .collect();
        (point_arrays, cell_arrays)
    }
}

/// `v` turned by the rotation vector `r` (Rodrigues' formula).
pub fn rotate(r: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    use crate::geom::{cross, dot, norm, scale};
    let angle = norm(r);
    if angle == 0.0 {
        return v;
    }
    let k = scale(r, 1.0 / angle);
    let (s, c) = angle.sin_cos();
    let kxv = cross(k, v);
    let kv = dot(k, v) * (1.0 - c);
    std::array::from_fn(|i| v[i] * c + kxv[i] * s + k[i] * kv)
}

/// The profile frames of a run: `<job>_profiles_NNNNN.vtu` and `<job>_profiles.pvd`.
pub struct BeamProfiles {
    profile: ProfileMesh,
    series: VtkSeries,
}

impl BeamProfiles {
    /// Profiles of `model`'s beams beside the frames on `frames`; None without beams.
    pub fn create(
        dir: &Path,
        job: &str,
        engine: &Engine,
        model: &Model,
        frames: &Mesh,
    ) -> Result<Option<Self>, Error> {
        let profile = ProfileMesh::of(engine, model, frames)
            .map_err(|m| Error::io("drawing the beam profiles", super::other_error(m)))?;
        if profile.cell_element.is_empty() {
            return Ok(None);
        }
        let series = VtkSeries::new(dir, &format!("{job}_profiles"), profile.mesh.clone())?;
        Ok(Some(BeamProfiles { profile, series }))
    }

    /// Write the profiles of the frame whose arrays are `points` and `cells`.
    pub fn write_frame(
        &mut self,
        points: &[Array],
        cells: &[Array],
        data: &FrameData,
        structure: &[bool],
    ) -> Result<(), Error> {
        let (p, c) = self.profile.arrays(points, cells, data, structure);
        let (p, c) = (super::frame_data::fields(&p), super::frame_data::fields(&c));
        self.series.write_frame(data.time, &p, &c)?;
        Ok(())
    }

    pub fn flush(&mut self) -> Result<(), Error> {
        self.series.flush()
    }

    pub fn pvd_path(&self) -> std::path::PathBuf {
        self.series.pvd_path()
    }

    /// Continue after a restart point whose frames were `frames` (the main series'): one
    /// profile frame beside each (the run that wrote the point drew them too).
    pub fn resume(&mut self, job: &str, frames: &[(f64, String)]) -> Result<(), Error> {
        let listed = frames
            .iter()
            .enumerate()
            .map(|(k, (t, _))| (*t, format!("{job}_profiles_{k:05}.vtu")))
            .collect();
        self.series.resume(listed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::section::{properties, top_fibre};

    const RECT: BeamShape = BeamShape::Rect { a: 0.05, b: 0.12 };
    const RAIL: BeamShape = BeamShape::I {
        l: 0.08,
        h: 0.172,
        b1: 0.15,
        b2: 0.072,
        t1: 0.02,
        t2: 0.05,
        t3: 0.0165,
    };
    const CIRC: BeamShape = BeamShape::Circ { r: 0.012 };

    /// The inscribed polygon's share of the circle's area.
    fn polygon_share() -> f64 {
        let n = CIRCLE_SIDES as f64;
        n * (2.0 * std::f64::consts::PI / n).sin() / (2.0 * std::f64::consts::PI)
    }

    #[test]
    fn the_drawn_sections_have_the_sections_area_and_top_fibre() {
        for shape in [RECT, RAIL, CIRC] {
            let cells = section_cells(&shape);
            let area = properties(&shape, 0.3).unwrap().area;
            let expected = match shape {
                BeamShape::Circ { .. } => area * polygon_share(),
                _ => area,
            };
            let drawn = cells.area();
            assert!(
                (drawn - expected).abs() <= 1e-14 * area,
                "{shape:?}: {drawn} vs {expected}"
            );
            let top = cells.vertices.iter().map(|v| v[1]).fold(f64::MIN, f64::max);
            assert!(
                (top - top_fibre(&shape)).abs() <= 1e-15,
                "{shape:?}: top {top}"
            );
        }
        // The circle's polygon: 0.64 % below pi r^2, as the module says.
        assert!((1.0 - polygon_share() - 0.0064).abs() < 0.0001);
        let bottom = section_cells(&RAIL)
            .vertices
            .iter()
            .map(|v| v[1])
            .fold(f64::MAX, f64::min);
        assert_eq!(bottom, -0.08, "the I's origin is l above its bottom");
    }

    /// Volume of a hexahedron or wedge (tetrahedra from its first point; faces planar).
    fn volume(p: &[[f64; 3]]) -> f64 {
        use crate::geom::{cross, dot, sub};
        let tet = |a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]| {
            dot(sub(b, a), cross(sub(c, a), sub(d, a))) / 6.0
        };
        // Faces (outward for VTK's orders), split into triangles from their first vertex.
        let faces: &[&[usize]] = if p.len() == 8 {
            &[
                &[0, 3, 2, 1],
                &[4, 5, 6, 7],
                &[0, 1, 5, 4],
                &[1, 2, 6, 5],
                &[2, 3, 7, 6],
                &[3, 0, 4, 7],
            ]
        } else {
            &[
                &[0, 1, 2],
                &[3, 5, 4],
                &[0, 3, 4, 1],
                &[1, 4, 5, 2],
                &[2, 5, 3, 0],
            ]
        };
        let o = p[0];
        faces
            .iter()
            .map(|f| {
                (1..f.len() - 1)
                    .map(|k| tet(o, p[f[0]], p[f[k]], p[f[k + 1]]))
                    .sum::<f64>()
            })
            .sum()
    }

    #[test]
    fn swept_sections_fill_the_element_length_times_the_area_and_sit_at_the_offsets() {
        // Three oblique B31 beams, one per shape, 0.5 m long, n1 not normal to the axis.
        let deck = "*Node\n1, 0, 0, 0\n2, 0.3, 0.4, 0\n3, 1, 0, 0\n4, 1.3, 0.4, 0\n5, 2, 0, 0\n6, 2.3, 0.4, 0\n\
            *Element, type=B31, elset=R\n1, 1, 2\n*Element, type=B31, elset=I\n2, 3, 4\n\
            *Element, type=B31, elset=C\n3, 5, 6\n\
            *Material, name=STEEL\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n\
            *Beam Section, elset=R, material=STEEL, section=RECT\n0.05, 0.12\n0.2, 0.1, 1.\n\
            *Beam Section, elset=I, material=STEEL, section=I\n0.08, 0.172, 0.15, 0.072, 0.02, 0.05, 0.0165\n0.2, 0.1, 1.\n\
            *Beam Section, elset=C, material=STEEL, section=CIRC\n0.012\n0.2, 0.1, 1.\n";
        let model = crate::deck::reader::read_str(deck, "beams.inp").unwrap();
        let (engine, _) = crate::engine::prepare(&model).unwrap();
        let frames = super::super::observers::FrameObserver::mesh(&engine, &model);
        let p = ProfileMesh::of(&engine, &model, &frames).unwrap();
        assert_eq!(p.cell_element.len(), 1 + 3 + CIRCLE_SIDES);
        assert_eq!(p.mesh.groups.part_names, ["R", "I", "C"]);
        for (e, shape) in [RECT, RAIL, CIRC].iter().enumerate() {
            let area = properties(shape, 0.3).unwrap().area;
            let mut total = 0.0;
            let mut start = 0;
            for (c, &end) in p.mesh.offsets.iter().enumerate() {
                let ids = &p.mesh.connectivity[start..end];
                start = end;
                if p.cell_element[c] != e {
                    continue;
                }
                let pts: Vec<[f64; 3]> = ids.iter().map(|&i| p.mesh.points[i]).collect();
                let v = volume(&pts);
                assert!(v > 0.0, "element {e} cell {c}: volume {v} (inverted)");
                total += v;
            }
            let expected = match shape {
                BeamShape::Circ { .. } => area * polygon_share(),
                _ => area,
            } * 0.5;
            assert!(
                (total - expected).abs() <= 1e-12 * expected,
                "{shape:?}: {total} vs {expected}"
            );
            // The largest offset along n2 is the top fibre; every offset is normal to t.
            let geometry = crate::element::beam::b31_geometry(
                &[model.nodes[2 * e].x, model.nodes[2 * e + 1].x],
                [0.2, 0.1, 1.0],
            )
            .unwrap();
            let [t, _, n2] = geometry.rotation;
            let offsets: Vec<&[f64; 3]> = p
                .vertex_offset
                .iter()
                .zip(&p.vertex_node)
                .filter(|(_, &n)| n / 2 == e)
                .map(|(d, _)| d)
                .collect();
            let top = offsets
                .iter()
                .map(|d| crate::geom::dot(**d, n2))
                .fold(f64::MIN, f64::max);
            assert!((top - top_fibre(shape)).abs() <= 1e-15);
            assert!(offsets
                .iter()
                .all(|d| crate::geom::dot(**d, t).abs() <= 1e-15));
        }
    }

    #[test]
    fn rodrigues_turns_about_the_vector_by_its_length() {
        let q = std::f64::consts::FRAC_PI_2;
        let v = rotate([0.0, 0.0, q], [1.0, 0.0, 2.0]);
        assert!((v[0]).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15 && (v[2] - 2.0).abs() < 1e-15);
        let w = rotate([0.3, -0.2, 0.1], [0.4, 0.5, -0.6]);
        let n = |a: [f64; 3]| crate::geom::norm(a);
        assert!((n(w) - n([0.4, 0.5, -0.6])).abs() < 1e-15);
        assert_eq!(rotate([0.0; 3], [1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]);
    }
}
