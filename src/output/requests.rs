//! Output requests turned into what the time loop evaluates: history columns
//! (`U2:N12`, `MISES:max(JOINTBAR)`, `ALLKE`), element values (stress, Mises, PEEQ) and the
//! schedule of output times.

use crate::energy::Energy;
use crate::engine::block::{ElementValues, OutputInput};
use crate::engine::Engine;
use crate::error::DeckError;
use crate::model::{Model, OutputInterval, OutputRequest, Reduce, Step};
use crate::state::State;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeQuantity {
    U,
    UR,
    V,
    VR,
    A,
    AR,
    RF,
    RM,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementQuantity {
    /// Stress component 0..6 (11, 22, 33, 12, 13, 23).
    S(u8),
    Mises,
    Peeq,
    /// Total strain component 0..6 (as the stress), engineering shears: E; `log` marks it
    /// requested as LE (the same numbers: railfe's elements are small-strain).
    E {
        comp: u8,
        log: bool,
    },
    /// Plastic strain component 0..6: PE (zero for elastic materials).
    PE(u8),
    /// Beam section force 0..3: SF1 the axial force (tension positive), SF2 and SF3 the
    /// transverse shear along the section's n1 and n2 (NaN for an element that is not a
    /// B21/B31 beam).
    SF(u8),
    /// `MISESEND` (railfe's own): a B21/B31 beam's largest von Mises stress at its two element
    /// ends, the moment extrapolated from the integration point by +-V L / 2 (NaN for an
    /// element that is not a beam). `MISES` is ABAQUS's, at the integration point.
    MisesEnd,
}

#[derive(Clone, Debug)]
pub enum Source {
    Node {
        node: usize,
        q: NodeQuantity,
        comp: u8,
    },
    NodeReduce {
        nodes: Vec<usize>,
        q: NodeQuantity,
        comp: u8,
        reduce: Reduce,
    },
    Element {
        element: usize,
        q: ElementQuantity,
    },
    ElementReduce {
        elements: Vec<usize>,
        q: ElementQuantity,
        reduce: Reduce,
    },
    Energy(&'static str),
    /// CFN (0), CFS (1), CPRESS (2) of contact pair `pair`.
    Contact {
        pair: usize,
        var: u8,
    },
}

#[derive(Clone, Debug)]
pub struct Column {
    pub name: String,
    pub source: Source,
}

/// Components of a node variable key (`U` -> all components of the model's dimension,
/// `U2` -> one), or None if the key is not a node variable.
pub fn node_components(key: &str, planar: bool) -> Option<(NodeQuantity, &'static str, Vec<u8>)> {
    let (base, comp) = split_component(key);
    let (q, name, rotational) = match base {
        "U" => (NodeQuantity::U, "U", false),
        "UR" => (NodeQuantity::UR, "UR", true),
        "V" => (NodeQuantity::V, "V", false),
        "VR" => (NodeQuantity::VR, "VR", true),
        "A" => (NodeQuantity::A, "A", false),
        "AR" => (NodeQuantity::AR, "AR", true),
        "RF" => (NodeQuantity::RF, "RF", false),
        "RM" => (NodeQuantity::RM, "RM", true),
        _ => return None,
    };
    let comps = match comp {
        Some(c) if (1..=3).contains(&c) => vec![c - 1],
        Some(_) => return None,
        None if planar && rotational => vec![2],
        None if planar => vec![0, 1],
        None => vec![0, 1, 2],
    };
    Some((q, name, comps))
}

fn split_component(key: &str) -> (&str, Option<u8>) {
    match key.as_bytes().last() {
        Some(c) if c.is_ascii_digit() => (&key[..key.len() - 1], Some(c - b'0')),
        _ => (key, None),
    }
}

const STRESS_NAMES: [&str; 6] = ["S11", "S22", "S33", "S12", "S13", "S23"];
const SF_NAMES: [&str; 3] = ["SF1", "SF2", "SF3"];
const E_NAMES: [&str; 6] = ["E11", "E22", "E33", "E12", "E13", "E23"];
const LE_NAMES: [&str; 6] = ["LE11", "LE22", "LE33", "LE12", "LE13", "LE23"];
const PE_NAMES: [&str; 6] = ["PE11", "PE22", "PE33", "PE12", "PE13", "PE23"];

/// A strain key (`E`, `LE22`, `PE`, ...) as its quantities: the whole tensor expands to
/// the stress's components of the model's dimension (plane: 11, 22, 33, 12).
fn strain_quantities(key: &str, planar: bool) -> Option<Vec<(ElementQuantity, &'static str)>> {
    let (names, of): (&[&'static str; 6], fn(u8) -> ElementQuantity) = match key {
        k if k == "E" || E_NAMES.contains(&k) => (&E_NAMES, |c| ElementQuantity::E {
            comp: c,
            log: false,
        }),
        k if k == "LE" || LE_NAMES.contains(&k) => {
            (&LE_NAMES, |c| ElementQuantity::E { comp: c, log: true })
        }
        k if k == "PE" || PE_NAMES.contains(&k) => (&PE_NAMES, ElementQuantity::PE),
        _ => return None,
    };
    let comps: Vec<u8> = match names.iter().position(|&n| n == key) {
        Some(c) => vec![c as u8],
        None if planar => vec![0, 1, 2, 3],
        None => (0..6).collect(),
    };
    Some(
        comps
            .into_iter()
            .map(|c| (of(c), names[c as usize]))
            .collect(),
    )
}

/// Element quantities of a key (`S` expands to the components of the model's dimension).
pub fn element_quantities(key: &str, planar: bool) -> Option<Vec<(ElementQuantity, &'static str)>> {
    if let Some(q) = strain_quantities(key, planar) {
        return Some(q);
    }
    Some(match key {
        "S" if planar => [0u8, 1, 2, 3]
            .iter()
            .map(|&c| (ElementQuantity::S(c), STRESS_NAMES[c as usize]))
            .collect(),
        "S" => (0u8..6)
            .map(|c| (ElementQuantity::S(c), STRESS_NAMES[c as usize]))
            .collect(),
        "MISES" => vec![(ElementQuantity::Mises, "MISES")],
        "PEEQ" => vec![(ElementQuantity::Peeq, "PEEQ")],
        "MISESEND" => vec![(ElementQuantity::MisesEnd, "MISESEND")],
        "SF" if planar => vec![
            (ElementQuantity::SF(0), "SF1"),
            (ElementQuantity::SF(1), "SF2"),
        ],
        "SF" => (0u8..3)
            .map(|c| (ElementQuantity::SF(c), SF_NAMES[c as usize]))
            .collect(),
        k if SF_NAMES.contains(&k) => {
            let c = SF_NAMES.iter().position(|&n| n == k)?;
            vec![(ElementQuantity::SF(c as u8), SF_NAMES[c])]
        }
        k => {
            let c = STRESS_NAMES.iter().position(|&n| n == k)?;
            vec![(ElementQuantity::S(c as u8), STRESS_NAMES[c])]
        }
    })
}

fn reduce_name(r: Reduce) -> &'static str {
    match r {
        Reduce::Max => "max",
        Reduce::Min => "min",
        Reduce::Mean => "mean",
    }
}

fn unsupported(req: &OutputRequest, key: &str, what: &str) -> DeckError {
    DeckError::new(
        req.origin.clone(),
        None,
        format!("output variable {key} is not available for {what} output in railfe"),
    )
}

/// History columns of all steps (in order of first appearance, each name once): every
/// history row carries every column.
pub fn history_columns(model: &Model) -> Result<Vec<Column>, DeckError> {
    let planar = model.is_planar();
    let mut cols: Vec<Column> = Vec::new();
    let mut push = |c: Column| {
        if !cols.iter().any(|x| x.name == c.name) {
            cols.push(c);
        }
    };
    for step in &model.steps {
        for h in &step.history_outputs {
            for req in &h.node {
                for key in &req.variables {
                    let (q, base, comps) = node_components(key, planar)
                        .ok_or_else(|| unsupported(req, key, "node"))?;
                    for c in comps {
                        let var = format!("{base}{}", c + 1);
                        match req.reduce {
                            Some(r) => push(Column {
                                name: format!(
                                    "{var}:{}({})",
                                    reduce_name(r),
                                    req.set.as_deref().unwrap_or("ALL")
                                ),
                                source: Source::NodeReduce {
                                    nodes: req.members.clone(),
                                    q,
                                    comp: c,
                                    reduce: r,
                                },
                            }),
                            None => {
                                for &n in &req.members {
                                    push(Column {
                                        name: format!("{var}:{}", model.node_name(n)),
                                        source: Source::Node {
                                            node: n,
                                            q,
                                            comp: c,
                                        },
                                    });
                                }
                            }
                        }
                    }
                }
            }
            for req in &h.element {
                for key in &req.variables {
                    let qs = element_quantities(key, planar)
                        .ok_or_else(|| unsupported(req, key, "element"))?;
                    for (q, var) in qs {
                        match req.reduce {
                            Some(r) => push(Column {
                                name: format!(
                                    "{var}:{}({})",
                                    reduce_name(r),
                                    req.set.as_deref().unwrap_or("ALL")
                                ),
                                source: Source::ElementReduce {
                                    elements: req.members.clone(),
                                    q,
                                    reduce: r,
                                },
                            }),
                            None => {
                                for &e in &req.members {
                                    push(Column {
                                        name: format!("{var}:{}", model.element_name(e)),
                                        source: Source::Element { element: e, q },
                                    });
                                }
                            }
                        }
                    }
                }
            }
            for req in &h.contact {
                for name in &req.pairs {
                    let pair = model
                        .contact_pairs
                        .iter()
                        .position(|p| &p.name == name)
                        .ok_or_else(|| {
                            DeckError::new(
                                req.origin.clone(),
                                Some("*Contact Output"),
                                format!("no contact pair {name}"),
                            )
                        })?;
                    for key in &req.variables {
                        let var = match key.as_str() {
                            "CFN" => 0,
                            "CFS" => 1,
                            "CPRESS" => 2,
                            "COPEN" => 3,
                            other => {
                                return Err(DeckError::new(
                                    req.origin.clone(),
                                    Some("*Contact Output"),
                                    format!("contact history variable {other} is not available (railfe writes CFN, CFS, CPRESS, COPEN)"),
                                ))
                            }
                        };
                        push(Column {
                            name: format!("{key}:{name}"),
                            source: Source::Contact { pair, var },
                        });
                    }
                }
            }
            for key in &h.energy {
                if let Some(&name) = Energy::NAMES.iter().find(|&&n| n == key.as_str()) {
                    push(Column {
                        name: name.to_string(),
                        source: Source::Energy(name),
                    });
                } else {
                    return Err(DeckError::new(
                        h.origin.clone(),
                        Some("*Energy Output"),
                        format!(
                            "energy variable {key} is not available (railfe writes {})",
                            Energy::NAMES.join(", ")
                        ),
                    ));
                }
            }
        }
    }
    Ok(cols)
}

/// Stress, Mises, PEEQ and strains of element `e` (model index) now; zero stress and NaN
/// strains for elements without internal force.
pub fn element_values(engine: &Engine, state: &State, e: usize) -> ElementValues {
    let Some(slot) = engine.slots[e] else {
        return ElementValues::default();
    };
    let b = slot.block as usize;
    let input = OutputInput {
        x0: &engine.x0,
        u: &state.nodal.u,
        ur: &state.nodal.ur,
        laws: &engine.laws,
    };
    engine.blocks[b].values(slot.index as usize, &state.blocks[b], &input)
}

/// Section forces [axial, shear along n1, shear along n2] of element `e` (model index) if
/// it is a B21/B31 beam.
pub fn section_forces(engine: &Engine, state: &State, e: usize) -> Option<[f64; 3]> {
    use crate::element::beam::{B21Geometry, B31Geometry};
    use crate::engine::blocks::beam::{BeamBlock, BeamState};
    let slot = engine.slots[e]?;
    let b = slot.block as usize;
    let i = slot.index as usize;
    let block = engine.blocks[b].as_any();
    let st: &BeamState = crate::engine::block::element_state(&state.blocks[b], i);
    let (u, ur) = (&state.nodal.u[..], &state.nodal.ur[..]);
    let s = if let Some(beam) = block.downcast_ref::<BeamBlock<B31Geometry>>() {
        beam.section_forces(i, st, u, ur)
    } else if let Some(beam) = block.downcast_ref::<BeamBlock<B21Geometry>>() {
        beam.section_forces(i, st, u, ur)
    } else {
        return None;
    };
    Some([s.axial, s.shear[0], s.shear[1]])
}

/// The largest von Mises stress at the two element ends of element `e` (model index) if it
/// is a B21/B31 beam.
pub fn beam_end_mises(engine: &Engine, state: &State, e: usize) -> Option<f64> {
    use crate::element::beam::{B21Geometry, B31Geometry, StressAt};
    use crate::engine::blocks::beam::{BeamBlock, BeamState};
    let slot = engine.slots[e]?;
    let b = slot.block as usize;
    let i = slot.index as usize;
    let block = engine.blocks[b].as_any();
    let st: &BeamState = crate::engine::block::element_state(&state.blocks[b], i);
    let (u, ur) = (&state.nodal.u[..], &state.nodal.ur[..]);
    let s = if let Some(beam) = block.downcast_ref::<BeamBlock<B31Geometry>>() {
        beam.stress(i, st, u, ur, StressAt::Ends)
    } else if let Some(beam) = block.downcast_ref::<BeamBlock<B21Geometry>>() {
        beam.stress(i, st, u, ur, StressAt::Ends)
    } else {
        return None;
    };
    Some(s.max_mises)
}

/// One element quantity of element `e` now.
pub fn element_quantity_of(engine: &Engine, state: &State, e: usize, q: ElementQuantity) -> f64 {
    match q {
        ElementQuantity::SF(c) => {
            section_forces(engine, state, e).map_or(f64::NAN, |s| s[c as usize])
        }
        ElementQuantity::MisesEnd => beam_end_mises(engine, state, e).unwrap_or(f64::NAN),
        _ => element_quantity(&element_values(engine, state, e), q),
    }
}

pub fn element_quantity(v: &ElementValues, q: ElementQuantity) -> f64 {
    match q {
        ElementQuantity::S(c) => v.stress[c as usize],
        ElementQuantity::Mises => v.mises,
        ElementQuantity::Peeq => v.peeq,
        ElementQuantity::E { comp, .. } => v.strain[comp as usize],
        ElementQuantity::PE(c) => v.plastic_strain[c as usize],
        ElementQuantity::SF(_) | ElementQuantity::MisesEnd => f64::NAN,
    }
}

pub fn node_quantity(state: &State, n: usize, q: NodeQuantity, comp: u8) -> f64 {
    let s = &state.nodal;
    let c = comp as usize;
    match q {
        NodeQuantity::U => s.u[n][c],
        NodeQuantity::UR => s.ur[n][c],
        NodeQuantity::V => s.v_out[n][c],
        NodeQuantity::VR => s.vr_out[n][c],
        NodeQuantity::A => s.a[n][c],
        NodeQuantity::AR => s.ar[n][c],
        NodeQuantity::RF => s.rf[n][c],
        NodeQuantity::RM => s.rm[n][c],
    }
}

fn reduce(values: impl Iterator<Item = f64>, r: Reduce) -> f64 {
    let mut count = 0usize;
    let mut acc = match r {
        Reduce::Max => f64::NEG_INFINITY,
        Reduce::Min => f64::INFINITY,
        Reduce::Mean => 0.0,
    };
    for v in values {
        count += 1;
        acc = match r {
            Reduce::Max => acc.max(v),
            Reduce::Min => acc.min(v),
            Reduce::Mean => acc + v,
        };
    }
    match (r, count) {
        (_, 0) => f64::NAN,
        (Reduce::Mean, n) => acc / n as f64,
        _ => acc,
    }
}

/// Evaluate every column now into `out` (same length as `columns`).
pub fn evaluate(
    engine: &Engine,
    state: &State,
    energy: &Energy,
    columns: &[Column],
    out: &mut [f64],
) {
    for (c, o) in columns.iter().zip(out.iter_mut()) {
        *o = match &c.source {
            Source::Node { node, q, comp } => node_quantity(state, *node, *q, *comp),
            Source::NodeReduce {
                nodes,
                q,
                comp,
                reduce: r,
            } => reduce(
                nodes.iter().map(|&n| node_quantity(state, n, *q, *comp)),
                *r,
            ),
            Source::Element { element, q } => element_quantity_of(engine, state, *element, *q),
            Source::ElementReduce {
                elements,
                q,
                reduce: r,
            } => reduce(
                elements
                    .iter()
                    .map(|&e| element_quantity_of(engine, state, e, *q)),
                *r,
            ),
            Source::Energy(name) => energy.get(name).unwrap_or(f64::NAN),
            Source::Contact { pair, var } => {
                let o = crate::contact::coupling::pair_output(&state.contact, *pair);
                [o.cfn, o.cfs, o.cpress, o.copen][*var as usize]
            }
        };
    }
}

/// When output is due in a step.
#[derive(Clone, Debug)]
pub struct Schedule {
    interval: OutputInterval,
    /// The next output time (a cursor the run's state keeps for restarts).
    pub next_time: f64,
    period: f64,
}

impl Schedule {
    pub fn new(interval: OutputInterval, period: f64) -> Self {
        Schedule {
            interval,
            next_time: 0.0,
            period,
        }
    }

    fn spacing(&self) -> Option<f64> {
        match self.interval {
            OutputInterval::NumberInterval(n) => Some(self.period / n.max(1) as f64),
            OutputInterval::TimeInterval(dt) => Some(dt),
            OutputInterval::Frequency(_) => None,
        }
    }

    /// True when output is due at step time `t` after `increment` increments; `last` marks
    /// the end of the step, where every schedule writes.
    pub fn due(&mut self, t: f64, increment: u64, last: bool) -> bool {
        if last {
            return true;
        }
        match self.interval {
            OutputInterval::Frequency(0) => false,
            OutputInterval::Frequency(n) => increment.is_multiple_of(n as u64),
            _ => {
                let h = self.spacing().unwrap_or(self.period);
                // A small tolerance keeps round-off in the sum of increments from skipping an
                // output time by one increment.
                if t + 1e-9 * h >= self.next_time {
                    // Summed output times (as the schedule has always stepped), but never
                    // more than a few steps per increment: an interval far below the
                    // increment (or below the rounding of the step time, where the sum
                    // stops moving) jumps to the first output time after t.
                    let mut steps = 0;
                    while self.next_time <= t + 1e-9 * h {
                        let next = self.next_time + h;
                        steps += 1;
                        if steps > 64 || next <= self.next_time {
                            let k = ((t + 1e-9 * h) / h).floor() + 1.0;
                            self.next_time = (k * h).max(t + f64::EPSILON * t.abs().max(h));
                            break;
                        }
                        self.next_time = next;
                    }
                    true
                } else {
                    false
                }
            }
        }
    }
}

/// Node and element arrays a step's field output asks for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldSelection {
    pub node: Vec<NodeQuantity>,
    /// CFORCE (contact forces on nodes).
    pub cforce: bool,
    pub stress: bool,
    pub mises: bool,
    pub peeq: bool,
    /// E and LE (the same small strain, written under the name asked for), PE.
    pub strain: bool,
    pub log_strain: bool,
    pub plastic_strain: bool,
}

pub fn field_selection(step: &Step, planar: bool) -> Result<FieldSelection, DeckError> {
    let mut sel = FieldSelection::default();
    for f in &step.field_outputs {
        sel.cforce |= f
            .contact
            .iter()
            .any(|c| c.variables.iter().any(|v| v == "CFORCE"));
        for req in &f.node {
            for key in &req.variables {
                let (q, _, _) = node_components(key, planar)
                    .ok_or_else(|| unsupported(req, key, "node field"))?;
                if !sel.node.contains(&q) {
                    sel.node.push(q);
                }
            }
        }
        for req in &f.element {
            for key in &req.variables {
                let qs = element_quantities(key, planar)
                    .ok_or_else(|| unsupported(req, key, "element field"))?;
                for (q, _) in qs {
                    match q {
                        ElementQuantity::S(_) => sel.stress = true,
                        ElementQuantity::Mises => sel.mises = true,
                        ElementQuantity::Peeq => sel.peeq = true,
                        ElementQuantity::E { log: false, .. } => sel.strain = true,
                        ElementQuantity::E { log: true, .. } => sel.log_strain = true,
                        ElementQuantity::PE(_) => sel.plastic_strain = true,
                        ElementQuantity::SF(_) => {
                            return Err(unsupported(
                                req,
                                key,
                                "element field (SF is a history variable)",
                            ))
                        }
                        ElementQuantity::MisesEnd => {
                            return Err(unsupported(
                                req,
                                key,
                                "element field (MISESEND is a history variable; the field MISES is ABAQUS's, at the integration point)",
                            ))
                        }
                    }
                }
            }
        }
    }
    Ok(sel)
}

#[cfg(test)]
mod schedule_tests {
    use super::*;

    #[test]
    fn an_interval_below_the_rounding_of_the_step_time_does_not_spin() {
        // time interval=1e-15 on a 1 s step: from 0 to t = 0.5 the sum would take 5e14
        // steps, and near 1 s a step of 1e-15 barely moves it.
        let mut s = Schedule::new(OutputInterval::TimeInterval(1e-15), 1.0);
        let started = std::time::Instant::now();
        assert!(s.due(0.5, 10, false));
        assert!(s.next_time > 0.5);
        assert!(s.due(0.999_999_999, 11, false));
        assert!(s.next_time > 0.999_999_999);
        // number interval=1e14: every increment writes, and each call returns at once.
        let mut s = Schedule::new(OutputInterval::NumberInterval(100_000_000_000_000), 1.0);
        for i in 1..1000u64 {
            assert!(s.due(i as f64 * 1e-3, i, false));
        }
        assert!(started.elapsed().as_secs_f64() < 1.0);
    }
}
