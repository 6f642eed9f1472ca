//! A small typed builder of a [`Model`] for the mesh generators: node and element blocks,
//! named sets, surfaces, materials, sections and element properties, rigid bodies, contact,
//! MPCs, amplitudes and steps.
//!
//! It fills the model the way the reader fills it from the equivalent deck, so that
//! `deck::writer` writes it and `deck::read` reads it back to the same model:
//! - nodes and elements are labelled 1, 2, ... in creation order;
//! - sets and surfaces are keyed by their upper-case name, members sorted without
//!   duplicates; adding to a set extends it, as a repeated `*Nset` does;
//! - contact pairs are named as the reader names a cpset's lines (`<cpset>` for one line,
//!   `<cpset>-1` ... for several);
//! - a new step starts with what the previous one leaves in force (boundaries, loads,
//!   output requests, bolt loads), as ABAQUS carries them over; the generator replaces what
//!   the step changes.
//!
//! Names are the generator's own, so a name it has not defined is a bug in the generator:
//! lookups record it and [`ModelBuilder::finish`] reports every one.

use crate::deck::reader::ENERGY_OUTPUT_VARIABLES;
use crate::model::*;
use std::collections::{BTreeMap, HashMap};

/// Upper-case key of a name, as the reader files sets, surfaces and amplitudes.
fn key(name: &str) -> String {
    name.trim().to_ascii_uppercase()
}

fn add_members(
    map: &mut BTreeMap<String, NamedSet>,
    name: &str,
    members: impl IntoIterator<Item = usize>,
) {
    let set = map.entry(key(name)).or_insert_with(|| NamedSet {
        name: name.to_string(),
        members: Vec::new(),
    });
    set.members.extend(members);
    set.members.sort_unstable();
    set.members.dedup();
}

#[derive(Default)]
pub struct ModelBuilder {
    model: Model,
    /// cpset key -> names of its contact pairs.
    cpsets: HashMap<String, Vec<String>>,
    errors: Vec<String>,
}

impl ModelBuilder {
    pub fn new(heading: &str) -> Self {
        let mut b = ModelBuilder::default();
        b.model.heading = heading.to_string();
        b
    }

    /// The model, or every undefined name the generator used.
    pub fn finish(self) -> Result<Model, String> {
        if self.errors.is_empty() {
            Ok(self.model)
        } else {
            Err(self.errors.join("; "))
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model being built, for a field no builder call sets.
    pub fn model_mut(&mut self) -> &mut Model {
        &mut self.model
    }

    // ----- geometry -----

    /// Nodes at the points; returns their indices.
    pub fn nodes(&mut self, points: impl IntoIterator<Item = [f64; 3]>) -> Vec<usize> {
        points.into_iter().map(|x| self.node(x)).collect()
    }

    pub fn node(&mut self, x: [f64; 3]) -> usize {
        let index = self.model.nodes.len();
        self.model.nodes.push(Node {
            label: index as u64 + 1,
            instance: None,
            x,
        });
        index
    }

    /// Elements of one type (connectivity by node index) added to the element set `elset`;
    /// returns their indices.
    pub fn elements<C: AsRef<[usize]>>(
        &mut self,
        etype: ElementType,
        elset: &str,
        connectivity: impl IntoIterator<Item = C>,
    ) -> Vec<usize> {
        let first = self.model.elements.len();
        for nodes in connectivity {
            let index = self.model.elements.len();
            self.model.elements.push(Element {
                label: index as u64 + 1,
                instance: None,
                etype,
                nodes: nodes.as_ref().to_vec(),
                property: None,
                origin: Origin::default(),
            });
        }
        let added: Vec<usize> = (first..self.model.elements.len()).collect();
        add_members(&mut self.model.elsets, elset, added.iter().copied());
        added
    }

    pub fn nset(&mut self, name: &str, nodes: impl IntoIterator<Item = usize>) {
        add_members(&mut self.model.nsets, name, nodes);
    }

    pub fn elset(&mut self, name: &str, elements: impl IntoIterator<Item = usize>) {
        add_members(&mut self.model.elsets, name, elements);
    }

    fn members(&mut self, nodes: bool, name: &str) -> Vec<usize> {
        let sets = if nodes {
            &self.model.nsets
        } else {
            &self.model.elsets
        };
        match sets.get(&key(name)) {
            Some(s) => s.members.clone(),
            None => {
                let what = if nodes { "node" } else { "element" };
                self.errors.push(format!("undefined {what} set '{name}'"));
                Vec::new()
            }
        }
    }

    /// The display name of a set (as output requests keep it).
    fn set_name(&mut self, nodes: bool, name: &str) -> String {
        let sets = if nodes {
            &self.model.nsets
        } else {
            &self.model.elsets
        };
        match sets.get(&key(name)) {
            Some(s) => s.name.clone(),
            None => {
                self.errors.push(format!("undefined set '{name}'"));
                name.to_string()
            }
        }
    }

    /// An element-based surface: face `face` (1..6 for S1..S6, 1 = SPOS and 2 = SNEG for
    /// beams and rigid elements) of every element of `elset`; adds to the surface if it
    /// exists.
    pub fn element_surface(&mut self, name: &str, elset: &str, face: u8) {
        let faces: Vec<(usize, u8)> = self
            .members(false, elset)
            .into_iter()
            .map(|e| (e, face))
            .collect();
        let s = self
            .model
            .surfaces
            .entry(key(name))
            .or_insert_with(|| Surface {
                name: name.to_string(),
                kind: SurfaceKind::Element(Vec::new()),
                origin: Origin::default(),
            });
        match &mut s.kind {
            SurfaceKind::Element(all) => {
                all.extend(faces);
                all.sort_unstable();
                all.dedup();
            }
            SurfaceKind::Node(_) => self.errors.push(format!(
                "surface '{name}' is node-based: no faces can be added"
            )),
        }
    }

    /// An element-based surface from explicit (element, face) pairs (faces as in
    /// [`ModelBuilder::element_surface`]); adds to the surface if it exists.
    pub fn face_surface(&mut self, name: &str, faces: impl IntoIterator<Item = (usize, u8)>) {
        let faces: Vec<(usize, u8)> = faces.into_iter().collect();
        let s = self
            .model
            .surfaces
            .entry(key(name))
            .or_insert_with(|| Surface {
                name: name.to_string(),
                kind: SurfaceKind::Element(Vec::new()),
                origin: Origin::default(),
            });
        match &mut s.kind {
            SurfaceKind::Element(all) => {
                all.extend(faces);
                all.sort_unstable();
                all.dedup();
            }
            SurfaceKind::Node(_) => self.errors.push(format!(
                "surface '{name}' is node-based: no faces can be added"
            )),
        }
    }

    /// A node-based surface (`*Surface, type=NODE`), e.g. the nodes a `*Coupling` binds.
    pub fn node_surface(&mut self, name: &str, nodes: impl IntoIterator<Item = usize>) {
        let mut nodes: Vec<usize> = nodes.into_iter().collect();
        nodes.sort_unstable();
        nodes.dedup();
        self.model.surfaces.insert(
            key(name),
            Surface {
                name: name.to_string(),
                kind: SurfaceKind::Node(nodes),
                origin: Origin::default(),
            },
        );
    }

    // ----- materials and element properties -----

    /// An isotropic elastic material; returns its index.
    pub fn material(
        &mut self,
        name: &str,
        density: f64,
        young: f64,
        poisson: f64,
        plasticity: Option<Plasticity>,
    ) -> usize {
        self.model.materials.push(Material {
            name: name.to_string(),
            density: Some(density),
            elastic: Some(Elastic { young, poisson }),
            damping_alpha: 0.0,
            plasticity,
            origin: Origin::default(),
        });
        self.model.materials.len() - 1
    }

    /// The material of that name (case-insensitive).
    pub fn material_index(&mut self, name: &str) -> usize {
        match self
            .model
            .materials
            .iter()
            .position(|m| key(&m.name) == key(name))
        {
            Some(i) => i,
            None => {
                self.errors.push(format!("undefined material '{name}'"));
                0
            }
        }
    }

    /// Give `property` (a section, spring, mass, ...) to every element of `elset`, as
    /// `*Solid Section, elset=` and its kin do.
    pub fn property(&mut self, elset: &str, property: Property) {
        let index = self.model.properties.len();
        for e in self.members(false, elset) {
            let el = &mut self.model.elements[e];
            if el.property.is_some() {
                self.errors.push(format!(
                    "element {} of '{elset}' already has a property",
                    el.label
                ));
            }
            el.property = Some(index);
        }
        self.model.properties.push(property);
    }

    /// A rigid body on `ref_node`: the nodes of the elements of `elset` and the nodes of
    /// `tie_nset`.
    pub fn rigid_body(&mut self, ref_node: usize, elset: Option<&str>, tie_nset: Option<&str>) {
        let elements = elset.map_or_else(Vec::new, |s| self.members(false, s));
        let mut nodes: Vec<usize> = elements
            .iter()
            .flat_map(|&e| self.model.elements[e].nodes.clone())
            .collect();
        if let Some(s) = tie_nset {
            nodes.extend(self.members(true, s));
        }
        nodes.sort_unstable();
        nodes.dedup();
        nodes.retain(|&n| n != ref_node);
        self.model.rigid_bodies.push(RigidBody {
            ref_node,
            nodes,
            elements,
            origin: Origin::default(),
        });
    }

    pub fn mpc(&mut self, kind: MpcKind, slave: usize, master: usize) {
        self.model.mpcs.push(Mpc {
            kind,
            slave,
            master,
            origin: Origin::default(),
        });
    }

    /// `*Tie, name=, adjust=` binding the slave surface's nodes to the master surface.
    pub fn tie(
        &mut self,
        name: &str,
        slave: &str,
        master: &str,
        adjust: bool,
        tolerance: Option<f64>,
    ) {
        for s in [slave, master] {
            if !self.model.surfaces.contains_key(&key(s)) {
                self.errors.push(format!("undefined surface '{s}'"));
            }
        }
        self.model.ties.push(Tie {
            name: name.to_string(),
            slave: key(slave),
            master: key(master),
            position_tolerance: tolerance,
            adjust,
            origin: Origin::default(),
        });
    }

    /// `*Coupling, constraint name=, ref node=, surface=` with `*Kinematic` on all dofs.
    pub fn coupling(&mut self, name: &str, ref_node: usize, surface: &str) {
        if !self.model.surfaces.contains_key(&key(surface)) {
            self.errors.push(format!("undefined surface '{surface}'"));
        }
        self.model.couplings.push(Coupling {
            name: name.to_string(),
            ref_node,
            surface: key(surface),
            dofs: vec![1, 2, 3, 4, 5, 6],
            origin: Origin::default(),
        });
    }

    // ----- contact -----

    pub fn interaction(&mut self, name: &str, friction: f64, behavior: PressureOverclosure) {
        self.model.interactions.push(SurfaceInteraction {
            name: name.to_string(),
            friction,
            behavior,
            rail_surface: Default::default(),
            contact_point: Default::default(),
            origin: Origin::default(),
        });
    }

    /// `*Contact Pair, interaction=, cpset=` with one (slave, master) surface pair a line.
    pub fn contact_pairs(&mut self, cpset: &str, interaction: &str, pairs: &[(&str, &str)]) {
        let Some(i) = self
            .model
            .interactions
            .iter()
            .position(|x| key(&x.name) == key(interaction))
        else {
            self.errors
                .push(format!("undefined surface interaction '{interaction}'"));
            return;
        };
        for (n, (slave, master)) in pairs.iter().enumerate() {
            for s in [slave, master] {
                if !self.model.surfaces.contains_key(&key(s)) {
                    self.errors.push(format!("undefined surface '{s}'"));
                }
            }
            let name = if pairs.len() > 1 {
                format!("{cpset}-{}", n + 1)
            } else {
                cpset.to_string()
            };
            self.cpsets
                .entry(key(cpset))
                .or_default()
                .push(name.clone());
            self.model.contact_pairs.push(ContactPair {
                name,
                interaction: i,
                slave: key(slave),
                master: key(master),
                penalty_scale: 1.0,
                origin: Origin::default(),
            });
        }
    }

    /// The pair names of a cpset.
    pub fn cpset(&mut self, name: &str) -> Vec<String> {
        match self.cpsets.get(&key(name)) {
            Some(p) => p.clone(),
            None => {
                self.errors.push(format!("undefined cpset '{name}'"));
                Vec::new()
            }
        }
    }

    /// A rail irregularity on the pairs of a cpset.
    pub fn irregularity(&mut self, cpset: &str, profile: IrregularityProfile) {
        let pairs = self.cpset(cpset);
        self.model.irregularities.push(RailIrregularity {
            pairs,
            profile,
            origin: Origin::default(),
        });
    }

    /// A rail irregularity on the named contact pairs.
    pub fn irregularity_on(&mut self, pairs: &[String], profile: IrregularityProfile) {
        self.model.irregularities.push(RailIrregularity {
            pairs: pairs.to_vec(),
            profile,
            origin: Origin::default(),
        });
    }

    // ----- history -----

    pub fn amplitude(
        &mut self,
        name: &str,
        definition: AmplitudeDefinition,
        total_time: bool,
        points: Vec<(f64, f64)>,
    ) {
        self.model.amplitudes.insert(
            key(name),
            Amplitude {
                name: name.to_string(),
                definition,
                total_time,
                points,
                origin: Origin::default(),
            },
        );
    }

    fn amplitude_key(&mut self, name: Option<&str>) -> Option<String> {
        let k = key(name?);
        if !self.model.amplitudes.contains_key(&k) {
            self.errors.push(format!("undefined amplitude '{k}'"));
        }
        Some(k)
    }

    /// One `*Boundary` data line on a node set: dofs `first..=last` prescribed to `value`.
    pub fn boundary(
        &mut self,
        nset: &str,
        (first_dof, last_dof): (u8, u8),
        value: f64,
        kind: BoundaryKind,
        amplitude: Option<&str>,
    ) -> Boundary {
        Boundary {
            nodes: self.members(true, nset),
            first_dof,
            last_dof,
            value,
            kind,
            amplitude: self.amplitude_key(amplitude),
            origin: Origin::default(),
        }
    }

    /// A model-level (every step) zero displacement boundary.
    pub fn fix(&mut self, nset: &str, dofs: (u8, u8)) {
        let b = self.boundary(nset, dofs, 0.0, BoundaryKind::Displacement, None);
        self.model.boundaries.push(b);
    }

    /// One `*Cload` data line on a node set.
    pub fn cload(&mut self, nset: &str, dof: u8, magnitude: f64, amplitude: Option<&str>) -> Cload {
        Cload {
            nodes: self.members(true, nset),
            dof,
            magnitude,
            amplitude: self.amplitude_key(amplitude),
            origin: Origin::default(),
        }
    }

    /// `*Node Output[, nset=]` (`None`: every node).
    pub fn node_output(
        &mut self,
        nset: Option<&str>,
        variables: &[&str],
        reduce: Option<Reduce>,
    ) -> OutputRequest {
        self.request(true, nset, variables, reduce)
    }

    /// `*Element Output[, elset=]` (`None`: every element).
    pub fn element_output(
        &mut self,
        elset: Option<&str>,
        variables: &[&str],
        reduce: Option<Reduce>,
    ) -> OutputRequest {
        self.request(false, elset, variables, reduce)
    }

    fn request(
        &mut self,
        nodes: bool,
        set: Option<&str>,
        variables: &[&str],
        reduce: Option<Reduce>,
    ) -> OutputRequest {
        let (set, members) = match set {
            Some(s) => (Some(self.set_name(nodes, s)), self.members(nodes, s)),
            None if nodes => (None, (0..self.model.nodes.len()).collect()),
            None => (None, (0..self.model.elements.len()).collect()),
        };
        OutputRequest {
            set,
            members,
            variables: variables.iter().map(|v| v.to_string()).collect(),
            reduce,
            origin: Origin::default(),
        }
    }

    /// `*Contact Output, cpset=`.
    pub fn contact_output(&mut self, cpset: &str, variables: &[&str]) -> ContactRequest {
        ContactRequest {
            pairs: self.cpset(cpset),
            variables: variables.iter().map(|v| v.to_string()).collect(),
            origin: Origin::default(),
        }
    }

    /// Every whole-model energy, as a bare `*Energy Output`.
    pub fn all_energies() -> Vec<String> {
        ENERGY_OUTPUT_VARIABLES
            .iter()
            .map(|v| v.to_string())
            .collect()
    }

    /// A `*Dynamic, Explicit` step of `time_period`, holding what the last step added
    /// leaves in force; add it with [`ModelBuilder::add_step`].
    pub fn explicit_step(&self, name: &str, time_period: f64) -> Step {
        let last = self.model.steps.last();
        Step {
            name: name.to_string(),
            description: String::new(),
            explicit: ExplicitStep {
                time_period,
                fixed_increment: None,
                bulk_viscosity: (0.06, 1.2),
                max_increment: None,
            },
            frequency: None,
            nlgeom: false,
            boundaries: last.map_or_else(Vec::new, |s| s.boundaries.clone()),
            cloads: last.map_or_else(Vec::new, |s| s.cloads.clone()),
            dloads: last.map_or_else(Vec::new, |s| s.dloads.clone()),
            field_outputs: last.map_or_else(Vec::new, |s| s.field_outputs.clone()),
            history_outputs: last.map_or_else(Vec::new, |s| s.history_outputs.clone()),
            bolt_loads: last.map_or_else(Vec::new, |s| s.bolt_loads.clone()),
            global_damping: last.map_or(0.0, |s| s.global_damping),
            restart: last.map_or_else(Default::default, |s| s.restart),
            mass_scaling: last.map_or_else(Vec::new, |s| s.mass_scaling.clone()),
            origin: Origin::default(),
        }
    }

    pub fn add_step(&mut self, step: Step) {
        self.model.steps.push(step);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_sort_and_extend_and_undefined_names_are_reported() {
        let mut b = ModelBuilder::new("t");
        let n = b.nodes([[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
        assert_eq!(b.model().nodes[2].label, 3);
        b.nset("Ends", [n[2], n[0]]);
        b.nset("ends", [n[0], n[1]]);
        assert_eq!(b.model().nsets["ENDS"].members, vec![0, 1, 2]);
        assert_eq!(b.model().nsets["ENDS"].name, "Ends");
        let e = b.elements(ElementType::B21, "BEAMS", [[n[0], n[1]], [n[1], n[2]]]);
        assert_eq!(e, vec![0, 1]);
        assert_eq!(b.model().elements[1].label, 2);
        b.boundary("NOWHERE", (1, 1), 0.0, BoundaryKind::Displacement, None);
        b.contact_pairs("C", "NONE", &[]);
        let err = b.finish().unwrap_err();
        assert!(err.contains("undefined node set 'NOWHERE'"), "{err}");
        assert!(
            err.contains("undefined surface interaction 'NONE'"),
            "{err}"
        );
    }

    #[test]
    fn pairs_are_named_as_the_reader_names_cpset_lines() {
        let mut b = ModelBuilder::new("t");
        let n = b.nodes([[0.0; 3], [1.0, 0.0, 0.0]]);
        b.elements(ElementType::R2D2, "R", [[n[0], n[1]]]);
        b.element_surface("A", "R", 1);
        b.element_surface("B", "R", 2);
        b.interaction(
            "I",
            0.0,
            PressureOverclosure::Hard {
                no_separation: false,
            },
        );
        b.contact_pairs("ONE", "I", &[("A", "B")]);
        b.contact_pairs("TWO", "I", &[("A", "B"), ("B", "A")]);
        assert_eq!(b.cpset("one"), vec!["ONE"]);
        assert_eq!(b.cpset("TWO"), vec!["TWO-1", "TWO-2"]);
        let m = b.finish().unwrap();
        assert_eq!(m.contact_pairs[2].slave, "B");
    }
}
