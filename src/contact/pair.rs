//! Pair configuration: each `*Contact Pair` of the Model built once into what the kernels
//! read (law, friction coefficient, rail irregularities, slave points, master facets, the
//! wheel a surface is, the capture distance of the search, the kernel that evaluates it).
//! Immutable after [`ContactSet::build`]; what evolves is in `state::ContactState`, what can
//! be rebuilt in `search::ContactCache`.
//!
//! Surfaces:
//! - Slave points are the nodes of the slave surface (B21 faces: moved to the named fibre,
//!   SPOS the top fibre `section::top_fibre` along the section's 2-direction n2 = t x n1,
//!   SNEG the bottom fibre along -n2).
//! - Master facets: CPS4R edges (outward by `geometry::outward_edge_nodes`), R2D2 lines
//!   (SPOS: left normal of node1->node2, SNEG reversed), B21 lines moved to the named fibre,
//!   as the slave; in 3D C3D8(R) faces (`geometry::outward_hex_face_nodes`) and R3D4 (SPOS
//!   right-hand normal, SNEG reversed).
//! - A wheel: a 2D surface whose facet nodes all belong to one rigid body and lie on a circle
//!   about its reference node (relative spread below 1e-6; at least 3 nodes, or, as the slave
//!   of a pair, the single diameter line of the source deck). As master the node-to-surface
//!   kernel uses the exact circle; as slave the pair is evaluated by `wheel_rail_2d`.
//! - Rail irregularity: the profiles of `*Rail Irregularity` that name the pair (or none),
//!   summed: the rail-top elevation r(x) (`contact::irregularity`, negative = rail below
//!   nominal) at the contact point's current x, so the effective gap is gap - r(x).
//!
//! The kernel of a pair is its [`ContactKernel`]: a new kind of contact is one kernel file,
//! one variant here (with its detection in `build_pair`) and one arm in each of
//! `coupling`'s two dispatches (evaluation and initial overclosures).

use super::geometry::{
    self, beam_fibre, hex_volume, norm, polygon_area, quad_area, sub, xy, Facet, SlavePoint, Wheel,
};
use super::laws::{self, bulk_modulus, Law};
use super::rail_surface::SurfaceScheme;
use super::wheel_rail_3d::{ContactSearch, HeightStep};
use super::wheel_rail_3d_pair::{self as wr3d, RailFace, WheelRail3d};
use super::{irregularity, laws::penalty_stiffness};
use crate::element::section;
use crate::error::DeckError;
use crate::model::{
    ContactPair, ContactPointSearch, ElementType, IrregularityProfile, Model, Origin,
    PressureOverclosure, Property, RailSurface, SurfaceInteraction, SurfaceKind,
};

const KEYWORD: &str = "*Contact Pair";
/// Relative spread of the radii below which a rigid surface is an exact circle.
const CIRCLE_TOLERANCE: f64 = 1e-6;

/// Which kernel evaluates a pair, with the data only that kind needs.
#[derive(Clone, Debug)]
pub(super) enum ContactKernel {
    /// Every slave point against the master facets or a wheel master (`node_surface`).
    NodeSurface,
    /// A rigid wheel slave against a 2D rail polyline: one contact point (`wheel_rail_2d`).
    WheelRail2d(Wheel),
    /// A rigid wheel of revolution (R3D4 tread) on a solid rail's running surface
    /// (`wheel_rail_3d`, engine side `wheel_rail_3d_pair`).
    WheelRail3d(Box<WheelRail3d>),
}

/// One contact pair, ready for the kernels.
#[derive(Clone, Debug)]
pub(super) struct Pair {
    pub name: String,
    pub law: Law,
    pub no_separation: bool,
    pub mu: f64,
    pub profiles: Vec<IrregularityProfile>,
    /// Slave points; for a wheel slave the single point of the reference node.
    pub points: Vec<SlavePoint>,
    pub facets: Vec<Facet>,
    /// The master when it is a wheel (then searched as the exact circle, not by facets).
    pub master_wheel: Option<Wheel>,
    pub kernel: ContactKernel,
    /// Largest facet stiffness (0 on a rigid master).
    pub facet_k_max: f64,
    /// The master facets' nodes, sorted (empty on a wheel master).
    pub master_nodes: Vec<usize>,
    /// Capture distance of the search (see `search`).
    pub capture: f64,
}

/// The model's contact pairs, ready for the time loop.
#[derive(Clone, Debug, Default)]
pub struct ContactSet {
    pub(super) pairs: Vec<Pair>,
    pub(super) planar: bool,
}

impl ContactSet {
    /// From the model's contact pairs. Err (at the pair's origin) for unsupported
    /// combinations: faces of elements that cannot carry contact in this dimension, HARD
    /// between two rigid surfaces, a wheel against a wheel, TABULAR without an area.
    pub fn build(model: &Model, planar: bool) -> Result<ContactSet, DeckError> {
        let pairs = model
            .contact_pairs
            .iter()
            .map(|cp| build_pair(model, planar, cp))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ContactSet { pairs, planar })
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
}

impl Pair {
    /// The irregularity's elevation at x (negative below the nominal rail top).
    pub fn profile(&self, x: f64) -> f64 {
        self.profile_with_slope(x).0
    }

    /// The irregularity's elevation and its slope d/dx at x, summed over the profiles.
    pub fn profile_with_slope(&self, x: f64) -> (f64, f64) {
        self.profiles.iter().fold((0.0, 0.0), |(v, s), p| {
            let (pv, ps) = match p {
                IrregularityProfile::CosineDip {
                    depth,
                    wavelength,
                    start,
                } => (
                    irregularity::cosine_dip(x, *depth, *wavelength, *start),
                    irregularity::cosine_dip_slope(x, *depth, *wavelength, *start),
                ),
                IrregularityProfile::Table(t) => (
                    irregularity::table_profile(t, x),
                    irregularity::table_slope(t, x),
                ),
                IrregularityProfile::Joint {
                    depth,
                    length,
                    centre,
                } => (
                    irregularity::joint(x, *depth, *length, *centre),
                    irregularity::joint_slope(x, *depth, *length, *centre),
                ),
                // Geometric: the 3D kernel's `HeightStep`s, not a smooth profile.
                IrregularityProfile::Step { .. } => (0.0, 0.0),
            };
            (v + pv, s + ps)
        })
    }
}

// ---------- build ----------

/// Elastic constants and the property of an element, if it has a stiffness.
fn element_elastic(model: &Model, e: usize) -> Option<(f64, f64, &Property)> {
    let prop = model.properties.get(model.elements[e].property?)?;
    let material = match prop {
        Property::Solid { material, .. } | Property::Beam { material, .. } => *material,
        _ => return None,
    };
    let el = model.materials.get(material)?.elastic?;
    Some((el.young, el.poisson, prop))
}

/// A face of a surface with its geometry and stiffness.
struct Face {
    facet: Facet,
    /// True on a B21 element (the slave point is moved to its fibre).
    beam: bool,
}

struct Builder<'a> {
    model: &'a Model,
    planar: bool,
    scale: f64,
    origin: &'a Origin,
}

impl Builder<'_> {
    fn error(&self, message: String) -> DeckError {
        DeckError::new(self.origin.clone(), Some(KEYWORD), message)
    }

    fn x(&self, n: usize) -> [f64; 3] {
        self.model.nodes[n].x
    }

    /// One element face as an oriented facet.
    fn face(&self, e: usize, face: u8) -> Result<Face, DeckError> {
        let el = &self.model.elements[e];
        let name = self.model.element_name(e);
        let bad = |what: &str| {
            self.error(format!(
                "element {name} ({}) face {face}: {what}",
                el.etype.name()
            ))
        };
        let elastic = element_elastic(self.model, e);
        let spos = face == 1;
        let two = |a: usize, b: usize| [a, b, 0, 0];
        match (el.etype, self.planar) {
            (ElementType::CPS4R, true) => {
                let x4: [[f64; 2]; 4] = std::array::from_fn(|i| xy(self.x(el.nodes[i])));
                let [i, j] = geometry::outward_edge_nodes(&x4, face as usize - 1)
                    .ok_or_else(|| bad("unknown edge or zero-area element"))?;
                let (a, b) = (el.nodes[i], el.nodes[j]);
                let thickness = match elastic {
                    Some((_, _, Property::Solid { thickness, .. })) => *thickness,
                    _ => 1.0,
                };
                let area = norm(sub(self.x(b), self.x(a))) * thickness;
                let xs: Vec<[f64; 3]> = el.nodes.iter().map(|&n| self.x(n)).collect();
                let volume = polygon_area(&xs) * thickness;
                let k = elastic.map_or(0.0, |(young, nu, _)| {
                    penalty_stiffness(bulk_modulus(young, nu), area, volume, self.scale)
                });
                Ok(Face {
                    facet: Facet {
                        nodes: two(a, b),
                        count: 2,
                        offset: 0.0,
                        k,
                        area,
                    },
                    beam: false,
                })
            }
            (ElementType::R2D2, true) => {
                let (a, b) = (el.nodes[0], el.nodes[1]);
                let (a, b) = if spos { (a, b) } else { (b, a) };
                Ok(Face {
                    facet: Facet {
                        nodes: two(a, b),
                        count: 2,
                        offset: 0.0,
                        k: 0.0,
                        area: norm(sub(self.x(b), self.x(a))),
                    },
                    beam: false,
                })
            }
            (ElementType::B21, true) => {
                let Some((young, nu, Property::Beam { shape, n1, .. })) = elastic else {
                    return Err(bad("a beam without an elastic material"));
                };
                if n1[2].abs() < 0.5 {
                    return Err(bad("a planar beam's n1 must be along -z or +z"));
                }
                // n2 = t x n1 is the left normal of node1->node2 when n1 = -z.
                let left_is_n2 = n1[2] < 0.0;
                let (a, b) = (el.nodes[0], el.nodes[1]);
                let (a, b) = if spos == left_is_n2 { (a, b) } else { (b, a) };
                let (offset, width) = beam_fibre(shape, spos);
                let length = norm(sub(self.x(b), self.x(a)));
                let props = section::properties(shape, nu).map_err(|m| bad(&m))?;
                let k = if length > 0.0 {
                    laws::beam_penalty_stiffness(self.scale, young, props.area, length)
                } else {
                    0.0
                };
                Ok(Face {
                    facet: Facet {
                        nodes: two(a, b),
                        count: 2,
                        offset,
                        k,
                        area: length * width,
                    },
                    beam: true,
                })
            }
            (ElementType::C3D8R | ElementType::C3D8, false) => {
                let ids = geometry::outward_hex_face_nodes(face as usize - 1)
                    .ok_or_else(|| bad("unknown face"))?;
                let nodes = ids.map(|i| el.nodes[i]);
                let area = quad_area(&nodes.map(|n| self.x(n)));
                let xs: Vec<[f64; 3]> = el.nodes.iter().map(|&n| self.x(n)).collect();
                let volume = hex_volume(&xs);
                let k = elastic.map_or(0.0, |(young, nu, _)| {
                    penalty_stiffness(bulk_modulus(young, nu), area, volume, self.scale)
                });
                Ok(Face {
                    facet: Facet {
                        nodes,
                        count: 4,
                        offset: 0.0,
                        k,
                        area,
                    },
                    beam: false,
                })
            }
            (ElementType::R3D4, false) => {
                let n = &el.nodes;
                let nodes = if spos {
                    [n[0], n[1], n[2], n[3]]
                } else {
                    [n[0], n[3], n[2], n[1]]
                };
                Ok(Face {
                    facet: Facet {
                        nodes,
                        count: 4,
                        offset: 0.0,
                        k: 0.0,
                        area: quad_area(&nodes.map(|n| self.x(n))),
                    },
                    beam: false,
                })
            }
            (t, planar) => Err(bad(&format!(
                "contact on {} faces is not supported in a {} model",
                t.name(),
                if planar { "planar" } else { "3D" }
            ))),
        }
    }

    fn faces(&self, surface: &str) -> Result<Vec<Face>, DeckError> {
        let s = self
            .model
            .surfaces
            .get(surface)
            .ok_or_else(|| self.error(format!("undefined surface '{surface}'")))?;
        match &s.kind {
            SurfaceKind::Element(list) => list.iter().map(|&(e, f)| self.face(e, f)).collect(),
            SurfaceKind::Node(_) => Err(self.error(format!(
                "surface '{}' is node-based: a master surface must be element-based",
                s.name
            ))),
        }
    }

    /// Penalty stiffness a node-based slave node gets from the elements around it.
    fn node_stiffness(&self, nodes: &[usize]) -> Vec<f64> {
        let mut k = vec![0.0; nodes.len()];
        for (e, el) in self.model.elements.iter().enumerate() {
            let Some((young, nu, prop)) = element_elastic(self.model, e) else {
                continue;
            };
            let xs: Vec<[f64; 3]> = el.nodes.iter().map(|&n| self.x(n)).collect();
            let ke = match (el.etype, prop) {
                (ElementType::CPS4R, Property::Solid { thickness, .. }) => {
                    let a = polygon_area(&xs);
                    penalty_stiffness(
                        bulk_modulus(young, nu),
                        thickness * a.sqrt(),
                        a * thickness,
                        self.scale,
                    )
                }
                (ElementType::C3D8R | ElementType::C3D8, _) => {
                    let v = hex_volume(&xs);
                    penalty_stiffness(bulk_modulus(young, nu), v.powf(2.0 / 3.0), v, self.scale)
                }
                (ElementType::B21 | ElementType::B31, Property::Beam { shape, .. }) => {
                    let l = norm(sub(xs[1], xs[0]));
                    match section::properties(shape, nu) {
                        Ok(p) if l > 0.0 => {
                            laws::beam_penalty_stiffness(self.scale, young, p.area, l)
                        }
                        _ => 0.0,
                    }
                }
                _ => 0.0,
            };
            for &n in &el.nodes {
                if let Ok(i) = nodes.binary_search(&n) {
                    k[i] = f64::max(k[i], ke);
                }
            }
        }
        k
    }

    fn slave_points(&self, surface: &str) -> Result<Vec<SlavePoint>, DeckError> {
        let s = self
            .model
            .surfaces
            .get(surface)
            .ok_or_else(|| self.error(format!("undefined surface '{surface}'")))?;
        match &s.kind {
            SurfaceKind::Node(nodes) => {
                let mut nodes = nodes.clone();
                nodes.sort_unstable();
                nodes.dedup();
                let k = self.node_stiffness(&nodes);
                let pts = nodes
                    .iter()
                    .zip(k)
                    .map(|(&n, k)| SlavePoint {
                        k,
                        ..SlavePoint::at(n)
                    })
                    .collect();
                Ok(pts)
            }
            SurfaceKind::Element(_) => {
                let faces = self.faces(surface)?;
                let mut nodes: Vec<usize> = faces
                    .iter()
                    .flat_map(|f| f.facet.nodes[..f.facet.count].to_vec())
                    .collect();
                nodes.sort_unstable();
                nodes.dedup();
                let mut pts: Vec<SlavePoint> = nodes.iter().map(|&n| SlavePoint::at(n)).collect();
                for f in &faces {
                    let fc = &f.facet;
                    for &n in &fc.nodes[..fc.count] {
                        let Ok(i) = nodes.binary_search(&n) else {
                            continue;
                        };
                        let p = &mut pts[i];
                        p.k = p.k.max(fc.k);
                        p.area += fc.area / fc.count as f64;
                        if f.beam {
                            p.offset = p.offset.max(fc.offset);
                            if p.n_dirs < 2 {
                                p.dirs[p.n_dirs] = [fc.nodes[0], fc.nodes[1]];
                                p.n_dirs += 1;
                            }
                        }
                    }
                }
                Ok(pts)
            }
        }
    }

    /// The wheel a surface is, if it is one (see the module docs).
    fn wheel(&self, facets: &[Facet], slave: bool) -> Option<Wheel> {
        if !self.planar || facets.is_empty() {
            return None;
        }
        let mut nodes: Vec<usize> = facets
            .iter()
            .flat_map(|f| f.nodes[..f.count].to_vec())
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        let body = self
            .model
            .rigid_bodies
            .iter()
            .find(|b| nodes.iter().all(|n| b.nodes.contains(n)))?;
        let c = self.x(body.ref_node);
        let radii: Vec<f64> = nodes.iter().map(|&n| norm(sub(self.x(n), c))).collect();
        let (lo, hi) = radii
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(l, h), &r| (l.min(r), h.max(r)));
        let mean = radii.iter().sum::<f64>() / radii.len() as f64;
        let enough = nodes.len() >= 3 || (slave && nodes.len() == 2);
        (enough && mean > 0.0 && (hi - lo) <= CIRCLE_TOLERANCE * mean).then_some(Wheel {
            centre: body.ref_node,
            radius: mean,
            rim: nodes[0],
        })
    }
}

impl Builder<'_> {
    /// The rigid body whose R3D4 faces a 3D slave surface is, if it is one (a 3D wheel).
    fn rigid_r3d4_wheel(&self, surface: &str) -> Option<usize> {
        if self.planar {
            return None;
        }
        let SurfaceKind::Element(list) = &self.model.surfaces.get(surface)?.kind else {
            return None;
        };
        if list.is_empty()
            || list
                .iter()
                .any(|&(e, _)| self.model.elements[e].etype != ElementType::R3D4)
        {
            return None;
        }
        let first = self.model.elements[list[0].0].nodes[0];
        let body = self
            .model
            .rigid_bodies
            .iter()
            .position(|b| b.nodes.contains(&first))?;
        let members = &self.model.rigid_bodies[body].nodes;
        list.iter()
            .all(|&(e, _)| {
                self.model.elements[e]
                    .nodes
                    .iter()
                    .all(|n| members.contains(n))
            })
            .then_some(body)
    }

    /// A rigid R3D4 wheel (HERTZ) on a solid rail's running surface: the 3D wheel-rail pair
    /// (`wheel_rail_3d_pair`), or an error naming the pair and what is wrong.
    fn wheel_rail_3d_pair(
        &self,
        cp: &ContactPair,
        interaction: &SurfaceInteraction,
        body: usize,
        c_h: f64,
        profiles: Vec<IrregularityProfile>,
    ) -> Result<Pair, DeckError> {
        let m = self.model;
        let surface_name = |key: &str| {
            m.surfaces
                .get(key)
                .map_or(key.to_string(), |s| s.name.clone())
        };
        let slave = surface_name(&cp.slave);
        let rb = &m.rigid_bodies[body];
        let Some(SurfaceKind::Element(list)) = m.surfaces.get(&cp.slave).map(|s| &s.kind) else {
            return Err(self.error(format!("undefined surface '{}'", cp.slave)));
        };
        let mut nodes: Vec<usize> = list
            .iter()
            .flat_map(|&(e, _)| m.elements[e].nodes.clone())
            .filter(|&n| n != rb.ref_node)
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        let x = |n: usize| m.nodes[n].x;
        let (tread, axle, lateral, frame) = wr3d::wheel_geometry(x(rb.ref_node), &nodes, &x)
            .map_err(|why| {
                self.error(format!(
                    "pair '{}': the slave surface '{slave}' is a rigid body's R3D4 faces with \
                     HERTZ contact, a 3D wheel, but {why}",
                    cp.name
                ))
            })?;
        let master = surface_name(&cp.master);
        let bad_master = |why: String| {
            self.error(format!(
                "pair '{}': the master surface '{master}' of the 3D wheel '{slave}' must be \
                 the rail's running surface (C3D8R or C3D8 faces): {why}",
                cp.name
            ))
        };
        let Some(sk) = m.surfaces.get(&cp.master) else {
            return Err(self.error(format!("undefined surface '{}'", cp.master)));
        };
        let SurfaceKind::Element(faces) = &sk.kind else {
            return Err(bad_master("it is node-based".into()));
        };
        let mut rail = Vec::with_capacity(faces.len());
        for &(e, f) in faces {
            let el = &m.elements[e];
            let name = format!("element {} face S{f}", m.element_name(e));
            if !matches!(el.etype, ElementType::C3D8R | ElementType::C3D8) {
                return Err(bad_master(format!("{name} is {}", el.etype.name())));
            }
            let ids = geometry::outward_hex_face_nodes(f as usize - 1)
                .ok_or_else(|| bad_master(format!("{name}: unknown face")))?;
            rail.push(RailFace {
                section: el.property,
                nodes: ids.map(|i| el.nodes[i]),
                name,
            });
        }
        let scheme = match interaction.rail_surface {
            RailSurface::Hermite => SurfaceScheme::Hermite,
            RailSurface::Linear => SurfaceScheme::Linear,
        };
        let x0: Vec<[f64; 3]> = m.nodes.iter().map(|n| n.x).collect();
        let node_name = |n: usize| m.node_name(n);
        let grid = wr3d::rail_top_grid(&rail, &x, &node_name, &x0, scheme).map_err(bad_master)?;
        let steps = profiles
            .iter()
            .filter_map(|p| match p {
                IrregularityProfile::Step { z, rise } => Some(HeightStep { z: *z, rise: *rise }),
                _ => None,
            })
            .collect();
        let mut master_nodes: Vec<usize> = rail.iter().flat_map(|f| f.nodes).collect();
        master_nodes.sort_unstable();
        master_nodes.dedup();
        let mut pair3d = WheelRail3d::new(
            grid,
            tread,
            axle,
            lateral,
            rb.ref_node,
            frame,
            &x0,
            c_h,
            steps,
        )
        .map_err(|why| self.error(format!("pair '{}': {why}", cp.name)))?;
        pair3d.search = match interaction.contact_point {
            ContactPointSearch::Reference => ContactSearch::Reference,
            ContactPointSearch::Deformed => ContactSearch::Deformed,
        };
        Ok(Pair {
            name: cp.name.clone(),
            law: Law::Hertz(c_h),
            no_separation: false,
            mu: interaction.friction,
            profiles,
            points: vec![SlavePoint::at(rb.ref_node)],
            facets: Vec::new(),
            master_wheel: None,
            kernel: ContactKernel::WheelRail3d(Box::new(pair3d)),
            facet_k_max: 0.0,
            master_nodes,
            capture: 0.0,
        })
    }
}

fn build_pair(model: &Model, planar: bool, cp: &ContactPair) -> Result<Pair, DeckError> {
    let b = Builder {
        model,
        planar,
        scale: cp.penalty_scale,
        origin: &cp.origin,
    };
    let interaction = model.interactions.get(cp.interaction).ok_or_else(|| {
        b.error(format!(
            "pair '{}' names an undefined surface interaction",
            cp.name
        ))
    })?;
    let (law, no_separation) = match &interaction.behavior {
        PressureOverclosure::Hard { no_separation } => (Law::Hard, *no_separation),
        PressureOverclosure::Tabular {
            points,
            no_separation,
        } => (Law::Tabular(points.clone()), *no_separation),
        PressureOverclosure::Hertz { constant } => (Law::Hertz(*constant), false),
    };
    let profiles: Vec<IrregularityProfile> = model
        .irregularities
        .iter()
        .filter(|r| r.pairs.is_empty() || r.pairs.iter().any(|n| n.eq_ignore_ascii_case(&cp.name)))
        .map(|r| r.profile.clone())
        .collect();
    if let Law::Hertz(c_h) = law {
        if let Some(body) = b.rigid_r3d4_wheel(&cp.slave) {
            return b.wheel_rail_3d_pair(cp, interaction, body, c_h, profiles);
        }
    }
    if profiles
        .iter()
        .any(|p| matches!(p, IrregularityProfile::Step { .. }))
    {
        return Err(b.error(format!(
            "pair '{}': *Rail Irregularity, type=STEP is a geometric step of the rail top of the \
             3D wheel-rail contact (a rigid R3D4 wheel on C3D8R rail faces, HERTZ); this pair \
             is not one (name the 3D pairs with pair=)",
            cp.name
        )));
    }
    let facets: Vec<Facet> = b.faces(&cp.master)?.into_iter().map(|f| f.facet).collect();
    let master_wheel = b.wheel(&facets, false);
    let slave_is_elements = matches!(
        model.surfaces.get(&cp.slave).map(|s| &s.kind),
        Some(SurfaceKind::Element(_))
    );
    let slave_wheel = if slave_is_elements {
        let f: Vec<Facet> = b.faces(&cp.slave)?.into_iter().map(|f| f.facet).collect();
        b.wheel(&f, true)
    } else {
        None
    };
    let facet_k_max = facets.iter().map(|f| f.k).fold(0.0, f64::max);
    let points = match slave_wheel {
        Some(w) => {
            if master_wheel.is_some() {
                return Err(b.error(format!(
                    "pair '{}': contact between two rigid circles is not supported",
                    cp.name
                )));
            }
            vec![SlavePoint::at(w.centre)]
        }
        None => b.slave_points(&cp.slave)?,
    };
    let rigid_rigid = facet_k_max == 0.0 && points.iter().all(|p| p.k == 0.0) && !points.is_empty();
    if rigid_rigid && matches!(law, Law::Hard) {
        return Err(b.error(format!(
            "pair '{}': HARD contact between two rigid (or stiffness-less) surfaces has no \
             element stiffness for the penalty; use pressure-overclosure=HERTZ or TABULAR",
            cp.name
        )));
    }
    if matches!(law, Law::Tabular(_))
        && master_wheel.is_some()
        && points.iter().any(|p| p.area == 0.0)
    {
        return Err(b.error(format!(
            "pair '{}': TABULAR against a rigid wheel needs an element-based slave surface \
             (the pressure needs a tributary area)",
            cp.name
        )));
    }
    let mut master_nodes: Vec<usize> = if master_wheel.is_some() {
        Vec::new()
    } else {
        facets
            .iter()
            .flat_map(|f| f.nodes[..f.count].to_vec())
            .collect()
    };
    master_nodes.sort_unstable();
    master_nodes.dedup();
    let mean_size = if facets.is_empty() {
        0.0
    } else {
        facets
            .iter()
            .map(|f| f.size(|n| model.nodes[n].x))
            .sum::<f64>()
            / facets.len() as f64
    };
    // The wheel slave queries the grid at its centre: the capture must reach the rail.
    let capture = match slave_wheel {
        Some(w) => 1.05 * w.radius + mean_size,
        None => mean_size.max(1e-12),
    };
    Ok(Pair {
        name: cp.name.clone(),
        law,
        no_separation,
        mu: interaction.friction,
        profiles,
        points,
        facets,
        master_wheel,
        kernel: match slave_wheel {
            Some(w) => ContactKernel::WheelRail2d(w),
            None => ContactKernel::NodeSurface,
        },
        facet_k_max,
        master_nodes,
        capture,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{model, wheel_on_rail};

    #[test]
    fn rigid_against_rigid_hard_is_refused() {
        // A wheel over a rigid R2D2 rail with HARD: neither side has an element stiffness.
        let m = model(
            "*Node\n1, 0., 0.\n2, 1., 0.\n3, 0.5, -1.\n10, 0.5, 0.5\n11, 0.5, 0.1\n12, 0.5, 0.9\n\
             *Element, type=R2D2, elset=rail\n1, 1, 2\n*Element, type=R2D2, elset=rim\n2, 11, 12\n\
             *Rigid Body, ref node=3, elset=rail\n*Rigid Body, ref node=10, elset=rim\n\
             *Surface, type=ELEMENT, name=w\nrim, SPOS\n*Surface, type=ELEMENT, name=r\nrail, SPOS\n\
             *Surface Interaction, name=I\n*Surface Behavior, pressure-overclosure=HARD\n\
             *Contact Pair, interaction=I, mechanical constraint=PENALTY\nw, r\n",
        );
        let err = ContactSet::build(&m, true).unwrap_err();
        assert!(err.message.contains("HERTZ"), "{err}");
    }

    #[test]
    fn a_height_step_on_a_pair_that_is_not_a_3d_wheel_is_refused() {
        // The 2D wheel evaluates smooth profiles only; a STEP is the 3D kernel's geometry.
        // A JOINT is a smooth profile: accepted.
        let m = wheel_on_rail(0.0, "*Rail Irregularity, type=STEP\n0.4, 1e-4\n");
        let err = ContactSet::build(&m, true).unwrap_err();
        assert!(
            err.message.contains("type=STEP") && err.message.contains("'WR'"),
            "{err}"
        );
        let m = wheel_on_rail(0.0, "*Rail Irregularity, type=JOINT\n1e-4, 0.4, 0.5\n");
        let set = ContactSet::build(&m, true).unwrap();
        assert!((set.pairs[0].profile(0.5) + 1e-4).abs() < 1e-18);
    }
}
