//! The constraints a partition must respect (what couples nodes beyond one element), the
//! groups of units that must stay on one rank, and where each constraint ended up.

use super::Units;
use crate::engine::Engine;
use crate::model::{ElementType, Model};

/// What couples the nodes of a constraint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ConstraintKind {
    /// A rigid body, a kinematic coupling or a BEAM MPC (`prepare` makes them all bodies).
    RigidBody,
    /// An element named by a `*Bolt Load`.
    Bolt,
    /// A SPRINGA or DASHPOTA element that is not a bolt.
    Connector,
    /// A `*Contact Pair`: its slave and master surfaces.
    ContactPair,
    /// A `*Tie`: its slave nodes and their master facets' nodes.
    Tie,
    /// An `*Equation`.
    Equation,
}

impl ConstraintKind {
    pub fn name(self) -> &'static str {
        match self {
            ConstraintKind::RigidBody => "rigid body",
            ConstraintKind::Bolt => "bolt",
            ConstraintKind::Connector => "connector",
            ConstraintKind::ContactPair => "contact pair",
            ConstraintKind::Tie => "tie",
            ConstraintKind::Equation => "equation",
        }
    }

    /// Kinds kept whole when they are light enough, exchanged otherwise. A connector is a
    /// single element: owned once like any other, its shared nodes exchanged like any.
    fn may_stay_whole(self) -> bool {
        self != ConstraintKind::Connector
    }
}

/// One constraint: its kind, a name for the report and the nodes it couples.
#[derive(Clone, Debug)]
pub struct Constraint {
    pub kind: ConstraintKind,
    pub name: String,
    /// Ascending, no repeats.
    pub nodes: Vec<usize>,
}

/// Where a constraint ended up.
#[derive(Clone, Debug)]
pub struct Placement {
    pub constraint: Constraint,
    /// The rank that evaluates it: the rank of its rigid body when it has one, else the
    /// one touching most of its nodes (the lowest of equals).
    pub owner: u32,
    /// True when every element on its nodes is the owner's: nothing to exchange for it
    /// beyond what it is.
    pub whole: bool,
    /// Its nodes that a rank other than the owner touches (what is exchanged for it).
    pub crossing: Vec<usize>,
    /// Elements with internal force in the group it was kept whole in (0 when it was not
    /// joined into one: exchanged, or a connector).
    pub group_weight: f64,
}

impl Placement {
    pub(super) fn of(c: Constraint, engine: &Engine, node_ranks: &[Vec<u32>]) -> Placement {
        let owner = owner(&c, engine, node_ranks);
        let crossing: Vec<usize> = c
            .nodes
            .iter()
            .copied()
            .filter(|&n| node_ranks[n].iter().any(|&r| r != owner))
            .collect();
        Placement {
            group_weight: 0.0,
            whole: crossing.is_empty(),
            owner,
            crossing,
            constraint: c,
        }
    }
}

fn owner(c: &Constraint, engine: &Engine, node_ranks: &[Vec<u32>]) -> u32 {
    let body_rank = c
        .nodes
        .iter()
        .filter(|&&n| engine.rigid_of_node[n].is_some())
        .find_map(|&n| node_ranks[n].first().copied());
    if let Some(r) = body_rank {
        return r;
    }
    let mut count = std::collections::BTreeMap::<u32, usize>::new();
    for &n in &c.nodes {
        for &r in &node_ranks[n] {
            *count.entry(r).or_default() += 1;
        }
    }
    // Most nodes first, then the lowest rank.
    count
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map_or(0, |(r, _)| r)
}

/// Every constraint of the prepared model, in a fixed order (kind, then model order).
pub(super) fn collect(model: &Model, engine: &Engine) -> Vec<Constraint> {
    let mut out = Vec::new();
    for (b, body) in engine.rigid.iter().enumerate() {
        let nodes = body.nodes.iter().map(|&n| n as usize);
        out.push(constraint(
            ConstraintKind::RigidBody,
            format!(
                "body {b} (reference node {})",
                engine.mesh.node_name(body.ref_node)
            ),
            nodes.chain([body.ref_node]).collect(),
        ));
    }
    let mut bolts: Vec<usize> = model
        .steps
        .iter()
        .flat_map(|s| &s.bolt_loads)
        .flat_map(|b| b.elements.iter().copied())
        .collect();
    bolts.sort_unstable();
    bolts.dedup();
    for (e, el) in model.elements.iter().enumerate() {
        let kind = if bolts.binary_search(&e).is_ok() {
            ConstraintKind::Bolt
        } else if matches!(el.etype, ElementType::SPRINGA | ElementType::DASHPOTA) {
            ConstraintKind::Connector
        } else {
            continue;
        };
        out.push(constraint(
            kind,
            engine.mesh.describe_element(e),
            el.nodes.clone(),
        ));
    }
    for cp in &model.contact_pairs {
        out.push(constraint(
            ConstraintKind::ContactPair,
            cp.name.clone(),
            surfaces_nodes(model, [&cp.slave, &cp.master]),
        ));
    }
    for tie in &model.ties {
        out.push(constraint(
            ConstraintKind::Tie,
            tie.name.clone(),
            surfaces_nodes(model, [&tie.slave, &tie.master]),
        ));
    }
    for (i, eq) in model.equations.iter().enumerate() {
        let nodes = eq.terms.iter().map(|t| t.node).collect();
        out.push(constraint(
            ConstraintKind::Equation,
            format!("equation {} ({}:{})", i + 1, eq.origin.file, eq.origin.line),
            nodes,
        ));
    }
    out
}

/// The nodes of a pair's two surfaces (slave and master; repeats removed by `constraint`).
fn surfaces_nodes(model: &Model, names: [&String; 2]) -> Vec<usize> {
    names
        .into_iter()
        .filter_map(|s| model.surfaces.get(s))
        .flat_map(|s| crate::engine::prepare::surface_nodes(model, s))
        .collect()
}

fn constraint(kind: ConstraintKind, name: String, mut nodes: Vec<usize>) -> Constraint {
    nodes.sort_unstable();
    nodes.dedup();
    Constraint { kind, name, nodes }
}

/// Units joined into groups that go to one rank each.
pub(crate) struct Groups {
    /// The group of every unit; groups are numbered 0.. in order of their first unit.
    pub of_unit: Vec<u32>,
    pub count: usize,
    /// The weight of every group.
    pub weight: Vec<f64>,
    /// For every constraint, the group it was joined into, if any.
    pub of_constraint: Vec<Option<u32>>,
}

/// Join the units of every constraint that weighs at most `limit` with the groups it
/// touches (the lightest first; ties in kind and model order: rigid bodies, bolts,
/// contact pairs, ties, equations), into groups. No group outweighs `limit` unless one
/// unit does.
pub(super) fn group(
    units: &Units,
    node_units: &[Vec<u32>],
    constraints: &[Constraint],
    limit: f64,
) -> Groups {
    let mut sets = DisjointSets::new(units.len(), &units.weight);
    let units_of = |c: &Constraint| -> Vec<u32> {
        let mut u: Vec<u32> = c
            .nodes
            .iter()
            .flat_map(|&n| node_units[n].iter().copied())
            .collect();
        u.sort_unstable();
        u.dedup();
        u
    };
    let mut joined = vec![None; constraints.len()];
    let mut optional: Vec<(f64, usize, Vec<u32>)> = constraints
        .iter()
        .enumerate()
        .filter(|(_, c)| c.kind.may_stay_whole())
        .map(|(i, c)| {
            let u = units_of(c);
            (sets.weight_of(&u), i, u)
        })
        .collect();
    optional.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (_, i, u) in &optional {
        // The weight of the groups as they are now (earlier joins may have grown them).
        if sets.weight_of(u) <= limit {
            sets.join_all(u);
            joined[*i] = u.first().copied();
        }
    }
    let mut groups = sets.numbered();
    groups.of_constraint = joined
        .into_iter()
        .map(|u| u.map(|u| groups.of_unit[u as usize]))
        .collect();
    groups
}

/// Union-find over units with the weight of each set at its root.
struct DisjointSets {
    parent: Vec<u32>,
    weight: Vec<f64>,
}

impl DisjointSets {
    fn new(n: usize, weight: &[f64]) -> Self {
        DisjointSets {
            parent: (0..n as u32).collect(),
            weight: weight.to_vec(),
        }
    }

    fn root(&mut self, mut u: u32) -> u32 {
        while self.parent[u as usize] != u {
            let p = self.parent[u as usize];
            self.parent[u as usize] = self.parent[p as usize];
            u = p;
        }
        u
    }

    /// Join into the lowest root, so that the result does not depend on the join order.
    fn join_all(&mut self, units: &[u32]) {
        if units.is_empty() {
            return;
        }
        let mut roots: Vec<u32> = units.iter().map(|&u| self.root(u)).collect();
        roots.sort_unstable();
        roots.dedup();
        let keep = roots[0];
        for &r in &roots[1..] {
            self.parent[r as usize] = keep;
            self.weight[keep as usize] += self.weight[r as usize];
        }
    }

    /// The weight of the distinct sets these units are in.
    fn weight_of(&mut self, units: &[u32]) -> f64 {
        let mut roots: Vec<u32> = units.iter().map(|&u| self.root(u)).collect();
        roots.sort_unstable();
        roots.dedup();
        roots.iter().map(|&r| self.weight[r as usize]).sum()
    }

    fn numbered(mut self) -> Groups {
        let n = self.parent.len();
        let mut number = vec![u32::MAX; n];
        let mut of_unit = vec![0u32; n];
        let mut weight = Vec::new();
        for u in 0..n as u32 {
            let r = self.root(u) as usize;
            if number[r] == u32::MAX {
                number[r] = weight.len() as u32;
                weight.push(self.weight[r]);
            }
            of_unit[u as usize] = number[r];
        }
        Groups {
            of_unit,
            count: weight.len(),
            weight,
            of_constraint: Vec::new(),
        }
    }
}
