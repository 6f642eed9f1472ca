//! The MPI partition (issue 13, `railfe::partition`): on the 2D default model and the
//! generated 3D IRJ CI model, every element is owned exactly once, the shared-node sets are
//! exactly the nodes two ranks touch and are symmetric between neighbours, and every
//! constraint (rigid body, bolt, contact pair, tie, connector) is either whole on one rank
//! or lists exactly the nodes that are exchanged for it.

use railfe::engine::Engine;
use railfe::model::Model;
use railfe::partition::{ConstraintKind, Partition};
use std::collections::BTreeSet;
use std::path::Path;

fn prepared_2d() -> (Model, Engine) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/jointed_rail_2d.inp");
    let model = railfe::deck::read(&path).unwrap();
    let (engine, _) = railfe::engine::prepare(&model).unwrap();
    (model, engine)
}

/// The CI case of tests/mesh_irj_3d.rs (inputs/irj_3d_ci.toml), generated and read back.
fn prepared_3d_ci() -> (Model, Engine) {
    use railfe::mesh::irj_3d::{write_deck, Irj3dParams};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/irj_3d_ci.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let p = Irj3dParams::from_toml(&text, "inputs/irj_3d_ci.toml").unwrap();
    let deck = write_deck(&p).unwrap();
    let model = railfe::deck::reader::read_str(&deck, "irj_3d.inp").unwrap();
    let (engine, _) = railfe::engine::prepare(&model).unwrap();
    (model, engine)
}

/// Every element on exactly one rank, and the rank lists agree with `element_rank`.
fn owned_once(p: &Partition, engine: &Engine) {
    let mut seen = vec![0u32; engine.element_count()];
    for (r, d) in p.ranks.iter().enumerate() {
        assert!(
            d.elements.windows(2).all(|w| w[0] < w[1]),
            "rank {r}: not ascending"
        );
        for &e in &d.elements {
            seen[e] += 1;
            assert_eq!(p.element_rank[e] as usize, r, "element {e}");
        }
    }
    assert!(
        seen.iter().all(|&k| k == 1),
        "an element owned {:?} times",
        seen.iter().find(|&&k| k != 1)
    );
    let active: usize = p.ranks.iter().map(|d| d.active).sum();
    assert_eq!(active, engine.active_element_count());
}

/// Touched, shared and neighbour sets recomputed from the elements alone.
fn shared_sets(p: &Partition, engine: &Engine) {
    let ranks = p.ranks.len();
    let mut touching: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); engine.node_count()];
    for (e, &r) in p.element_rank.iter().enumerate() {
        for &n in engine.mesh.element_nodes(e) {
            touching[n as usize].insert(r as usize);
        }
    }
    for (r, d) in p.ranks.iter().enumerate() {
        let nodes: Vec<usize> = (0..engine.node_count())
            .filter(|&n| touching[n].contains(&r))
            .collect();
        assert_eq!(d.nodes, nodes, "rank {r}: touched nodes");
        let shared: Vec<usize> = nodes
            .iter()
            .copied()
            .filter(|&n| touching[n].len() > 1)
            .collect();
        assert_eq!(d.shared, shared, "rank {r}: shared nodes");
        let mut union = BTreeSet::new();
        for (q, with) in &d.neighbours {
            let q = *q as usize;
            assert!(q != r && q < ranks);
            let expected: Vec<usize> = shared
                .iter()
                .copied()
                .filter(|&n| touching[n].contains(&q))
                .collect();
            assert_eq!(with, &expected, "rank {r} with {q}");
            // Symmetric: q lists r with the same nodes.
            let back = p.ranks[q].neighbours.iter().find(|(k, _)| *k as usize == r);
            assert_eq!(
                back.map(|b| &b.1),
                Some(with),
                "rank {q} does not list rank {r} alike"
            );
            union.extend(with.iter().copied());
        }
        assert_eq!(
            union.into_iter().collect::<Vec<_>>(),
            shared,
            "rank {r}: neighbours' nodes"
        );
    }
}

/// Every constraint whole (every element on one of its nodes on the owner's rank) or
/// exchanged (its crossing nodes exactly those some other rank touches).
fn constraints_hold(p: &Partition, engine: &Engine) {
    let mesh = &engine.mesh;
    let mut on_node: Vec<Vec<usize>> = vec![Vec::new(); engine.node_count()];
    for e in 0..mesh.element_count() {
        for &n in mesh.element_nodes(e) {
            on_node[n as usize].push(e);
        }
    }
    for c in &p.constraints {
        let k = &c.constraint;
        let ranks: BTreeSet<u32> = k
            .nodes
            .iter()
            .flat_map(|&n| on_node[n].iter().map(|&e| p.element_rank[e]))
            .collect();
        if c.whole {
            assert!(
                ranks.len() <= 1,
                "{} marked whole on ranks {ranks:?}",
                k.name
            );
            assert!(ranks.is_empty() || ranks.contains(&c.owner), "{}", k.name);
        } else {
            let crossing: Vec<usize> = k
                .nodes
                .iter()
                .copied()
                .filter(|&n| on_node[n].iter().any(|&e| p.element_rank[e] != c.owner))
                .collect();
            assert!(!crossing.is_empty());
            assert_eq!(c.crossing, crossing, "{}", k.name);
        }
    }
}

fn check_all(model: &Model, engine: &Engine, ranks: &[usize]) -> Vec<Partition> {
    ranks
        .iter()
        .map(|&n| {
            let p = Partition::build(model, engine, n).unwrap();
            assert_eq!(p.ranks.len(), n);
            owned_once(&p, engine);
            shared_sets(&p, engine);
            constraints_hold(&p, engine);
            p
        })
        .collect()
}

#[test]
fn the_2d_default_model_partitions_with_its_constraints_kept() {
    let (model, engine) = prepared_2d();
    let parts = check_all(&model, &engine, &[1, 2, 3, 4, 8]);
    // One rank: nothing shared, nothing exchanged, nothing to send but the reductions (none).
    let one = &parts[0];
    assert!(one.ranks[0].shared.is_empty() && one.constraints.iter().all(|c| c.whole));
    let v = railfe::partition::volume::per_rank(one, &engine);
    assert_eq!(v[0].total(), 0);
    // Two ranks share an interface, and both send across it.
    let two = railfe::partition::volume::per_rank(&parts[1], &engine);
    assert!(two.iter().all(|v| v.halo > 0), "{two:?}");
    // The same partition on every call (every rank computes its own).
    let again = Partition::build(&model, &engine, 4).unwrap();
    assert_eq!(again.element_rank, parts[3].element_rank);
}

#[test]
fn the_3d_irj_ci_model_partitions_with_its_constraints_kept() {
    let (model, engine) = prepared_3d_ci();
    let parts = check_all(&model, &engine, &[2, 4, 8]);
    for p in &parts {
        // The wheelset (the one body with its R3D4 wheel treads, weightless) and the bolts
        // stay whole.
        let whole = |kind: ConstraintKind| {
            p.constraints
                .iter()
                .filter(|c| c.constraint.kind == kind)
                .all(|c| c.whole)
        };
        assert!(
            whole(ConstraintKind::Bolt),
            "{} ranks: a bolt is exchanged",
            p.ranks.len()
        );
        let wheels = p.constraints.iter().filter(|c| {
            c.constraint.kind == ConstraintKind::RigidBody && c.constraint.nodes.len() > 100
        });
        assert!(wheels.clone().count() == 1 && wheels.clone().all(|c| c.whole));
        // Whole chunks of 256 and the groups of the wheelset and the bolts: the busiest
        // rank within 10 % of the mean on this 60 000-element model.
        let active: Vec<usize> = p.ranks.iter().map(|d| d.active).collect();
        let mean = active.iter().sum::<usize>() as f64 / active.len() as f64;
        let max = *active.iter().max().unwrap() as f64;
        assert!(max / mean < 1.10, "{} ranks: {active:?}", p.ranks.len());
    }
}

#[test]
fn zero_ranks_is_an_error_not_a_panic() {
    let (model, engine) = prepared_2d();
    let e = Partition::build(&model, &engine, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("between 1 and 65536"), "{e}");
}
