//! Step data: procedures, boundaries and loads, bolt loads and output requests.
//!
//! The model holds each step's boundaries, loads and output requests with the ABAQUS
//! propagation resolved. The writer replays the reader's propagation: every (node, dof) of a
//! boundary or concentrated load belongs to the data line that set it last, and a step's
//! list is rebuilt from the surviving keys of each line. A step writes the fewest trailing
//! entries of its list that, added to what the earlier steps left (`op=MOD`, the default),
//! give the list back: nothing when it is unchanged, a few lines when they override part of
//! a set; else the whole list with `op=NEW`. One data line per entry. Distributed loads and
//! output requests are written whole (`op=NEW`) when they change; requests that only add to
//! the previous step's are written alone.
//!
//! Bolt loads carry over by name and cannot be removed: each step writes the ones that
//! changed. A bolt from a `*Pre-tension Section` is tightened by `*Cload` on its node's dof 1
//! and held by the `*Boundary, fixed` line that is also the boundary entry on that dof.

use super::*;

/// The reader's propagation table of one keyword: each key (node, dof) belongs to the data
/// line that set it last.
#[derive(Clone)]
struct Table<E> {
    lines: Vec<E>,
    owner: BTreeMap<(usize, u8), usize>,
}

impl<E> Default for Table<E> {
    fn default() -> Self {
        Table {
            lines: Vec::new(),
            owner: BTreeMap::new(),
        }
    }
}

/// A boundary or load entry as one data line.
trait Line: Clone + Serialize {
    fn keys(&self) -> Vec<(usize, u8)>;
    /// The entries the reader makes of this line's surviving keys (sorted).
    fn rebuild(&self, keys: &[(usize, u8)], out: &mut Vec<Self>);
}

impl<E: Line> Table<E> {
    fn add(&mut self, line: &E) {
        let id = self.lines.len();
        for k in line.keys() {
            self.owner.insert(k, id);
        }
        self.lines.push(line.clone());
    }

    /// The step's list as the reader rebuilds it.
    fn list(&self) -> Vec<E> {
        let mut by_line: BTreeMap<usize, Vec<(usize, u8)>> = BTreeMap::new();
        for (&k, &id) in &self.owner {
            by_line.entry(id).or_default().push(k);
        }
        let mut out = Vec::new();
        for (id, keys) in by_line {
            self.lines[id].rebuild(&keys, &mut out);
        }
        out
    }

    /// (op=NEW, first entry to write): the shortest tail of `list` that, added to the
    /// table, gives `list`, and that `accept`s; else the whole list anew.
    fn plan(&self, list: &[E], accept: impl Fn(&[E]) -> bool) -> (bool, usize) {
        for k in (0..=list.len()).rev() {
            let mut t = self.clone();
            list[k..].iter().for_each(|l| t.add(l));
            if accept(&list[k..]) && same(t.list().as_slice(), list) {
                return (false, k);
            }
        }
        (true, 0)
    }

    /// The table after writing `list[first..]` (anew when `new`); an error when the reader
    /// would not give the list back (entries overlapping on a node and dof).
    fn written(&self, list: &[E], new: bool, first: usize, what: &str) -> Result<Self> {
        let mut t = if new { Table::default() } else { self.clone() };
        list[first..].iter().for_each(|l| t.add(l));
        if !same(t.list().as_slice(), list) {
            return fail(format!(
                "{what}: entries overlap on a node and dof (a later line would take them over)"
            ));
        }
        Ok(t)
    }
}

/// Nodes per dof of sorted (node, dof) keys.
fn per_dof(keys: &[(usize, u8)]) -> BTreeMap<u8, Vec<usize>> {
    let mut out: BTreeMap<u8, Vec<usize>> = BTreeMap::new();
    for &(node, dof) in keys {
        out.entry(dof).or_default().push(node);
    }
    out
}

impl Line for Boundary {
    fn keys(&self) -> Vec<(usize, u8)> {
        self.nodes
            .iter()
            .flat_map(|&n| (self.first_dof..=self.last_dof).map(move |d| (n, d)))
            .collect()
    }

    /// Contiguous dofs with the same nodes make one entry.
    fn rebuild(&self, keys: &[(usize, u8)], out: &mut Vec<Self>) {
        let mut ranges: Vec<(u8, u8, Vec<usize>)> = Vec::new();
        for (dof, nodes) in per_dof(keys) {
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
                ..self.clone()
            });
        }
    }
}

impl Line for Cload {
    fn keys(&self) -> Vec<(usize, u8)> {
        self.nodes.iter().map(|&n| (n, self.dof)).collect()
    }

    fn rebuild(&self, keys: &[(usize, u8)], out: &mut Vec<Self>) {
        for (dof, nodes) in per_dof(keys) {
            out.push(Cload {
                nodes,
                dof,
                ..self.clone()
            });
        }
    }
}

/// What the reader's propagation holds after the steps written so far.
#[derive(Default)]
struct Carried<'m> {
    boundaries: Table<Boundary>,
    cloads: Table<Cload>,
    dloads: &'m [Dload],
    /// `dloads[..dload_lines]` were written as `*Dload`, the rest as `*Dsload`.
    dload_lines: usize,
    field: &'m [FieldOutput],
    history: &'m [HistoryOutput],
    bolts: &'m [BoltLoad],
    /// The `*Global Damping` alpha in force (0 before the first step).
    global_damping: f64,
    /// The `*Restart, write` request in force.
    restart: RestartRequest,
    /// The mass scaling in force.
    mass_scaling: &'m [MassScaling],
}

/// (op=NEW, first entry to write) for a list of output blocks.
fn output_plan<T: Serialize>(now: &[T], before: &[T], what: &str) -> Result<(bool, usize)> {
    if now.len() >= before.len() && same(&now[..before.len()], before) {
        return Ok((false, before.len()));
    }
    if now.is_empty() {
        return fail(format!(
            "{what}: the requests of the earlier steps are gone (a deck can only replace them)"
        ));
    }
    Ok((true, 0))
}

fn interval(i: OutputInterval) -> String {
    match i {
        OutputInterval::Frequency(n) => format!("frequency={n}"),
        OutputInterval::NumberInterval(n) => format!("number interval={n}"),
        OutputInterval::TimeInterval(dt) => format!("time interval={}", num(dt)),
    }
}

impl<'m> Writer<'m> {
    pub(super) fn steps(&mut self) -> Result<()> {
        let m = self.m;
        let mut carried = Carried::default();
        for s in &m.steps {
            self.step(s, &mut carried)?;
        }
        Ok(())
    }

    /// `*Fixed Mass Scaling` / `*Variable Mass Scaling` when the step's differ from those
    /// carried over (a step that drops them gets the identity `factor=1`).
    fn mass_scaling(&mut self, s: &'m Step, c: &mut Carried<'m>) -> Result<()> {
        if s.mass_scaling == c.mass_scaling {
            return Ok(());
        }
        if s.mass_scaling.is_empty() {
            self.line("*Fixed Mass Scaling, factor=1.");
        }
        for d in &s.mass_scaling {
            let mut line = match d.variable {
                None => "*Fixed Mass Scaling".to_string(),
                Some(MassScalingInterval::Increments(n)) => {
                    format!("*Variable Mass Scaling, frequency={n}")
                }
                Some(MassScalingInterval::Intervals(n)) => {
                    format!("*Variable Mass Scaling, number interval={n}")
                }
            };
            if let Some(f) = d.factor {
                line += &format!(", factor={}", num(f));
            }
            if let Some(dt) = d.dt {
                line += &format!(", dt={}", num(dt));
                line += match d.kind {
                    MassScalingType::BelowMin => ", type=BELOW MIN",
                    MassScalingType::Uniform => ", type=UNIFORM",
                    MassScalingType::SetEqualDt => ", type=SET EQUAL DT",
                };
            }
            if let Some(elements) = &d.elements {
                let what = format!("step '{}': mass scaling", s.name);
                line += &format!(", elset={}", self.elset_param(elements, &what)?);
            }
            self.line(line);
        }
        c.mass_scaling = &s.mass_scaling;
        Ok(())
    }

    fn step(&mut self, s: &'m Step, c: &mut Carried<'m>) -> Result<()> {
        let what = |x: &str| format!("step '{}': {x}", s.name);
        let nlgeom = if s.nlgeom { ", nlgeom=YES" } else { "" };
        self.line(format!("*Step, name={}{nlgeom}", text(&s.name)?));
        if !s.description.is_empty() {
            self.line(text(&s.description)?);
        }
        self.procedure(s)?;
        if s.global_damping.to_bits() != c.global_damping.to_bits() {
            self.line(format!("*Global Damping, alpha={}", num(s.global_damping)));
            c.global_damping = s.global_damping;
        }
        if s.restart != c.restart {
            self.line(match s.restart {
                RestartRequest::None => "*Restart, write, frequency=0".to_string(),
                RestartRequest::EveryIncrements(n) => format!("*Restart, write, frequency={n}"),
                RestartRequest::Intervals(n) => format!("*Restart, write, number interval={n}"),
            });
            c.restart = s.restart;
        }
        self.mass_scaling(s, c)?;

        // A bolt newly held needs its `*Boundary, fixed` line in this step.
        let newly_held: Vec<String> = s
            .bolt_loads
            .iter()
            .filter(|b| b.force.is_none() && changed(c.bolts, b))
            .map(|b| key(&b.name))
            .filter(|k| self.pretension.contains_key(k))
            .collect();
        let (new, first) = c.boundaries.plan(&s.boundaries, |lines| {
            let held = self.held_by(lines);
            newly_held.iter().all(|k| held.contains(k))
        });
        let what_bc = what("boundaries");
        c.boundaries = c.boundaries.written(&s.boundaries, new, first, &what_bc)?;
        if new && s.boundaries.is_empty() {
            self.line("*Boundary, op=NEW");
        }
        let held = self.boundary_blocks(&s.boundaries[first..], true, new, &what_bc)?;

        let (new, first) = c.cloads.plan(&s.cloads, |_| true);
        let what_cl = what("concentrated loads");
        c.cloads = c.cloads.written(&s.cloads, new, first, &what_cl)?;
        self.cloads(&s.cloads[first..], new, &what_cl)?;

        if !same(s.dloads.as_slice(), c.dloads) {
            c.dload_lines = self.dloads(&s.dloads, c, &what("distributed loads"))?;
        }
        c.dloads = &s.dloads;

        self.bolt_loads(s, c.bolts, &held, &what("bolt loads"))?;
        c.bolts = &s.bolt_loads;

        let (new, first) = output_plan(&s.field_outputs, c.field, &what("field output"))?;
        for (i, f) in s.field_outputs[first..].iter().enumerate() {
            self.field_output(f, new && i == 0)?;
        }
        c.field = &s.field_outputs;
        let (new, first) = output_plan(&s.history_outputs, c.history, &what("history output"))?;
        for (i, h) in s.history_outputs[first..].iter().enumerate() {
            self.history_output(h, new && i == 0)?;
        }
        c.history = &s.history_outputs;
        self.line("*End Step");
        Ok(())
    }

    fn procedure(&mut self, s: &Step) -> Result<()> {
        let e = &s.explicit;
        match &s.frequency {
            Some(f) => {
                if e.time_period.to_bits() != 0 || e.fixed_increment.is_some() {
                    return fail(format!(
                        "step '{}': a *Frequency step has no time period or increment",
                        s.name
                    ));
                }
                self.line("*Frequency");
                let mut fields = vec![f.num_eigen.to_string()];
                fields.extend(
                    [f.min_frequency, f.max_frequency, f.shift]
                        .map(|x| x.map(num).unwrap_or_default()),
                );
                while fields.last().is_some_and(String::is_empty) {
                    fields.pop();
                }
                self.line(fields.join(", "));
            }
            None => {
                // The 4th field: the largest increment the user allows.
                let max = e
                    .max_increment
                    .map(|x| format!(", , {}", num(x)))
                    .unwrap_or_default();
                match e.fixed_increment {
                    Some(dt) => {
                        self.line("*Dynamic, Explicit, direct user control");
                        self.line(format!("{}, {}{max}", num(dt), num(e.time_period)));
                    }
                    None => {
                        self.line("*Dynamic, Explicit");
                        self.line(format!(", {}{max}", num(e.time_period)));
                    }
                }
            }
        }
        let (b1, b2) = e.bulk_viscosity;
        if b1.to_bits() != 0.06f64.to_bits() || b2.to_bits() != 1.2f64.to_bits() {
            self.line("*Bulk Viscosity");
            self.line(format!("{}, {}", num(b1), num(b2)));
        }
        Ok(())
    }

    /// The bolt load key of a pre-tension node.
    fn pretension_bolt(&self, node: usize) -> Option<&String> {
        self.pretension
            .iter()
            .find(|(_, p)| p.node == node)
            .map(|(k, _)| k)
    }

    /// The bolt loads (keys) that `*Boundary, fixed` lines of these entries hold: those of
    /// the pre-tension nodes of entries on dof 1.
    fn held_by(&self, lines: &[Boundary]) -> Vec<String> {
        lines
            .iter()
            .filter(|b| b.first_dof == 1)
            .flat_map(|b| b.nodes.iter().filter_map(|&n| self.pretension_bolt(n)))
            .cloned()
            .collect()
    }

    /// `*Boundary` blocks, one line per entry, the first with `op=NEW` when `new`. Entries
    /// on dof 1 of pre-tension nodes are `fixed` lines; returns the bolts they hold.
    pub(super) fn boundary_blocks(
        &mut self,
        list: &[Boundary],
        in_step: bool,
        new: bool,
        what: &str,
    ) -> Result<Vec<String>> {
        let mut header = None;
        for (i, b) in list.iter().enumerate() {
            let what = format!("{what}, entry {}", i + 1);
            let holds = !self.held_by(std::slice::from_ref(b)).is_empty();
            if holds {
                let all = b.nodes.iter().all(|&n| self.pretension_bolt(n).is_some());
                if !in_step || b.kind != BoundaryKind::Displacement || !all {
                    return fail(format!(
                        "{what}: dof 1 of a pre-tension node can only be held by a step's *Boundary, fixed on pre-tension nodes alone"
                    ));
                }
            }
            let kind = match b.kind {
                BoundaryKind::Displacement => "",
                BoundaryKind::Velocity => ", type=VELOCITY",
            };
            let fixed = if holds { ", fixed" } else { "" };
            let h = format!(
                "*Boundary{kind}{}{fixed}",
                self.amplitude_param(&b.amplitude)?
            );
            if header.as_ref() != Some(&h) {
                let op = if new && header.is_none() {
                    ", op=NEW"
                } else {
                    ""
                };
                self.line(format!("{h}{op}"));
                header = Some(h);
            }
            let value = if b.value.to_bits() == 0 {
                String::new()
            } else {
                format!(", {}", num(b.value))
            };
            let row = format!(
                "{}, {}, {}{value}",
                self.nodes_field(&b.nodes, &what)?,
                b.first_dof,
                b.last_dof
            );
            self.line(row);
        }
        Ok(self.held_by(list))
    }

    fn cloads(&mut self, list: &[Cload], new: bool, what: &str) -> Result<()> {
        if new && list.is_empty() {
            self.line("*Cload, op=NEW");
        }
        let mut header = None;
        for (i, l) in list.iter().enumerate() {
            let what = format!("{what}, entry {}", i + 1);
            if l.nodes.iter().any(|&n| self.pretension_bolt(n).is_some()) {
                return fail(format!(
                    "{what}: it acts on a pre-tension node (whose dof 1 is the bolt force)"
                ));
            }
            let h = format!("*Cload{}", self.amplitude_param(&l.amplitude)?);
            if header.as_ref() != Some(&h) {
                let op = if new && header.is_none() {
                    ", op=NEW"
                } else {
                    ""
                };
                self.line(format!("{h}{op}"));
                header = Some(h);
            }
            let row = format!(
                "{}, {}, {}",
                self.nodes_field(&l.nodes, &what)?,
                l.dof,
                num(l.magnitude)
            );
            self.line(row);
        }
        Ok(())
    }

    /// `*Dload` lines for the leading entries, `*Dsload` (pressure on a surface) for the
    /// rest: the reader lists `*Dload` entries first, and each keyword's entries must set
    /// distinct (element, load) keys. Returns how many went to `*Dload`.
    fn dloads(&mut self, list: &[Dload], c: &Carried, what: &str) -> Result<usize> {
        let mut element_lines = Vec::new();
        for (i, d) in list.iter().enumerate() {
            element_lines.push(self.dload_line(d, &format!("{what} {}", i + 1))?);
        }
        let surface_lines: Vec<Option<String>> = list.iter().map(|d| self.dsload_line(d)).collect();
        let last = element_lines
            .iter()
            .position(Option::is_none)
            .unwrap_or(list.len());
        // the most entries as *Dload that leave a valid split
        let split = (0..=last).rev().find(|&k| {
            surface_lines[k..].iter().all(Option::is_some)
                && distinct_keys(&list[..k])
                && distinct_keys(&list[k..])
        });
        let Some(split) = split else {
            return fail(format!(
                "{what}: no order of *Dload (element set, one face) and *Dsload (surface) lines gives them back"
            ));
        };
        let mut dload = Vec::new();
        let mut dsload = Vec::new();
        for (i, d) in list.iter().enumerate() {
            let text = if i < split {
                &element_lines[i]
            } else {
                &surface_lines[i]
            };
            let line = (text.clone().unwrap_or_default(), d);
            if i < split {
                dload.push(line);
            } else {
                dsload.push(line);
            }
        }
        let was_surface = c.dloads.len() > c.dload_lines;
        self.load_blocks("*Dload", &dload, c.dload_lines > 0)?;
        self.load_blocks("*Dsload", &dsload, was_surface)?;
        Ok(split)
    }

    /// Blocks of one load keyword grouped by amplitude, the first with `op=NEW`; a bare
    /// `op=NEW` line clears what earlier steps left when nothing is written.
    fn load_blocks(
        &mut self,
        keyword: &str,
        lines: &[(String, &Dload)],
        clear: bool,
    ) -> Result<()> {
        if lines.is_empty() && clear {
            self.line(format!("{keyword}, op=NEW"));
        }
        let mut header = None;
        for (line, d) in lines {
            let h = format!("{keyword}{}", self.amplitude_param(&d.amplitude)?);
            if header.as_ref() != Some(&h) {
                let op = if header.is_none() { ", op=NEW" } else { "" };
                self.line(format!("{h}{op}"));
                header = Some(h);
            }
            self.line(line);
        }
        Ok(())
    }

    /// The `*Dload` data line of an entry; `None` for a pressure that no element set with a
    /// single face gives (it may still be a `*Dsload`).
    fn dload_line(&self, d: &Dload, what: &str) -> Result<Option<String>> {
        let m = self.m;
        Ok(Some(match &d.kind {
            DloadKind::Gravity {
                magnitude,
                direction,
            } => {
                // The reader divides the direction by its length: it must come back as is.
                let len = direction.iter().map(|c| c * c).sum::<f64>().sqrt();
                if direction.iter().any(|c| (c / len).to_bits() != c.to_bits()) {
                    return fail(format!(
                        "{what}: the GRAV direction {direction:?} does not read back (the reader divides it by its length, {len:?})"
                    ));
                }
                let whole = d.elements.len() == m.elements.len()
                    && d.elements.iter().enumerate().all(|(i, &e)| i == e);
                let set = if whole {
                    String::new()
                } else {
                    self.elements_field(&d.elements, what)?
                };
                format!(
                    "{set}, GRAV, {}, {}",
                    num(*magnitude),
                    direction.map(num).join(", ")
                )
            }
            DloadKind::Body { dof, magnitude } => {
                let load = match dof {
                    1 => "BX",
                    2 => "BY",
                    3 => "BZ",
                    _ => return fail(format!("{what}: body force dof {dof}")),
                };
                format!(
                    "{}, {load}, {}",
                    self.elements_field(&d.elements, what)?,
                    num(*magnitude)
                )
            }
            DloadKind::Pressure { faces, magnitude } => {
                let Some(&(_, f)) = faces.first() else {
                    return Ok(None);
                };
                let one_face = faces.iter().all(|&(_, g)| g == f)
                    && faces.iter().map(|&(e, _)| e).eq(d.elements.iter().copied());
                match (one_face, self.elements_field(&d.elements, what)) {
                    (true, Ok(set)) => format!("{set}, P{f}, {}", num(*magnitude)),
                    _ => return Ok(None),
                }
            }
        }))
    }

    /// The `*Dsload` data line of a pressure whose faces a surface holds.
    fn dsload_line(&self, d: &Dload) -> Option<String> {
        let DloadKind::Pressure { faces, magnitude } = &d.kind else {
            return None;
        };
        let mut elements: Vec<usize> = faces.iter().map(|&(e, _)| e).collect();
        elements.dedup();
        if elements != d.elements {
            return None;
        }
        let surface = self.m.surfaces.values().find(|s| match &s.kind {
            SurfaceKind::Element(f) => f == faces,
            SurfaceKind::Node(_) => false,
        })?;
        Some(format!(
            "{}, P, {}",
            text(&surface.name).ok()?,
            num(*magnitude)
        ))
    }

    /// This step's bolt loads: those that changed since the last step, in order. The reader
    /// keeps earlier bolts in place and appends new ones.
    fn bolt_loads(
        &mut self,
        s: &Step,
        before: &[BoltLoad],
        held: &[String],
        what: &str,
    ) -> Result<()> {
        let names: Vec<String> = s.bolt_loads.iter().map(|b| key(&b.name)).collect();
        let mut order: Vec<String> = before.iter().map(|b| key(&b.name)).collect();
        if names.len() < order.len() || names[..order.len()] != order[..] {
            return fail(format!(
                "{what}: the bolts of earlier steps are gone or reordered (a deck cannot remove a bolt load)"
            ));
        }
        for k in held {
            let ok = s
                .bolt_loads
                .iter()
                .find(|b| key(&b.name) == *k)
                .is_some_and(|b| b.force.is_none() && b.amplitude.is_none());
            if !ok {
                return fail(format!(
                    "{what}: the pre-tension node of bolt '{k}' is held by *Boundary, fixed, but the bolt is not fixed"
                ));
            }
            if !order.contains(k) {
                order.push(k.clone());
            }
        }
        for b in &s.bolt_loads {
            let k = key(&b.name);
            if held.contains(&k) || !changed(before, b) {
                continue;
            }
            if !order.contains(&k) {
                order.push(k.clone());
            }
            let amplitude = self.amplitude_param(&b.amplitude)?;
            match (self.pretension.get(&k).copied(), b.force) {
                (Some(p), Some(f)) => {
                    self.line(format!("*Cload{amplitude}"));
                    self.line(format!("{}, 1, {}", self.node(p.node), num(f)));
                }
                (Some(_), None) => {
                    return fail(format!(
                        "{what}: bolt '{}' is held, but no boundary holds dof 1 of its pre-tension node",
                        b.name
                    ))
                }
                (None, force) => {
                    let elset = self.elset_param(&b.elements, &format!("bolt load '{}'", b.name))?;
                    let fix = if force.is_none() { ", fix" } else { "" };
                    self.line(format!(
                        "*Bolt Load, name={}, elset={elset}{amplitude}{fix}",
                        text(&b.name)?
                    ));
                    if let Some(f) = force {
                        self.line(num(f));
                    }
                }
            }
        }
        if order != names {
            return fail(format!(
                "{what}: new bolt loads cannot be written in the model's order"
            ));
        }
        Ok(())
    }

    fn field_output(&mut self, f: &FieldOutput, new: bool) -> Result<()> {
        let op = if new { ", op=NEW" } else { "" };
        let envelope = if f.envelope { ", envelope" } else { "" };
        self.line(format!(
            "*Output, field, {}{op}{envelope}",
            interval(f.interval)
        ));
        for r in &f.node {
            self.request(r, true)?;
        }
        for r in &f.element {
            self.request(r, false)?;
        }
        for r in &f.contact {
            self.contact_request(r)?;
        }
        Ok(())
    }

    fn history_output(&mut self, h: &HistoryOutput, new: bool) -> Result<()> {
        let op = if new { ", op=NEW" } else { "" };
        self.line(format!("*Output, history, {}{op}", interval(h.interval)));
        for r in &h.node {
            self.request(r, true)?;
        }
        for r in &h.element {
            self.request(r, false)?;
        }
        for r in &h.contact {
            self.contact_request(r)?;
        }
        if !h.energy.is_empty() {
            self.line("*Energy Output");
            self.rows(&h.energy);
        }
        Ok(())
    }

    /// `*Node Output` (node = true) or `*Element Output`.
    fn request(&mut self, r: &OutputRequest, node: bool) -> Result<()> {
        let m = self.m;
        let (keyword, param, sets, count) = if node {
            ("*Node Output", "nset", &m.nsets, m.nodes.len())
        } else {
            ("*Element Output", "elset", &m.elsets, m.elements.len())
        };
        let mut line = keyword.to_string();
        match &r.set {
            Some(name) => match sets.get(&key(name)) {
                Some(s) if s.name == *name && s.members == r.members => {
                    line += &format!(", {param}={}", text(name)?);
                }
                _ => {
                    return fail(format!(
                        "{keyword} of set '{name}': no set of that name holds its members"
                    ))
                }
            },
            None => {
                let whole =
                    r.members.len() == count && r.members.iter().enumerate().all(|(i, &x)| i == x);
                if !whole {
                    return fail(format!(
                        "{keyword} without a set covers only part of the model"
                    ));
                }
            }
        }
        if let Some(reduce) = r.reduce {
            line += match reduce {
                Reduce::Max => ", reduce=MAX",
                Reduce::Min => ", reduce=MIN",
                Reduce::Mean => ", reduce=MEAN",
            };
        }
        self.line(line);
        self.rows(&r.variables);
        Ok(())
    }

    /// `*Contact Output` naming its pairs: all of them, a cpset or pair, or by surfaces.
    fn contact_request(&mut self, r: &ContactRequest) -> Result<()> {
        let pairs = &self.m.contact_pairs;
        let all = !pairs.is_empty() && pairs.iter().map(|p| &p.name).eq(r.pairs.iter());
        let param = if all {
            String::new()
        } else if let Ok(c) = self.pairs_ref(&r.pairs, "") {
            format!(", cpset={c}")
        } else {
            self.by_surfaces(r)?
        };
        self.line(format!("*Contact Output{param}"));
        self.rows(&r.variables);
        Ok(())
    }

    /// `master=`/`slave=` choosing exactly the request's pairs.
    fn by_surfaces(&self, r: &ContactRequest) -> Result<String> {
        let pairs = &self.m.contact_pairs;
        for p in pairs {
            for (master, slave) in [
                (Some(&p.master), None),
                (None, Some(&p.slave)),
                (Some(&p.master), Some(&p.slave)),
            ] {
                let chosen = pairs.iter().filter(|q| {
                    master.is_none_or(|m| *m == q.master) && slave.is_none_or(|s| *s == q.slave)
                });
                if chosen.map(|q| &q.name).eq(r.pairs.iter()) {
                    let mut param = String::new();
                    if let Some(k) = master {
                        param += &format!(", master={}", self.surface(k, "contact output")?);
                    }
                    if let Some(k) = slave {
                        param += &format!(", slave={}", self.surface(k, "contact output")?);
                    }
                    return Ok(param);
                }
            }
        }
        fail(format!(
            "*Contact Output: no cpset, pair or surfaces name exactly the pairs {:?}",
            r.pairs
        ))
    }
}

/// The bolt differs from the one of that name in `before` (or is new).
fn changed(before: &[BoltLoad], b: &BoltLoad) -> bool {
    before
        .iter()
        .find(|p| key(&p.name) == key(&b.name))
        .is_none_or(|p| !same(p, b))
}

/// No two loads set the same (element, tag) key.
fn distinct_keys(loads: &[Dload]) -> bool {
    let mut seen = HashSet::new();
    loads.iter().flat_map(load_keys).all(|k| seen.insert(k))
}

/// The (element, tag) keys a load sets in the reader's table (gravity 0, body force its dof,
/// pressure 10 + face).
fn load_keys(d: &Dload) -> Vec<(usize, u8)> {
    match &d.kind {
        DloadKind::Gravity { .. } => d.elements.iter().map(|&e| (e, 0)).collect(),
        DloadKind::Body { dof, .. } => d.elements.iter().map(|&e| (e, *dof)).collect(),
        DloadKind::Pressure { faces, .. } => faces.iter().map(|&(e, f)| (e, 10 + f)).collect(),
    }
}

/// Model-level boundaries are lines of one table that starts empty: the reader must give
/// them back as they are.
pub(super) fn check_model_boundaries(list: &[Boundary], what: &str) -> Result<()> {
    Table::default().written(list, false, 0, what).map(|_| ())
}
