//! The bytes each rank sends per increment, and the report of `railfe partition`.
//!
//! The scheme counted (the target of issue 13): every rank integrates the nodes it
//! touches, so a shared node's force must reach every rank that touches it, as the
//! per-element force slots of the other ranks' elements on it (the gather adds them in
//! global element order: the serial bits):
//! - **halo**: for every shared node, each slot of an owned element on it (3 f64, 24 B,
//!   and as much again for a beam's moment slot), to every other rank touching the node;
//! - **constraints**: an exchanged constraint's owner receives the displacement and its
//!   increment (48 B) of each of its nodes it does not touch, from the lowest rank that
//!   touches it, and sends the constraint's force on each crossing node (24 B) to every
//!   other rank touching it. A contact pair is counted on all its surface nodes: an upper
//!   bound (a wheel touches the rail over a few elements; sending only the search's
//!   candidates is the obvious refinement);
//! - **reductions**: one `ChunkResult` per owned chunk (energies and stable increment,
//!   added in chunk order by every rank), sent to every other rank (all-gather).
//!
//! Beside it, **full slab**: the bytes of all the rank's force slots, what the simplest
//! first stage (every rank keeps the whole nodal state) all-gathers.

use super::{ConstraintKind, Partition};
use crate::engine::block::ChunkResult;
use crate::engine::Engine;

/// Bytes of one force slot.
const SLOT: usize = 24;
/// Bytes of a displacement and its increment.
const DISPLACEMENT: usize = 48;

/// What one rank sends per increment, in bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Volume {
    pub halo: usize,
    pub constraints: usize,
    pub reductions: usize,
    pub full_slab: usize,
}

impl Volume {
    /// What the scheme of the module doc sends (the full slab is the alternative).
    pub fn total(&self) -> usize {
        self.halo + self.constraints + self.reductions
    }
}

/// The bytes every rank sends per increment.
pub fn per_rank(p: &Partition, engine: &Engine) -> Vec<Volume> {
    let ranks = p.ranks.len();
    let mut out = vec![Volume::default(); ranks];
    let moments: Vec<bool> = engine.blocks.iter().map(|b| b.moment_slots() > 0).collect();
    for (e, &r) in p.element_rank.iter().enumerate() {
        let Some(slot) = engine.slots[e] else {
            continue;
        };
        let per_slot = SLOT * if moments[slot.block as usize] { 2 } else { 1 };
        let v = &mut out[r as usize];
        for &n in engine.mesh.element_nodes(e) {
            let others = p.node_ranks[n as usize].len() - 1;
            v.halo += per_slot * others;
            v.full_slab += per_slot;
        }
    }
    for c in p.constraints.iter().filter(|c| !c.whole) {
        for &n in &c.crossing {
            let touching = &p.node_ranks[n];
            if !touching.contains(&c.owner) {
                out[touching[0] as usize].constraints += DISPLACEMENT;
            }
            let others = touching.iter().filter(|&&r| r != c.owner).count();
            out[c.owner as usize].constraints += SLOT * others;
        }
    }
    let result = std::mem::size_of::<ChunkResult>();
    for (r, s) in p.ranks.iter().enumerate() {
        out[r].reductions = result * s.chunks * (ranks - 1);
    }
    out
}

/// The report of one partition: a line per rank (all of them up to 16 ranks, else the
/// smallest, the largest and a summary), and the constraints.
pub fn report(p: &Partition, engine: &Engine) -> String {
    use std::fmt::Write;
    let volume = per_rank(p, engine);
    let ranks = p.ranks.len();
    let mut s = String::new();
    let active: Vec<usize> = p.ranks.iter().map(|r| r.active).collect();
    let mean = active.iter().sum::<usize>() as f64 / ranks as f64;
    let max = active.iter().copied().max().unwrap_or(0);
    let _ = writeln!(
        s,
        "ranks      {ranks}: elements with internal force per rank {} .. {} (mean {mean:.0}, imbalance max/mean {:.3})",
        active.iter().min().unwrap_or(&0),
        max,
        if mean > 0.0 { max as f64 / mean } else { 1.0 }
    );
    let _ = writeln!(
        s,
        "{:>5} {:>8} {:>8} {:>6} {:>8} {:>8} {:>4} {:>11} {:>11} {:>9} {:>11} {:>11}",
        "rank",
        "elements",
        "active",
        "chunks",
        "nodes",
        "shared",
        "nbrs",
        "halo B",
        "constr. B",
        "reduce B",
        "total B",
        "full slab B"
    );
    let line = |s: &mut String, r: usize| {
        let d = &p.ranks[r];
        let v = &volume[r];
        let _ = writeln!(
            s,
            "{:>5} {:>8} {:>8} {:>6} {:>8} {:>8} {:>4} {:>11} {:>11} {:>9} {:>11} {:>11}",
            r,
            d.elements.len(),
            d.active,
            d.chunks,
            d.nodes.len(),
            d.shared.len(),
            d.neighbours.len(),
            v.halo,
            v.constraints,
            v.reductions,
            v.total(),
            v.full_slab
        );
    };
    if ranks <= 16 {
        for r in 0..ranks {
            line(&mut s, r);
        }
    } else {
        let by_total = |r: &usize| volume[*r].total();
        let lo = (0..ranks).min_by_key(by_total).unwrap_or(0);
        let hi = (0..ranks).max_by_key(by_total).unwrap_or(0);
        let _ = writeln!(s, "(the rank sending least, then most)");
        line(&mut s, lo);
        line(&mut s, hi);
    }
    let totals: Vec<usize> = volume.iter().map(Volume::total).collect();
    let _ = writeln!(
        s,
        "per increment: sent per rank mean {:.0} B, max {} B; all ranks {} B (full slab: mean {:.0} B per rank)",
        totals.iter().sum::<usize>() as f64 / ranks as f64,
        totals.iter().max().unwrap_or(&0),
        totals.iter().sum::<usize>(),
        volume.iter().map(|v| v.full_slab).sum::<usize>() as f64 / ranks as f64
    );
    if let Some(c) = p
        .constraints
        .iter()
        .max_by(|a, b| a.group_weight.total_cmp(&b.group_weight))
        .filter(|c| c.group_weight > 0.0)
    {
        let _ = writeln!(
            s,
            "heaviest group kept whole: {:.0} elements with internal force, with {} {} (a rank's share is {mean:.0})",
            c.group_weight,
            c.constraint.kind.name(),
            c.constraint.name
        );
    }
    s += &constraint_summary(p);
    s
}

/// Per kind: how many constraints are whole, how many exchanged; each exchanged one
/// except connectors (there are thousands) by name with its owner and crossing nodes.
fn constraint_summary(p: &Partition) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let mut kinds: Vec<ConstraintKind> = p.constraints.iter().map(|c| c.constraint.kind).collect();
    kinds.sort_unstable();
    kinds.dedup();
    for kind in kinds {
        let of_kind = || {
            p.constraints
                .iter()
                .filter(move |c| c.constraint.kind == kind)
        };
        let whole = of_kind().filter(|c| c.whole).count();
        let exchanged = of_kind().count() - whole;
        let _ = writeln!(
            s,
            "{:<13} {whole} whole on one rank, {exchanged} exchanged",
            kind.name()
        );
        if kind == ConstraintKind::Connector {
            continue;
        }
        for c in of_kind().filter(|c| !c.whole) {
            let _ = writeln!(
                s,
                "  exchanged {}: evaluated on rank {}, {} of its {} nodes touched by other ranks",
                c.constraint.name,
                c.owner,
                c.crossing.len(),
                c.constraint.nodes.len()
            );
        }
    }
    s
}
