//! The elastic-range test of the plastic laws, for the lanes of a pack at once.
//!
//! `Mises::update_3d`, `DruckerPrager::update_3d` and the plane-stress driver first form
//! the elastic trial stress and return it untouched (no dissipation, state unchanged) when
//! a cheap test accepts it: Mises `q^2 <= sigma_y^2`, Drucker-Prager
//! `p tan(beta) + d >= 0 and q^2 <= (K (p tan(beta) + d))^2`. Most points of a ballast
//! or rail model are in that range most of the time, so the packs run the same test in
//! vector form on the trial they already have, with the laws' operations in the laws'
//! order (so it accepts exactly the lanes the law would), and call the scalar law only for
//! the others. A lane the law would still accept by a later test (the Drucker-Prager
//! third-invariant test for K < 1) goes to the law, which returns the same trial: the
//! result is the same either way, only the cost differs.

use super::lanes::{Lanes, Packed, PACK};
use crate::material::{Law, PlasticState};

/// Of the slice lanes `o .. o + N` whose bits are set in `candidates` (bit i: lane o + i),
/// those whose law accepts the elastic trial `trial` by its first test.
#[inline(always)]
pub(super) fn accepted<S: Lanes>(
    s: S,
    o: usize,
    candidates: u8,
    material: &[u32; PACK],
    laws: &[Law],
    plastic: &[PlasticState; PACK],
    trial: &[S::V; 6],
) -> u8 {
    let (mut dp, mut mises) = (0u8, 0u8);
    let (mut tan_beta, mut cohesion, mut ratio) = ([0.0; PACK], [0.0; PACK], [0.0; PACK]);
    let mut yield_stress = [0.0; PACK];
    let mut back = [[0.0; PACK]; 6];
    for i in 0..S::N {
        if candidates & (1 << i) == 0 {
            continue;
        }
        let l = o + i;
        match &laws[material[l] as usize] {
            Law::DruckerPrager(d) => {
                tan_beta[l] = d.tan_beta;
                cohesion[l] = d.cohesion(plastic[l].peeq);
                ratio[l] = d.flow_stress_ratio;
                dp |= 1 << i;
            }
            Law::Mises(m) => {
                yield_stress[l] = m.yield_stress(&plastic[l]);
                for k in 0..6 {
                    back[k][l] = plastic[l].back_stress[k];
                }
                mises |= 1 << i;
            }
            Law::Elastic(_) => {}
        }
    }
    let ld = |a: &Packed| s.load(a, o);
    let t = trial;
    let (three, zero) = (s.splat(3.0), s.splat(0.0));
    let sum = s.add(s.add(t[0], t[1]), t[2]);
    let mut ok = 0;
    if dp != 0 {
        // drucker_prager::Invariants::of and admissible_invariants' first test.
        let p = s.div(s.mul(s.splat(-1.0), sum), three);
        let q2 = q2(
            s,
            [
                s.add(t[0], p),
                s.add(t[1], p),
                s.add(t[2], p),
                t[3],
                t[4],
                t[5],
            ],
        );
        let strength = s.add(s.mul(p, ld(&tan_beta)), ld(&cohesion));
        let bound = s.mul(ld(&ratio), strength);
        ok |= dp & s.le_mask(zero, strength) & s.le_mask(q2, s.mul(bound, bound));
    }
    if mises != 0 {
        // von_mises::relative_deviator, equivalent_squared, q^2 <= sigma_y^2.
        let mean = s.div(sum, three);
        let a: [S::V; 6] = std::array::from_fn(|k| ld(&back[k]));
        let q2 = q2(
            s,
            [
                s.sub(s.sub(t[0], mean), a[0]),
                s.sub(s.sub(t[1], mean), a[1]),
                s.sub(s.sub(t[2], mean), a[2]),
                s.sub(t[3], a[3]),
                s.sub(t[4], a[4]),
                s.sub(t[5], a[5]),
            ],
        );
        let sy = ld(&yield_stress);
        ok |= mises & s.le_mask(q2, s.mul(sy, sy));
    }
    ok
}

/// (3/2) x : x of a deviator in Voigt order: both laws' q^2, same operations. A function,
/// not a closure: a closure is compiled without the backend's target features, so its
/// intrinsics became calls (measured: 6.4 % of the 2D default example's time in
/// out-of-line `_mm512_mul_pd` and `_mm512_add_pd`).
#[inline(always)]
fn q2<S: Lanes>(s: S, x: [S::V; 6]) -> S::V {
    let normal = s.add(
        s.add(s.mul(x[0], x[0]), s.mul(x[1], x[1])),
        s.mul(x[2], x[2]),
    );
    let shear = s.add(
        s.add(s.mul(x[3], x[3]), s.mul(x[4], x[4])),
        s.mul(x[5], x[5]),
    );
    s.mul(s.splat(1.5), s.add(normal, s.mul(s.splat(2.0), shear)))
}
