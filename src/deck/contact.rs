//! Contact and constraint keywords: `*Surface Interaction` with its sub-options `*Friction`
//! and `*Surface Behavior`, `*Contact Pair`, `*Contact Controls`, `*Tie`, `*Coupling` with
//! `*Kinematic`, `*MPC`, and the railfe extension `*Rail Irregularity`. The step keywords
//! `*Bolt Load` and `*Contact Output` are read in `history.rs`.
//!
//! Rules railfe chose where ABAQUS leaves room:
//! - `*Contact Pair` and `*Tie` data lines are `slave, master`, one pair per line. A contact
//!   pair is named by its `cpset=`; when one cpset has several data lines the pairs are
//!   `<cpset>-1`, `<cpset>-2`, ... in line order (ties likewise with their `name=`). A pair
//!   without cpset is named `<slave>-<master>` as written.
//! - The master surface of a contact pair or tie must be element-based (as in ABAQUS).
//! - `*Contact Pair` may be model data or step data (ABAQUS/Explicit writes it in the step);
//!   railfe makes every pair active from the start of the analysis and warns about a pair
//!   first written after the first step.
//! - The interaction of a pair, the targets of `*Contact Controls` (model or step level) and
//!   the `pair=` of `*Rail Irregularity` are resolved at the end of the deck, so they may be
//!   written before or after what they name; controls apply in deck order, the last wins.
//! - A `*Coupling` must be followed by `*Kinematic` (distributing couplings are not
//!   implemented).

use super::block::{field, is_blank, Block};
use super::lexer::DataLine;
use super::reader::{key, Reader};
use super::resolve::Kind;
use crate::error::DeckError;
use crate::model::*;
use std::collections::HashMap;

/// A Coulomb coefficient above this is read, but flagged: dry steel and ballast contacts
/// have mu well below 1, so a larger value is more often a typing slip than intent.
const UNUSUAL_FRICTION: f64 = 1.0;

/// Hertz constant C_H = G^-1.5 (N/m^1.5) from Zhai's wheel-rail coefficient
/// G = 3.86 R^-0.115 x 1e-8 m/N^(2/3), R the wheel radius in metres (source 004).
pub fn zhai_hertz_constant(wheel_radius: f64) -> f64 {
    let g = 3.86 * wheel_radius.powf(-0.115) * 1e-8;
    g.powf(-1.5)
}

/// The `*Surface Interaction` that `*Friction` and `*Surface Behavior` apply to.
struct InteractionCursor {
    index: usize,
    has_friction: bool,
    has_behavior: bool,
}

/// A reference resolved at the end of the deck: (target, upper-case name, name as written,
/// keyword as written, origin).
struct Pending {
    target: usize,
    key: String,
    name: String,
    keyword: String,
    origin: Origin,
}

/// `*Contact Controls, scale penalty=`.
struct Control {
    /// `cpset=` as (upper-case key, name as written); `None`: every pair.
    cpset: Option<(String, String)>,
    scale: f64,
    keyword: String,
    origin: Origin,
}

/// Reader state for contact and constraints.
#[derive(Default)]
pub(super) struct ContactState {
    interaction: Option<InteractionCursor>,
    /// The `*Coupling` that a following `*Kinematic` completes.
    coupling: Option<usize>,
    interaction_keys: HashMap<String, usize>,
    /// cpset key -> indices of its contact pairs.
    cpsets: HashMap<String, Vec<usize>>,
    pair_interactions: Vec<Pending>,
    irregularity_pairs: Vec<Pending>,
    controls: Vec<Control>,
}

impl ContactState {
    /// Called before every keyword: sub-options only attach to the keyword just before.
    pub(super) fn next_keyword(&mut self, k: &str) {
        if !matches!(k, "FRICTION" | "SURFACE BEHAVIOR") {
            self.interaction = None;
        }
        if k != "KINEMATIC" {
            self.coupling = None;
        }
    }

    /// Pairs named `name`: the pairs of that cpset, else the pair of that name.
    pub(super) fn pairs_named(&self, pairs: &[ContactPair], name: &str) -> Vec<usize> {
        let k = key(name);
        if let Some(list) = self.cpsets.get(&k) {
            return list.clone();
        }
        pairs
            .iter()
            .position(|p| key(&p.name) == k)
            .into_iter()
            .collect()
    }
}

impl Reader {
    /// The surface named in field `i`: its upper-case key and whether it is element-based.
    fn surface_field(
        &self,
        b: &Block,
        d: &DataLine,
        i: usize,
        what: &str,
    ) -> Result<(String, bool), DeckError> {
        let name = field(d, i);
        if name.is_empty() {
            return Err(b.error_at(d, format!("field {} ({what}) is missing", i + 1)));
        }
        match self.find_surface(name) {
            Some(s) => Ok((
                key(&self.qualified(name)),
                matches!(s.kind, SurfaceKind::Element(_)),
            )),
            None => Err(b.error_at(d, format!("undefined surface '{name}' ({what})"))),
        }
    }

    /// A `slave, master` data line: the two surface keys, checked.
    fn surface_pair(&self, b: &Block, d: &DataLine) -> Result<(String, String), DeckError> {
        b.at_most_fields(d, 2)?;
        if field(d, 1).is_empty() && !field(d, 0).is_empty() {
            return Err(b.error_at(
                d,
                "field 2 (master surface) is missing: self-contact is not supported",
            ));
        }
        let (slave, _) = self.surface_field(b, d, 0, "slave surface")?;
        let (master, master_faces) = self.surface_field(b, d, 1, "master surface")?;
        if !master_faces {
            return Err(b.error_at(
                d,
                format!(
                    "master surface '{}' is node-based: a master surface must be element-based",
                    field(d, 1)
                ),
            ));
        }
        if slave == master {
            return Err(b.error_at(
                d,
                format!(
                    "surface '{}' is both slave and master: self-contact is not supported",
                    field(d, 0)
                ),
            ));
        }
        Ok((slave, master))
    }

    // ----- interaction properties -----

    pub(super) fn surface_interaction(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let name = b.required("NAME")?.to_string();
        // The optional data line is the out-of-plane thickness of 2D models; railfe takes
        // the thickness from the sections, so only the default 1 is accepted.
        b.at_most_lines(1)?;
        if let Some(d) = b.data.first() {
            b.at_most_fields(d, 1)?;
            let t = b.real_or(d, 0, "out-of-plane thickness", 1.0)?;
            if t != 1.0 {
                return Err(b.error_at(
                    d,
                    format!("out-of-plane thickness {t}: railfe takes the thickness from the sections (only 1 accepted)"),
                ));
            }
        }
        let k = key(&name);
        if self.contact.interaction_keys.contains_key(&k) {
            return Err(b.error(format!("surface interaction '{name}' is defined twice")));
        }
        let index = self.model.interactions.len();
        self.contact.interaction_keys.insert(k, index);
        self.model.interactions.push(SurfaceInteraction {
            name,
            friction: 0.0,
            behavior: PressureOverclosure::Hard {
                no_separation: false,
            },
            rail_surface: RailSurface::Hermite,
            contact_point: ContactPointSearch::default(),
            origin: b.origin().clone(),
        });
        self.contact.interaction = Some(InteractionCursor {
            index,
            has_friction: false,
            has_behavior: false,
        });
        Ok(())
    }

    fn interaction_cursor(&mut self, b: &Block) -> Result<&mut InteractionCursor, DeckError> {
        self.contact
            .interaction
            .as_mut()
            .ok_or_else(|| b.error(format!("{} must follow a *Surface Interaction", b.name())))
    }

    pub(super) fn friction(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let cursor = self.interaction_cursor(b)?;
        if cursor.has_friction {
            return Err(b.error("the surface interaction already has a *Friction"));
        }
        cursor.has_friction = true;
        let index = cursor.index;
        let lines = b.lines("friction coefficient mu")?;
        if let Some(d) = lines.get(1) {
            return Err(b.error_at(
                d,
                "one data line (mu) expected: rate- or pressure-dependent friction is not supported",
            ));
        }
        let d = &lines[0];
        b.at_most_fields(d, 1)?;
        let mu = b.real(d, 0, "friction coefficient mu")?;
        if mu < 0.0 {
            return Err(b.error_at(
                d,
                format!("friction coefficient must not be negative, read {mu}"),
            ));
        }
        if mu > UNUSUAL_FRICTION {
            let o = d.origin.clone();
            self.warn(
                &o,
                format!(
                    "*Friction: mu = {mu} is unusual (dry contacts have mu below 1); read as given"
                ),
            );
        }
        if let Some(i) = self.model.interactions.get_mut(index) {
            i.friction = mu;
        }
        Ok(())
    }

    pub(super) fn surface_behavior(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let cursor = self.interaction_cursor(b)?;
        if cursor.has_behavior {
            return Err(b.error("the surface interaction already has a *Surface Behavior"));
        }
        cursor.has_behavior = true;
        let index = cursor.index;
        let kind = b.choice(
            "PRESSURE-OVERCLOSURE",
            &["HARD", "TABULAR", "HERTZ"],
            "HARD",
        )?;
        let no_separation = b.flag("NO SEPARATION");
        let radius = b.real_param("WHEEL RADIUS")?;
        if radius.is_some() && kind != "HERTZ" {
            return Err(b.error("wheel radius= applies to pressure-overclosure=HERTZ only"));
        }
        // railfe: the 3D wheel-rail kernel's rail-top interpolation.
        let rail_surface = match b.value("RAIL SURFACE")? {
            None => RailSurface::Hermite,
            Some(_) if kind != "HERTZ" => {
                return Err(b.error("rail surface= applies to pressure-overclosure=HERTZ only"))
            }
            Some(_) => match b
                .choice("RAIL SURFACE", &["HERMITE", "LINEAR"], "HERMITE")?
                .as_str()
            {
                "LINEAR" => RailSurface::Linear,
                _ => RailSurface::Hermite,
            },
        };
        let contact_point = match b.value("CONTACT POINT")? {
            None => ContactPointSearch::Reference,
            Some(_) if kind != "HERTZ" => {
                return Err(b.error("contact point= applies to pressure-overclosure=HERTZ only"))
            }
            Some(_) => match b
                .choice("CONTACT POINT", &["DEFORMED", "REFERENCE"], "REFERENCE")?
                .as_str()
            {
                "DEFORMED" => ContactPointSearch::Deformed,
                _ => ContactPointSearch::Reference,
            },
        };
        let behavior = match kind.as_str() {
            "TABULAR" => PressureOverclosure::Tabular {
                points: Self::overclosure_table(b)?,
                no_separation,
            },
            "HERTZ" => {
                if no_separation {
                    return Err(
                        b.error("no separation is not available with pressure-overclosure=HERTZ")
                    );
                }
                PressureOverclosure::Hertz {
                    constant: Self::hertz_constant(b, radius)?,
                }
            }
            _ => {
                b.no_data()?;
                PressureOverclosure::Hard { no_separation }
            }
        };
        if let Some(i) = self.model.interactions.get_mut(index) {
            i.behavior = behavior;
            i.rail_surface = rail_surface;
            i.contact_point = contact_point;
        }
        Ok(())
    }

    /// TABULAR data: (pressure, overclosure) per line, overclosure strictly increasing,
    /// pressure non-negative and non-decreasing.
    fn overclosure_table(b: &Block) -> Result<Vec<(f64, f64)>, DeckError> {
        let lines = b.lines("pressure, overclosure")?;
        let mut points: Vec<(f64, f64)> = Vec::with_capacity(lines.len());
        for d in lines {
            b.at_most_fields(d, 2)?;
            let p = b.real(d, 0, "pressure")?;
            let c = b.real(d, 1, "overclosure")?;
            if p < 0.0 {
                return Err(b.error_at(d, format!("pressure must not be negative, read {p}")));
            }
            if let Some(&(p0, c0)) = points.last() {
                if c <= c0 {
                    return Err(b.error_at(
                        d,
                        format!(
                            "overclosure must increase strictly down the table: {c} follows {c0}"
                        ),
                    ));
                }
                if p < p0 {
                    return Err(b.error_at(
                        d,
                        format!(
                            "pressure must not decrease as overclosure grows: {p} follows {p0}"
                        ),
                    ));
                }
            }
            points.push((p, c));
        }
        if points.len() < 2 {
            return Err(b.error(
                "pressure-overclosure=TABULAR needs at least two (pressure, overclosure) lines",
            ));
        }
        Ok(points)
    }

    /// HERTZ: C_H on the data line, or `wheel radius=R` (Zhai) with no data.
    fn hertz_constant(b: &Block, radius: Option<f64>) -> Result<f64, DeckError> {
        match (radius, b.data.first()) {
            (Some(_), Some(d)) => Err(b.error_at(
                d,
                "give the Hertz constant on the data line or wheel radius=, not both",
            )),
            (Some(r), None) if r > 0.0 => Ok(zhai_hertz_constant(r)),
            (Some(r), None) => Err(b.error(format!("wheel radius must be positive, read {r}"))),
            (None, None) => Err(b.error(
                "pressure-overclosure=HERTZ needs the Hertz constant C_H (N/m^1.5) on a data line, or wheel radius=R (m)",
            )),
            (None, Some(d)) => {
                b.at_most_lines(1)?;
                b.at_most_fields(d, 1)?;
                let c = b.real(d, 0, "Hertz constant C_H (N/m^1.5)")?;
                if c <= 0.0 {
                    return Err(b.error_at(d, format!("Hertz constant must be positive, read {c}")));
                }
                Ok(c)
            }
        }
    }

    // ----- contact pairs and controls -----

    pub(super) fn contact_pair(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let interaction = b.required("INTERACTION")?.to_string();
        let constraint = b.choice(
            "MECHANICAL CONSTRAINT",
            &["PENALTY", "KINEMATIC"],
            "KINEMATIC",
        )?;
        let o = b.origin().clone();
        // ABAQUS/Standard's discretisation choice; railfe's contact is node-to-surface.
        if b.choice(
            "TYPE",
            &["NODE TO SURFACE", "SURFACE TO SURFACE"],
            "NODE TO SURFACE",
        )? == "SURFACE TO SURFACE"
        {
            self.warn(
                &o,
                "*Contact Pair, type=SURFACE TO SURFACE read as node to surface: railfe's contact acts at the slave nodes",
            );
        }
        if constraint != "PENALTY" {
            self.warn(
                &o,
                "*Contact Pair: mechanical constraint=KINEMATIC (the ABAQUS/Explicit default) read as PENALTY: railfe enforces contact by penalty",
            );
        }
        if self.history.in_step() && !self.model.steps.is_empty() {
            self.warn(
                &o,
                "*Contact Pair in a later step: railfe makes every contact pair active from the start of the analysis",
            );
        }
        let cpset = b.value("CPSET")?.map(str::to_string);
        let lines = b.lines("slave surface, master surface")?;
        let several = lines.len() > 1;
        for (i, d) in lines.iter().enumerate() {
            let (slave, master) = self.surface_pair(b, d)?;
            let name = match &cpset {
                Some(c) if several => format!("{c}-{}", i + 1),
                Some(c) => c.clone(),
                None => format!("{}-{}", field(d, 0), field(d, 1)),
            };
            if self
                .model
                .contact_pairs
                .iter()
                .any(|p| key(&p.name) == key(&name))
            {
                return Err(b.error_at(d, format!("contact pair '{name}' is defined twice")));
            }
            let index = self.model.contact_pairs.len();
            self.model.contact_pairs.push(ContactPair {
                name,
                interaction: 0, // resolved at the end of the deck
                slave,
                master,
                penalty_scale: 1.0,
                origin: d.origin.clone(),
            });
            self.contact.pair_interactions.push(Pending {
                target: index,
                key: key(&interaction),
                name: interaction.clone(),
                keyword: b.name(),
                origin: o.clone(),
            });
            if let Some(c) = &cpset {
                self.contact.cpsets.entry(key(c)).or_default().push(index);
            }
        }
        Ok(())
    }

    pub(super) fn contact_controls(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.no_data()?;
        let Some(scale) = b.real_param("SCALE PENALTY")? else {
            return Err(b.error(
                "missing parameter scale penalty= (the only contact control railfe reads)",
            ));
        };
        if scale <= 0.0 {
            return Err(b.error(format!("scale penalty must be positive, read {scale}")));
        }
        let cpset = b.value("CPSET")?.map(|c| (key(c), c.to_string()));
        self.contact.controls.push(Control {
            cpset,
            scale,
            keyword: b.name(),
            origin: b.origin().clone(),
        });
        Ok(())
    }

    // ----- constraints -----

    pub(super) fn tie(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let name = b.required("NAME")?.to_string();
        let adjust = b.choice("ADJUST", &["YES", "NO"], "YES")? == "YES";
        let position_tolerance = b.real_param("POSITION TOLERANCE")?;
        if let Some(t) = position_tolerance.filter(|&t| t <= 0.0) {
            return Err(b.error(format!("position tolerance must be positive, read {t}")));
        }
        let lines = b.lines("slave surface, master surface")?;
        let several = lines.len() > 1;
        for (i, d) in lines.iter().enumerate() {
            let (slave, master) = self.surface_pair(b, d)?;
            let tie_name = if several {
                format!("{name}-{}", i + 1)
            } else {
                name.clone()
            };
            if self
                .model
                .ties
                .iter()
                .any(|t| key(&t.name) == key(&tie_name))
            {
                return Err(b.error_at(d, format!("tie '{tie_name}' is defined twice")));
            }
            self.model.ties.push(Tie {
                name: tie_name,
                slave,
                master,
                position_tolerance,
                adjust,
                origin: d.origin.clone(),
            });
        }
        Ok(())
    }

    pub(super) fn coupling(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.no_data()?;
        let name = b.required("CONSTRAINT NAME")?.to_string();
        let ref_node = self.one(Kind::Node, b, None, b.required("REF NODE")?, "ref node")?;
        let surface = b.required("SURFACE")?;
        if self.find_surface(surface).is_none() {
            return Err(b.error(format!("undefined surface '{surface}'")));
        }
        let surface = key(&self.qualified(surface));
        if self
            .model
            .couplings
            .iter()
            .any(|c| key(&c.name) == key(&name))
        {
            return Err(b.error(format!("coupling '{name}' is defined twice")));
        }
        self.contact.coupling = Some(self.model.couplings.len());
        self.model.couplings.push(Coupling {
            name,
            ref_node,
            surface,
            dofs: Vec::new(), // filled by *Kinematic
            origin: b.origin().clone(),
        });
        Ok(())
    }

    pub(super) fn kinematic(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let Some(index) = self.contact.coupling.take() else {
            return Err(b.error("*Kinematic must follow a *Coupling"));
        };
        let mut dofs = Vec::new();
        for d in b.data.iter().filter(|d| !is_blank(d)) {
            b.at_most_fields(d, 2)?;
            let first = b.dof(d, 0)?;
            let last = if field(d, 1).is_empty() {
                first
            } else {
                b.dof(d, 1)?
            };
            if last < first {
                return Err(b.error_at(d, format!("last dof {last} is below first dof {first}")));
            }
            dofs.extend(first..=last);
        }
        if dofs.is_empty() {
            dofs.extend(1..=6);
        }
        dofs.sort_unstable();
        dofs.dedup();
        if let Some(c) = self.model.couplings.get_mut(index) {
            c.dofs = dofs;
        }
        Ok(())
    }

    pub(super) fn mpc(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        for d in b.lines("MPC type, slave node, master node")? {
            b.at_most_fields(d, 3)?;
            let kind = match field(d, 0).to_ascii_uppercase().as_str() {
                "BEAM" => MpcKind::Beam,
                "TIE" => MpcKind::Tie,
                other => {
                    return Err(b.error_at(
                        d,
                        format!("MPC type '{other}' is not supported (supported: BEAM, TIE)"),
                    ))
                }
            };
            let slave = self.one(Kind::Node, b, Some(d), field(d, 1), "field 2 (slave node)")?;
            let master = self.one(Kind::Node, b, Some(d), field(d, 2), "field 3 (master node)")?;
            if slave == master {
                return Err(b.error_at(d, "slave and master are the same node"));
            }
            self.model.mpcs.push(Mpc {
                kind,
                slave,
                master,
                origin: d.origin.clone(),
            });
        }
        Ok(())
    }

    /// `*Equation`: per equation a line with the number of terms N, then N (node or node
    /// set, dof, coefficient) triplets, up to four per line, continuing on the next lines.
    /// A node set stands for one equation per node, sets taken in their (sorted) order; all
    /// sets of an equation must have as many nodes, a single node repeats.
    pub(super) fn equation(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let lines: Vec<&DataLine> = b.data.iter().filter(|d| !is_blank(d)).collect();
        if lines.is_empty() {
            return Err(b.error("missing data line (number of terms)"));
        }
        let mut at = 0;
        while at < lines.len() {
            let head = lines[at];
            at += 1;
            b.at_most_fields(head, 1)?;
            let n = b.label(head, 0, "number of terms")?;
            if n == 0 {
                return Err(b.error_at(head, "an equation needs at least one term"));
            }
            // The terms: (names, dof, coefficient, line) read until n are given.
            let mut terms: Vec<(Vec<usize>, u8, f64, &DataLine)> = Vec::new();
            while (terms.len() as u64) < n {
                let Some(&d) = lines.get(at) else {
                    return Err(b.error_at(
                        head,
                        format!(
                            "the equation has {n} terms, only {} given before the end of *Equation",
                            terms.len()
                        ),
                    ));
                };
                at += 1;
                let fields = d.fields.len();
                if fields % 3 != 0 {
                    return Err(b.error_at(
                        d,
                        format!("terms are node, dof, coefficient triplets, read {fields} fields"),
                    ));
                }
                if fields / 3 > 4 {
                    return Err(b.error_at(d, "at most four terms per data line"));
                }
                for t in 0..fields / 3 {
                    if terms.len() as u64 == n {
                        return Err(b.error_at(
                            d,
                            format!("more terms than the {n} the equation announces"),
                        ));
                    }
                    let nodes = self.nodes_named(b, d, 3 * t, self.instance)?;
                    let dof = b.dof(d, 3 * t + 1)?;
                    let c = b.real(d, 3 * t + 2, "coefficient")?;
                    terms.push((nodes, dof, c, d));
                }
            }
            if terms[0].2 == 0.0 {
                return Err(b.error_at(
                    terms[0].3,
                    "the coefficient of the first term (the dof eliminated) must not be zero",
                ));
            }
            let count = terms.iter().map(|t| t.0.len()).max().unwrap_or(1);
            if let Some(t) = terms.iter().find(|t| t.0.len() != count && t.0.len() != 1) {
                return Err(b.error_at(
                    t.3,
                    format!(
                        "node sets of one equation must have as many nodes: {} and {count}",
                        t.0.len()
                    ),
                ));
            }
            for k in 0..count {
                let expanded: Vec<EquationTerm> = terms
                    .iter()
                    .map(|(nodes, dof, coefficient, _)| EquationTerm {
                        node: if nodes.len() == 1 { nodes[0] } else { nodes[k] },
                        dof: *dof,
                        coefficient: *coefficient,
                    })
                    .collect();
                let first = expanded[0];
                if let Some(t) = expanded[1..]
                    .iter()
                    .find(|t| t.node == first.node && t.dof == first.dof)
                {
                    return Err(b.error_at(
                        head,
                        format!(
                            "node {} dof {} is the eliminated dof and appears again in the equation",
                            self.model.node_name(t.node),
                            t.dof
                        ),
                    ));
                }
                if let Some(e) = self
                    .model
                    .equations
                    .iter()
                    .find(|e| e.terms[0].node == first.node && e.terms[0].dof == first.dof)
                {
                    return Err(b.error_at(
                        head,
                        format!(
                            "node {} dof {} is already eliminated by the equation at {}",
                            self.model.node_name(first.node),
                            first.dof,
                            e.origin
                        ),
                    ));
                }
                self.model.equations.push(Equation {
                    terms: expanded,
                    origin: head.origin.clone(),
                });
            }
        }
        Ok(())
    }

    /// `*Pre-tension Section, element=<bolt element>, node=<pre-tension node>` (model data):
    /// the bolt (B21, B31 or SPRINGA) is then loaded the ABAQUS way, by `*Cload` on the
    /// pre-tension node's dof 1 (the force) and held by `*Boundary, fixed` on it (see
    /// `history.rs`). The surface= form cuts a solid bolt, which railfe cannot pretension.
    pub(super) fn pre_tension_section(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        if b.value("SURFACE")?.is_some() {
            return Err(b.error(
                "*Pre-tension Section, surface= (a bolt of solid elements) is not supported: model the bolt as B31 (or B21) beam elements or a SPRINGA connector and give *Pre-tension Section, element=<bolt element>, node=<pre-tension node>, or use the railfe keyword *Bolt Load, name=, elset=",
            ));
        }
        if self.history.in_step() {
            return Err(
                b.error("*Pre-tension Section is model data: give it before the first *Step")
            );
        }
        b.no_data()?;
        let node = self.one(
            Kind::Node,
            b,
            None,
            b.required("NODE")?,
            "node= (pre-tension node)",
        )?;
        let element = self.one(Kind::Element, b, None, b.required("ELEMENT")?, "element=")?;
        let el = &self.model.elements[element];
        if !matches!(
            el.etype,
            ElementType::B21 | ElementType::B31 | ElementType::SPRINGA
        ) {
            return Err(b.error(format!(
                "element {} is a {} element: a pre-tension section element= is a bolt of B21, B31 or SPRINGA elements",
                el.label,
                el.etype.name()
            )));
        }
        // The node's dof 1 is read as the bolt force: on a node of the mesh it would also
        // be a real load, so ABAQUS's separate reference node is required.
        if let Some(e) = self.model.elements.iter().find(|e| e.nodes.contains(&node)) {
            return Err(b.error(format!(
                "pre-tension node {} belongs to element {}: give a node of no element (its dof 1 stands for the bolt force)",
                self.model.node_name(node),
                e.label
            )));
        }
        self.history
            .add_pretension_section(b, super::history::PretensionSection { node, element })
    }

    // ----- rail irregularities -----

    pub(super) fn rail_irregularity(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        if b.value("TYPE")?.is_none() {
            return Err(b.error("missing parameter type= (COSINE DIP, TABLE, JOINT or STEP)"));
        }
        let profile = match b
            .choice("TYPE", &["COSINE DIP", "TABLE", "JOINT", "STEP"], "TABLE")?
            .as_str()
        {
            "COSINE DIP" => {
                let [depth, wavelength, start] =
                    Self::irregularity_line(b, ["depth", "wavelength", "start"])?;
                if depth <= 0.0 || wavelength <= 0.0 {
                    return Err(b.error_at(
                        &b.data[0],
                        format!(
                            "depth and wavelength must be positive, read {depth}, {wavelength}"
                        ),
                    ));
                }
                IrregularityProfile::CosineDip {
                    depth,
                    wavelength,
                    start,
                }
            }
            "JOINT" => {
                let [depth, length, centre] =
                    Self::irregularity_line(b, ["depth", "length", "centre"])?;
                if length <= 0.0 {
                    return Err(b.error_at(
                        &b.data[0],
                        format!("length must be positive, read {length}"),
                    ));
                }
                IrregularityProfile::Joint {
                    depth,
                    length,
                    centre,
                }
            }
            "STEP" => {
                let [z, rise] = Self::irregularity_line(b, ["z", "rise"])?;
                IrregularityProfile::Step { z, rise }
            }
            _ => IrregularityProfile::Table(Self::irregularity_table(b)?),
        };
        let index = self.model.irregularities.len();
        if let Some(pair) = b.value("PAIR")? {
            self.contact.irregularity_pairs.push(Pending {
                target: index,
                key: key(pair),
                name: pair.to_string(),
                keyword: b.name(),
                origin: b.origin().clone(),
            });
        }
        self.model.irregularities.push(RailIrregularity {
            pairs: Vec::new(),
            profile,
            origin: b.origin().clone(),
        });
        Ok(())
    }

    /// The one data line of a parametric irregularity: N reals named `names`.
    fn irregularity_line<const N: usize>(
        b: &Block,
        names: [&str; N],
    ) -> Result<[f64; N], DeckError> {
        let lines = b.lines(&names.join(", "))?;
        b.at_most_lines(1)?;
        let d = &lines[0];
        b.at_most_fields(d, N)?;
        let mut out = [0.0; N];
        for (i, name) in names.iter().enumerate() {
            out[i] = b.real(d, i, name)?;
        }
        Ok(out)
    }

    /// (x, mu) pairs, several per line allowed (as `*Amplitude`), x strictly increasing.
    fn irregularity_table(b: &Block) -> Result<Vec<(f64, f64)>, DeckError> {
        let mut points: Vec<(f64, f64)> = Vec::new();
        for d in b.lines("x, mu pairs")? {
            let n = d.fields.len();
            if n % 2 != 0 {
                return Err(b.error_at(d, format!("x, mu pairs expected, read {n} fields")));
            }
            for p in 0..n / 2 {
                let x = b.real(d, 2 * p, "x")?;
                let mu = b.real(d, 2 * p + 1, "irregularity mu")?;
                if let Some(&(x0, _)) = points.last() {
                    if x <= x0 {
                        return Err(b.error_at(d, format!("x must increase: {x} follows {x0}")));
                    }
                }
                points.push((x, mu));
            }
        }
        if points.len() < 2 {
            return Err(b.error("type=TABLE needs at least two (x, mu) points"));
        }
        Ok(points)
    }

    // ----- end of deck -----

    /// Resolve what may be named before it is defined, and check couplings are complete.
    pub(super) fn finish_contact(&mut self) -> Result<(), DeckError> {
        let state = &self.contact;
        for p in &state.pair_interactions {
            let Some(&i) = state.interaction_keys.get(&p.key) else {
                return Err(DeckError::new(
                    p.origin.clone(),
                    Some(&p.keyword),
                    format!("undefined surface interaction '{}'", p.name),
                ));
            };
            if let Some(pair) = self.model.contact_pairs.get_mut(p.target) {
                pair.interaction = i;
            }
        }
        for c in &state.controls {
            let targets: Vec<usize> = match &c.cpset {
                Some((_, name)) => state.pairs_named(&self.model.contact_pairs, name),
                None => (0..self.model.contact_pairs.len()).collect(),
            };
            if targets.is_empty() {
                let message = match &c.cpset {
                    Some((_, name)) => format!("undefined contact pair set '{name}'"),
                    None => {
                        "no *Contact Pair in the deck for scale penalty to apply to".to_string()
                    }
                };
                return Err(DeckError::new(c.origin.clone(), Some(&c.keyword), message));
            }
            for t in targets {
                if let Some(pair) = self.model.contact_pairs.get_mut(t) {
                    pair.penalty_scale = c.scale;
                }
            }
        }
        for p in &state.irregularity_pairs {
            let names: Vec<String> = state
                .pairs_named(&self.model.contact_pairs, &p.name)
                .into_iter()
                .filter_map(|i| self.model.contact_pairs.get(i).map(|c| c.name.clone()))
                .collect();
            if names.is_empty() {
                return Err(DeckError::new(
                    p.origin.clone(),
                    Some(&p.keyword),
                    format!("pair={}: undefined contact pair or cpset", p.name),
                ));
            }
            if let Some(irr) = self.model.irregularities.get_mut(p.target) {
                irr.pairs = names;
            }
        }
        if let Some(c) = self.model.couplings.iter().find(|c| c.dofs.is_empty()) {
            return Err(DeckError::new(
                c.origin.clone(),
                Some("*Coupling"),
                format!(
                    "coupling '{}' is not followed by *Kinematic (railfe implements kinematic couplings only)",
                    c.name
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zhai_constant_for_a_460_mm_wheel() {
        // 0.46^-0.115 = e^(0.115 * 0.776529) = 1.09341, so G = 3.86 * 1.09341e-8 =
        // 4.2206e-8 m/N^(2/3) and C_H = G^-1.5 = 1 / 8.6707e-12 = 1.1533e11 N/m^1.5.
        // Hand arithmetic to 5 significant figures, hence the 1e-4 relative tolerance.
        let c = zhai_hertz_constant(0.46);
        assert!((c / 1.1533e11 - 1.0).abs() < 1e-4, "{c}");
    }
}

#[cfg(test)]
mod pretension_tests {
    use crate::deck::reader::read_str;

    /// A SPRINGA bolt 10 between nodes 1 and 2, a free node 9 for the pre-tension section,
    /// and `steps` after it.
    fn deck(section: &str, steps: &str) -> String {
        format!(
            "*Node\n1, 0., 0., 0.\n2, 0., 0., 0.1\n3, 0., 0.1, 0.\n9, 0., 0., 0.05\n*Element, type=SPRINGA, elset=BOLT\n10, 1, 2\n*Element, type=MASS, elset=M\n11, 3\n*Spring, elset=BOLT\n1e9\n*Mass, elset=M\n1.\n*Amplitude, name=A\n0, 0, 1e-3, 1\n{section}{steps}"
        )
    }

    const STEPS: &str = "*Step, name=Pre\n*Dynamic, Explicit\n, 1e-3\n*Cload, amplitude=A\n9, 1, 2e5\n3, 2, 5.\n*End Step\n*Step, name=Hold\n*Dynamic, Explicit\n, 1e-3\n*Boundary, fixed\n9, 1, 1\n*End Step\n";

    #[test]
    fn the_pre_tension_node_cload_is_the_bolt_force_and_its_fixed_boundary_holds_it() {
        let m = read_str(
            &deck("*Pre-tension Section, element=10, node=9\n", STEPS),
            "pt.inp",
        )
        .unwrap();
        let bolt = m.elements.iter().position(|e| e.label == 10).unwrap();
        let pre = &m.steps[0].bolt_loads;
        assert_eq!(pre.len(), 1);
        assert_eq!(pre[0].elements, vec![bolt]);
        assert_eq!(pre[0].force, Some(2e5));
        assert_eq!(pre[0].amplitude.as_deref(), Some("A"));
        // The pre-tension node's dof 1 is no nodal load; node 3's load stays one.
        assert_eq!(m.steps[0].cloads.len(), 1);
        assert_eq!(m.steps[0].cloads[0].nodes, vec![2]);
        let hold = &m.steps[1].bolt_loads;
        assert_eq!(hold.len(), 1);
        assert_eq!(hold[0].force, None);
        assert_eq!(hold[0].name, pre[0].name);
    }

    fn error(text: &str) -> String {
        read_str(text, "pt.inp").unwrap_err().message
    }

    #[test]
    fn pre_tension_section_errors() {
        let e = error(&deck("*Pre-tension Section, surface=S, node=9\n", ""));
        assert!(
            e.contains(
                "surface= (a bolt of solid elements) is not supported: model the bolt as B31"
            ),
            "{e}"
        );
        let e = error(&deck("*Pre-tension Section, element=11, node=9\n", ""));
        assert!(e.contains("element 11 is a MASS element"), "{e}");
        let e = error(&deck("*Pre-tension Section, element=10, node=3\n", ""));
        assert!(
            e.contains("pre-tension node N3 belongs to element 11"),
            "{e}"
        );
        let e = error(&deck("*Pre-tension Section, element=12, node=9\n", ""));
        assert!(e.contains("undefined element 12"), "{e}");
        let section = "*Pre-tension Section, element=10, node=9\n";
        let step = |body: &str| format!("*Step\n*Dynamic, Explicit\n, 1e-3\n{body}*End Step\n");
        let e = error(&deck(section, &step("*Cload\n9, 2, 1e5\n")));
        assert!(
            e.contains("only its dof 1 (the bolt force) takes a *Cload"),
            "{e}"
        );
        let e = error(&deck(section, &step("*Cload\n9, 1, -1e5\n")));
        assert!(e.contains("must be positive (tension)"), "{e}");
        let e = error(&deck(section, &step("*Boundary\n9, 1, 1\n")));
        assert!(
            e.contains("railfe holds a bolt with *Boundary, fixed"),
            "{e}"
        );
        let e = error(&deck(section, &step("*Boundary, fixed\n3, 1, 1\n")));
        assert!(
            e.contains("*Boundary, fixed is supported on pre-tension nodes only"),
            "{e}"
        );
        let e = error(&deck(
            section,
            &step("*Pre-tension Section, element=10, node=9\n"),
        ));
        assert!(e.contains("model data"), "{e}");
        let e = error(&deck(&format!("{section}{section}"), ""));
        assert!(e.contains("already has a *Pre-tension Section"), "{e}");
    }
}
