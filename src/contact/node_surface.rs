//! The node-to-surface kernel: every slave point against the master facets (or a wheel
//! master, the exact circle), with HARD, TABULAR or HERTZ (the single most penetrated
//! point) and Coulomb friction.
//!
//! Per evaluation: each slave point is projected on the master (`find_hit`: the facet of
//! the last evaluation while the point still projects on it, else the facet with the
//! smallest |gap| among the search's candidates; penetrations deeper than the capture
//! ignored), the rail irregularity subtracted from the gap; then each point with a hit gets
//! its law's normal force along the master normal plus its friction force, on the slave
//! node (at its fibre offset) and the opposite on the master: shared on the facet nodes by
//! the projection's shape functions (`Sink::add_on_facet`), or on a wheel master's reference
//! node with the moment about its centre. The friction slip is the slave point's increment
//! minus the master material point's (facets: shape-function mean; wheel: centre increment
//! plus the rotation increment, measured from one rim node, times the arm).
//!
//! CFN and CFS are the magnitudes of the vector sums of the normal and tangential forces on
//! the slave side; CPRESS is the largest force / tributary area over the points, and for a
//! HERTZ contact on a wheel master the Hertz mean pressure of a sphere of radius R on a
//! plane, F / (pi R delta) (contact radius a^2 = R delta).

use super::assembly::Sink;
use super::geometry::{norm, pos, scale, sub, Hit, Motion, WHEEL};
use super::laws::{self, ContactEnergy, Law};
use super::pair::Pair;
use super::search::{BucketGrid, PairSearch};
use super::state::{stored_delta, PairOutput, PairState};

/// Projection of slave point `p` on the master: the wheel circle, or the facet with the
/// smallest |gap| among the candidates (penetrations deeper than the capture ignored).
fn find_hit(
    pair: &Pair,
    grid: Option<&BucketGrid>,
    candidates: &mut Vec<u32>,
    p: [f64; 3],
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    previous: Option<usize>,
) -> Option<Hit> {
    if let Some(w) = pair.master_wheel {
        return w.project(p, x0, u);
    }
    // Track the facet of the last increment while the point still projects on it: a
    // point on a shared vertex or edge would otherwise flip between facets whose gaps
    // differ once the master deforms, and each flip changes the stored penalty energy
    // (energy is created).
    if let Some(f) = previous.filter(|&f| f < pair.facets.len()) {
        if let Some(h) = pair.facets[f].project(f, p, x0, u) {
            if h.gap > -pair.capture {
                return Some(h);
            }
        }
    }
    let grid = grid?;
    grid.candidates(p, candidates);
    let mut best: Option<Hit> = None;
    for &ci in candidates.iter() {
        let i = ci as usize;
        if let Some(h) = pair.facets[i].project(i, p, x0, u) {
            if h.gap > -pair.capture && best.is_none_or(|b| h.gap.abs() < b.gap.abs()) {
                best = Some(h);
            }
        }
    }
    best
}

/// Increment of the master material point of `hit`.
fn master_increment(pair: &Pair, hit: &Hit, m: Motion) -> [f64; 3] {
    match (hit.facet, pair.master_wheel) {
        (WHEEL, Some(w)) => w.point_increment(hit.point, m.x0, m.u, m.du),
        (i, _) => pair.facets[i].point_increment(&hit.weights, m.x0, m.u, m.du),
    }
}

/// The opposite of `force` (the force on the slave) onto the master of `hit`.
fn apply_master(pair: &Pair, hit: &Hit, force: [f64; 3], m: Motion, sink: &mut Sink) {
    let reaction = scale(force, -1.0);
    match (hit.facet, pair.master_wheel) {
        (WHEEL, Some(w)) => {
            let arm = sub(hit.point, pos(m.x0, m.u, w.centre));
            sink.add(w.centre, reaction, arm);
        }
        (i, _) => sink.add_on_facet(&pair.facets[i], &hit.weights, reaction, m.x0, m.u),
    }
}

/// Tributary area of point `i`: its own, or (node-based slave) the hit facet's share.
fn point_area(pair: &Pair, i: usize, hit: &Hit) -> f64 {
    let a = pair.points[i].area;
    if a > 0.0 || hit.facet == WHEEL {
        a
    } else {
        let f = &pair.facets[hit.facet];
        f.area / f.count as f64
    }
}

/// Penalty stiffness of point `i` on `hit`: the facet's element, else the slave's.
fn penalty_k(pair: &Pair, i: usize, hit: &Hit) -> f64 {
    let kf = if hit.facet == WHEEL {
        0.0
    } else {
        pair.facets[hit.facet].k
    };
    if kf > 0.0 {
        kf
    } else {
        pair.points[i].k
    }
}

/// Node-to-surface contacts of every slave point (HARD, TABULAR), or the single most
/// penetrated point (HERTZ).
pub(super) fn evaluate(
    pair: &Pair,
    state: &mut PairState,
    search: &mut PairSearch,
    m: Motion,
    sink: &mut Sink,
) -> ContactEnergy {
    let Motion { x0, u, du } = m;
    let PairSearch {
        grid,
        hits,
        candidates,
        ..
    } = search;
    let mut energy = ContactEnergy::default();
    let mut fn_sum = [0.0; 3];
    let mut ft_sum = [0.0; 3];
    let mut cpress = 0.0_f64;
    // Gaps first (HERTZ needs the most penetrated point).
    let mut deepest: Option<(usize, f64)> = None;
    let mut min_gap = f64::INFINITY;
    for i in 0..pair.points.len() {
        let (p, _) = pair.points[i].position(x0, u);
        let previous = state.points[i].facet;
        let hit = find_hit(pair, grid.as_ref(), candidates, p, x0, u, previous).map(|mut h| {
            h.gap -= pair.profile(h.point[0]);
            h
        });
        if let Some(h) = hit {
            min_gap = min_gap.min(h.gap);
            if h.gap < deepest.map_or(0.0, |d| d.1) {
                deepest = Some((i, h.gap));
            }
        }
        hits[i] = hit;
        state.points[i].facet = hit.map(|h| h.facet).filter(|&f| f != WHEEL);
    }
    state.delta_prev = state.delta;
    state.delta = stored_delta(-min_gap);
    state.k_hertz = 0.0;
    for i in 0..pair.points.len() {
        let Some(hit) = hits[i] else {
            state.points[i].friction = [0.0; 3];
            continue;
        };
        let gap = hit.gap;
        let area = point_area(pair, i, &hit);
        let k_pen = penalty_k(pair, i, &hit);
        let closed = state.points[i].closed;
        let normal = match &pair.law {
            Law::Hard => laws::hard(k_pen, -gap, closed, pair.no_separation),
            Law::Tabular(t) => laws::tabular(t, -gap, area, k_pen, pair.no_separation && closed),
            Law::Hertz(c_h) => {
                if deepest.map(|d| d.0) == Some(i) {
                    let n = laws::hertz(*c_h, -gap);
                    state.k_hertz = n.k_t;
                    n
                } else {
                    laws::Normal {
                        force: 0.0,
                        stored: 0.0,
                        k_t: 0.0,
                    }
                }
            }
        };
        if gap < 0.0 {
            state.points[i].closed = true;
        }
        let normal_force = normal.force;
        if normal_force == 0.0 {
            state.points[i].friction = [0.0; 3];
            continue;
        }
        let n = hit.normal;
        let mut ft = [0.0; 3];
        if pair.mu > 0.0 {
            let slip = sub(du[pair.points[i].node], master_increment(pair, &hit, m));
            ft = laws::coulomb(
                state.points[i].friction,
                slip,
                n,
                normal_force,
                normal.k_t,
                pair.mu,
                &mut energy,
            );
        }
        state.points[i].friction = ft;
        energy.elastic += normal.stored;
        let fnv = scale(n, normal_force);
        let force = [fnv[0] + ft[0], fnv[1] + ft[1], fnv[2] + ft[2]];
        let (_, arm) = pair.points[i].position(x0, u);
        sink.add(pair.points[i].node, force, arm);
        apply_master(pair, &hit, force, m, sink);
        for d in 0..3 {
            fn_sum[d] += fnv[d];
            ft_sum[d] += ft[d];
        }
        let pressure = match (&pair.law, pair.master_wheel) {
            (Law::Hertz(_), Some(w)) => normal_force / (std::f64::consts::PI * w.radius * (-gap)),
            _ if area > 0.0 => normal_force.abs() / area,
            _ => 0.0,
        };
        cpress = cpress.max(pressure);
    }
    state.out = PairOutput {
        cfn: norm(fn_sum),
        cfs: norm(ft_sum),
        cpress,
        copen: if min_gap.is_finite() { min_gap } else { 0.0 },
    };
    energy
}

/// Slave points that penetrate the master at x0 + u by more than `tolerance` x the facet
/// size (the wheel radius on a wheel master), rail irregularity included, as
/// (node, penetration); `search` is fresh.
pub(super) fn overclosures(
    pair: &Pair,
    search: &mut PairSearch,
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    tolerance: f64,
) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    for pt in &pair.points {
        let (p, _) = pt.position(x0, u);
        let hit = find_hit(
            pair,
            search.grid.as_ref(),
            &mut search.candidates,
            p,
            x0,
            u,
            None,
        );
        if let Some(h) = hit {
            let gap = h.gap - pair.profile(h.point[0]);
            let s = match (h.facet, pair.master_wheel) {
                (WHEEL, Some(w)) => w.radius,
                (f, _) => pair.facets[f].size(|n| x0[n]),
            };
            if -gap > tolerance * s {
                out.push((pt.node, -gap));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::contact::coupling;
    use crate::contact::test_support::*;

    #[test]
    fn node_below_a_rigid_r3d4_plate_is_pushed_out_by_k_g() {
        // Rigid master: k from the slave cube, k = 0.1 K A^2/V with A = V^(2/3):
        // 0.1 x 175e9 x 0.1 = 1.75e9 N/m (LS-DYNA form, penalty.rs). The force k g along
        // +z on the slave, -k g shared by the plate nodes, zero net force and moment
        // (rounding of 1e-12 of k g).
        let m = plate_and_cube();
        let mut c = Contact::build(&m, false);
        assert_eq!(coupling::pair_names(&c.set), vec!["P".to_string()]);
        let k = 0.1 * K_STEEL * 0.1;
        let g = 1e-4;
        let s = node(&m, 21);
        let mut u = vec![[0.0; 3]; m.nodes.len()];
        for n in 21..=28 {
            u[node(&m, n)][2] = -g;
        }
        let du = vec![[0.0; 3]; m.nodes.len()];
        let e = c.eval(&m, &u, &du);
        let fz = -e.f[s][2];
        assert!((fz / (k * g) - 1.0).abs() < 1e-9, "{fz} vs {}", k * g);
        assert!(e.f[s][0].abs() < 1e-9 * fz && e.f[s][1].abs() < 1e-9 * fz);
        let master: f64 = (1..=4).map(|l| -e.f[node(&m, l)][2]).sum();
        assert!((master + fz).abs() < 1e-9 * fz);
        let (f, mo) = resultant(&m, &e, &u);
        assert!(
            f.iter().chain(&mo).all(|v| v.abs() < 1e-9 * fz),
            "{f:?} {mo:?}"
        );
        // Stored energy k g^2 / 2.
        assert!((e.energy.elastic / (0.5 * k * g * g) - 1.0).abs() < 1e-9);
        let out = c.output(0);
        assert!((out.cfn / (k * g) - 1.0).abs() < 1e-9 && out.cfs == 0.0);
        // CFORCE: equal and opposite.
        let mut cf = vec![[0.0; 3]; m.nodes.len()];
        coupling::nodal_forces(&c.state, &mut cf);
        assert!((cf[s][2] - fz).abs() < 1e-9 * fz);
        // Above the plate: no force.
        for n in 21..=28 {
            u[node(&m, n)][2] = g;
        }
        let e = c.eval(&m, &u, &du);
        assert!(e.f.iter().all(|f| f == &[0.0; 3]));
        assert_eq!(c.output(0).cfn, 0.0);
    }

    #[test]
    fn cps4r_edge_master_pushes_outward_for_either_winding() {
        // Deformable master: k = 0.1 K (edge x t)^2 / (area x t) = 0.1 x 175e9 = 1.75e10 N/m.
        // The force on the slave is +k g along +y (out of the square) in both windings, and
        // the edge nodes 3 (x = 1) and 4 (x = 0) take 0.25 and 0.75 of it (slave at x = 0.25).
        let k = 0.1 * K_STEEL;
        let g = 1e-5;
        for clockwise in [false, true] {
            let m = square(clockwise, None);
            let mut c = Contact::build(&m, true);
            let s = node(&m, 10);
            let mut u = vec![[0.0; 3]; m.nodes.len()];
            u[s][1] = -g;
            let du = vec![[0.0; 3]; m.nodes.len()];
            let e = c.eval(&m, &u, &du);
            let fy = -e.f[s][1];
            assert!((fy / (k * g) - 1.0).abs() < 1e-9, "cw {clockwise}: {fy}");
            assert!(e.f[s][0].abs() < 1e-9 * fy);
            assert!((e.f[node(&m, 4)][1] / (0.75 * k * g) - 1.0).abs() < 1e-9);
            assert!((e.f[node(&m, 3)][1] / (0.25 * k * g) - 1.0).abs() < 1e-9);
            let (f, mo) = resultant(&m, &e, &u);
            assert!(f.iter().chain(&mo).all(|v| v.abs() < 1e-9 * fy));
            // Outside (above the edge): nothing.
            u[s][1] = g;
            let e = c.eval(&m, &u, &du);
            assert!(e.f.iter().all(|f| f == &[0.0; 3]));
        }
    }

    #[test]
    fn sliding_node_carries_mu_n_and_dissipates_mu_n_per_metre() {
        // Penetration g = 1 um gives N = k g = 17.5 kN; the slave slides +x by 10 nm per
        // increment for 5 um. Elastic slip mu N / k = 0.3 um, then F_t = -mu N (against the
        // slip) and the dissipation is mu N (S - mu N / k) (friction.rs return mapping).
        // Tolerance 1e-9: the gap is the difference of coordinates near 1 m, so N carries a
        // rounding of 2.2e-16 / g = 2.2e-10 relative.
        // CFN = N, CFS = mu N, CPRESS = N / (edge length x t / 2) for a node-based slave.
        let mu = 0.3;
        let k = 0.1 * K_STEEL;
        let g = 1e-6;
        let n_force = k * g;
        let m = square(false, Some(mu));
        let mut c = Contact::build(&m, true);
        let s = node(&m, 10);
        let mut u = vec![[0.0; 3]; m.nodes.len()];
        let mut du = vec![[0.0; 3]; m.nodes.len()];
        u[s][1] = -g;
        let step = 1e-8;
        let steps = 500;
        let mut work = 0.0;
        let mut last = None;
        for _ in 0..steps {
            u[s][0] += step;
            du[s][0] = step;
            let e = c.eval(&m, &u, &du);
            work += e.energy.friction_dissipation;
            last = Some(e);
        }
        let e = last.unwrap();
        let ft = -e.f[s][0];
        assert!((ft + mu * n_force).abs() < 1e-9 * mu * n_force, "{ft}");
        let slide = steps as f64 * step;
        let expected = mu * n_force * (slide - mu * n_force / k);
        assert!((work / expected - 1.0).abs() < 1e-9, "{work} vs {expected}");
        let out = c.output(0);
        assert!((out.cfn / n_force - 1.0).abs() < 1e-9);
        assert!((out.cfs / (mu * n_force) - 1.0).abs() < 1e-9);
        assert!((out.cpress / (n_force / 0.5) - 1.0).abs() < 1e-9);
        // The tangential spring holds (mu N)^2 / (2 k) next to k g^2 / 2.
        let stored = 0.5 * k * g * g + 0.5 * (mu * n_force).powi(2) / k;
        assert!((e.energy.elastic / stored - 1.0).abs() < 1e-9);
    }
}
