//! Step (history) keywords and the ABAQUS propagation rules.
//!
//! Boundary conditions and loads stay active from step to step. In a later step, `op=MOD`
//! (the default) adds new ones and replaces those already acting on the same node and dof
//! (for loads: the same element and load type); `op=NEW` first removes all of that keyword's
//! step-level definitions. Each active (node, dof) or (element, load) entry remembers the data
//! line that set it, so a step's list is rebuilt from the surviving entries of each line.
//! Model-level boundaries (outside any step) go to `Model::boundaries` and stay in every step.
//! Output requests also carry over to later steps unless `*Output, op=NEW` removes the
//! earlier requests of that kind (field or history). `*Bolt Load`s carry over by name: a
//! later step's `*Bolt Load` of the same name replaces the earlier one (typically with `fix`).
//! `*Contact Output` names its pairs when read: without `cpset=`, `master=` or `slave=` it
//! covers the pairs defined so far.

use super::block::{field, is_blank, Block};
use super::reader::key;
use super::reader::{
    Reader, ELEMENT_OUTPUT_VARIABLES, ENERGY_OUTPUT_VARIABLES, FIELD_PRESELECT_ELEMENT,
    FIELD_PRESELECT_NODE, NODE_OUTPUT_VARIABLES,
};
use super::resolve::Kind;
use crate::error::DeckError;
use crate::model::*;
use std::collections::BTreeMap;

/// ABAQUS/Explicit default when `*Output, field` gives no interval: 20 evenly spaced
/// intervals (Abaqus Keywords Reference, *OUTPUT, NUMBER INTERVAL).
const FIELD_DEFAULT_INTERVALS: usize = 20;
/// History output without an interval: 200 evenly spaced intervals, the default that
/// Abaqus/CAE proposes for Explicit history requests (not checked against the Keywords
/// Reference, which could not be consulted here). Dense enough to resolve impact peaks.
const HISTORY_DEFAULT_INTERVALS: usize = 200;

/// Active entries keyed by (node or element, dof or load tag) -> index of the data line
/// (source) that set them.
struct Table<S> {
    sources: Vec<S>,
    active: BTreeMap<(usize, u8), usize>,
}

impl<S> Default for Table<S> {
    fn default() -> Self {
        Table {
            sources: Vec::new(),
            active: BTreeMap::new(),
        }
    }
}

impl<S> Table<S> {
    fn add(&mut self, source: S, keys: impl IntoIterator<Item = (usize, u8)>) {
        let id = self.sources.len();
        self.sources.push(source);
        for k in keys {
            self.active.insert(k, id);
        }
    }

    /// Surviving keys grouped by source, sources in order of appearance.
    fn by_source(&self) -> BTreeMap<usize, Vec<(usize, u8)>> {
        let mut out: BTreeMap<usize, Vec<(usize, u8)>> = BTreeMap::new();
        for (&k, &s) in &self.active {
            out.entry(s).or_default().push(k);
        }
        out
    }
}

struct BoundarySource {
    value: f64,
    kind: BoundaryKind,
    amplitude: Option<String>,
    origin: Origin,
}

struct CloadSource {
    magnitude: f64,
    amplitude: Option<String>,
    origin: Origin,
}

#[derive(Clone, Copy)]
enum DloadSourceKind {
    Gravity { magnitude: f64, direction: [f64; 3] },
    Body { dof: u8, magnitude: f64 },
    Pressure { magnitude: f64 },
}

struct DloadSource {
    kind: DloadSourceKind,
    amplitude: Option<String>,
    origin: Origin,
}

/// Load tags for the (element, tag) keys: gravity, body forces per dof, pressure per face.
const TAG_GRAVITY: u8 = 0;
const TAG_PRESSURE: u8 = 10;

struct StepBuilder {
    step: Step,
    has_dynamic: bool,
    /// `*Step, perturbation`: a linear perturbation step, which in railfe is a frequency step.
    perturbation: bool,
    /// The `*Output` block that `*Node Output` etc. add to: (is field, index).
    output: Option<(bool, usize)>,
    /// Upper-case names of the bolt loads written in this step.
    bolts_here: Vec<String>,
    /// The step has defined mass scaling of its own (the carried-over ones are dropped).
    mass_scaling_here: bool,
}

#[derive(Default)]
pub(super) struct History {
    step: Option<StepBuilder>,
    model_boundaries: Table<BoundarySource>,
    boundaries: Table<BoundarySource>,
    cloads: Table<CloadSource>,
    dloads: Table<DloadSource>,
    dsloads: Table<DloadSource>,
    field_outputs: Vec<FieldOutput>,
    history_outputs: Vec<HistoryOutput>,
    bolt_loads: Vec<BoltLoad>,
    pretension_sections: Vec<PretensionSection>,
    /// `*Global Damping` alpha in force (model data sets the first step's).
    global_damping: f64,
    /// `*Restart, write` in force (model data sets the first step's).
    restart: RestartRequest,
    /// Mass scaling in force: the last step's definitions, carried over to a step that
    /// defines none.
    mass_scaling: Vec<MassScaling>,
}

/// `*Pre-tension Section, element=, node=`: the ABAQUS way to load a bolt. The pre-tension
/// node's dof 1 stands for the bolt's tightening: a `*Cload` on it is the bolt force, a
/// `*Boundary, fixed` on it holds the bolt length reached. railfe reads both as the
/// `*Bolt Load` of that one element (the pre-tension section), named after the node.
pub(super) struct PretensionSection {
    pub node: usize,
    pub element: usize,
}

fn boundaries_of(table: &Table<BoundarySource>) -> Vec<Boundary> {
    let mut out = Vec::new();
    for (s, keys) in table.by_source() {
        let Some(src) = table.sources.get(s) else {
            continue;
        };
        // nodes per dof, then contiguous dofs with the same nodes merge into one range
        let mut per_dof: BTreeMap<u8, Vec<usize>> = BTreeMap::new();
        for (node, dof) in keys {
            per_dof.entry(dof).or_default().push(node);
        }
        let mut ranges: Vec<(u8, u8, Vec<usize>)> = Vec::new();
        for (dof, nodes) in per_dof {
            match ranges.last_mut() {
                Some((_, last, n)) if *last + 1 == dof && *n == nodes => *last = dof,
                _ => ranges.push((dof, dof, nodes)),
            }
        }
        for (first_dof, last_dof, nodes) in ranges {
            out.push(Boundary {
                nodes,
                first_dof,
                last_dof,
                value: src.value,
                kind: src.kind,
                amplitude: src.amplitude.clone(),
                origin: src.origin.clone(),
            });
        }
    }
    out
}

fn cloads_of(table: &Table<CloadSource>) -> Vec<Cload> {
    let mut out = Vec::new();
    for (s, keys) in table.by_source() {
        let Some(src) = table.sources.get(s) else {
            continue;
        };
        let mut per_dof: BTreeMap<u8, Vec<usize>> = BTreeMap::new();
        for (node, dof) in keys {
            per_dof.entry(dof).or_default().push(node);
        }
        for (dof, nodes) in per_dof {
            out.push(Cload {
                nodes,
                dof,
                magnitude: src.magnitude,
                amplitude: src.amplitude.clone(),
                origin: src.origin.clone(),
            });
        }
    }
    out
}

fn dloads_of(table: &Table<DloadSource>, out: &mut Vec<Dload>) {
    for (s, keys) in table.by_source() {
        let Some(src) = table.sources.get(s) else {
            continue;
        };
        let mut elements: Vec<usize> = keys.iter().map(|&(e, _)| e).collect();
        elements.dedup();
        let kind = match src.kind {
            DloadSourceKind::Gravity {
                magnitude,
                direction,
            } => DloadKind::Gravity {
                magnitude,
                direction,
            },
            DloadSourceKind::Body { dof, magnitude } => DloadKind::Body { dof, magnitude },
            DloadSourceKind::Pressure { magnitude } => DloadKind::Pressure {
                faces: keys
                    .iter()
                    .map(|&(e, tag)| (e, tag - TAG_PRESSURE))
                    .collect(),
                magnitude,
            },
        };
        out.push(Dload {
            elements,
            kind,
            amplitude: src.amplitude.clone(),
            origin: src.origin.clone(),
        });
    }
}

impl History {
    pub(super) fn in_step(&self) -> bool {
        self.step.is_some()
    }

    pub(super) fn check_terminated(&self) -> Result<(), DeckError> {
        match &self.step {
            Some(s) => Err(DeckError::new(
                s.step.origin.clone(),
                Some("*Step"),
                format!(
                    "unterminated *Step '{}': no *End Step before the end of the deck",
                    s.step.name
                ),
            )),
            None => Ok(()),
        }
    }

    pub(super) fn model_boundaries(&self) -> Vec<Boundary> {
        boundaries_of(&self.model_boundaries)
    }

    /// Register a pre-tension section; one per node and per element.
    pub(super) fn add_pretension_section(
        &mut self,
        b: &Block,
        section: PretensionSection,
    ) -> Result<(), DeckError> {
        if self
            .pretension_sections
            .iter()
            .any(|p| p.node == section.node || p.element == section.element)
        {
            return Err(
                b.error("this element or pre-tension node already has a *Pre-tension Section")
            );
        }
        self.pretension_sections.push(section);
        Ok(())
    }

    fn pretension_at(&self, node: usize) -> Option<&PretensionSection> {
        self.pretension_sections.iter().find(|p| p.node == node)
    }
}

/// `ENCASTRE`, `XSYMM`, ... as the dofs they fix.
fn named_boundary(name: &str) -> Option<&'static [u8]> {
    Some(match name.to_ascii_uppercase().as_str() {
        "ENCASTRE" => &[1, 2, 3, 4, 5, 6],
        "PINNED" => &[1, 2, 3],
        "XSYMM" => &[1, 5, 6],
        "YSYMM" => &[2, 4, 6],
        "ZSYMM" => &[3, 4, 5],
        "XASYMM" => &[2, 3, 4],
        "YASYMM" => &[1, 3, 5],
        "ZASYMM" => &[1, 2, 6],
        _ => return None,
    })
}

/// The variables an output request's data lines name (upper case, each once), sorted into
/// those railfe writes and those it skips.
#[derive(Default)]
struct Requested {
    written: Vec<String>,
    skipped: Vec<String>,
}

impl Requested {
    fn any(&self) -> bool {
        !(self.written.is_empty() && self.skipped.is_empty())
    }
}

fn requested(b: &Block, supported: &[&str]) -> Requested {
    let mut r = Requested::default();
    for d in &b.data {
        for f in d.fields.iter().filter(|f| !f.is_empty()) {
            let v = f.to_ascii_uppercase();
            let list = if supported.contains(&v.as_str()) {
                &mut r.written
            } else {
                &mut r.skipped
            };
            if !list.contains(&v) {
                list.push(v);
            }
        }
    }
    r
}

impl Reader {
    /// One warning for the variables of a request railfe does not write, naming the line
    /// of the keyword (ABAQUS too skips what it cannot write, and says so), and for a
    /// logarithmic strain LE, which railfe writes as the small strain.
    fn warn_unwritten(&mut self, b: &Block, r: &Requested, supported: &[&str]) {
        let mut parts = Vec::new();
        if !r.skipped.is_empty() {
            parts.push(format!(
                "{} not available in railfe, skipped (available: {})",
                r.skipped.join(", "),
                supported.join(", ")
            ));
        }
        let log: Vec<&str> = r
            .written
            .iter()
            .filter(|v| v.starts_with("LE"))
            .map(|v| v.as_str())
            .collect();
        if !log.is_empty() {
            parts.push(format!(
                "{} written as the small strain E (railfe's elements are small-strain: LE = E)",
                log.join(", ")
            ));
        }
        if !parts.is_empty() {
            let o = b.origin().clone();
            self.warn(&o, format!("{}: {}", b.name(), parts.join("; ")));
        }
    }
}

fn reduce_param(b: &Block) -> Result<Option<Reduce>, DeckError> {
    if b.value("REDUCE")?.is_none() {
        return Ok(None);
    }
    Ok(Some(
        match b.choice("REDUCE", &["MAX", "MIN", "MEAN"], "MAX")?.as_str() {
            "MIN" => Reduce::Min,
            "MEAN" => Reduce::Mean,
            _ => Reduce::Max,
        },
    ))
}

/// `op=MOD|NEW`; true for NEW.
fn op_new(b: &Block) -> Result<bool, DeckError> {
    Ok(b.choice("OP", &["MOD", "NEW"], "MOD")? == "NEW")
}

impl Reader {
    fn step_mut(&mut self, b: &Block) -> Result<&mut StepBuilder, DeckError> {
        self.history
            .step
            .as_mut()
            .ok_or_else(|| b.error(format!("{} must be inside a *Step", b.name())))
    }

    pub(super) fn begin_step(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        // The optional data line is the step's description.
        b.at_most_lines(1)?;
        let description = b.data.first().map(|d| d.raw.clone()).unwrap_or_default();
        let name = match b.value("NAME")? {
            Some(n) => n.to_string(),
            None => format!("Step-{}", self.model.steps.len() + 1),
        };
        // A bare `nlgeom` means YES (Abaqus Keywords Guide, *STEP).
        let nlgeom = match b.kw.param("NLGEOM").map(|p| p.value.as_deref()) {
            Some(None) => true,
            _ => b.choice("NLGEOM", &["YES", "NO"], "NO")? == "YES",
        };
        if nlgeom {
            let o = b.origin().clone();
            self.warn(
                &o,
                "*Step, nlgeom=YES: railfe uses small-strain kinematics for deformable elements",
            );
        }
        b.count_param("INC")?; // the increment cap of ABAQUS; the explicit loop needs none
        self.history.step = Some(StepBuilder {
            step: Step {
                name,
                description,
                explicit: ExplicitStep {
                    time_period: 0.0,
                    fixed_increment: None,
                    bulk_viscosity: (0.06, 1.2),
                    max_increment: None,
                },
                frequency: None,
                nlgeom,
                boundaries: Vec::new(),
                cloads: Vec::new(),
                dloads: Vec::new(),
                field_outputs: self.history.field_outputs.clone(),
                history_outputs: self.history.history_outputs.clone(),
                bolt_loads: self.history.bolt_loads.clone(),
                global_damping: self.history.global_damping,
                restart: self.history.restart,
                mass_scaling: self.history.mass_scaling.clone(),
                origin: b.origin().clone(),
            },
            mass_scaling_here: false,
            has_dynamic: false,
            perturbation: b.flag("PERTURBATION"),
            output: None,
            bolts_here: Vec::new(),
        });
        Ok(())
    }

    pub(super) fn end_step(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.no_data()?;
        let Some(builder) = self.history.step.take() else {
            return Err(b.error("*End Step without *Step"));
        };
        let mut step = builder.step;
        if !builder.has_dynamic {
            return Err(DeckError::new(
                step.origin.clone(),
                Some("*Step"),
                format!(
                    "step '{}' has no procedure (*Dynamic, Explicit or *Frequency)",
                    step.name
                ),
            ));
        }
        if builder.perturbation && step.frequency.is_none() {
            return Err(DeckError::new(
                step.origin.clone(),
                Some("*Step"),
                format!(
                    "step '{}': perturbation marks a linear perturbation step, which in railfe is a *Frequency step (an explicit dynamic step is never one)",
                    step.name
                ),
            ));
        }
        let h = &mut self.history;
        step.boundaries = boundaries_of(&h.boundaries);
        step.cloads = cloads_of(&h.cloads);
        dloads_of(&h.dloads, &mut step.dloads);
        dloads_of(&h.dsloads, &mut step.dloads);
        h.field_outputs = step.field_outputs.clone();
        h.history_outputs = step.history_outputs.clone();
        h.bolt_loads = step.bolt_loads.clone();
        self.model.steps.push(step);
        Ok(())
    }

    /// `*Dynamic, Explicit`: one data line (fixed increment with direct user control, time
    /// period, a field left blank, maximum increment of the automatic increment).
    pub(super) fn dynamic(&mut self, b: &Block) -> Result<(), DeckError> {
        if !b.flag("EXPLICIT") {
            return Err(b.error(
                "only *Dynamic, Explicit is supported (*Dynamic without explicit is the implicit procedure of ABAQUS/Standard)",
            ));
        }
        b.check_params()?;
        let direct = b.flag("DIRECT USER CONTROL");
        let lines = b.lines("[fixed increment], time period, , [maximum increment]")?;
        b.at_most_lines(1)?;
        let d = &lines[0];
        b.at_most_fields(d, 4)?;
        let time_period = b.real(d, 1, "time period")?;
        if time_period <= 0.0 {
            return Err(b.error_at(
                d,
                format!("time period must be positive, read {time_period}"),
            ));
        }
        let o = d.origin.clone();
        let fixed_increment = if direct {
            let dt = b.real(d, 0, "fixed time increment (direct user control)")?;
            if dt <= 0.0 || dt > time_period {
                return Err(b.error_at(
                    d,
                    format!("fixed time increment must lie in (0, time period], read {dt}"),
                ));
            }
            Some(dt)
        } else {
            if !field(d, 0).is_empty() {
                self.warn(
                    &o,
                    "*Dynamic, Explicit: field 1 ignored (a fixed increment needs direct user control)",
                );
            }
            None
        };
        if !field(d, 2).is_empty() {
            self.warn(
                &o,
                "*Dynamic, Explicit: field 3 ignored (ABAQUS/Explicit leaves it blank)",
            );
        }
        let mut max_increment = b.opt_real(d, 3, "maximum time increment")?;
        if let Some(m) = max_increment {
            if m <= 0.0 {
                return Err(b.error_at(
                    d,
                    format!("maximum time increment must be positive, read {m}"),
                ));
            }
            if direct {
                self.warn(
                    &o,
                    "*Dynamic, Explicit: field 4 (maximum increment) ignored: the increment is fixed by direct user control",
                );
                max_increment = None;
            }
        }
        let s = self.step_mut(b)?;
        if s.has_dynamic {
            return Err(b.error("a step takes one procedure (*Dynamic or *Frequency)"));
        }
        s.has_dynamic = true;
        s.step.explicit.time_period = time_period;
        s.step.explicit.fixed_increment = fixed_increment;
        s.step.explicit.max_increment = max_increment;
        Ok(())
    }

    /// `*Frequency[, eigensolver=LANCZOS][, normalization=MASS|DISPLACEMENT]`: one data line
    /// (number of eigenvalues, min frequency, max frequency, shift point in (cycles/time)^2).
    pub(super) fn frequency(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.choice("EIGENSOLVER", &["LANCZOS"], "LANCZOS")?;
        let o = b.origin().clone();
        if b.choice("NORMALIZATION", &["MASS", "DISPLACEMENT"], "MASS")? == "DISPLACEMENT" {
            self.warn(
                &o,
                "*Frequency, normalization=DISPLACEMENT: railfe writes the modes mass-normalised (the frequencies do not depend on it)",
            );
        }
        // `sim` (the solver architecture of ABAQUS/Standard) and `acoustic coupling` (for
        // acoustic elements, which railfe has none of) change nothing here.
        b.choice("ACOUSTIC COUPLING", &["ON", "OFF", "PROJECTION"], "ON")?;
        if b.value("STORAGE")?.is_some() {
            self.warn(
                &o,
                "*Frequency, storage= (a CalculiX parameter) ignored: the modes are always written",
            );
        }
        let lines = b.lines("number of eigenvalues, [min frequency], [max frequency], [shift]")?;
        b.at_most_lines(1)?;
        let d = &lines[0];
        b.at_most_fields(d, 6)?;
        if !field(d, 4).is_empty() || !field(d, 5).is_empty() {
            let o = d.origin.clone();
            self.warn(
                &o,
                "*Frequency: fields 5 and 6 (Lanczos block size and block steps) ignored: railfe chooses its own",
            );
        }
        let n = b.label(d, 0, "number of eigenvalues")?;
        if n < 1 {
            return Err(b.error_at(
                d,
                format!("number of eigenvalues must be at least 1, read {n}"),
            ));
        }
        let optional = |i: usize, what: &str| -> Result<Option<f64>, DeckError> {
            let Some(v) = b.opt_real(d, i, what)? else {
                return Ok(None);
            };
            if v < 0.0 {
                return Err(b.error_at(d, format!("{what} must not be negative, read {v}")));
            }
            Ok(Some(v))
        };
        let step = FrequencyStep {
            num_eigen: n as usize,
            min_frequency: optional(1, "minimum frequency (Hz)")?,
            max_frequency: optional(2, "maximum frequency (Hz)")?,
            shift: optional(3, "shift point ((cycles/time)^2)")?,
        };
        if let (Some(lo), Some(hi)) = (step.min_frequency, step.max_frequency) {
            if hi <= lo {
                return Err(b.error_at(
                    d,
                    format!("maximum frequency {hi} is not above the minimum {lo}"),
                ));
            }
        }
        let s = self.step_mut(b)?;
        if s.has_dynamic {
            return Err(b.error("a step takes one procedure (*Dynamic or *Frequency)"));
        }
        s.has_dynamic = true;
        s.step.frequency = Some(step);
        Ok(())
    }

    /// `*Global Damping, alpha=, beta=, field=`: mass-proportional (alpha) damping of the
    /// whole model, from here on (model data: from the first step). Stiffness-proportional
    /// damping (beta) is refused, as for `*Damping`: it would need element strain rates and
    /// lower the stable increment.
    pub(super) fn global_damping(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.no_data()?;
        b.choice("FIELD", &["MECHANICAL", "ALL"], "ALL")?;
        let alpha = b.real_param("ALPHA")?.unwrap_or(0.0);
        if !(alpha >= 0.0 && alpha.is_finite()) {
            return Err(b.error(format!(
                "alpha={alpha}: the mass-proportional damping must be a finite value >= 0 (1/s)"
            )));
        }
        if b.real_param("BETA")?.unwrap_or(0.0) != 0.0 {
            return Err(b.error(
                "beta: stiffness-proportional global damping is not supported (explicit \
                 integration would need the element strain rates and a smaller stable \
                 increment); use alpha, *Damping or dashpots",
            ));
        }
        self.history.global_damping = alpha;
        if let Some(s) = self.history.step.as_mut() {
            s.step.global_damping = alpha;
        }
        Ok(())
    }

    /// `*Restart, write, frequency=N | number interval=N`: restart points from here on
    /// (model data: from the first step). `frequency=0` or `number interval=0` stops them.
    pub(super) fn restart_write(&mut self, b: &Block) -> Result<(), DeckError> {
        let frequency = b.count_param("FREQUENCY")?;
        let intervals = b.count_param("NUMBER INTERVAL")?;
        let request = match (frequency, intervals) {
            (Some(_), Some(_)) => {
                return Err(
                    b.error("frequency= and number interval= are alternatives: give one of them")
                )
            }
            (Some(0), None) | (None, Some(0)) => RestartRequest::None,
            (Some(n), None) => RestartRequest::EveryIncrements(n as u64),
            (None, Some(n)) => RestartRequest::Intervals(u32::try_from(n).map_err(|_| {
                b.error(format!(
                    "number interval={n}: at most {} restart points",
                    u32::MAX
                ))
            })?),
            // ABAQUS/Explicit's default: one restart point, at the step's end.
            (None, None) => RestartRequest::Intervals(1),
        };
        self.history.restart = request;
        if let Some(s) = self.history.step.as_mut() {
            s.step.restart = request;
        }
        Ok(())
    }

    /// `*Fixed Mass Scaling, factor=, dt=, type=, elset=` and `*Variable Mass Scaling,
    /// dt=, type=, frequency= | number interval=, elset=` (step data). The first
    /// definition of a step replaces the ones carried over from the step before.
    pub(super) fn mass_scaling(&mut self, b: &Block, variable: bool) -> Result<(), DeckError> {
        b.check_params()?;
        b.no_data()?;
        let positive = |name: &str| -> Result<Option<f64>, DeckError> {
            match b.real_param(name)? {
                Some(v) if !(v > 0.0 && v.is_finite()) => Err(b.error(format!(
                    "{}={v}: must be a finite value > 0",
                    name.to_lowercase()
                ))),
                v => Ok(v),
            }
        };
        let factor = if variable { None } else { positive("FACTOR")? };
        let dt = positive("DT")?;
        let kind = match b
            .choice(
                "TYPE",
                &["BELOW MIN", "UNIFORM", "SET EQUAL DT"],
                "BELOW MIN",
            )?
            .as_str()
        {
            "UNIFORM" => MassScalingType::Uniform,
            "SET EQUAL DT" => MassScalingType::SetEqualDt,
            _ => MassScalingType::BelowMin,
        };
        let interval = if variable {
            if dt.is_none() {
                return Err(b.error("*Variable Mass Scaling needs dt= (the target increment)"));
            }
            Some(
                match (b.count_param("FREQUENCY")?, b.count_param("NUMBER INTERVAL")?) {
                    (Some(_), Some(_)) => {
                        return Err(b.error(
                            "frequency= and number interval= are alternatives: give one of them",
                        ))
                    }
                    (Some(n), None) if n > 0 => MassScalingInterval::Increments(n as u64),
                    (None, Some(n)) if n > 0 => {
                        MassScalingInterval::Intervals(u32::try_from(n).map_err(|_| {
                            b.error(format!("number interval={n}: at most {}", u32::MAX))
                        })?)
                    }
                    (None, None) => {
                        return Err(b.error(
                            "*Variable Mass Scaling needs frequency=N or number interval=N (when it is recomputed)",
                        ))
                    }
                    _ => return Err(b.error("frequency= or number interval= must be at least 1")),
                },
            )
        } else {
            if factor.is_none() && dt.is_none() {
                return Err(b.error(
                    "*Fixed Mass Scaling needs factor= or dt= (or both: the factor first)",
                ));
            }
            None
        };
        if b.value("TYPE")?.is_some() && dt.is_none() {
            return Err(b.error("type= needs dt= (the target increment it scales to)"));
        }
        let elset = b.value("ELSET")?.map(|s| s.to_string());
        let elements = match elset {
            Some(_) => Some(self.elset_param(b, "ELSET")?),
            None => None,
        };
        let def = MassScaling {
            variable: interval,
            factor,
            dt,
            kind,
            elset,
            elements,
            origin: b.origin().clone(),
        };
        let s = self.step_mut(b)?;
        if !s.mass_scaling_here {
            s.step.mass_scaling.clear();
            s.mass_scaling_here = true;
        }
        s.step.mass_scaling.push(def);
        let now = s.step.mass_scaling.clone();
        self.history.mass_scaling = now;
        Ok(())
    }

    pub(super) fn bulk_viscosity(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.at_most_lines(1)?;
        let (mut b1, mut b2) = (0.06, 1.2);
        if let Some(d) = b.data.first() {
            b.at_most_fields(d, 2)?;
            b1 = b.real_or(d, 0, "linear coefficient b1", b1)?;
            b2 = b.real_or(d, 1, "quadratic coefficient b2", b2)?;
            if b1 < 0.0 || b2 < 0.0 {
                return Err(b.error_at(d, "bulk viscosity coefficients must not be negative"));
            }
        }
        self.step_mut(b)?.step.explicit.bulk_viscosity = (b1, b2);
        Ok(())
    }

    pub(super) fn boundary(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let fixed = b.flag("FIXED");
        let kind = match b
            .choice("TYPE", &["DISPLACEMENT", "VELOCITY"], "DISPLACEMENT")?
            .as_str()
        {
            "VELOCITY" => BoundaryKind::Velocity,
            _ => BoundaryKind::Displacement,
        };
        let in_step = self.history.in_step();
        if !in_step && b.value("AMPLITUDE")?.is_some() {
            return Err(b.error("amplitude= is only allowed on a *Boundary inside a *Step"));
        }
        let amplitude = self.amplitude_ref(b)?;
        let new = op_new(b)?;
        let mut entries = Vec::new();
        for d in &b.data {
            b.at_most_fields(d, 4)?;
            let nodes = self.nodes_named(b, d, 0, self.instance)?;
            let (dofs, value): (Vec<u8>, f64) = match named_boundary(field(d, 1)) {
                Some(dofs) => {
                    b.at_most_fields(d, 2)?;
                    (dofs.to_vec(), 0.0)
                }
                None => {
                    let first = b.dof(d, 1)?;
                    let last = if field(d, 2).is_empty() {
                        first
                    } else {
                        b.dof(d, 2)?
                    };
                    if last < first {
                        return Err(
                            b.error_at(d, format!("last dof {last} is below first dof {first}"))
                        );
                    }
                    (
                        (first..=last).collect(),
                        b.real_or(d, 3, "prescribed value", 0.0)?,
                    )
                }
            };
            let nodes = self.pretension_boundary(b, d, nodes, &dofs, kind, fixed)?;
            entries.push((nodes, dofs, value, d.origin.clone()));
        }
        let table = if in_step {
            &mut self.history.boundaries
        } else {
            &mut self.history.model_boundaries
        };
        if new {
            table.active.clear();
        }
        for (nodes, dofs, value, origin) in entries {
            let keys: Vec<(usize, u8)> = nodes
                .iter()
                .flat_map(|&n| dofs.iter().map(move |&dof| (n, dof)))
                .collect();
            table.add(
                BoundarySource {
                    value,
                    kind,
                    amplitude: amplitude.clone(),
                    origin,
                },
                keys,
            );
        }
        Ok(())
    }

    pub(super) fn cload(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let amplitude = self.amplitude_ref(b)?;
        let new = op_new(b)?;
        let mut entries = Vec::new();
        for d in &b.data {
            b.at_most_fields(d, 3)?;
            let nodes = self.nodes_named(b, d, 0, self.instance)?;
            let dof = b.dof(d, 1)?;
            let magnitude = b.real(d, 2, "magnitude")?;
            let nodes = self.pretension_cload(b, d, nodes, dof, magnitude, &amplitude)?;
            entries.push((nodes, dof, magnitude, d.origin.clone()));
        }
        let table = &mut self.history.cloads;
        if new {
            table.active.clear();
        }
        for (nodes, dof, magnitude, origin) in entries {
            table.add(
                CloadSource {
                    magnitude,
                    amplitude: amplitude.clone(),
                    origin,
                },
                nodes.into_iter().map(|n| (n, dof)),
            );
        }
        Ok(())
    }

    pub(super) fn dload(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let amplitude = self.amplitude_ref(b)?;
        let new = op_new(b)?;
        let mut entries = Vec::new();
        for d in &b.data {
            let load = field(d, 1).to_ascii_uppercase();
            let elements = if field(d, 0).is_empty() && load == "GRAV" {
                (0..self.model.elements.len()).collect()
            } else {
                self.elements_named(b, d, 0, self.instance)?
            };
            let (kind, keys): (DloadSourceKind, Vec<(usize, u8)>) = match load.as_str() {
                "GRAV" => {
                    b.at_most_fields(d, 6)?;
                    let magnitude = b.real(d, 2, "gravity magnitude")?;
                    let mut direction = [0.0; 3];
                    for (i, what) in ["direction x", "direction y", "direction z"]
                        .iter()
                        .enumerate()
                    {
                        direction[i] = b.real_or(d, 3 + i, what, 0.0)?;
                    }
                    let len = direction.iter().map(|c| c * c).sum::<f64>().sqrt();
                    if len == 0.0 {
                        return Err(b.error_at(d, "GRAV: the direction (fields 4 to 6) is zero"));
                    }
                    direction.iter_mut().for_each(|c| *c /= len);
                    (
                        DloadSourceKind::Gravity {
                            magnitude,
                            direction,
                        },
                        elements.iter().map(|&e| (e, TAG_GRAVITY)).collect(),
                    )
                }
                "BX" | "BY" | "BZ" => {
                    b.at_most_fields(d, 3)?;
                    let dof = match load.as_str() {
                        "BX" => 1,
                        "BY" => 2,
                        _ => 3,
                    };
                    let magnitude = b.real(d, 2, "body force magnitude")?;
                    (
                        DloadSourceKind::Body { dof, magnitude },
                        elements.iter().map(|&e| (e, dof)).collect(),
                    )
                }
                _ => {
                    let face = load
                        .strip_prefix('P')
                        .and_then(|f| f.parse::<u8>().ok())
                        .filter(|f| (1..=6).contains(f));
                    let Some(face) = face else {
                        return Err(b.error_at(
                            d,
                            format!(
                                "load type '{}' is not supported (supported: GRAV, BX, BY, BZ, P1 to P6)",
                                field(d, 1)
                            ),
                        ));
                    };
                    b.at_most_fields(d, 3)?;
                    let magnitude = b.real(d, 2, "pressure")?;
                    for &e in &elements {
                        if let Some(el) = self.model.elements.get(e) {
                            if face > super::model_data::pressure_faces(el.etype) {
                                return Err(b.error_at(
                                    d,
                                    format!(
                                        "P{face} is not a face of {} element {}",
                                        el.etype.name(),
                                        el.label
                                    ),
                                ));
                            }
                        }
                    }
                    (
                        DloadSourceKind::Pressure { magnitude },
                        elements.iter().map(|&e| (e, TAG_PRESSURE + face)).collect(),
                    )
                }
            };
            entries.push((kind, keys, d.origin.clone()));
        }
        let table = &mut self.history.dloads;
        if new {
            table.active.clear();
        }
        for (kind, keys, origin) in entries {
            table.add(
                DloadSource {
                    kind,
                    amplitude: amplitude.clone(),
                    origin,
                },
                keys,
            );
        }
        Ok(())
    }

    pub(super) fn dsload(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let amplitude = self.amplitude_ref(b)?;
        let new = op_new(b)?;
        let mut entries = Vec::new();
        for d in &b.data {
            b.at_most_fields(d, 3)?;
            let name = field(d, 0);
            let Some(surface) = self.find_surface(name) else {
                return Err(b.error_at(d, format!("undefined surface '{name}'")));
            };
            let SurfaceKind::Element(faces) = &surface.kind else {
                return Err(b.error_at(
                    d,
                    format!("surface '{name}' is node-based: pressure needs an element surface"),
                ));
            };
            if !field(d, 1).eq_ignore_ascii_case("P") {
                return Err(b.error_at(
                    d,
                    format!(
                        "load type '{}' is not supported (supported: P)",
                        field(d, 1)
                    ),
                ));
            }
            let magnitude = b.real(d, 2, "pressure")?;
            let keys: Vec<(usize, u8)> =
                faces.iter().map(|&(e, f)| (e, TAG_PRESSURE + f)).collect();
            entries.push((magnitude, keys, d.origin.clone()));
        }
        let table = &mut self.history.dsloads;
        if new {
            table.active.clear();
        }
        for (magnitude, keys, origin) in entries {
            table.add(
                DloadSource {
                    kind: DloadSourceKind::Pressure { magnitude },
                    amplitude: amplitude.clone(),
                    origin,
                },
                keys,
            );
        }
        Ok(())
    }

    pub(super) fn find_surface(&self, name: &str) -> Option<&Surface> {
        self.model
            .surfaces
            .get(&super::reader::key(&self.qualified(name)))
    }

    pub(super) fn output(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        b.no_data()?;
        if b.value("TIME MARKS")?.is_some()
            && b.choice("TIME MARKS", &["YES", "NO"], "NO")? == "YES"
        {
            let o = b.origin().clone();
            self.warn(
                &o,
                "*Output, time marks=YES: railfe writes at the first increment at or after each output time (as time marks=NO)",
            );
        }
        let field_output = match (b.flag("FIELD"), b.flag("HISTORY")) {
            (true, false) => true,
            (false, true) => false,
            _ => return Err(b.error("needs exactly one of field or history")),
        };
        let frequency = b.count_param("FREQUENCY")?;
        let number = b.count_param("NUMBER INTERVAL")?;
        let time = b.real_param("TIME INTERVAL")?;
        let interval = match (frequency, number, time) {
            (Some(n), None, None) => OutputInterval::Frequency(n),
            (None, Some(n), None) if n > 0 => OutputInterval::NumberInterval(n),
            (None, None, Some(dt)) if dt > 0.0 => OutputInterval::TimeInterval(dt),
            (None, None, None) if field_output => {
                OutputInterval::NumberInterval(FIELD_DEFAULT_INTERVALS)
            }
            (None, None, None) => OutputInterval::NumberInterval(HISTORY_DEFAULT_INTERVALS),
            (None, Some(_), None) => return Err(b.error("number interval must be at least 1")),
            (None, None, Some(_)) => return Err(b.error("time interval must be positive")),
            _ => {
                return Err(
                    b.error("give at most one of frequency, number interval and time interval")
                )
            }
        };
        let envelope = b.flag("ENVELOPE");
        if envelope && !field_output {
            return Err(b.error("envelope is a field output parameter (*Output, field, envelope)"));
        }
        let preselect = match b.value("VARIABLE")? {
            None => false,
            Some(_) => {
                b.choice("VARIABLE", &["PRESELECT"], "PRESELECT")?;
                true
            }
        };
        let new = op_new_output(b)?;
        let (all_nodes, all_elements) = (
            (0..self.model.nodes.len()).collect::<Vec<_>>(),
            (0..self.model.elements.len()).collect::<Vec<_>>(),
        );
        let origin = b.origin().clone();
        let request = |members: Vec<usize>, vars: &[&str]| OutputRequest {
            set: None,
            members,
            variables: vars.iter().map(|v| v.to_string()).collect(),
            reduce: None,
            origin: origin.clone(),
        };
        let s = self.step_mut(b)?;
        if field_output {
            if new {
                s.step.field_outputs.clear();
            }
            let mut out = FieldOutput {
                interval,
                node: Vec::new(),
                element: Vec::new(),
                contact: Vec::new(),
                envelope,
                origin: origin.clone(),
            };
            if preselect {
                out.node.push(request(all_nodes, FIELD_PRESELECT_NODE));
                out.element
                    .push(request(all_elements, FIELD_PRESELECT_ELEMENT));
            }
            s.step.field_outputs.push(out);
            s.output = Some((true, s.step.field_outputs.len() - 1));
        } else {
            if new {
                s.step.history_outputs.clear();
            }
            let energy = if preselect {
                ENERGY_OUTPUT_VARIABLES
                    .iter()
                    .map(|v| v.to_string())
                    .collect()
            } else {
                Vec::new()
            };
            s.step.history_outputs.push(HistoryOutput {
                interval,
                node: Vec::new(),
                element: Vec::new(),
                energy,
                contact: Vec::new(),
                origin: origin.clone(),
            });
            s.output = Some((false, s.step.history_outputs.len() - 1));
        }
        Ok(())
    }

    /// A `*Node Output` / `*Element Output` request; `node` picks which.
    fn request(&mut self, b: &Block, node: bool) -> Result<(), DeckError> {
        let (set_param, supported, preselect) = if node {
            ("NSET", NODE_OUTPUT_VARIABLES, FIELD_PRESELECT_NODE)
        } else {
            ("ELSET", ELEMENT_OUTPUT_VARIABLES, FIELD_PRESELECT_ELEMENT)
        };
        if node {
            b.check_params()?;
        } else {
            b.check_params()?;
            b.choice("DIRECTIONS", &["YES", "NO"], "YES")?;
        }
        let asked = requested(b, supported);
        let mut vars = asked.written.clone();
        let preselected = b.value("VARIABLE")?.is_some();
        if preselected {
            b.choice("VARIABLE", &["PRESELECT"], "PRESELECT")?;
            for v in preselect {
                if !vars.iter().any(|x| x == v) {
                    vars.push(v.to_string());
                }
            }
        }
        if !asked.any() && !preselected {
            return Err(b.error(format!(
                "no output variables given (supported: {})",
                supported.join(", ")
            )));
        }
        self.warn_unwritten(b, &asked, supported);
        let reduce = reduce_param(b)?;
        let kind = if node { Kind::Node } else { Kind::Element };
        let (set, members) = match b.value(set_param)? {
            Some(name) => match self.resolve_set(kind, name, self.instance) {
                Ok(s) => (Some(s.name.clone()), s.members.clone()),
                Err(m) => return Err(b.error(m)),
            },
            None if node => (None, (0..self.model.nodes.len()).collect()),
            None => (None, (0..self.model.elements.len()).collect()),
        };
        // Nothing left to write: the request was all skipped variables (warned above).
        let keep = !vars.is_empty();
        let request = OutputRequest {
            set,
            members,
            variables: vars,
            reduce,
            origin: b.origin().clone(),
        };
        let s = self.step_mut(b)?;
        let list =
            match s.output {
                Some((true, i)) => s.step.field_outputs.get_mut(i).map(|o| {
                    if node {
                        &mut o.node
                    } else {
                        &mut o.element
                    }
                }),
                Some((false, i)) => s.step.history_outputs.get_mut(i).map(|o| {
                    if node {
                        &mut o.node
                    } else {
                        &mut o.element
                    }
                }),
                None => None,
            };
        match list {
            Some(list) => {
                if keep {
                    list.push(request);
                }
                Ok(())
            }
            None => Err(b.error(format!(
                "{} must follow an *Output in the same step",
                b.name()
            ))),
        }
    }

    pub(super) fn node_output(&mut self, b: &Block) -> Result<(), DeckError> {
        self.request(b, true)
    }

    pub(super) fn element_output(&mut self, b: &Block) -> Result<(), DeckError> {
        self.request(b, false)
    }

    pub(super) fn energy_output(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        if b.value("VARIABLE")?.is_some() {
            b.choice("VARIABLE", &["PRESELECT", "ALL"], "PRESELECT")?;
        }
        let asked = requested(b, ENERGY_OUTPUT_VARIABLES);
        self.warn_unwritten(b, &asked, ENERGY_OUTPUT_VARIABLES);
        // No data line: every energy; data lines naming only skipped variables: none.
        let vars = if asked.any() {
            asked.written
        } else {
            ENERGY_OUTPUT_VARIABLES
                .iter()
                .map(|v| v.to_string())
                .collect()
        };
        let s = self.step_mut(b)?;
        match s.output {
            Some((false, i)) => match s.step.history_outputs.get_mut(i) {
                Some(h) => {
                    for v in vars {
                        if !h.energy.contains(&v) {
                            h.energy.push(v);
                        }
                    }
                    Ok(())
                }
                None => Err(b.error("must follow an *Output, history")),
            },
            _ => Err(b.error(
                "*Energy Output must follow an *Output, history (energies are history output)",
            )),
        }
    }
}

/// Contact output variables railfe writes: history totals per pair, field point forces.
pub const CONTACT_HISTORY_VARIABLES: &[&str] = &["CFN", "CFS", "CPRESS", "COPEN"];
pub const CONTACT_FIELD_VARIABLES: &[&str] = &["CFORCE"];

/// Element types a bolt may be made of.
const BOLT_ELEMENTS: [ElementType; 3] = [ElementType::B21, ElementType::B31, ElementType::SPRINGA];

impl Reader {
    /// railfe `*Bolt Load, name=, elset=[, amplitude=]`: the force (N, tension positive;
    /// negative only for SPRINGA sets: a preloaded spring) on the data line, or `fix`.
    pub(super) fn bolt_load(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let amplitude = self.amplitude_ref(b)?;
        let name = b.required("NAME")?.to_string();
        let elements = self.elset_param(b, "ELSET")?;
        if elements.is_empty() {
            return Err(b.error("the bolt element set is empty"));
        }
        for &e in &elements {
            if let Some(el) = self.model.elements.get(e) {
                if !BOLT_ELEMENTS.contains(&el.etype) {
                    return Err(b.error(format!(
                        "element {} is a {} element: a bolt is made of B21, B31 or SPRINGA elements",
                        el.label,
                        el.etype.name()
                    )));
                }
            }
        }
        let force = if b.flag("FIX") {
            b.no_data()?;
            None
        } else {
            let lines: Vec<_> = b.data.iter().filter(|d| !is_blank(d)).collect();
            let Some(d) = lines.first() else {
                return Err(
                    b.error("missing data line (bolt force in N), or give the parameter fix")
                );
            };
            b.at_most_lines(1)?;
            b.at_most_fields(d, 1)?;
            let f = b.real(d, 0, "bolt force")?;
            // A compressive pretension is a preloaded spring (a suspension nest carrying
            // its static load); a beam bolt is tightened in tension.
            let springs = elements.iter().all(|&e| {
                self.model.elements.get(e).map(|el| el.etype) == Some(ElementType::SPRINGA)
            });
            if f == 0.0 || (f < 0.0 && !springs) {
                return Err(b.error_at(
                    d,
                    format!(
                        "bolt force must be positive (tension), read {f}; a compressive pretension (negative) is for sets of SPRINGA elements only"
                    ),
                ));
            }
            Some(f)
        };
        let load = BoltLoad {
            name,
            elements,
            force,
            amplitude,
            origin: b.origin().clone(),
        };
        self.set_bolt_load(b, load)
    }

    /// This step's bolt load: replaces an earlier step's one of the same name.
    fn set_bolt_load(&mut self, b: &Block, load: BoltLoad) -> Result<(), DeckError> {
        let s = self.step_mut(b)?;
        let k = key(&load.name);
        if s.bolts_here.contains(&k) {
            return Err(b.error(format!(
                "bolt load '{}' is defined twice in this step",
                load.name
            )));
        }
        s.bolts_here.push(k.clone());
        match s.step.bolt_loads.iter_mut().find(|l| key(&l.name) == k) {
            Some(earlier) => *earlier = load,
            None => s.step.bolt_loads.push(load),
        }
        Ok(())
    }

    /// The name of the bolt load a pre-tension section's node drives.
    fn pretension_bolt_name(&self, p: &PretensionSection) -> String {
        format!("pre-tension node {}", self.model.node_name(p.node))
    }

    /// `*Cload` on pre-tension nodes: dof 1 is the bolt force (ABAQUS), read as the bolt
    /// load of the section's element. Returns the other nodes, loaded as usual.
    fn pretension_cload(
        &mut self,
        b: &Block,
        d: &super::lexer::DataLine,
        nodes: Vec<usize>,
        dof: u8,
        magnitude: f64,
        amplitude: &Option<String>,
    ) -> Result<Vec<usize>, DeckError> {
        let (tightened, others): (Vec<usize>, Vec<usize>) = nodes
            .into_iter()
            .partition(|&n| self.history.pretension_at(n).is_some());
        for n in tightened {
            let p = self.history.pretension_at(n).expect("partitioned on it");
            if dof != 1 {
                return Err(b.error_at(
                    d,
                    format!(
                        "node {} is a pre-tension node: only its dof 1 (the bolt force) takes a *Cload, read dof {dof}",
                        self.model.node_name(n)
                    ),
                ));
            }
            if magnitude <= 0.0 {
                return Err(b.error_at(
                    d,
                    format!("bolt force (pre-tension node dof 1) must be positive (tension), read {magnitude}"),
                ));
            }
            let load = BoltLoad {
                name: self.pretension_bolt_name(p),
                elements: vec![p.element],
                force: Some(magnitude),
                amplitude: amplitude.clone(),
                origin: d.origin.clone(),
            };
            self.set_bolt_load(b, load)?;
        }
        Ok(others)
    }

    /// `*Boundary` on pre-tension nodes: `fixed` on dof 1 holds the bolt length reached
    /// (the bolt load's `fix`); anything else on dof 1 would prescribe a tightening length,
    /// which railfe does not do. `fixed` elsewhere is refused (railfe does not freeze other
    /// dofs at their current value). Returns the nodes for the ordinary boundary table:
    /// all of them (a pre-tension node is part of no element, its boundary acts on nothing).
    fn pretension_boundary(
        &mut self,
        b: &Block,
        d: &super::lexer::DataLine,
        nodes: Vec<usize>,
        dofs: &[u8],
        kind: BoundaryKind,
        fixed: bool,
    ) -> Result<Vec<usize>, DeckError> {
        let (tightened, others): (Vec<usize>, Vec<usize>) = nodes
            .into_iter()
            .partition(|&n| self.history.pretension_at(n).is_some());
        if fixed && !others.is_empty() {
            return Err(b.error_at(
                d,
                format!(
                    "*Boundary, fixed is supported on pre-tension nodes only (node {} is none): give the value to hold",
                    self.model.node_name(others[0])
                ),
            ));
        }
        let mut kept = others;
        for n in tightened {
            if !dofs.contains(&1) {
                kept.push(n);
                continue;
            }
            let p = self.history.pretension_at(n).expect("partitioned on it");
            let node = self.model.node_name(n);
            if !self.history.in_step() {
                return Err(b.error_at(
                    d,
                    format!("pre-tension node {node}: hold the bolt with *Boundary, fixed inside a *Step"),
                ));
            }
            if !fixed || kind != BoundaryKind::Displacement {
                return Err(b.error_at(
                    d,
                    format!("pre-tension node {node} dof 1: railfe holds a bolt with *Boundary, fixed (a prescribed tightening length or velocity is not supported; load the bolt by *Cload on dof 1)"),
                ));
            }
            let load = BoltLoad {
                name: self.pretension_bolt_name(p),
                elements: vec![p.element],
                force: None,
                amplitude: None,
                origin: d.origin.clone(),
            };
            self.set_bolt_load(b, load)?;
            kept.push(n);
        }
        Ok(kept)
    }

    /// `*Contact Output` after an `*Output, history` (CFN, CFS, CPRESS, COPEN) or
    /// `*Output, field` (CFORCE).
    pub(super) fn contact_output(&mut self, b: &Block) -> Result<(), DeckError> {
        b.check_params()?;
        let field_output = match self.step_mut(b)?.output {
            Some((f, _)) => f,
            None => return Err(b.error("*Contact Output must follow an *Output in the same step")),
        };
        let supported = if field_output {
            CONTACT_FIELD_VARIABLES
        } else {
            CONTACT_HISTORY_VARIABLES
        };
        let asked = requested(b, supported);
        if !asked.any() {
            return Err(b.error(format!(
                "no output variables given (supported: {})",
                supported.join(", ")
            )));
        }
        self.warn_unwritten(b, &asked, supported);
        let variables = asked.written;
        let pairs = &self.model.contact_pairs;
        let cpset = b.value("CPSET")?;
        let surface_key = |param: &str| -> Result<Option<String>, DeckError> {
            Ok(b.value(param)?.map(|n| key(&self.qualified(n))))
        };
        let (master, slave) = (surface_key("MASTER")?, surface_key("SLAVE")?);
        let chosen: Vec<usize> = match (cpset, &master, &slave) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(b.error("give cpset= or master=/slave=, not both"))
            }
            (Some(c), None, None) => {
                let found = self.contact.pairs_named(pairs, c);
                if found.is_empty() {
                    return Err(b.error(format!("undefined contact pair set '{c}'")));
                }
                found
            }
            (None, None, None) => {
                if pairs.is_empty() {
                    return Err(b.error("no *Contact Pair is defined before this request"));
                }
                (0..pairs.len()).collect()
            }
            (None, m, s) => {
                let found: Vec<usize> = (0..pairs.len())
                    .filter(|&i| {
                        m.as_ref().is_none_or(|m| *m == pairs[i].master)
                            && s.as_ref().is_none_or(|s| *s == pairs[i].slave)
                    })
                    .collect();
                if found.is_empty() {
                    return Err(b.error("no contact pair has these master and slave surfaces"));
                }
                found
            }
        };
        let request = ContactRequest {
            pairs: chosen.iter().map(|&i| pairs[i].name.clone()).collect(),
            variables,
            origin: b.origin().clone(),
        };
        let s = self.step_mut(b)?;
        let list = match s.output {
            Some((true, i)) => s.step.field_outputs.get_mut(i).map(|o| &mut o.contact),
            Some((false, i)) => s.step.history_outputs.get_mut(i).map(|o| &mut o.contact),
            None => None,
        };
        match list {
            Some(list) => {
                if !request.variables.is_empty() {
                    list.push(request);
                }
                Ok(())
            }
            None => Err(b.error("*Contact Output must follow an *Output in the same step")),
        }
    }
}

/// `op=NEW|ADD` on `*Output` (ABAQUS also has REPLACE, not supported).
fn op_new_output(b: &Block) -> Result<bool, DeckError> {
    Ok(b.choice("OP", &["ADD", "NEW"], "ADD")? == "NEW")
}
