//! The 2D wheel-rail kernel: a rigid wheel (the slave, as the source deck pairs it) against
//! a planar rail polyline (B21 fibre lines, CPS4R edges or R2D2 lines) as one contact point.
//!
//! The contact point q is the closest point of the master polyline (fibre offsets included)
//! to the wheel centre c among the segments whose outer side faces it; the penetration is
//! delta = R - |c - q| + r(x_q) with the rail irregularity r. The force acts on the rail
//! nodes by the segment's shape functions (`Sink::add_on_facet`) and the opposite on the
//! wheel's reference node with its moment (q - c) x F (the engine's rigid-body resultant sums
//! it). The irregularity tilts the normal by its slope (energy-consistent, see `evaluate`).
//! Friction (one state for the pair): the slip is the wheel's material point increment at q
//! (centre increment plus the rotation increment, measured from one rim node, times the arm)
//! minus the rail's fibre point increment.
//!
//! Output: CFN the normal force, CFS the friction force, CPRESS for HERTZ the Hertz mean
//! pressure of a sphere of radius R on a plane, F / (pi R delta) (contact radius
//! a^2 = R delta), else F / the facet area.

use super::assembly::Sink;
use super::geometry::{dot, left_normal, norm, pos, scale, sub, xy, Motion, Wheel};
use super::laws::{self, ContactEnergy, Law};
use super::pair::Pair;
use super::search::{BucketGrid, PairSearch};
use super::state::{stored_delta, PairOutput, PairState};

/// The wheel's closest rail point: (distance from the centre, facet, xi, point, unit normal
/// towards the centre).
type Closest = (f64, usize, f64, [f64; 3], [f64; 3]);

/// Closest point to the wheel centre `c` over the candidate segments whose outer side
/// faces it: (distance, facet, xi, closest point, unit normal towards the centre).
fn closest(
    pair: &Pair,
    grid: &BucketGrid,
    c: [f64; 3],
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    candidates: &mut Vec<u32>,
) -> Option<Closest> {
    grid.candidates(c, candidates);
    let mut best: Option<Closest> = None;
    for &ci in candidates.iter() {
        let i = ci as usize;
        let (x, _) = pair.facets[i].corners(x0, u);
        let t = sub(x[1], x[0]);
        let l2 = dot(t, t);
        if l2.is_nan() || l2 <= 0.0 {
            continue;
        }
        let xi = (dot(sub(c, x[0]), t) / l2).clamp(0.0, 1.0);
        let q = [x[0][0] + xi * t[0], x[0][1] + xi * t[1], 0.0];
        let r = sub(c, q);
        let d = norm(r);
        let side = left_normal(xy(x[0]), xy(x[1]));
        if (d.is_nan() || d <= 0.0) || r[0] * side[0] + r[1] * side[1] <= 0.0 {
            continue;
        }
        if best.is_none_or(|b| d < b.0) {
            best = Some((d, i, xi, q, scale(r, 1.0 / d)));
        }
    }
    best
}

/// The wheel slave: one contact point at the closest point of the master polyline to
/// the wheel centre.
pub(super) fn evaluate(
    pair: &Pair,
    w: &Wheel,
    state: &mut PairState,
    search: &mut PairSearch,
    m: Motion,
    sink: &mut Sink,
) -> ContactEnergy {
    let Motion { x0, u, du } = m;
    let mut energy = ContactEnergy::default();
    state.out = PairOutput::default();
    state.k_hertz = 0.0;
    let Some(grid) = search.grid.as_ref() else {
        return energy;
    };
    let c = pos(x0, u, w.centre);
    let best = closest(pair, grid, c, x0, u, &mut search.candidates);
    state.delta_prev = state.delta;
    let point = &mut state.points[0];
    let Some((d, facet, xi, q, n)) = best else {
        point.friction = [0.0; 3];
        state.delta = stored_delta(f64::NEG_INFINITY);
        return energy;
    };
    // Effective penetration: a rail dip (negative profile) reduces it.
    let (elevation, slope) = pair.profile_with_slope(q[0]);
    let delta = w.radius - d + elevation;
    state.delta = stored_delta(delta);
    state.out.copen = -delta;
    let f = &pair.facets[facet];
    let normal = match &pair.law {
        Law::Hard => laws::hard(f.k, delta, point.closed, pair.no_separation),
        Law::Tabular(t) => laws::tabular(t, delta, f.area, f.k, false),
        Law::Hertz(c_h) => {
            let n = laws::hertz(*c_h, delta);
            state.k_hertz = n.k_t;
            n
        }
    };
    if delta > 0.0 {
        point.closed = true;
    }
    let normal_force = normal.force;
    if normal_force == 0.0 {
        point.friction = [0.0; 3];
        return energy;
    }
    let weights = [1.0 - xi, xi, 0.0, 0.0];
    let mut ft = [0.0; 3];
    if pair.mu > 0.0 {
        let rail = f.point_increment(&weights, x0, u, du);
        let slip = sub(w.point_increment(q, x0, u, du), rail);
        ft = laws::coulomb(
            point.friction,
            slip,
            n,
            normal_force,
            normal.k_t,
            pair.mu,
            &mut energy,
        );
    }
    point.friction = ft;
    energy.elastic += normal.stored;
    // The irregularity tilts the normal: the penetration R - d + profile(x_q) grows by
    // profile' per unit of wheel travel along the rail tangent t, so the force
    // -dE/dc on the wheel is F (n - profile' t) (a downhill slope pushes the wheel on).
    let tangent = [n[1], -n[0], 0.0];
    let fnv = [
        normal_force * (n[0] - slope * tangent[0]),
        normal_force * (n[1] - slope * tangent[1]),
        0.0,
    ];
    let force = [fnv[0] + ft[0], fnv[1] + ft[1], 0.0];
    // On the wheel: at q, about the centre; on the rail the opposite at its fibre point.
    sink.add(w.centre, force, sub(q, c));
    sink.add_on_facet(f, &weights, scale(force, -1.0), x0, u);
    let cpress = match pair.law {
        Law::Hertz(_) => normal_force / (std::f64::consts::PI * w.radius * delta),
        _ if f.area > 0.0 => normal_force.abs() / f.area,
        _ => 0.0,
    };
    state.out = PairOutput {
        cfn: normal_force.abs(),
        cfs: norm(ft),
        cpress,
        copen: -delta,
    };
    energy
}

/// The wheel's penetration into the rail at x0 + u if deeper than `tolerance` x the facet
/// size, rail irregularity included, as (reference node, penetration); `search` is fresh.
pub(super) fn overclosures(
    pair: &Pair,
    w: &Wheel,
    search: &mut PairSearch,
    x0: &[[f64; 3]],
    u: &[[f64; 3]],
    tolerance: f64,
) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    let Some(grid) = search.grid.as_ref() else {
        return out;
    };
    let c = x0[w.centre];
    if let Some((d, facet, _, q, _)) = closest(pair, grid, c, x0, u, &mut search.candidates) {
        let delta = w.radius - d + pair.profile(q[0]);
        if delta > tolerance * pair.facets[facet].size(|n| x0[n]) {
            out.push((w.centre, delta));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::contact::coupling;
    use crate::contact::test_support::*;

    #[test]
    fn wheel_on_beam_rail_hertz_force_at_the_top_fibre() {
        // Exact circle on the offset rail line: penetration = delta, F = C_H delta^1.5 up on
        // the wheel reference node, down on rail nodes 5 (x = 0.4) and 6 (x = 0.5) with
        // shares 0.7 and 0.3 (point of action x = 0.43). Tolerance 1e-7: delta is the
        // difference of coordinates near 0.5 m (rounding 1e-16 / 1e-4 = 1e-12 relative), but
        // the 17-digit deck coordinates of the centre and the section top carry ~1e-9, and
        // F goes as delta^1.5.
        let delta = 1e-4;
        let c_h = 1e11;
        let m = wheel_on_rail(delta, "");
        let mut c = Contact::build(&m, true);
        let u = vec![[0.0; 3]; m.nodes.len()];
        let e = c.eval(&m, &u, &u);
        let f = c_h * delta.powf(1.5);
        let wheel = node(&m, 100);
        assert!(
            (-e.f[wheel][1] / f - 1.0).abs() < 1e-7,
            "{} vs {f}",
            -e.f[wheel][1]
        );
        assert!(e.f[wheel][0].abs() < 1e-9 * f && e.m[wheel][2].abs() < 1e-9 * f);
        let (f5, f6) = (-e.f[node(&m, 5)][1], -e.f[node(&m, 6)][1]);
        assert!((f5 / (-0.7 * f) - 1.0).abs() < 1e-7 && (f6 / (-0.3 * f) - 1.0).abs() < 1e-7);
        let x_action = (0.4 * f5 + 0.5 * f6) / (f5 + f6);
        assert!((x_action - 0.43).abs() < 1e-12);
        let (net, mo) = resultant(&m, &e, &u);
        assert!(
            net.iter().chain(&mo).all(|v| v.abs() < 1e-9 * f),
            "{net:?} {mo:?}"
        );
        assert!((e.energy.elastic / (0.4 * c_h * delta.powf(2.5)) - 1.0).abs() < 1e-6);
        // CPRESS: Hertz mean pressure of a sphere R on a plane, F / (pi R delta).
        let out = c.output(0);
        assert!((out.cfn / f - 1.0).abs() < 1e-7);
        let pm = f / (std::f64::consts::PI * 0.46 * delta);
        assert!((out.cpress / pm - 1.0).abs() < 1e-6);
        // The Hertz stiffness 1.5 C_H delta^0.5 against a 500 kg wheel and 2 kg rail nodes.
        let wheel_mass = |n: usize| if n == wheel { 500.0 } else { 2.0 };
        let k = 1.5 * c_h * delta.sqrt();
        let dt = coupling::stable_increment(&c.set, &c.state, &wheel_mass);
        assert!((dt / (2.0 / (k * (1.0 / 500.0 + 0.5)).sqrt()) - 1.0).abs() < 1e-7);
    }

    #[test]
    fn cosine_dip_under_the_wheel_reduces_the_penetration() {
        // Mandal's dip of depth h = 4e-5 m, lambda = 0.4 m, starting 0.1 m before the
        // contact point: the joint (x0 + lambda/4) is right under the wheel, the rail top is
        // h lower, and the penetration is delta - h (irregularity.rs sign convention).
        let (delta, h) = (1e-4, 4e-5);
        let dip = format!("*Rail Irregularity, type=COSINE DIP, pair=WR\n{h}, 0.4, 0.33\n");
        let m = wheel_on_rail(delta, &dip);
        let mut c = Contact::build(&m, true);
        let u = vec![[0.0; 3]; m.nodes.len()];
        let e = c.eval(&m, &u, &u);
        let f = 1e11 * (delta - h).powf(1.5);
        let wheel = node(&m, 100);
        assert!(
            (-e.f[wheel][1] / f - 1.0).abs() < 1e-6,
            "{} vs {f}",
            -e.f[wheel][1]
        );
        // A dip deeper than delta lifts the rail top clear of the wheel.
        let deep = format!(
            "*Rail Irregularity, type=COSINE DIP\n{}, 0.4, 0.33\n",
            2.0 * delta
        );
        let m = wheel_on_rail(delta, &deep);
        let mut c = Contact::build(&m, true);
        let e = c.eval(&m, &u, &u);
        assert!(e.f.iter().all(|f| f == &[0.0; 3]));
    }

    #[test]
    fn a_sloping_rail_top_pushes_the_wheel_along_it() {
        // A measured profile sloping down by 2 mm/m under the wheel (table -1e-5 at x =
        // 0.33 to -4.1e-4 at 0.53: elevation -2.1e-4 at the contact point x = 0.43): the
        // force on the wheel is F (n - s t) with n = up, t = +x, s = -2e-3: a horizontal
        // push +2e-3 F downhill, F = C_H (delta + profile)^1.5 (energy-consistent: the
        // penetration grows by -s per metre of travel). Tolerance 1e-6 as above.
        let delta = 4e-4;
        let table = "*Rail Irregularity, type=TABLE, pair=WR\n0.33, -1e-5\n0.53, -4.1e-4\n";
        let m = wheel_on_rail(delta, table);
        let mut c = Contact::build(&m, true);
        let u = vec![[0.0; 3]; m.nodes.len()];
        let e = c.eval(&m, &u, &u);
        let f = 1e11 * (delta - 2.1e-4_f64).powf(1.5);
        let wheel = node(&m, 100);
        assert!(
            (-e.f[wheel][1] / f - 1.0).abs() < 1e-6,
            "{} vs {f}",
            -e.f[wheel][1]
        );
        assert!(
            (-e.f[wheel][0] / (2e-3 * f) - 1.0).abs() < 1e-6,
            "{}",
            -e.f[wheel][0]
        );
        // The rail takes the opposite: the pair is in equilibrium.
        let (net, _) = resultant(&m, &e, &u);
        assert!(net.iter().all(|v| v.abs() < 1e-9 * f), "{net:?}");
    }

    #[test]
    fn friction_on_a_beam_rail_acts_at_the_fibre_that_turns_with_the_chord() {
        // The wheel of `wheel_on_rail` (delta = 1e-4, N = C_H delta^1.5 = 1e5 N) with
        // mu = 0.3 stands still while the rail element 5-6 turns by phi = 1e-6 rad about
        // the contact point's axis point (x = 0.43: node 5 dy = -0.03 phi, node 6 +0.07
        // phi). The top fibre there (offset c = 0.09599 m) moves by -c phi along x, so the
        // wheel slips +c phi relative to the rail and, sticking (k_t c phi = 144 N < mu N),
        // carries F_t = -k_t c phi with k_t = 1.5 C_H delta^0.5 = 1.5e9 N/m (the Hertz
        // tangent, friction.rs). Tolerance 1e-6: second-order terms in phi are 1e-6, the
        // deck coordinates' rounding in delta 1e-9.
        // The work of the nodal contact forces over the increment (trapezoid from zero
        // tangential force) balances the stored tangential energy k_t (c phi)^2 / 2, to
        // 1e-3 of it (the normal force's exchange is phi^2 N R = 3e-8 J, and conservative).
        let deck = wheel_on_rail_deck(1e-4).replace(
            "*Surface Interaction, name=WRI\n",
            "*Surface Interaction, name=WRI\n*Friction\n0.3\n",
        );
        let m = model(&deck);
        let mut contact = Contact::build(&m, true);
        let zero = vec![[0.0; 3]; m.nodes.len()];
        let e0 = contact.eval(&m, &zero, &zero);
        let phi = 1e-6;
        let c = 0.17 - 0.07401;
        let mut du = zero.clone();
        du[node(&m, 5)][1] = -0.03 * phi;
        du[node(&m, 6)][1] = 0.07 * phi;
        let e1 = contact.eval(&m, &du, &du);
        let k_t = 1.5 * 1e11 * 1e-4_f64.sqrt();
        let ft = -e1.f[node(&m, 100)][0];
        // Plus the normal force N = 1e5 N tilted with the rail: -N phi along x.
        let expected = -k_t * c * phi - 1e5 * phi;
        assert!((ft / expected - 1.0).abs() < 1e-6, "{ft} vs {expected}");
        let work: f64 = (0..m.nodes.len())
            .map(|n| -0.5 * (e0.f[n][1] + e1.f[n][1]) * du[n][1] - 0.5 * e1.f[n][0] * du[n][0])
            .sum();
        let stored = 0.5 * k_t * (c * phi).powi(2);
        let change = e1.energy.elastic - e0.energy.elastic;
        assert!(
            (work + change).abs() < 1e-3 * stored,
            "work {work:e}, energy change {change:e}, tangential {stored:e}"
        );
        let (net, mo) = resultant(&m, &e1, &du);
        assert!(
            net.iter().chain(&mo).all(|v| v.abs() < 1e-9 * 1e5),
            "{net:?} {mo:?}"
        );
    }
}
