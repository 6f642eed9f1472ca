//! The coupling of contact to the time loop: everything the loop and the output call.
//!
//! Set-up: [`ContactSet::build`] from the Model, then [`ContactState::new`] and
//! [`ContactCache::new`]; [`initial_overclosures`] before the first increment. Every
//! increment: [`stable_increment`] for the increment size and [`add_forces`] with the
//! internal forces. Output: [`pair_names`], [`pair_output`] (CFN, CFS, CPRESS, COPEN, see the
//! kernels' docs), [`nodal_forces`] (CFORCE) and [`search_rebuilds`] (run summary).
//!
//! The pairs are evaluated in order, each by its kernel, into the same force arrays, so the
//! sums are the same for any thread count.
//!
//! Restart: write the [`ContactState`], read it back and continue with a new
//! [`ContactCache`]: the run goes on to the same bits (the tests below). A text format must
//! read every f64 back exactly (serde_json only does with its `float_roundtrip` feature).

use super::assembly::Sink;
use super::geometry::Motion;
use super::laws::{ContactEnergy, Law};
use super::pair::{ContactKernel, ContactSet};
use super::search::{ContactCache, PairSearch};
use super::state::{self, ContactState, PairOutput, PairState};
use super::{hertz, node_surface, wheel_rail_2d, wheel_rail_3d_pair};

/// Adds the contact forces at x0 + u into `f_int`/`m_int` as internal forces
/// (f_int -= force on the node); `du` is the last increment (friction slip). Updates the
/// state (closed flags, friction, Hertz history, outputs, CFORCE, stored energy) and the
/// search cache (grids rebuilt as the master moves).
#[allow(clippy::too_many_arguments)] // the time loop's arrays, as the loop holds them
pub fn add_forces(
    set: &ContactSet,
    state: &mut ContactState,
    cache: &mut ContactCache,
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    du: &[[f64; 3]],
    f_int: &mut [[f64; 3]],
    m_int: &mut [[f64; 3]],
) -> ContactEnergy {
    debug_assert_eq!(
        state.pairs.len(),
        set.pairs.len(),
        "state of another contact set"
    );
    debug_assert_eq!(
        cache.pairs.len(),
        set.pairs.len(),
        "cache of another contact set"
    );
    let ContactState {
        pairs,
        contributions,
        elastic,
    } = state;
    contributions.clear();
    // A state read back from a file holds no spare room: make it once, not per increment.
    contributions.reserve(state::contribution_capacity(set));
    let mut energy = ContactEnergy::default();
    let mut sink = Sink {
        f_int,
        m_int,
        contributions,
    };
    let motion = Motion { x0, u, du };
    for ((pair, st), search) in set.pairs.iter().zip(pairs).zip(&mut cache.pairs) {
        search.update(pair, set.planar, x0, u, st);
        let e = match &pair.kernel {
            ContactKernel::NodeSurface => {
                node_surface::evaluate(pair, st, search, motion, &mut sink)
            }
            ContactKernel::WheelRail2d(w) => {
                wheel_rail_2d::evaluate(pair, w, st, search, motion, &mut sink)
            }
            ContactKernel::WheelRail3d(w) => {
                wheel_rail_3d_pair::evaluate(pair, w, st, motion, &mut sink)
            }
        };
        energy.elastic += e.elastic;
        energy.friction_dissipation += e.friction_dissipation;
    }
    // The penalty springs store energy (a state: exact when a point enters or leaves
    // contact within an increment, where a trapezoid of the forces is not).
    energy.elastic_change = energy.elastic - *elastic;
    *elastic = energy.elastic;
    energy
}

/// Stable increment of the penalty springs, 2 / sqrt(k (1/m_slave + 1/m_master)), over
/// every slave point (active or potential). m_master is the smallest mass of the pair's
/// master nodes (the wheel: its body), conservative for any facet share; HERTZ uses the
/// current tangent stiffness (zero, so no limit, while open).
pub fn stable_increment(
    set: &ContactSet,
    state: &ContactState,
    node_mass: &dyn Fn(usize) -> f64,
) -> f64 {
    let mut dt = f64::INFINITY;
    for (p, st) in set.pairs.iter().zip(&state.pairs) {
        if let ContactKernel::WheelRail3d(w) = &p.kernel {
            let k = wheel_rail_3d_pair::k_ahead(w.c_h, st);
            dt = dt.min(wheel_rail_3d_pair::stable_increment(p, w, st, node_mass, k));
            continue;
        }
        let master_mass = match p.master_wheel {
            Some(w) => node_mass(w.centre),
            None => p
                .master_nodes
                .iter()
                .map(|&n| node_mass(n))
                .fold(f64::INFINITY, f64::min),
        };
        let facet_area_max = p
            .facets
            .iter()
            .map(|f| f.area / f.count as f64)
            .fold(0.0, f64::max);
        for pt in &p.points {
            let k = match &p.law {
                Law::Hard => {
                    if p.facet_k_max > 0.0 {
                        p.facet_k_max
                    } else {
                        pt.k
                    }
                }
                Law::Tabular(t) => {
                    let slope = t
                        .windows(2)
                        .map(|w| hertz::tabular_stiffness(t, w[1].1))
                        .fold(0.0, f64::max);
                    let area = if pt.area > 0.0 {
                        pt.area
                    } else {
                        facet_area_max
                    };
                    slope * area
                }
                // The stiffness at the penetration two increments ahead at the present
                // closing rate: a Hertz contact stiffens as it closes, and an open one
                // about to close must already limit the increment.
                Law::Hertz(c_h) => wheel_rail_3d_pair::k_ahead(*c_h, st),
            };
            let inv_m = 1.0 / node_mass(pt.node) + 1.0 / master_mass;
            if k > 0.0 && inv_m > 0.0 {
                dt = dt.min(2.0 / (k * inv_m).sqrt());
            }
        }
    }
    dt
}

/// Initial overclosures: every slave point (for a wheel slave: its reference node) that
/// penetrates the master in the reference configuration `x0` by more than 1e-9 of the
/// facet size (the wheel radius on a wheel master), as (node, penetration, pair index),
/// pairs in order. For the caller to report, adjust or reject before the first
/// increment, so that no penalty force appears as a silent jump.
pub fn initial_overclosures(set: &ContactSet, x0: &[[f64; 3]]) -> Vec<(usize, f64, usize)> {
    const TOLERANCE: f64 = 1e-9;
    let u = vec![[0.0; 3]; x0.len()];
    let mut out = Vec::new();
    for (k, pair) in set.pairs.iter().enumerate() {
        let mut search = PairSearch::new(pair);
        search.update(pair, set.planar, x0, &u, &mut PairState::default());
        let found = match &pair.kernel {
            ContactKernel::NodeSurface => {
                node_surface::overclosures(pair, &mut search, x0, &u, TOLERANCE)
            }
            ContactKernel::WheelRail2d(w) => {
                wheel_rail_2d::overclosures(pair, w, &mut search, x0, &u, TOLERANCE)
            }
            ContactKernel::WheelRail3d(w) => {
                wheel_rail_3d_pair::overclosures(pair, w, x0, &u, TOLERANCE)
            }
        };
        out.extend(found.into_iter().map(|(n, d)| (n, d, k)));
    }
    out
}

/// The pairs' names, in order (the index of [`pair_output`]).
pub fn pair_names(set: &ContactSet) -> Vec<String> {
    set.pairs.iter().map(|p| p.name.clone()).collect()
}

/// CFN, CFS, CPRESS, COPEN of pair `i` at the last `add_forces` (see the kernels' docs).
pub fn pair_output(state: &ContactState, i: usize) -> PairOutput {
    state.pairs.get(i).map(|p| p.out).unwrap_or_default()
}

/// CFORCE: contact forces on the nodes (slave and master) of the last `add_forces`.
pub fn nodal_forces(state: &ContactState, out: &mut [[f64; 3]]) {
    for o in out.iter_mut() {
        *o = [0.0; 3];
    }
    for c in &state.contributions {
        if let Some(o) = out.get_mut(c.node) {
            for d in 0..3 {
                o[d] += c.force[d];
            }
        }
    }
}

/// Number of search-grid builds so far (all pairs), for the run summary.
pub fn search_rebuilds(state: &ContactState) -> usize {
    state.pairs.iter().map(|p| p.grid_builds).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::coupling;
    use crate::contact::test_support::*;
    use crate::model::Model;

    #[test]
    fn stable_increment_of_the_penalty_spring() {
        // 2 / sqrt(k (1/m_s + 1/m_m)), k = 1.75e10 N/m, m_s = 2 kg, m_m = 3 kg (closed form of
        // a two-mass spring's central-difference limit, 2/omega).
        let m = square(false, None);
        let c = Contact::build(&m, true);
        let s = node(&m, 10);
        let mass = |n: usize| if n == s { 2.0 } else { 3.0 };
        let k = 0.1 * K_STEEL;
        let expected = 2.0 / (k * (1.0 / 2.0 + 1.0 / 3.0)).sqrt();
        let dt = coupling::stable_increment(&c.set, &c.state, &mass);
        assert!((dt / expected - 1.0).abs() < 1e-12, "{dt} vs {expected}");
        // A fixed master (infinite mass) leaves the slave's own 2 sqrt(m/k).
        let fixed = |n: usize| if n == s { 2.0 } else { f64::INFINITY };
        let dt = coupling::stable_increment(&c.set, &c.state, &fixed);
        assert!((dt / (2.0 * (2.0 / k).sqrt()) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn initial_overclosures_name_the_node_and_the_depth() {
        // The cube corner 21 put 1 mm below the rigid plate z = 0: penetration 1e-3 (the
        // gap is a difference of coordinates of order 1: rounding 1e-16).
        let m = plate_and_cube();
        let c = Contact::build(&m, false);
        let mut x0: Vec<[f64; 3]> = m.nodes.iter().map(|n| n.x).collect();
        assert!(coupling::initial_overclosures(&c.set, &x0).is_empty());
        let s = node(&m, 21);
        x0[s][2] = -1e-3;
        let o = coupling::initial_overclosures(&c.set, &x0);
        assert_eq!(o.len(), 1, "{o:?}");
        assert_eq!((o[0].0, o[0].2), (s, 0));
        assert!((o[0].1 - 1e-3).abs() < 1e-15, "{o:?}");
        // The wheel 0.1 mm into the beam rail's top fibre: its reference node, 1e-4
        // (1e-9: the 17-digit deck coordinates, see wheel_rail_2d's Hertz test).
        let m = wheel_on_rail(1e-4, "");
        let c = Contact::build(&m, true);
        let x0: Vec<[f64; 3]> = m.nodes.iter().map(|n| n.x).collect();
        let o = coupling::initial_overclosures(&c.set, &x0);
        assert_eq!(o.len(), 1, "{o:?}");
        assert_eq!((o[0].0, o[0].2), (node(&m, 100), 0));
        assert!((o[0].1 / 1e-4 - 1.0).abs() < 1e-9, "{o:?}");
        // Just touching (the rolling-wheel deck's start): nothing to report.
        let m = wheel_on_rail(0.0, "");
        let c = Contact::build(&m, true);
        let x0: Vec<[f64; 3]> = m.nodes.iter().map(|n| n.x).collect();
        assert!(coupling::initial_overclosures(&c.set, &x0).is_empty());
    }

    /// Evaluations k = 1..=steps at the displacements `motion(k)`, each after
    /// `interrupt(k, contact)`: the Debug text of every evaluation's forces, moments and
    /// energy and of the final state (Debug prints the shortest text that reads back to the
    /// same f64, signed zeros included, so equal texts are equal bits), and the contact.
    fn sequence(
        m: &Model,
        planar: bool,
        steps: usize,
        motion: &dyn Fn(usize) -> Vec<[f64; 3]>,
        interrupt: &dyn Fn(usize, &mut Contact),
    ) -> (Vec<String>, Contact) {
        let mut c = Contact::build(m, planar);
        let mut u_old = vec![[0.0; 3]; m.nodes.len()];
        let mut out = Vec::new();
        for k in 1..=steps {
            let u = motion(k);
            let du: Vec<[f64; 3]> = u
                .iter()
                .zip(&u_old)
                .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                .collect();
            interrupt(k, &mut c);
            let e = c.eval(m, &u, &du);
            out.push(format!("{k}: {:?} {:?} {:?}", e.f, e.m, e.energy));
            u_old = u;
        }
        out.push(format!("{:?}", c.state));
        (out, c)
    }

    fn drop_cache(at: &'static [usize]) -> impl Fn(usize, &mut Contact) {
        move |k, c| {
            if at.contains(&k) {
                c.cache = ContactCache::new(&c.set);
            }
        }
    }

    /// The state through serde's data model (exact for f64, unlike text JSON parsed
    /// without serde_json's `float_roundtrip`) and a new cache, before evaluation `at`.
    fn read_back(at: usize) -> impl Fn(usize, &mut Contact) {
        move |k, c| {
            if k == at {
                let value = serde_json::to_value(&c.state).unwrap();
                c.state = serde_json::from_value(value).unwrap();
                c.cache = ContactCache::new(&c.set);
            }
        }
    }

    fn assert_same(a: &[String], b: &[String], what: &str) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x, y, "{what}");
        }
    }

    /// Eight CPS4R elements of 0.25 x 0.5 with their top edge (y = 0.5, top node 15 at
    /// x = 1 raised by `lift`) as master, and point masses at `slaves` (label, x, y) as
    /// node-based slaves. HARD, mu = 0.3.
    fn strip_with(lift: f64, slaves: &[(u64, f64, f64)]) -> Model {
        let mut deck = String::from("*Node\n");
        for i in 0..9 {
            let x = 0.25 * i as f64;
            let y = if i == 4 { 0.5 + lift } else { 0.5 };
            deck += &format!("{}, {x:.17e}, 0.\n{}, {x:.17e}, {y:.17e}\n", i + 1, i + 11);
        }
        for (l, x, y) in slaves {
            deck += &format!("{l}, {x:.17e}, {y:.17e}\n");
        }
        deck += "*Element, type=CPS4R, elset=strip\n";
        for i in 0..8 {
            deck += &format!("{}, {}, {}, {}, {}\n", i + 1, i + 1, i + 2, i + 12, i + 11);
        }
        let labels: Vec<String> = slaves.iter().map(|s| s.0.to_string()).collect();
        deck += &format!("*Solid Section, elset=strip, material=steel\n1.\n{STEEL}*Element, type=MASS, elset=pm\n");
        for (k, l) in labels.iter().enumerate() {
            deck += &format!("{}, {l}\n", 101 + k);
        }
        deck += &format!(
            "*Mass, elset=pm\n2.\n*Nset, nset=sl\n{}\n\
             *Surface, type=ELEMENT, name=top\nstrip, S3\n\
             *Surface, type=NODE, name=sliders\nsl\n\
             *Surface Interaction, name=I\n*Friction\n0.3\n\
             *Surface Behavior, pressure-overclosure=HARD\n\
             *Contact Pair, interaction=I, mechanical constraint=PENALTY\nsliders, top\n",
            labels.join(", ")
        );
        model(&deck)
    }

    /// The strip with slaves 31 and 32 on its top and 33 0.2 above it (beyond capture / 2
    /// = 0.125 of it, inside the grid).
    fn strip() -> Model {
        strip_with(0.0, &[(31, 0.3, 0.5), (32, 0.55, 0.5), (33, 0.8, 0.7)])
    }

    #[test]
    fn a_new_cache_or_a_state_read_back_midway_gives_the_same_bits() {
        // The strip slides 0.005 per evaluation (grid rebuilds every 26), its top waving by
        // 2e-7; slaves 31 and 32 slide 0.011 per evaluation 1e-6 deep across the facets
        // (friction), 33 comes down into contact by evaluation 40. Dropping the cache (at
        // 23, at a rebuild 26, at 41) or reading the state back with a new cache (at 31)
        // must change no bit of any force, moment, energy or of the final state.
        let m = strip();
        let strip_node = |l: u64| (1..=9).contains(&l) || (11..=19).contains(&l);
        let motion = |k: usize| -> Vec<[f64; 3]> {
            let t = k as f64;
            m.nodes
                .iter()
                .map(|n| match n.label {
                    l if strip_node(l) => {
                        let wave = if l > 10 {
                            2e-7 * (0.7 * l as f64 + 0.3 * t).sin()
                        } else {
                            0.0
                        };
                        [0.005 * t, wave, 0.0]
                    }
                    31 | 32 => [0.011 * t, -1e-6, 0.0],
                    _ => [0.009 * t, -(0.2 + 1e-6) * (t / 40.0).min(1.0), 0.0],
                })
                .collect()
        };
        let none = |_: usize, _: &mut Contact| {};
        let (kept, c) = sequence(&m, true, 60, &motion, &none);
        // The sequence exercises what could differ: several grid builds, sliding under
        // friction, and the far point closing.
        assert!(coupling::search_rebuilds(&c.state) >= 3);
        let out = c.output(0);
        assert!(out.cfs > 0.0 && out.cfn > 0.0, "{out:?}");
        assert!(c.state.pairs[0].points[2].closed);
        let (dropped, _) = sequence(&m, true, 60, &motion, &drop_cache(&[23, 26, 41]));
        assert_same(&kept, &dropped, "new cache");
        let (restarted, _) = sequence(&m, true, 60, &motion, &read_back(31));
        assert_same(&kept, &restarted, "state read back");
    }

    #[test]
    fn the_rolling_wheel_continues_to_the_same_bits_with_a_new_cache() {
        // The wheel of `wheel_on_rail` (HERTZ, mu = 0.3) rolls 0.003 per evaluation along
        // the beam rail, which moves 0.008 per evaluation (a grid rebuild at 38: capture / 2
        // = (1.05 x 0.46 + 0.1) / 2) and waves by 2e-6 under it.
        let deck = wheel_on_rail_deck(1e-4).replace(
            "*Surface Interaction, name=WRI\n",
            "*Surface Interaction, name=WRI\n*Friction\n0.3\n",
        );
        let m = model(&deck);
        let centre = m.nodes[node(&m, 100)].x;
        let motion = |k: usize| -> Vec<[f64; 3]> {
            let t = k as f64;
            let (s, co) = (-0.003 * t / 0.46).sin_cos();
            m.nodes
                .iter()
                .map(|n| match n.label {
                    l if l <= 11 => [0.008 * t, 2e-6 * (l as f64 + 0.2 * t).sin(), 0.0],
                    100 => [0.011 * t, 0.0, 0.0],
                    _ => {
                        let r = [n.x[0] - centre[0], n.x[1] - centre[1]];
                        [
                            0.011 * t + co * r[0] - s * r[1] - r[0],
                            s * r[0] + co * r[1] - r[1],
                            0.0,
                        ]
                    }
                })
                .collect()
        };
        let none = |_: usize, _: &mut Contact| {};
        let (kept, c) = sequence(&m, true, 60, &motion, &none);
        assert!(coupling::search_rebuilds(&c.state) >= 2);
        let out = c.output(0);
        assert!(out.cfs > 0.0 && out.cfn > 0.0, "{out:?}");
        let (dropped, _) = sequence(&m, true, 60, &motion, &drop_cache(&[20, 38]));
        assert_same(&kept, &dropped, "new cache");
        let (restarted, _) = sequence(&m, true, 60, &motion, &read_back(30));
        assert_same(&kept, &restarted, "state read back");
    }

    #[test]
    fn a_fresh_state_reads_back_through_serde() {
        // Before the first increment delta is None (no -inf, which JSON cannot hold).
        let m = strip();
        let c = Contact::build(&m, true);
        let text = serde_json::to_string(&c.state).unwrap();
        let back: ContactState = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c.state);
    }

    #[test]
    fn the_grid_anchor_keeps_the_hits_a_grid_built_afresh_would_change() {
        // Why the state keeps where the grid was built. The strip sinks by 0.1 over ten
        // evaluations (less than capture / 2 = 0.125: the grid of evaluation 1 stays). A
        // slave node comes down from y = 0.9 and right to x = 0.755, just past the vertex
        // x = 0.75 of facets F = [0.5, 0.75] and G = [0.75, 1] (G rises by 1e-4 over its
        // length), to 3e-6 below F's line at evaluation 40. The kept grid (top of its range
        // 0.49 + 0.25) lists F when the node is still over F's interior; the node then
        // tracks F to the end. A grid built afresh at evaluation 12 (top of range 0.4 + 0.25)
        // first lists the node past the vertex, where G is nearer: it tracks G, whose line
        // is 2e-6 higher there, and the force differs. Rebuilt at the anchor it is the kept
        // grid, to the bit.
        let m = strip_with(1e-4, &[(31, 0.6, 0.9)]);
        let slave = node(&m, 31);
        let motion = |k: usize| -> Vec<[f64; 3]> {
            let t = k as f64;
            let s = ((t - 12.0) / 28.0).clamp(0.0, 1.0);
            let mut u = vec![[0.0, -0.1 * (t / 10.0).min(1.0), 0.0]; m.nodes.len()];
            u[slave] = [0.155 * (s / 0.45).min(1.0), -(0.5 + 3e-6) * s, 0.0];
            u
        };
        let none = |_: usize, _: &mut Contact| {};
        let (kept, c) = sequence(&m, true, 40, &motion, &none);
        assert_eq!(coupling::search_rebuilds(&c.state), 1);
        assert_eq!(c.state.pairs[0].points[0].facet, Some(2));
        let (anchored, _) = sequence(&m, true, 40, &motion, &drop_cache(&[12]));
        assert_same(&kept, &anchored, "new cache");
        let afresh = |k: usize, c: &mut Contact| {
            if k == 12 {
                c.cache = ContactCache::new(&c.set);
                c.state.pairs[0].grid_anchor.clear();
                c.state.pairs[0].grid_builds = 0;
            }
        };
        let (fresh, c) = sequence(&m, true, 40, &motion, &afresh);
        assert_eq!(c.state.pairs[0].points[0].facet, Some(3));
        assert_ne!(kept[39], fresh[39], "the force at evaluation 40");
    }
}
