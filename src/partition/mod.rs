//! Domain decomposition for MPI (issue 13): which rank owns which elements, which nodes
//! two ranks share, and what they must exchange every increment.
//!
//! **The unit is the engine's work item.** The engine computes element forces in chunks
//! of [`CHUNK`] consecutive elements of one block and adds each chunk's energies element
//! after element (`engine::block`). A rank that owns whole chunks can send one
//! `ChunkResult` per chunk and every rank adds them in chunk order: the energies stay the
//! serial bits for any number of ranks. So a partition assigns whole chunks (and each
//! element without internal force, rigid facets, as a unit of its own), never half a
//! chunk; the balance is then within a chunk per rank, about 1 % of 306 550 elements
//! over 64 ranks.
//!
//! **Recursive coordinate bisection, not METIS.** The meshes are swept rails, sleepers and
//! ballast blocks whose chunks are compact slabs along the track: a cut by coordinate
//! gives near-planar interfaces, which is what a graph partitioner would find too, without
//! a C library and a bindgen build in the default build, and it is deterministic (sorted
//! by coordinate with the unit index as tie-break) on every rank and every platform: each
//! rank partitions the model itself and all agree without a message. [`rcb`] is the
//! bisection.
//!
//! **Constraints.** A constraint couples nodes beyond one element ([`constraint`]): rigid
//! bodies (also couplings and BEAM MPCs, which `prepare` makes rigid bodies), bolts,
//! contact pairs (wheel-rail, node-surface), ties and equations. Each is *kept whole*
//! when the units with an element on its nodes (with the groups they are already in)
//! weigh at most a quarter of one rank's share: they join one group, and a group goes to
//! one rank, which then has every force on the constraint's nodes. A heavier one is
//! *exchanged*: one rank (the one with its rigid body, else the one touching most of its
//! nodes) evaluates it from what the other ranks send for its nodes they touch, and
//! returns the result. On the 8 mm IRJ the wheels stay whole, while the rail top of a
//! wheel-rail pair, a joint bar's tie and, at 64 ranks, the bolted joint (48 bolts
//! through the bars and the rail web, whose couplings the one B31 chunk joins) are
//! exchanged: keeping the joint whole would put 14 896 elements, three ranks' shares,
//! on one rank. Connectors (SPRINGA, DASHPOTA) are single elements: owned once like any
//! element, a node they share with another rank is exchanged like every shared node.
//!
//! [`volume`] counts the bytes each rank sends per increment under that scheme and
//! writes the report of `railfe partition`.

mod constraint;
mod rcb;
pub mod volume;

pub use constraint::{Constraint, ConstraintKind, Placement};

use crate::engine::block::CHUNK;
use crate::engine::Engine;
use crate::model::Model;

/// A model split into `ranks` subdomains.
#[derive(Clone, Debug)]
pub struct Partition {
    /// The rank of every model element.
    pub element_rank: Vec<u32>,
    pub ranks: Vec<Subdomain>,
    /// For every node, the ranks whose elements touch it, ascending (empty: no element).
    pub node_ranks: Vec<Vec<u32>>,
    /// The model's constraints and how each is placed.
    pub constraints: Vec<Placement>,
}

/// What one rank owns and shares.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Subdomain {
    /// Owned model elements, ascending.
    pub elements: Vec<usize>,
    /// Owned elements with internal forces (the ones that cost time).
    pub active: usize,
    /// Owned chunks (energy partial sums the rank sends).
    pub chunks: usize,
    /// Nodes of the owned elements, ascending.
    pub nodes: Vec<usize>,
    /// Touched nodes that another rank touches too, ascending.
    pub shared: Vec<usize>,
    /// The ranks it shares nodes with, ascending, each with those nodes (ascending).
    pub neighbours: Vec<(u32, Vec<usize>)>,
}

/// A request the partition cannot meet.
#[derive(Debug, thiserror::Error)]
#[error("partition: {0}")]
pub struct PartitionError(pub String);

/// The engine's units of work: whole chunks of each block, then every element without
/// internal force on its own. Their elements, ascending within a unit.
#[derive(Clone, Debug)]
pub(crate) struct Units {
    pub elements: Vec<Vec<usize>>,
    /// Elements with internal force per unit (the weight the bisection balances).
    pub weight: Vec<f64>,
    /// True for a chunk of a block (it sends a ChunkResult).
    pub is_chunk: Vec<bool>,
    pub of_element: Vec<u32>,
}

impl Units {
    fn of(engine: &Engine) -> Units {
        let n = engine.element_count();
        let mut u = Units {
            elements: Vec::new(),
            weight: Vec::new(),
            is_chunk: Vec::new(),
            of_element: vec![u32::MAX; n],
        };
        for block in &engine.blocks {
            for chunk in block.elements().chunks(CHUNK) {
                u.push(chunk.to_vec(), chunk.len() as f64, true);
            }
        }
        for e in 0..n {
            if engine.slots[e].is_none() {
                u.push(vec![e], 0.0, false);
            }
        }
        u
    }

    fn push(&mut self, elements: Vec<usize>, weight: f64, is_chunk: bool) {
        let id = self.elements.len() as u32;
        for &e in &elements {
            self.of_element[e] = id;
        }
        self.elements.push(elements);
        self.weight.push(weight);
        self.is_chunk.push(is_chunk);
    }

    fn len(&self) -> usize {
        self.elements.len()
    }
}

impl Partition {
    /// Split the prepared model into `ranks` subdomains (1 ..= 65536).
    pub fn build(
        model: &Model,
        engine: &Engine,
        ranks: usize,
    ) -> Result<Partition, PartitionError> {
        if ranks == 0 || ranks > 65536 {
            return Err(PartitionError(format!(
                "{ranks} ranks: the number of ranks must be between 1 and 65536"
            )));
        }
        let units = Units::of(engine);
        let node_units = node_units(engine, &units);
        let constraints = constraint::collect(model, engine);
        let share = units.weight.iter().sum::<f64>() / ranks as f64;
        let groups = constraint::group(&units, &node_units, &constraints, 0.25 * share);
        let centroids = unit_centroids(engine, &units);
        let group_rank = rcb::bisect(&groups, &units.weight, &centroids, ranks);
        let mut element_rank = vec![0u32; engine.element_count()];
        for (unit, elements) in units.elements.iter().enumerate() {
            for &e in elements {
                element_rank[e] = group_rank[groups.of_unit[unit] as usize];
            }
        }
        let node_ranks = node_ranks(engine, &element_rank);
        let subdomains = subdomains(engine, &units, &element_rank, &node_ranks, ranks);
        let placements = constraints
            .into_iter()
            .zip(&groups.of_constraint)
            .map(|(c, g)| {
                let mut p = Placement::of(c, engine, &node_ranks);
                p.group_weight = g.map_or(0.0, |g| groups.weight[g as usize]);
                p
            })
            .collect();
        Ok(Partition {
            element_rank,
            ranks: subdomains,
            node_ranks,
            constraints: placements,
        })
    }
}

/// For every node, the units with an element on it (ascending, no repeats).
fn node_units(engine: &Engine, units: &Units) -> Vec<Vec<u32>> {
    per_node(engine, &units.of_element)
}

/// The mean of the element centroids of each unit (reference coordinates).
fn unit_centroids(engine: &Engine, units: &Units) -> Vec<[f64; 3]> {
    let mesh = &engine.mesh;
    units
        .elements
        .iter()
        .map(|elements| {
            let mut c = [0.0; 3];
            for &e in elements {
                let nodes = mesh.element_nodes(e);
                for &n in nodes {
                    for k in 0..3 {
                        c[k] += engine.x0[n as usize][k] / nodes.len() as f64;
                    }
                }
            }
            c.map(|x| x / elements.len().max(1) as f64)
        })
        .collect()
}

/// For every node, the ranks whose elements touch it, ascending.
fn node_ranks(engine: &Engine, element_rank: &[u32]) -> Vec<Vec<u32>> {
    per_node(engine, element_rank)
}

/// For every node, the labels (`of_element[e]`) of the elements on it, ascending, no
/// repeats.
fn per_node(engine: &Engine, of_element: &[u32]) -> Vec<Vec<u32>> {
    let mesh = &engine.mesh;
    let mut out = vec![Vec::new(); engine.node_count()];
    for (e, &label) in of_element.iter().enumerate() {
        for &n in mesh.element_nodes(e) {
            out[n as usize].push(label);
        }
    }
    for list in &mut out {
        list.sort_unstable();
        list.dedup();
    }
    out
}

fn subdomains(
    engine: &Engine,
    units: &Units,
    element_rank: &[u32],
    node_ranks: &[Vec<u32>],
    ranks: usize,
) -> Vec<Subdomain> {
    let mut out = vec![Subdomain::default(); ranks];
    for (e, &r) in element_rank.iter().enumerate() {
        let s = &mut out[r as usize];
        s.elements.push(e);
        s.active += usize::from(engine.slots[e].is_some());
    }
    for (u, elements) in units.elements.iter().enumerate() {
        if units.is_chunk[u] {
            out[element_rank[elements[0]] as usize].chunks += 1;
        }
    }
    // Per rank, its neighbours in rank order (a map: a ranks x ranks table would be 4e9
    // entries at the 65536 ranks `build` accepts).
    let mut with: Vec<std::collections::BTreeMap<u32, Vec<usize>>> =
        vec![Default::default(); ranks];
    for (n, list) in node_ranks.iter().enumerate() {
        for &r in list {
            out[r as usize].nodes.push(n);
            if list.len() > 1 {
                out[r as usize].shared.push(n);
                for &q in list.iter().filter(|&&q| q != r) {
                    with[r as usize].entry(q).or_default().push(n);
                }
            }
        }
    }
    for (r, row) in with.into_iter().enumerate() {
        out[r].neighbours = row.into_iter().collect();
    }
    out
}
