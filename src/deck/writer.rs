//! Deck writer: a [`Model`] as a flat ABAQUS deck (no parts or instances) that
//! [`crate::deck::read`] reads back to the same model, origins and warnings aside.
//!
//! The deck is written in this order: `*Heading`, nodes and elements in index order (so the
//! indices survive), sets, sections and element properties in property order, rigid bodies,
//! surfaces, materials, interactions, contact pairs and controls, ties, couplings, MPCs,
//! pre-tension sections, rail irregularities, amplitudes, initial velocities, model-level
//! boundaries, then the steps.
//!
//! Rules:
//! - Numbers are written in Rust's shortest round-trip form (`{:?}`: `0.3`, `1e-5`,
//!   `210000000000.0`), so they read back bit for bit. Data lines hold at most 16 entries,
//!   tables four pairs a line.
//! - Labels: nodes and elements keep their labels when these are unique in the model. When
//!   instances make them collide, nodes outside any instance keep theirs and those of
//!   instance k (k = 1, 2, ... in the order of `Model::instances`) become k 10^d + label,
//!   10^d the smallest power of ten above every label (elements likewise, on their own): node
//!   17 of the second instance of a model whose labels stay below 1000 is written 2017.
//!   [`flattened`] is the model the written deck reads back to.
//! - A node, element or face list (of a boundary, a load, a section, an output request, a
//!   surface, ...) is written as the name of the set or surface that holds exactly it; a single
//!   node or element may go by label. A list that no set names cannot be written without
//!   adding a set, which would change the model: that is a [`WriteError`] naming the list.
//! - Contact pairs are written one `*Contact Pair` each with `cpset=<pair name>`, which gives
//!   the pair its name; consecutive pairs named `<C>-1` ... `<C>-n` with one interaction go
//!   back into cpset `<C>` with n data lines, as the reader names them.
//! - Steps replay the reader's propagation (`steps.rs`): a step writes only what changed,
//!   `op=NEW` when nothing less gives its lists back.
//! - Bolt loads are `*Bolt Load, elset=` when an element set holds exactly the bolt; a bolt
//!   the reader made of a `*Pre-tension Section` (named `pre-tension node <node>`) without
//!   such a set goes back the ABAQUS way: the section, `*Cload` on the node's dof 1,
//!   `*Boundary, fixed` to hold it.
//! - The Hertz constant of `pressure-overclosure=HERTZ` is written as the number the model
//!   holds (a `wheel radius=` is not recoverable from it); HARD is written explicitly.
//!
//! What a deck cannot say, so [`write`] refuses it (every model the reader makes is
//! written): a node, element or face list that no set, surface or single label gives; a
//! name that is empty, padded or holds a quote, or a heading line that is blank or starts
//! with `*`; a GRAV direction that dividing by its length changes; distributed loads in an
//! order that no `*Dload`-then-`*Dsload` split gives; a later step without bolt loads or
//! output requests of an earlier one (a deck can replace them, not remove them); a model
//! boundary with an amplitude.

mod steps;

use super::reader::key;
use crate::model::*;
use serde::Serialize;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::ops::Range;

/// Entries on a data line of labels or names (ABAQUS's limit for set data).
const PER_LINE: usize = 16;
/// (x, y) pairs on a table line (`*Amplitude`, `*Rail Irregularity`), as ABAQUS writes them.
const PAIRS_PER_LINE: usize = 4;
/// The prefix of the bolt loads the reader makes of a `*Pre-tension Section`.
const PRETENSION_PREFIX: &str = "pre-tension node ";

/// What the model holds that a deck cannot say without changing the model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WriteError(pub String);

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write the deck: {}", self.0)
    }
}

impl std::error::Error for WriteError {}

type Result<T> = std::result::Result<T, WriteError>;

fn fail<T>(message: impl Into<String>) -> Result<T> {
    Err(WriteError(message.into()))
}

/// The model as a flat deck.
pub fn write(model: &Model) -> Result<String> {
    write_with_comment(model, "")
}

/// The model as a flat deck, with `comment` written as `**` lines after the heading (the
/// generators put their parameters there).
pub fn write_with_comment(model: &Model, comment: &str) -> Result<String> {
    let mut w = Writer::new(model)?;
    w.heading(comment)?;
    w.geometry()?;
    w.properties()?;
    w.rigid_bodies()?;
    w.surfaces()?;
    w.materials()?;
    w.interactions()?;
    w.contact_pairs()?;
    w.constraints()?;
    w.pretension_sections()?;
    w.irregularities()?;
    w.amplitudes()?;
    w.initial_velocities()?;
    w.model_boundaries()?;
    w.steps()?;
    Ok(w.out)
}

/// The model that the written deck reads back to: no instances, the labels as written (see
/// the module doc) and bolt loads of pre-tension sections named after their written node.
/// For a model without instances this is the model itself.
pub fn flattened(model: &Model) -> Result<Model> {
    let nodes = flat_labels(model.nodes.iter().map(|n| (n.label, n.instance)), "node")?;
    let elements = flat_labels(
        model.elements.iter().map(|e| (e.label, e.instance)),
        "element",
    )?;
    let pretension = plan_bolts(model, &SetIndex::new(&model.elsets))?;
    let mut flat = model.clone();
    flat.instances.clear();
    for (n, label) in flat.nodes.iter_mut().zip(nodes) {
        n.label = label;
        n.instance = None;
    }
    for (e, label) in flat.elements.iter_mut().zip(elements) {
        e.label = label;
        e.instance = None;
    }
    for step in &mut flat.steps {
        for b in &mut step.bolt_loads {
            if let Some(p) = pretension.get(&key(&b.name)) {
                b.name = format!("{PRETENSION_PREFIX}N{}", flat.nodes[p.node].label);
            }
        }
    }
    Ok(flat)
}

/// Labels as written: kept when unique, else offset per instance (module doc).
fn flat_labels(
    items: impl Iterator<Item = (u64, Option<usize>)> + Clone,
    what: &str,
) -> Result<Vec<u64>> {
    let mut seen = HashSet::new();
    if items.clone().all(|(label, _)| seen.insert(label)) {
        return Ok(items.map(|(label, _)| label).collect());
    }
    let max = items.clone().map(|(label, _)| label).max().unwrap_or(0);
    let mut base: u64 = 10;
    while base <= max {
        base = base
            .checked_mul(10)
            .ok_or_else(|| WriteError(format!("{what} labels too large to renumber")))?;
    }
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    for (label, instance) in items {
        let flat = match instance {
            None => Some(label),
            Some(i) => (i as u64 + 1)
                .checked_mul(base)
                .and_then(|o| o.checked_add(label)),
        };
        let Some(flat) = flat else {
            return fail(format!("{what} labels too large to renumber"));
        };
        if !seen.insert(flat) {
            return fail(format!(
                "{what} label {label} is used twice in one instance"
            ));
        }
        out.push(flat);
    }
    Ok(out)
}

/// Shortest round-trip form of a number.
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// A name as a parameter value or data field: quoted when it holds a comma or starts with
/// a star; names the lexer cannot give back (empty, padded, with quotes or line breaks)
/// are an error.
fn text(name: &str) -> Result<String> {
    if name.is_empty() || name.trim() != name || name.contains(['"', '\n', '\r']) {
        return fail(format!(
            "the name '{name}' cannot be written (empty, padded, or holding a quote or line break)"
        ));
    }
    Ok(if name.contains(',') || name.starts_with('*') {
        format!("\"{name}\"")
    } else {
        name.to_string()
    })
}

/// The two values serialize the same, origins aside.
fn same<T: Serialize + ?Sized>(a: &T, b: &T) -> bool {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                map.remove("origin");
                map.values_mut().for_each(strip);
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    match (serde_json::to_value(a), serde_json::to_value(b)) {
        (Ok(mut x), Ok(mut y)) => {
            strip(&mut x);
            strip(&mut y);
            x == y
        }
        _ => false,
    }
}

/// Sets by their members, names in key order.
struct SetIndex<'m> {
    by_members: HashMap<&'m [usize], Vec<&'m str>>,
}

impl<'m> SetIndex<'m> {
    fn new(sets: &'m BTreeMap<String, NamedSet>) -> Self {
        let mut by_members: HashMap<&[usize], Vec<&str>> = HashMap::new();
        for s in sets.values() {
            by_members
                .entry(s.members.as_slice())
                .or_default()
                .push(&s.name);
        }
        SetIndex { by_members }
    }

    /// A set holding exactly `members`, for a parameter (`elset=`).
    fn param(&self, members: &[usize]) -> Option<&'m str> {
        self.by_members
            .get(members)
            .and_then(|n| n.first().copied())
    }

    /// A set holding exactly `members`, for a data field: a name that reads as a number
    /// would be taken for a label.
    fn field(&self, members: &[usize]) -> Option<&'m str> {
        self.by_members
            .get(members)
            .and_then(|n| n.iter().find(|s| s.parse::<u64>().is_err()).copied())
    }
}

/// A bolt load written the ABAQUS way, as a `*Pre-tension Section` of one element.
#[derive(Clone, Copy, Debug)]
struct Pretension {
    node: usize,
    element: usize,
}

/// Bolt loads (by key) that need `*Pre-tension Section`: those whose elements no set holds
/// and that the reader made of a pre-tension section (named after a node of no element).
fn plan_bolts(m: &Model, elsets: &SetIndex) -> Result<HashMap<String, Pretension>> {
    let mut by_name: BTreeMap<String, Vec<(&str, &BoltLoad)>> = BTreeMap::new();
    for s in &m.steps {
        for b in &s.bolt_loads {
            by_name
                .entry(key(&b.name))
                .or_default()
                .push((s.name.as_str(), b));
        }
    }
    let mut node_names: Option<HashMap<String, usize>> = None;
    let mut planned = HashMap::new();
    for (k, uses) in by_name {
        if uses
            .iter()
            .all(|(_, b)| elsets.param(&b.elements).is_some())
        {
            continue;
        }
        let (step, b) = uses[0];
        let not_written = || {
            WriteError(format!(
                "bolt load '{}' (step '{step}'): no element set holds exactly its elements",
                b.name
            ))
        };
        let rest = b
            .name
            .strip_prefix(PRETENSION_PREFIX)
            .ok_or_else(not_written)?;
        let names = node_names
            .get_or_insert_with(|| (0..m.nodes.len()).map(|n| (m.node_name(n), n)).collect());
        let node = *names.get(rest).ok_or_else(not_written)?;
        let [element] = b.elements[..] else {
            return Err(not_written());
        };
        if uses.iter().any(|(_, u)| u.elements != [element]) {
            return Err(not_written());
        }
        if m.elements.iter().any(|e| e.nodes.contains(&node)) {
            return Err(not_written());
        }
        planned.insert(k, Pretension { node, element });
    }
    let mut nodes = HashSet::new();
    let mut elements = HashSet::new();
    for p in planned.values() {
        if !nodes.insert(p.node) || !elements.insert(p.element) {
            return fail("two pre-tension sections share a node or an element");
        }
    }
    Ok(planned)
}

struct Writer<'m> {
    m: &'m Model,
    out: String,
    /// Labels as written, per node and element index.
    node_labels: Vec<u64>,
    element_labels: Vec<u64>,
    nsets: SetIndex<'m>,
    elsets: SetIndex<'m>,
    /// Bolt loads (by key) written as pre-tension sections.
    pretension: HashMap<String, Pretension>,
    /// Contact pairs as written: (cpset, pair indices).
    cpsets: Vec<(String, Range<usize>)>,
}

impl<'m> Writer<'m> {
    fn new(m: &'m Model) -> Result<Self> {
        for (what, sets) in [("node set", &m.nsets), ("element set", &m.elsets)] {
            if let Some((k, s)) = sets.iter().find(|(k, s)| **k != key(&s.name)) {
                return fail(format!("{what} '{}' is filed under '{k}'", s.name));
            }
        }
        if let Some((k, s)) = m.surfaces.iter().find(|(k, s)| **k != key(&s.name)) {
            return fail(format!("surface '{}' is filed under '{k}'", s.name));
        }
        if let Some((k, a)) = m.amplitudes.iter().find(|(k, a)| **k != key(&a.name)) {
            return fail(format!("amplitude '{}' is filed under '{k}'", a.name));
        }
        let elsets = SetIndex::new(&m.elsets);
        let pretension = plan_bolts(m, &elsets)?;
        Ok(Writer {
            m,
            out: String::new(),
            node_labels: flat_labels(m.nodes.iter().map(|n| (n.label, n.instance)), "node")?,
            element_labels: flat_labels(
                m.elements.iter().map(|e| (e.label, e.instance)),
                "element",
            )?,
            nsets: SetIndex::new(&m.nsets),
            elsets,
            pretension,
            cpsets: cpset_groups(&m.contact_pairs),
        })
    }

    fn line(&mut self, s: impl AsRef<str>) {
        self.out.push_str(s.as_ref());
        self.out.push('\n');
    }

    /// Entries, PER_LINE a line.
    fn rows(&mut self, entries: &[String]) {
        for chunk in entries.chunks(PER_LINE) {
            self.line(chunk.join(", "));
        }
    }

    /// (x, y) pairs, PAIRS_PER_LINE a line.
    fn pairs(&mut self, points: &[(f64, f64)]) {
        for chunk in points.chunks(PAIRS_PER_LINE) {
            let row: Vec<String> = chunk
                .iter()
                .map(|&(x, y)| format!("{}, {}", num(x), num(y)))
                .collect();
            self.line(row.join(", "));
        }
    }

    fn node(&self, n: usize) -> String {
        self.node_labels[n].to_string()
    }

    fn element(&self, e: usize) -> String {
        self.element_labels[e].to_string()
    }

    /// A node list as one data field: the node set that holds exactly it, else the label
    /// of a single node.
    fn nodes_field(&self, nodes: &[usize], what: &str) -> Result<String> {
        match (self.nsets.field(nodes), nodes) {
            (Some(name), _) => text(name),
            (None, [n]) => Ok(self.node(*n)),
            _ => fail(format!(
                "{what}: its {} nodes are no node set (give them a *Nset)",
                nodes.len()
            )),
        }
    }

    /// An element list as one data field (as `nodes_field`).
    fn elements_field(&self, elements: &[usize], what: &str) -> Result<String> {
        match (self.elsets.field(elements), elements) {
            (Some(name), _) => text(name),
            (None, [e]) => Ok(self.element(*e)),
            _ => fail(format!(
                "{what}: its {} elements are no element set (give them an *Elset)",
                elements.len()
            )),
        }
    }

    /// An element list as an `elset=` value.
    fn elset_param(&self, elements: &[usize], what: &str) -> Result<String> {
        match self.elsets.param(elements) {
            Some(name) => text(name),
            None => fail(format!(
                "{what}: its {} elements are no element set (give them an *Elset)",
                elements.len()
            )),
        }
    }

    /// The display name of a surface key.
    fn surface(&self, k: &str, what: &str) -> Result<String> {
        match self.m.surfaces.get(k) {
            Some(s) => text(&s.name),
            None => fail(format!("{what}: undefined surface '{k}'")),
        }
    }

    fn amplitude_param(&self, amplitude: &Option<String>) -> Result<String> {
        match amplitude {
            None => Ok(String::new()),
            Some(k) => match self.m.amplitudes.get(k) {
                Some(a) => Ok(format!(", amplitude={}", text(&a.name)?)),
                None => fail(format!("undefined amplitude '{k}'")),
            },
        }
    }

    // ----- heading and geometry -----

    fn heading(&mut self, comment: &str) -> Result<()> {
        let heading = self.m.heading.clone();
        if !heading.is_empty() {
            self.line("*Heading");
            for l in heading.lines() {
                let readable = !l.is_empty()
                    && l.trim() == l
                    && !l.starts_with('*')
                    && l.matches('"').count() % 2 == 0;
                if !readable {
                    return fail(format!(
                        "heading line '{l}' cannot be read back (blank, padded, starting with * or with an open quote)"
                    ));
                }
                self.line(l);
            }
        }
        for l in comment.lines() {
            self.line(format!("** {l}").trim_end());
        }
        Ok(())
    }

    fn geometry(&mut self) -> Result<()> {
        let m = self.m;
        let planar = m.nodes.iter().all(|n| n.x[2].to_bits() == 0);
        let mut written = HashSet::new();
        for (range, set) in blocks(&m.nsets, m.nodes.len(), |_| m.nodes.len()) {
            match set {
                Some(s) => {
                    self.line(format!("*Node, nset={}", text(s)?));
                    written.insert(key(s));
                }
                None => self.line("*Node"),
            }
            for i in range {
                let [x, y, z] = m.nodes[i].x;
                let z = if planar {
                    String::new()
                } else {
                    format!(", {}", num(z))
                };
                self.line(format!("{}, {}, {}{z}", self.node(i), num(x), num(y)));
            }
        }
        let run_ends = type_run_ends(&m.elements);
        let mut written_el = HashSet::new();
        for (range, set) in blocks(&m.elsets, m.elements.len(), |i| run_ends[i]) {
            let etype = m.elements[range.start].etype.name();
            match set {
                Some(s) => {
                    self.line(format!("*Element, type={etype}, elset={}", text(s)?));
                    written_el.insert(key(s));
                }
                None => self.line(format!("*Element, type={etype}")),
            }
            for e in range {
                let mut row = vec![self.element(e)];
                row.extend(m.elements[e].nodes.iter().map(|&n| self.node(n)));
                self.line(row.join(", "));
            }
        }
        for (k, s) in &m.nsets {
            if !written.contains(k) {
                let labels: Vec<u64> = s.members.iter().map(|&n| self.node_labels[n]).collect();
                self.set("*Nset, nset", &s.name, &labels)?;
            }
        }
        for (k, s) in &m.elsets {
            if !written_el.contains(k) {
                let labels: Vec<u64> = s.members.iter().map(|&e| self.element_labels[e]).collect();
                self.set("*Elset, elset", &s.name, &labels)?;
            }
        }
        Ok(())
    }

    /// `*Nset`/`*Elset` data: `generate` when the labels are evenly spaced.
    fn set(&mut self, keyword: &str, name: &str, labels: &[u64]) -> Result<()> {
        let mut sorted = labels.to_vec();
        sorted.sort_unstable();
        let step = match sorted[..] {
            [a, b, ..] if b > a => Some(b - a),
            _ => None,
        };
        let even =
            step.filter(|&d| sorted.len() >= 3 && sorted.windows(2).all(|w| w[1] - w[0] == d));
        match even {
            Some(d) => {
                self.line(format!("{keyword}={}, generate", text(name)?));
                self.line(format!("{}, {}, {d}", sorted[0], sorted[sorted.len() - 1]));
            }
            None => {
                self.line(format!("{keyword}={}", text(name)?));
                let row: Vec<String> = labels.iter().map(u64::to_string).collect();
                self.rows(&row);
            }
        }
        Ok(())
    }

    // ----- sections and element properties -----

    fn properties(&mut self) -> Result<()> {
        let m = self.m;
        let mut owners: Vec<Vec<usize>> = vec![Vec::new(); m.properties.len()];
        for (e, el) in m.elements.iter().enumerate() {
            if let Some(p) = el.property {
                match owners.get_mut(p) {
                    Some(o) => o.push(e),
                    None => return fail(format!("element {} has no property {p}", el.label)),
                }
            }
        }
        for (i, p) in m.properties.iter().enumerate() {
            let elset = self.elset_param(&owners[i], &format!("property {}", i + 1))?;
            let material = |index: usize| -> Result<String> {
                match m.materials.get(index) {
                    Some(mat) => text(&mat.name),
                    None => fail(format!("property {}: no material {index}", i + 1)),
                }
            };
            match p {
                Property::Solid {
                    material: mat,
                    thickness,
                } => {
                    let controls = match m.property_controls.get(&i) {
                        Some(k) => match m.section_controls.get(k) {
                            Some(c) => format!(", controls={}", text(&c.name)?),
                            None => {
                                return fail(format!("property {}: no section controls {k}", i + 1))
                            }
                        },
                        None => String::new(),
                    };
                    self.line(format!(
                        "*Solid Section, elset={elset}, material={}{controls}",
                        material(*mat)?
                    ));
                    self.line(num(*thickness));
                }
                Property::Beam {
                    material: mat,
                    shape,
                    n1,
                } => {
                    let (section, dims) = match shape {
                        BeamShape::Rect { a, b } => ("RECT", vec![*a, *b]),
                        BeamShape::I {
                            l,
                            h,
                            b1,
                            b2,
                            t1,
                            t2,
                            t3,
                        } => ("I", vec![*l, *h, *b1, *b2, *t1, *t2, *t3]),
                        BeamShape::Circ { r } => ("CIRC", vec![*r]),
                    };
                    self.line(format!(
                        "*Beam Section, elset={elset}, material={}, section={section}",
                        material(*mat)?
                    ));
                    self.line(dims.into_iter().map(num).collect::<Vec<_>>().join(", "));
                    self.line(n1.map(num).join(", "));
                }
                Property::Spring { stiffness } => {
                    self.line(format!("*Spring, elset={elset}"));
                    self.line(num(*stiffness));
                }
                Property::Dashpot { coefficient } => {
                    self.line(format!("*Dashpot, elset={elset}"));
                    self.line(num(*coefficient));
                }
                Property::Mass { mass } => {
                    self.line(format!("*Mass, elset={elset}"));
                    self.line(num(*mass));
                }
                Property::RotaryInertia { inertia } => {
                    self.line(format!("*Rotary Inertia, elset={elset}"));
                    self.line(inertia.map(num).join(", "));
                }
            }
        }
        Ok(())
    }

    fn rigid_bodies(&mut self) -> Result<()> {
        let m = self.m;
        for (i, r) in m.rigid_bodies.iter().enumerate() {
            let what = format!("rigid body {} (ref node {})", i + 1, self.node(r.ref_node));
            let mut line = format!("*Rigid Body, ref node={}", self.node(r.ref_node));
            let mut covered: Vec<usize> = Vec::new();
            if !r.elements.is_empty() {
                line += &format!(", elset={}", self.elset_param(&r.elements, &what)?);
                for &e in &r.elements {
                    covered.extend(&m.elements[e].nodes);
                }
            }
            covered.retain(|&n| n != r.ref_node);
            covered.sort_unstable();
            covered.dedup();
            if covered != r.nodes {
                // the rest comes from a node set: one that with the elements' nodes gives
                // exactly the body's nodes
                let found = m.nsets.values().find(|s| {
                    let mut all: Vec<usize> = covered.clone();
                    all.extend(s.members.iter().filter(|&&n| n != r.ref_node));
                    all.sort_unstable();
                    all.dedup();
                    all == r.nodes
                });
                match found {
                    Some(s) => line += &format!(", tie nset={}", text(&s.name)?),
                    None => {
                        return fail(format!(
                            "{what}: no node set gives its nodes (give them a *Nset)"
                        ))
                    }
                }
            }
            self.line(line);
        }
        Ok(())
    }

    fn surfaces(&mut self) -> Result<()> {
        let m = self.m;
        for s in m.surfaces.values() {
            let name = text(&s.name)?;
            match &s.kind {
                SurfaceKind::Element(faces) => {
                    self.line(format!("*Surface, type=ELEMENT, name={name}"));
                    // elements per face identifier, in face order
                    let mut by_face: BTreeMap<(u8, &str), Vec<usize>> = BTreeMap::new();
                    for &(e, f) in faces {
                        let etype = m.elements[e].etype;
                        let Some(id) = face_name(etype, f) else {
                            return fail(format!(
                                "surface '{}': {} element {} has no face {f}",
                                s.name,
                                etype.name(),
                                self.element(e)
                            ));
                        };
                        by_face.entry((f, id)).or_default().push(e);
                    }
                    for ((_, id), elements) in by_face {
                        match self.elsets.field(&elements) {
                            Some(set) => self.line(format!("{}, {id}", text(set)?)),
                            None => {
                                for e in elements {
                                    self.line(format!("{}, {id}", self.element(e)));
                                }
                            }
                        }
                    }
                }
                SurfaceKind::Node(nodes) => {
                    self.line(format!("*Surface, type=NODE, name={name}"));
                    match self.nsets.field(nodes) {
                        Some(set) if !nodes.is_empty() => self.line(text(set)?),
                        _ => {
                            for &n in nodes {
                                self.line(self.node(n));
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }

    // ----- materials and contact -----

    fn materials(&mut self) -> Result<()> {
        for mat in &self.m.materials {
            self.line(format!("*Material, name={}", text(&mat.name)?));
            if let Some(rho) = mat.density {
                self.line("*Density");
                self.line(num(rho));
            }
            if let Some(e) = mat.elastic {
                self.line("*Elastic");
                self.line(format!("{}, {}", num(e.young), num(e.poisson)));
            }
            if mat.damping_alpha.to_bits() != 0 {
                self.line(format!("*Damping, alpha={}", num(mat.damping_alpha)));
            }
            match &mat.plasticity {
                None => {}
                Some(Plasticity::Mises { table, hardening }) => {
                    self.line(match hardening {
                        MisesHardening::Isotropic => "*Plastic",
                        MisesHardening::Kinematic => "*Plastic, hardening=KINEMATIC",
                    });
                    self.table(table);
                }
                Some(Plasticity::DruckerPrager {
                    friction_angle,
                    flow_stress_ratio,
                    dilation_angle,
                    hardening,
                }) => {
                    self.line("*Drucker Prager, shear criterion=LINEAR");
                    self.line(format!(
                        "{}, {}, {}",
                        num(*friction_angle),
                        num(*flow_stress_ratio),
                        num(*dilation_angle)
                    ));
                    let kind = match hardening.kind {
                        DruckerPragerHardeningKind::Compression => "COMPRESSION",
                        DruckerPragerHardeningKind::Tension => "TENSION",
                        DruckerPragerHardeningKind::Shear => "SHEAR",
                    };
                    self.line(format!("*Drucker Prager Hardening, type={kind}"));
                    self.table(&hardening.table);
                }
            }
        }
        Ok(())
    }

    /// One (a, b) row a line: hardening and pressure-overclosure tables.
    fn table(&mut self, rows: &[(f64, f64)]) {
        for &(a, b) in rows {
            self.line(format!("{}, {}", num(a), num(b)));
        }
    }

    fn interactions(&mut self) -> Result<()> {
        for i in &self.m.interactions {
            self.line(format!("*Surface Interaction, name={}", text(&i.name)?));
            if i.friction.to_bits() != 0 {
                self.line("*Friction");
                self.line(num(i.friction));
            }
            let separation = |no: bool| if no { ", no separation" } else { "" };
            match &i.behavior {
                PressureOverclosure::Hard { no_separation } => self.line(format!(
                    "*Surface Behavior, pressure-overclosure=HARD{}",
                    separation(*no_separation)
                )),
                PressureOverclosure::Tabular {
                    points,
                    no_separation,
                } => {
                    self.line(format!(
                        "*Surface Behavior, pressure-overclosure=TABULAR{}",
                        separation(*no_separation)
                    ));
                    self.table(points);
                }
                PressureOverclosure::Hertz { constant } => {
                    let surface = match i.rail_surface {
                        RailSurface::Hermite => "",
                        RailSurface::Linear => ", rail surface=LINEAR",
                    };
                    let point = match i.contact_point {
                        ContactPointSearch::Reference => "",
                        ContactPointSearch::Deformed => ", contact point=DEFORMED",
                    };
                    self.line(format!(
                        "*Surface Behavior, pressure-overclosure=HERTZ{surface}{point}"
                    ));
                    self.line(num(*constant));
                }
            }
        }
        Ok(())
    }

    fn contact_pairs(&mut self) -> Result<()> {
        let m = self.m;
        for (cpset, range) in self.cpsets.clone() {
            let first = &m.contact_pairs[range.start];
            let Some(interaction) = m.interactions.get(first.interaction) else {
                return fail(format!("contact pair '{}': no interaction", first.name));
            };
            self.line(format!(
                "*Contact Pair, interaction={}, mechanical constraint=PENALTY, cpset={}",
                text(&interaction.name)?,
                text(&cpset)?
            ));
            for p in &m.contact_pairs[range] {
                let what = format!("contact pair '{}'", p.name);
                let row = format!(
                    "{}, {}",
                    self.surface(&p.slave, &what)?,
                    self.surface(&p.master, &what)?
                );
                self.line(row);
            }
        }
        self.contact_controls()
    }

    /// `*Contact Controls, scale penalty=`: once for all pairs when they share a scale,
    /// else per cpset or pair.
    fn contact_controls(&mut self) -> Result<()> {
        let pairs = &self.m.contact_pairs;
        let default = |s: f64| s.to_bits() == 1f64.to_bits();
        if pairs.iter().all(|p| default(p.penalty_scale)) {
            return Ok(());
        }
        let first = pairs[0].penalty_scale;
        if pairs
            .iter()
            .all(|p| p.penalty_scale.to_bits() == first.to_bits())
        {
            self.line(format!("*Contact Controls, scale penalty={}", num(first)));
            return Ok(());
        }
        for (cpset, range) in self.cpsets.clone() {
            let scales: Vec<f64> = pairs[range.clone()]
                .iter()
                .map(|p| p.penalty_scale)
                .collect();
            if scales.iter().all(|s| s.to_bits() == scales[0].to_bits()) {
                if !default(scales[0]) {
                    self.line(format!(
                        "*Contact Controls, cpset={}, scale penalty={}",
                        text(&cpset)?,
                        num(scales[0])
                    ));
                }
                continue;
            }
            for p in &pairs[range] {
                if !default(p.penalty_scale) {
                    let target = self.pairs_ref(std::slice::from_ref(&p.name), &p.name)?;
                    self.line(format!(
                        "*Contact Controls, cpset={target}, scale penalty={}",
                        num(p.penalty_scale)
                    ));
                }
            }
        }
        Ok(())
    }

    /// The pair names that `cpset=name` (or `pair=name`) names in the written deck, as the
    /// reader resolves it: a cpset, else the pair of that name.
    fn resolve_pairs(&self, name: &str) -> Vec<&'m str> {
        let pairs = &self.m.contact_pairs;
        let k = key(name);
        let in_cpsets: Vec<&str> = self
            .cpsets
            .iter()
            .filter(|(c, _)| key(c) == k)
            .flat_map(|(_, r)| pairs[r.clone()].iter().map(|p| p.name.as_str()))
            .collect();
        if !in_cpsets.is_empty() {
            return in_cpsets;
        }
        pairs
            .iter()
            .filter(|p| key(&p.name) == k)
            .take(1)
            .map(|p| p.name.as_str())
            .collect()
    }

    /// A `cpset=`/`pair=` value naming exactly `names`.
    fn pairs_ref(&self, names: &[String], what: &str) -> Result<String> {
        let candidates = self
            .cpsets
            .iter()
            .map(|(c, _)| c.as_str())
            .chain(self.m.contact_pairs.iter().map(|p| p.name.as_str()));
        for c in candidates {
            if self.resolve_pairs(c) == names {
                return text(c);
            }
        }
        fail(format!(
            "{what}: no cpset or pair name gives the contact pairs {names:?}"
        ))
    }

    fn constraints(&mut self) -> Result<()> {
        let m = self.m;
        for t in &m.ties {
            let what = format!("tie '{}'", t.name);
            let tolerance = match t.position_tolerance {
                Some(x) => format!(", position tolerance={}", num(x)),
                None => String::new(),
            };
            let adjust = if t.adjust { "YES" } else { "NO" };
            self.line(format!(
                "*Tie, name={}, adjust={adjust}{tolerance}",
                text(&t.name)?
            ));
            let row = format!(
                "{}, {}",
                self.surface(&t.slave, &what)?,
                self.surface(&t.master, &what)?
            );
            self.line(row);
        }
        for c in &m.couplings {
            let what = format!("coupling '{}'", c.name);
            self.line(format!(
                "*Coupling, constraint name={}, ref node={}, surface={}",
                text(&c.name)?,
                self.node(c.ref_node),
                self.surface(&c.surface, &what)?
            ));
            self.line("*Kinematic");
            for (first, last) in dof_ranges(&c.dofs) {
                self.line(format!("{first}, {last}"));
            }
        }
        for c in m.section_controls.values() {
            let hourglass = c
                .hourglass
                .map(|h| format!(", hourglass={}", h.name()))
                .unwrap_or_default();
            self.line(format!(
                "*Section Controls, name={}{hourglass}",
                text(&c.name)?
            ));
            self.line(num(c.hourglass_scale));
        }
        for eq in &m.equations {
            self.line("*Equation");
            self.line(eq.terms.len().to_string());
            for row in eq.terms.chunks(4) {
                let fields: Vec<String> = row
                    .iter()
                    .map(|t| format!("{}, {}, {}", self.node(t.node), t.dof, num(t.coefficient)))
                    .collect();
                self.line(fields.join(", "));
            }
        }
        if !m.mpcs.is_empty() {
            self.line("*MPC");
            for c in &m.mpcs {
                let kind = match c.kind {
                    MpcKind::Beam => "BEAM",
                    MpcKind::Tie => "TIE",
                };
                self.line(format!(
                    "{kind}, {}, {}",
                    self.node(c.slave),
                    self.node(c.master)
                ));
            }
        }
        Ok(())
    }

    fn pretension_sections(&mut self) -> Result<()> {
        let mut sections: Vec<Pretension> = self.pretension.values().copied().collect();
        sections.sort_by_key(|p| p.node);
        for p in sections {
            self.line(format!(
                "*Pre-tension Section, element={}, node={}",
                self.element(p.element),
                self.node(p.node)
            ));
        }
        Ok(())
    }

    fn irregularities(&mut self) -> Result<()> {
        for (i, r) in self.m.irregularities.iter().enumerate() {
            let pair = if r.pairs.is_empty() {
                String::new()
            } else {
                let what = format!("rail irregularity {}", i + 1);
                format!(", pair={}", self.pairs_ref(&r.pairs, &what)?)
            };
            match &r.profile {
                IrregularityProfile::CosineDip {
                    depth,
                    wavelength,
                    start,
                } => {
                    self.line(format!("*Rail Irregularity, type=COSINE DIP{pair}"));
                    self.line(format!(
                        "{}, {}, {}",
                        num(*depth),
                        num(*wavelength),
                        num(*start)
                    ));
                }
                IrregularityProfile::Table(points) => {
                    self.line(format!("*Rail Irregularity, type=TABLE{pair}"));
                    self.pairs(points);
                }
                IrregularityProfile::Joint {
                    depth,
                    length,
                    centre,
                } => {
                    self.line(format!("*Rail Irregularity, type=JOINT{pair}"));
                    self.line(format!(
                        "{}, {}, {}",
                        num(*depth),
                        num(*length),
                        num(*centre)
                    ));
                }
                IrregularityProfile::Step { z, rise } => {
                    self.line(format!("*Rail Irregularity, type=STEP{pair}"));
                    self.line(format!("{}, {}", num(*z), num(*rise)));
                }
            }
        }
        Ok(())
    }

    fn amplitudes(&mut self) -> Result<()> {
        for a in self.m.amplitudes.values() {
            let definition = match a.definition {
                AmplitudeDefinition::Tabular => "TABULAR",
                AmplitudeDefinition::SmoothStep => "SMOOTH STEP",
            };
            let time = if a.total_time {
                ", time=TOTAL TIME"
            } else {
                ""
            };
            self.line(format!(
                "*Amplitude, name={}, definition={definition}{time}",
                text(&a.name)?
            ));
            self.pairs(&a.points);
        }
        Ok(())
    }

    /// One line per node, or per run of nodes with one dof and value that a set holds.
    fn initial_velocities(&mut self) -> Result<()> {
        let v = &self.m.initial_velocities;
        if v.is_empty() {
            return Ok(());
        }
        self.line("*Initial Conditions, type=VELOCITY");
        let mut i = 0;
        while i < v.len() {
            let mut j = i + 1;
            while j < v.len()
                && v[j].dof == v[i].dof
                && v[j].value.to_bits() == v[i].value.to_bits()
                && v[j].node > v[j - 1].node
            {
                j += 1;
            }
            let nodes: Vec<usize> = v[i..j].iter().map(|x| x.node).collect();
            let tail = format!(", {}, {}", v[i].dof, num(v[i].value));
            match self.nsets.field(&nodes) {
                Some(set) if nodes.len() > 1 => self.line(format!("{}{tail}", text(set)?)),
                _ => {
                    for n in nodes {
                        self.line(format!("{}{tail}", self.node(n)));
                    }
                }
            }
            i = j;
        }
        Ok(())
    }

    fn model_boundaries(&mut self) -> Result<()> {
        let list = &self.m.boundaries;
        if list.iter().any(|b| b.amplitude.is_some()) {
            return fail("a model-level boundary has an amplitude (only step boundaries may)");
        }
        let what = "model-level boundaries";
        steps::check_model_boundaries(list, what)?;
        self.boundary_blocks(list, false, false, what)?;
        Ok(())
    }
}

/// Pairs grouped back into the cpsets the reader names them after: `<C>-1` ... `<C>-n`
/// (n >= 2, consecutive, one interaction) is cpset C; any other pair is its own cpset.
fn cpset_groups(pairs: &[ContactPair]) -> Vec<(String, Range<usize>)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < pairs.len() {
        let group = pairs[i].name.strip_suffix("-1").and_then(|c| {
            let n = (i..pairs.len())
                .take_while(|&j| {
                    pairs[j].interaction == pairs[i].interaction
                        && pairs[j].name == format!("{c}-{}", j - i + 1)
                })
                .count();
            (n >= 2 && !c.is_empty()).then(|| (c.to_string(), i..i + n))
        });
        let (name, range) = group.unwrap_or_else(|| (pairs[i].name.clone(), i..i + 1));
        i = range.end;
        out.push((name, range));
    }
    out
}

/// Sorted dofs as (first, last) ranges.
fn dof_ranges(dofs: &[u8]) -> Vec<(u8, u8)> {
    let mut out: Vec<(u8, u8)> = Vec::new();
    for &d in dofs {
        match out.last_mut() {
            Some((_, last)) if *last + 1 == d => *last = d,
            _ => out.push((d, d)),
        }
    }
    out
}

/// The face identifier of face `f` of an element type, as `*Surface` data writes it.
fn face_name(etype: ElementType, f: u8) -> Option<&'static str> {
    const S: [&str; 6] = ["S1", "S2", "S3", "S4", "S5", "S6"];
    let solid = |n: u8| (1..=n).contains(&f).then(|| S[f as usize - 1]);
    match etype {
        ElementType::C3D8R | ElementType::C3D8 => solid(6),
        ElementType::CPS4R => solid(4),
        ElementType::R3D4 | ElementType::B21 | ElementType::B31 | ElementType::R2D2 => match f {
            1 => Some("SPOS"),
            2 => Some("SNEG"),
            _ => None,
        },
        _ => None,
    }
}

/// End (exclusive) of the run of elements of one type that holds each element.
fn type_run_ends(elements: &[Element]) -> Vec<usize> {
    let mut ends = vec![elements.len(); elements.len()];
    for i in (0..elements.len().saturating_sub(1)).rev() {
        if elements[i].etype != elements[i + 1].etype {
            ends[i] = i + 1;
        } else {
            ends[i] = ends[i + 1];
        }
    }
    ends
}

/// Split 0..n into `*Node`/`*Element` blocks. A block that starts where a set of consecutive
/// indices starts takes the longest such set that fits before `limit(start)` and is named
/// after it (`nset=`/`elset=` on the block, so the set need not be written again); other
/// blocks run to the next such start.
fn blocks(
    sets: &BTreeMap<String, NamedSet>,
    n: usize,
    limit: impl Fn(usize) -> usize,
) -> Vec<(Range<usize>, Option<&str>)> {
    let mut starts: BTreeMap<usize, Vec<(usize, &str)>> = BTreeMap::new();
    for s in sets.values() {
        if let (Some(&a), Some(&b)) = (s.members.first(), s.members.last()) {
            if b - a + 1 == s.members.len() && b < n {
                starts.entry(a).or_default().push((b + 1, &s.name));
            }
        }
    }
    for c in starts.values_mut() {
        c.sort_by_key(|x| std::cmp::Reverse(x.0)); // longest first; stable: names in key order
    }
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let end = limit(i);
        let named = starts
            .get(&i)
            .and_then(|c| c.iter().find(|(e, _)| *e <= end).copied());
        match named {
            Some((e, name)) => {
                out.push((i..e, Some(name)));
                i = e;
            }
            None => {
                let next = starts.range(i + 1..end).next().map_or(end, |(&s, _)| s);
                out.push((i..next, None));
                i = next;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_bit_for_bit() {
        for x in [
            0.1,
            1e-5,
            -0.0,
            210e9,
            1.0 / 3.0,
            5e-324,
            f64::MAX,
            0.1 + 0.2,
            0.07401,
        ] {
            let back = super::super::block::parse_real(&num(x)).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x}: {}", num(x));
        }
    }

    #[test]
    fn colliding_instance_labels_are_offset_by_a_power_of_ten() {
        // Labels up to 50 in two instances and 7 outside: base 100.
        let items = vec![(7, None), (1, Some(0)), (50, Some(0)), (1, Some(1))];
        let flat = flat_labels(items.into_iter(), "node").unwrap();
        assert_eq!(flat, vec![7, 101, 150, 201]);
        // Unique labels are kept even inside instances.
        let items = vec![(7, None), (1, Some(0)), (2, Some(1))];
        assert_eq!(
            flat_labels(items.into_iter(), "node").unwrap(),
            vec![7, 1, 2]
        );
    }

    #[test]
    fn blocks_follow_runs_of_consecutive_sets() {
        let set = |name: &str, members: Vec<usize>| {
            (
                name.to_string(),
                NamedSet {
                    name: name.to_string(),
                    members,
                },
            )
        };
        let sets: BTreeMap<String, NamedSet> = [
            set("A", vec![0, 1, 2]),
            set("AB", vec![0, 1, 2, 3, 4]),
            set("C", vec![6, 7]),
            set("GAPPY", vec![3, 5]),
        ]
        .into_iter()
        .collect();
        // One run of 8: AB (longest from 0), then 5..6 unnamed, then C.
        let b = blocks(&sets, 8, |_| 8);
        assert_eq!(b, vec![(0..5, Some("AB")), (5..6, None), (6..8, Some("C"))]);
        // A type change at 3: AB no longer fits, A does.
        let b = blocks(&sets, 8, |i| if i < 3 { 3 } else { 8 });
        assert_eq!(b, vec![(0..3, Some("A")), (3..6, None), (6..8, Some("C"))]);
    }

    #[test]
    fn pairs_named_c_1_to_c_n_go_back_into_cpset_c() {
        let pair = |name: &str, interaction: usize| ContactPair {
            name: name.to_string(),
            interaction,
            slave: "S".into(),
            master: "M".into(),
            penalty_scale: 1.0,
            origin: Origin::default(),
        };
        let pairs = vec![
            pair("WR-1", 0),
            pair("WR-2", 0),
            pair("WR-3", 0),
            pair("X-1", 0),
            pair("Y-1", 0),
            pair("Y-2", 1),
        ];
        let g = cpset_groups(&pairs);
        let names: Vec<(&str, Range<usize>)> =
            g.iter().map(|(n, r)| (n.as_str(), r.clone())).collect();
        assert_eq!(
            names,
            vec![("WR", 0..3), ("X-1", 3..4), ("Y-1", 4..5), ("Y-2", 5..6)]
        );
    }

    #[test]
    fn names_with_commas_are_quoted_and_unreadable_names_refused() {
        assert_eq!(text("top ballast").unwrap(), "top ballast");
        assert_eq!(text("a,b").unwrap(), "\"a,b\"");
        assert!(text(" padded").is_err());
        assert!(text("say \"x\"").is_err());
    }
}
