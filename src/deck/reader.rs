//! Deck reader: keyword blocks -> [`Model`].
//!
//! The deck is read in one pass. A `*Part` is recorded as a range of blocks and replayed for
//! every `*Instance` of it, with the instance's transform applied to its nodes and its set and
//! surface names qualified by the instance name (`Rail-1.Set-2`). Labels are unique per
//! instance; flat decks (no parts) and assembly-level definitions have no instance.
//! References that may be written before their target (materials, amplitudes) are checked
//! at the end, with the origin of the referring line.
//!
//! Model data keywords live in `model_data.rs`, contact and constraint keywords in
//! `contact.rs`, step (history) keywords in `history.rs`.

use super::block::{self, Block};
use super::contact::ContactState;
use super::history::History;
use super::keywords::{self, Level, Support};
use super::lexer;
use crate::error::DeckError;
use crate::model::{ElementType, Model, Origin, Property};
use std::collections::HashMap;
use std::path::Path;

/// Node output variables railfe can write (field and history).
pub const NODE_OUTPUT_VARIABLES: &[&str] = &[
    "U", "U1", "U2", "U3", "UR", "UR1", "UR2", "UR3", "V", "V1", "V2", "V3", "VR", "VR1", "VR2",
    "VR3", "A", "A1", "A2", "A3", "AR", "AR1", "AR2", "AR3", "RF", "RF1", "RF2", "RF3", "RM",
    "RM1", "RM2", "RM3",
];

/// Element output variables railfe can write (`SF`, `SF1`-`SF3`: beam section forces,
/// history only; the strains `E`, `LE` (the same small strain) and `PE` of continuum
/// elements, engineering shears; `MISESEND`: a beam's Mises stress at its element ends,
/// railfe's own, history only; `MISES` of a beam is ABAQUS's, at the integration point).
pub const ELEMENT_OUTPUT_VARIABLES: &[&str] = &[
    "S", "S11", "S22", "S33", "S12", "S13", "S23", "MISES", "PEEQ", "SF", "SF1", "SF2", "SF3", "E",
    "E11", "E22", "E33", "E12", "E13", "E23", "LE", "LE11", "LE22", "LE33", "LE12", "LE13", "LE23",
    "PE", "PE11", "PE22", "PE33", "PE12", "PE13", "PE23", "MISESEND",
];

/// Whole-model energies (`*Energy Output`, history `variable=PRESELECT`).
pub const ENERGY_OUTPUT_VARIABLES: &[&str] = &[
    "ALLKE", "ALLIE", "ALLSE", "ALLAE", "ALLVD", "ALLPD", "ALLFD", "ALLWK", "ETOTAL",
];

/// Field output `variable=PRESELECT`, as railfe defines it (ABAQUS/Explicit's preselection
/// includes PEEQ too; it is zero for elastic elements).
pub const FIELD_PRESELECT_NODE: &[&str] = &["U", "V", "A", "RF"];
pub const FIELD_PRESELECT_ELEMENT: &[&str] = &["S", "MISES", "PEEQ"];

/// Read a deck file (following `*Include` relative to each including file) to run: an
/// empty deck, or one without a `*Step`, is refused (there is nothing to run; `railfe check`
/// refuses it too, so that a deck that passes `check` starts with `run`).
pub fn read_file(path: &Path) -> Result<Model, DeckError> {
    let lexed = lexer::lex_file(path).map_err(capped)?;
    let name = path.display().to_string();
    let model = read_lines(lexed, &name)?;
    require_step(&model, &name).map_err(capped)?;
    Ok(model)
}

/// Read deck text; `*Include` paths are relative to the current directory. Model data
/// without a `*Step` is accepted here (meshes, and tests of model data); an empty deck is
/// refused.
pub fn read_str(text: &str, file_name: &str) -> Result<Model, DeckError> {
    read_str_in(text, file_name, Path::new(""))
}

/// [`read_str`] with `*Include` paths relative to `base_dir`.
pub fn read_str_in(text: &str, file_name: &str, base_dir: &Path) -> Result<Model, DeckError> {
    let lexed = lexer::lex_str(text, file_name, base_dir).map_err(capped)?;
    read_lines(lexed, file_name)
}

fn read_lines(lexed: lexer::Lexed, file_name: &str) -> Result<Model, DeckError> {
    let last_line = lexed.last_line.max(1);
    let end = Origin {
        file: file_name.to_string(),
        line: last_line,
    };
    if lexed.lines.is_empty() {
        return Err(DeckError::new(
            end,
            None,
            "the deck is empty: no keyword lines (comments and blank lines only)",
        ));
    }
    let mut blocks = block::group(lexed.lines).map_err(capped)?;
    for b in &mut blocks {
        keywords::canonicalize(b).map_err(capped)?;
    }
    let mut reader = Reader::new(file_name);
    reader.model.warnings = lexed.warnings;
    reader.last_line = end;
    reader.run(&blocks).map_err(capped)?;
    let mut model = reader.finish().map_err(capped)?;
    for w in &mut model.warnings {
        *w = cap_tokens(w);
    }
    Ok(model)
}

/// A deck to run needs a step.
fn require_step(model: &Model, file_name: &str) -> Result<(), DeckError> {
    if model.steps.is_empty() {
        let line = model
            .elements
            .last()
            .map(|e| e.origin.line)
            .unwrap_or(1)
            .max(1);
        return Err(DeckError::new(
            Origin {
                file: file_name.to_string(),
                line,
            },
            None,
            "the deck has no *Step: it defines a model but no analysis to run (add *Step, *Dynamic, Explicit or *Frequency, ..., *End Step)",
        ));
    }
    Ok(())
}

/// Longest quoted or unbroken piece of user text a message repeats.
const MAX_TOKEN_CHARS: usize = 80;

/// The error with every long token of user text cut to [`MAX_TOKEN_CHARS`] characters and
/// `...`, so a hostile 1 MiB field does not come back whole in the message.
fn capped(mut e: DeckError) -> DeckError {
    e.message = cap_tokens(&e.message);
    e
}

/// `message` with each quoted span (`'...'`) and each run of non-blank characters longer
/// than [`MAX_TOKEN_CHARS`] shortened.
pub(super) fn cap_tokens(message: &str) -> String {
    if message.len() <= MAX_TOKEN_CHARS {
        return message.to_string();
    }
    let mut out = String::with_capacity(message.len().min(4096));
    let mut run = 0usize; // characters in the current quoted span or unbroken run
    let mut quoted = false;
    let mut cut = false;
    let mut previous = ' ';
    for c in message.chars() {
        // A quote opens after a blank, `(` or `=` (an apostrophe inside a word does not).
        let opens = !quoted && c == '\'' && matches!(previous, ' ' | '(' | '=');
        let closes = quoted && c == '\'';
        previous = c;
        if opens || closes || (!quoted && c.is_whitespace()) {
            quoted ^= opens || closes;
            run = 0;
            cut = false;
            out.push(c);
            continue;
        }
        run += 1;
        if run <= MAX_TOKEN_CHARS {
            out.push(c);
        } else if !cut {
            out.push_str("...");
            cut = true;
        }
    }
    out
}

/// Rigid placement of an instance: translate first, then rotate about the axis a -> b
/// (the order ABAQUS documents for the `*Instance` data lines).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Transform {
    translation: [f64; 3],
    /// Point a, unit axis a -> b, angle (radians).
    rotation: Option<([f64; 3], [f64; 3], f64)>,
}

impl Transform {
    pub(super) fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        let p = [
            x[0] + self.translation[0],
            x[1] + self.translation[1],
            x[2] + self.translation[2],
        ];
        let Some((a, k, angle)) = self.rotation else {
            return p;
        };
        // Rodrigues: v' = v cos + (k x v) sin + k (k . v)(1 - cos)
        let v = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
        let (s, c) = angle.sin_cos();
        let kxv = [
            k[1] * v[2] - k[2] * v[1],
            k[2] * v[0] - k[0] * v[2],
            k[0] * v[1] - k[1] * v[0],
        ];
        let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
        let mut out = [0.0; 3];
        for i in 0..3 {
            out[i] = a[i] + v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c);
        }
        out
    }
}

/// A `*Part` ... `*End Part` range of blocks.
struct Part {
    start: usize,
    end: usize,
}

/// A section or property waiting for its material (materials usually follow the parts).
pub(super) struct PendingSection {
    pub property: usize,
    /// Upper-case key and the name as written.
    pub material: String,
    pub material_name: String,
    pub origin: Origin,
    pub keyword: String,
}

pub(super) struct Reader {
    pub model: Model,
    parts: HashMap<String, Part>,
    /// (instance, label) -> index.
    pub node_ids: HashMap<(Option<usize>, u64), usize>,
    pub elem_ids: HashMap<(Option<usize>, u64), usize>,
    /// Instance whose definitions are being read (`None`: flat deck or assembly level).
    pub instance: Option<usize>,
    transform: Transform,
    in_assembly: Option<Origin>,
    instance_origin: Option<Origin>,
    /// The material that `*Density`, `*Elastic`, ... apply to.
    pub material: Option<usize>,
    pub material_keys: HashMap<String, usize>,
    pub pending_sections: Vec<PendingSection>,
    /// (upper-case name, name as written, keyword, origin) of every amplitude reference.
    pub pending_amplitudes: Vec<(String, String, String, Origin)>,
    /// Where each element got its property, for double assignments.
    pub property_origin: HashMap<usize, Origin>,
    pub history: History,
    pub contact: ContactState,
    /// `*Solid Section, controls=` references, resolved at the end of the deck:
    /// (property, upper-case name, name as written, origin).
    pub pending_controls: Vec<(usize, String, String, Origin)>,
    /// The last line of the deck, for refusals about the deck as a whole.
    pub last_line: Origin,
}

/// Upper-case key of a name (spaces inside names are significant).
pub(super) fn key(name: &str) -> String {
    name.trim().to_ascii_uppercase()
}

impl Reader {
    fn new(file_name: &str) -> Self {
        Reader {
            model: Model {
                file: file_name.to_string(),
                ..Model::default()
            },
            parts: HashMap::new(),
            node_ids: HashMap::new(),
            elem_ids: HashMap::new(),
            instance: None,
            transform: Transform::default(),
            in_assembly: None,
            instance_origin: None,
            material: None,
            material_keys: HashMap::new(),
            pending_sections: Vec::new(),
            pending_amplitudes: Vec::new(),
            property_origin: HashMap::new(),
            history: History::default(),
            contact: ContactState::default(),
            pending_controls: Vec::new(),
            last_line: Origin::default(),
        }
    }

    pub fn warn(&mut self, origin: &Origin, message: impl std::fmt::Display) {
        self.model.warnings.push(format!("{origin}: {message}"));
    }

    fn run(&mut self, blocks: &[Block]) -> Result<(), DeckError> {
        let mut i = 0;
        while let Some(b) = blocks.get(i) {
            self.material = self.material.filter(|_| is_material_keyword(&b.kw.key));
            self.contact.next_keyword(&b.kw.key);
            match b.kw.key.as_str() {
                "PART" => {
                    i = self.define_part(blocks, i)?;
                    continue;
                }
                "END PART" => return Err(b.error("*End Part without *Part")),
                "ASSEMBLY" => {
                    b.check_params()?;
                    b.no_data()?;
                    if self.in_assembly.is_some() || self.history.in_step() {
                        return Err(b.error("*Assembly inside an *Assembly or a *Step"));
                    }
                    self.in_assembly = Some(b.origin().clone());
                }
                "END ASSEMBLY" => {
                    b.check_params()?;
                    if self.in_assembly.take().is_none() {
                        return Err(b.error("*End Assembly without *Assembly"));
                    }
                    if self.instance.is_some() {
                        return Err(b.error("*End Assembly inside an *Instance"));
                    }
                }
                "INSTANCE" => self.begin_instance(blocks, b)?,
                "END INSTANCE" => {
                    b.check_params()?;
                    if self.instance_origin.take().is_none() {
                        return Err(b.error("*End Instance without *Instance"));
                    }
                    self.instance = None;
                    self.transform = Transform::default();
                }
                _ => self.keyword(b)?,
            }
            i += 1;
        }
        if let Some(o) = &self.instance_origin {
            return Err(DeckError::new(
                o.clone(),
                Some("*Instance"),
                "unterminated *Instance: no *End Instance before the end of the deck",
            ));
        }
        if let Some(o) = &self.in_assembly {
            return Err(DeckError::new(
                o.clone(),
                Some("*Assembly"),
                "unterminated *Assembly: no *End Assembly before the end of the deck",
            ));
        }
        self.history.check_terminated()
    }

    /// Record `*Part` ... `*End Part`; returns the index after `*End Part`.
    fn define_part(&mut self, blocks: &[Block], at: usize) -> Result<usize, DeckError> {
        let b = &blocks[at.min(blocks.len().saturating_sub(1))];
        b.check_params()?;
        b.no_data()?;
        let name = b.required("NAME")?;
        if self.in_assembly.is_some() || self.history.in_step() {
            return Err(b.error("*Part inside an *Assembly or a *Step"));
        }
        let mut end = at + 1;
        loop {
            match blocks.get(end) {
                None => {
                    return Err(b.error(format!(
                        "unterminated *Part '{name}': no *End Part before the end of the deck"
                    )))
                }
                Some(e) if e.kw.key == "END PART" => break,
                Some(e) if matches!(e.kw.key.as_str(), "PART" | "ASSEMBLY" | "STEP") => {
                    return Err(e.error(format!(
                        "{} inside *Part '{name}' (missing *End Part?)",
                        e.name()
                    )))
                }
                Some(_) => end += 1,
            }
        }
        if self.parts.contains_key(&key(name)) {
            return Err(b.error(format!("part '{name}' is defined twice")));
        }
        self.parts.insert(key(name), Part { start: at + 1, end });
        Ok(end + 1)
    }

    fn begin_instance(&mut self, blocks: &[Block], b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let name = b.required("NAME")?;
        let part_name = b.required("PART")?;
        if self.in_assembly.is_none() {
            return Err(b.error("*Instance outside *Assembly"));
        }
        if self.instance_origin.is_some() {
            return Err(b.error("*Instance inside another *Instance (missing *End Instance?)"));
        }
        if self.model.instances.iter().any(|n| key(n) == key(name)) {
            return Err(b.error(format!("instance '{name}' is defined twice")));
        }
        let (start, end) = match self.parts.get(&key(part_name)) {
            Some(p) => (p.start, p.end),
            None => return Err(b.error(format!("undefined part '{part_name}'"))),
        };
        self.transform = instance_transform(b)?;
        self.model.instances.push(name.to_string());
        self.instance = Some(self.model.instances.len() - 1);
        self.instance_origin = Some(b.origin().clone());
        for pb in blocks.get(start..end).unwrap_or_default() {
            self.material = self.material.filter(|_| is_material_keyword(&pb.kw.key));
            self.contact.next_keyword(&pb.kw.key);
            match pb.kw.key.as_str() {
                "INSTANCE" | "END INSTANCE" | "END ASSEMBLY" | "END STEP" => {
                    return Err(pb.error(format!("{} is not allowed inside a *Part", pb.name())))
                }
                _ => self.keyword(pb)?,
            }
        }
        Ok(())
    }

    /// One keyword that is not a structural one (parts, assembly, instances).
    fn keyword(&mut self, b: &Block) -> Result<(), DeckError> {
        let k = b.kw.key.as_str();
        let Some(spec) = b.spec else {
            return Err(unknown_keyword(b));
        };
        let in_step = self.history.in_step();
        if spec.level == Level::Step && !in_step {
            return Err(if k == "END STEP" {
                b.error("*End Step without *Step")
            } else {
                b.error(format!(
                    "{} is step data: it must be inside a *Step",
                    b.name()
                ))
            });
        }
        if spec.level == Level::Model && in_step {
            return Err(b.error(format!(
                "{} is model data: it is not allowed inside a *Step (missing *End Step?)",
                b.name()
            )));
        }
        if is_material_keyword(k) && k != "MATERIAL" && self.material.is_none() {
            return Err(b.error(format!("{} must follow a *Material", b.name())));
        }
        if matches!(
            k,
            "MATERIAL"
                | "SURFACE INTERACTION"
                | "AMPLITUDE"
                | "INITIAL CONDITIONS"
                | "STEP"
                | "HEADING"
                | "SECTION CONTROLS"
        ) && (self.instance.is_some() || self.in_assembly.is_some())
        {
            return Err(b.error(format!(
                "{} is not allowed inside a *Part, *Instance or *Assembly",
                b.name()
            )));
        }
        match k {
            "HEADING" => self.heading(b),
            "PREPRINT" => {
                b.check_params()?;
                b.no_data()
            }
            "RESTART" => self.restart(b),
            "NODE" => self.node(b),
            "ELEMENT" => self.element(b),
            "NSET" => self.set(b, true),
            "ELSET" => self.set(b, false),
            "SOLID SECTION" => self.solid_section(b),
            "SECTION CONTROLS" => self.section_controls(b),
            "BEAM SECTION" => self.beam_section(b),
            "MASS" => self.mass(b),
            "ROTARY INERTIA" => self.rotary_inertia(b),
            "SPRING" => self.connector(b, true),
            "DASHPOT" => self.connector(b, false),
            "RIGID BODY" => self.rigid_body(b),
            "SURFACE" => self.surface(b),
            "MATERIAL" => self.material(b),
            "DENSITY" => self.density(b),
            "ELASTIC" => self.elastic(b),
            "DAMPING" => self.damping(b),
            "PLASTIC" => self.plastic(b),
            "DRUCKER PRAGER" => self.drucker_prager(b),
            "DRUCKER PRAGER HARDENING" => self.drucker_prager_hardening(b),
            "AMPLITUDE" => self.amplitude(b),
            "INITIAL CONDITIONS" => self.initial_conditions(b),
            "STEP" => self.begin_step(b),
            "END STEP" => self.end_step(b),
            "DYNAMIC" => self.dynamic(b),
            "FREQUENCY" => self.frequency(b),
            "BULK VISCOSITY" => self.bulk_viscosity(b),
            "GLOBAL DAMPING" => self.global_damping(b),
            "FIXED MASS SCALING" => self.mass_scaling(b, false),
            "VARIABLE MASS SCALING" => self.mass_scaling(b, true),
            "BOUNDARY" => self.boundary(b),
            "CLOAD" => self.cload(b),
            "DLOAD" => self.dload(b),
            "DSLOAD" => self.dsload(b),
            "OUTPUT" => self.output(b),
            "NODE OUTPUT" => self.node_output(b),
            "ELEMENT OUTPUT" => self.element_output(b),
            "ENERGY OUTPUT" => self.energy_output(b),
            "SURFACE INTERACTION" => self.surface_interaction(b),
            "FRICTION" => self.friction(b),
            "SURFACE BEHAVIOR" => self.surface_behavior(b),
            "CONTACT PAIR" => self.contact_pair(b),
            "CONTACT CONTROLS" => self.contact_controls(b),
            "TIE" => self.tie(b),
            "COUPLING" => self.coupling(b),
            "KINEMATIC" => self.kinematic(b),
            "MPC" => self.mpc(b),
            "EQUATION" => self.equation(b),
            "PRE-TENSION SECTION" => self.pre_tension_section(b),
            "RAIL IRREGULARITY" => self.rail_irregularity(b),
            "BOLT LOAD" => self.bolt_load(b),
            "CONTACT OUTPUT" => self.contact_output(b),
            _ => match spec.support {
                Support::Warned => {
                    let o = b.origin().clone();
                    self.warn(&o, format!("{}: {}", b.name(), spec.note));
                    Ok(())
                }
                Support::Rejected => {
                    Err(b.error(format!("{} is not supported: {}", spec.name, spec.note)))
                }
                Support::Honoured => Err(unknown_keyword(b)),
            },
        }
    }

    /// `*Restart, write` is skipped with a warning; `*Restart, read` (a deck that continues
    /// an earlier job) is refused before its references to that job fail one by one.
    fn restart(&mut self, b: &Block) -> Result<(), DeckError> {
        if b.flag("READ") {
            return Err(b.error(
                "*Restart, read: railfe continues a run with `railfe run DECK --restart` (the restart point in the run's output directory), not from the deck",
            ));
        }
        b.check_params()?;
        b.no_data()?;
        for ignored in ["TIME MARKS", "STEP", "INC", "END STEP", "TIME INTERVAL"] {
            let given = match ignored {
                "TIME MARKS" => b.flag(ignored),
                _ => b.kw.param(ignored).is_some(),
            };
            if given {
                let o = b.origin().clone();
                self.warn(
                    &o,
                    format!(
                        "*Restart: {} is not used: railfe writes restart points by frequency= or number interval=",
                        ignored.to_ascii_lowercase()
                    ),
                );
            }
        }
        self.restart_write(b)
    }

    fn heading(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let text: Vec<&str> = b.data.iter().map(|d| d.raw.as_str()).collect();
        if !self.model.heading.is_empty() && !text.is_empty() {
            self.model.heading.push('\n');
        }
        self.model.heading.push_str(&text.join("\n"));
        Ok(())
    }

    /// Record a reference to an amplitude (checked at the end); returns its key.
    pub fn amplitude_ref(&mut self, b: &Block) -> Result<Option<String>, DeckError> {
        let Some(name) = b.value("AMPLITUDE")? else {
            return Ok(None);
        };
        let k = key(name);
        self.pending_amplitudes
            .push((k.clone(), name.to_string(), b.name(), b.origin().clone()));
        Ok(Some(k))
    }

    pub fn transform_point(&self, x: [f64; 3]) -> [f64; 3] {
        self.transform.apply(x)
    }

    // ----- end of deck -----

    fn finish(mut self) -> Result<Model, DeckError> {
        for p in &self.pending_sections {
            let Some(&m) = self.material_keys.get(&p.material) else {
                return Err(DeckError::new(
                    p.origin.clone(),
                    Some(&p.keyword),
                    format!("undefined material '{}'", p.material_name),
                ));
            };
            let mat = &self.model.materials[m];
            let missing = match (mat.density, mat.elastic) {
                (None, _) => Some("*Density"),
                (_, None) => Some("*Elastic"),
                _ => None,
            };
            if let Some(what) = missing {
                return Err(DeckError::new(
                    p.origin.clone(),
                    Some(&p.keyword),
                    format!("material '{}' has no {what}", mat.name),
                ));
            }
            match self.model.properties.get_mut(p.property) {
                Some(Property::Solid { material, .. }) | Some(Property::Beam { material, .. }) => {
                    *material = m
                }
                _ => {}
            }
        }
        for (property, k, name, origin) in &self.pending_controls {
            if !self.model.section_controls.contains_key(k) {
                return Err(DeckError::new(
                    origin.clone(),
                    Some("*Solid Section"),
                    format!(
                        "undefined section controls '{name}' (controls= names a *Section Controls)"
                    ),
                ));
            }
            self.model.property_controls.insert(*property, k.clone());
        }
        for mat in &self.model.materials {
            if let Some(crate::model::Plasticity::DruckerPrager { hardening, .. }) = &mat.plasticity
            {
                if hardening.table.is_empty() {
                    return Err(DeckError::new(
                        mat.origin.clone(),
                        Some("*Material"),
                        format!(
                            "material '{}' has *Drucker Prager but no *Drucker Prager Hardening",
                            mat.name
                        ),
                    ));
                }
            }
        }
        for (k, name, keyword, origin) in &self.pending_amplitudes {
            if !self.model.amplitudes.contains_key(k) {
                return Err(DeckError::new(
                    origin.clone(),
                    Some(keyword),
                    format!("undefined amplitude '{name}'"),
                ));
            }
        }
        if let Some(e) = self
            .model
            .elements
            .iter()
            .find(|e| e.property.is_none() && !e.etype.is_rigid())
        {
            let what = match e.etype {
                ElementType::SPRINGA => "*Spring",
                ElementType::DASHPOTA => "*Dashpot",
                ElementType::MASS => "*Mass",
                ElementType::ROTARYI => "*Rotary Inertia",
                ElementType::B21 | ElementType::B31 => "*Beam Section",
                _ => "*Solid Section",
            };
            let name = match e.instance.and_then(|i| self.model.instances.get(i)) {
                Some(inst) => format!("{inst}.{}", e.label),
                None => e.label.to_string(),
            };
            return Err(DeckError::new(
                e.origin.clone(),
                Some("*Element"),
                format!(
                    "element {name} ({}) has no section or property (expected a {what})",
                    e.etype.name()
                ),
            ));
        }
        self.finish_contact()?;
        self.model.boundaries = self.history.model_boundaries();
        Ok(self.model)
    }
}

fn is_material_keyword(k: &str) -> bool {
    matches!(
        k,
        "MATERIAL"
            | "DENSITY"
            | "ELASTIC"
            | "DAMPING"
            | "PLASTIC"
            | "DRUCKER PRAGER"
            | "DRUCKER PRAGER HARDENING"
    )
}

fn unknown_keyword(b: &Block) -> DeckError {
    b.error(format!(
        "unknown or unsupported keyword (supported: {})",
        keywords::honoured_names().join(", ")
    ))
}

/// `*Instance` data: line 1 translation, line 2 rotation (a, b, angle in degrees).
fn instance_transform(b: &Block) -> Result<Transform, DeckError> {
    b.at_most_lines(2)?;
    let mut t = Transform::default();
    if let Some(d) = b.data.first() {
        b.at_most_fields(d, 3)?;
        for (i, what) in ["x translation", "y translation", "z translation"]
            .iter()
            .enumerate()
        {
            t.translation[i] = b.real_or(d, i, what, 0.0)?;
        }
    }
    if let Some(d) = b.data.get(1) {
        b.at_most_fields(d, 7)?;
        let mut v = [0.0; 7];
        let names = ["a x", "a y", "a z", "b x", "b y", "b z", "angle (degrees)"];
        for (i, what) in names.iter().enumerate() {
            v[i] = b.real(d, i, what)?;
        }
        let axis = [v[3] - v[0], v[4] - v[1], v[5] - v[2]];
        let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if len == 0.0 {
            return Err(b.error_at(d, "rotation axis: points a and b coincide"));
        }
        t.rotation = Some((
            [v[0], v[1], v[2]],
            [axis[0] / len, axis[1] / len, axis[2] / len],
            v[6].to_radians(),
        ));
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_of_120_degrees_about_the_cube_diagonal_permutes_the_axes() {
        // A turn of 120 degrees about (1, 1, 1) maps x -> y -> z -> x (exact in theory;
        // 1e-15 allows for the round-off of sin/cos of 2 pi / 3).
        let t = Transform {
            translation: [0.0; 3],
            rotation: Some(([0.0; 3], [1.0 / 3f64.sqrt(); 3], 120f64.to_radians())),
        };
        let y = t.apply([1.0, 0.0, 0.0]);
        for (got, want) in y.iter().zip([0.0, 1.0, 0.0]) {
            assert!((got - want).abs() < 1e-15, "{y:?}");
        }
    }

    #[test]
    fn translation_is_applied_before_the_rotation() {
        // Translate (1, 0, 0) by (1, 0, 0) to (2, 0, 0), then turn 90 degrees about the
        // z axis through the origin: (0, 2, 0). Rotating first would give (1, 1, 0).
        let t = Transform {
            translation: [1.0, 0.0, 0.0],
            rotation: Some(([0.0; 3], [0.0, 0.0, 1.0], 90f64.to_radians())),
        };
        let p = t.apply([1.0, 0.0, 0.0]);
        assert!((p[0]).abs() < 1e-15 && (p[1] - 2.0).abs() < 1e-15, "{p:?}");
    }
}
