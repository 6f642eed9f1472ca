//! Closed-form impact forces and track bending of the source papers, as pure functions in SI
//! units. `000` is Mandal, Dhanasekar & Sun, *Impact forces at dipped rail joints* (2014);
//! `002` is the review *Analysis of methods for determining impact forces at crossing of wheel
//! over rail irregularities*. Each function names the equation it implements.
//!
//! Angles: `two_alpha` is always the TOTAL dip angle 2 alpha in radians (000's convention, after
//! Jenkins), so the vertical velocity change at the joint is `two_alpha * v`.

use serde::Serialize;

/// Standard gravity, m/s2 (used only to state the British Rail formula's weight form).
pub const GRAVITY: f64 = 9.81;

/// Jenkins' P1 and P2 (000 Eq. 1; 002 Eqs. 9 and 12 without damping).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JenkinsInput {
    /// Static wheel load P0, N.
    pub p0: f64,
    /// Total dip angle 2 alpha, rad.
    pub two_alpha: f64,
    /// Vehicle speed V0, m/s.
    pub v: f64,
    /// Unsprung mass per wheel m_u, kg.
    pub mu: f64,
    /// Equivalent track mass for P2 m_t, kg.
    pub mt: f64,
    /// Equivalent track stiffness k_t, N/m.
    pub kt: f64,
    /// Equivalent track damping c_t, N s/m.
    pub ct: f64,
    /// Linearised Hertz contact stiffness K_H, N/m.
    pub kh: f64,
    /// Equivalent rail mass for P1 m_e, kg.
    pub me: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactForces {
    /// N.
    pub p1: f64,
    /// N.
    pub p2: f64,
}

/// Jenkins et al. (1974) as written in 000 Eq. (1), forces in N:
///
/// P1 = P0 + 2 alpha V sqrt(K_H m_e / (1 + m_e/m_u)),
/// P2 = P0 + 2 alpha V sqrt(m_u/(m_u + m_t)) [1 - pi c_t / (4 sqrt(k_t (m_u + m_t)))] sqrt(k_t m_u).
///
/// P1 is the velocity jump 2 alpha V times sqrt(K_H x reduced mass of m_u and m_e); P2 is the
/// spring force k_t x_max of m_u + m_t sharing the wheel's momentum, with the first-order
/// damping reduction 1 - (pi/2) zeta. (002 Eq. 9 prints sqrt(k_h m_t/(1 + m_w/m_t)), which is
/// not a reduced mass; 000's form is the physically consistent one and is used here.)
pub fn jenkins(i: &JenkinsInput) -> ImpactForces {
    let jump = i.two_alpha * i.v;
    let p1 = i.p0 + jump * (i.kh * i.me / (1.0 + i.me / i.mu)).sqrt();
    let damping = 1.0 - std::f64::consts::PI * i.ct / (4.0 * (i.kt * (i.mu + i.mt)).sqrt());
    let p2 = i.p0 + jump * (i.mu / (i.mu + i.mt)).sqrt() * damping * (i.kt * i.mu).sqrt();
    ImpactForces { p1, p2 }
}

/// British Rail joint model P1 (000 Eq. 2, after Jeffs and Tew), N:
/// P1 = P0 + 2 alpha V0 (K_t W_u / g)^(1/2), with K_t the track stiffness at the joint and W_u
/// the unsprung WEIGHT. The extracted text writes "K_t m_u / g" with K_t in kN/m; that only has
/// the units of a force when m_u is a weight (kN), so in SI with the unsprung MASS
/// `mu` (kg) the term is sqrt(K_t m_u).
///
/// `p0` N, `two_alpha` rad, `v` m/s, `kt` N/m, `mu` kg.
pub fn british_rail_p1(p0: f64, two_alpha: f64, v: f64, kt: f64, mu: f64) -> f64 {
    let unsprung_weight = mu * GRAVITY;
    p0 + two_alpha * v * (kt * unsprung_weight / GRAVITY).sqrt()
}

/// Mandal's dimensionless parameter X (000 Eq. 10):
/// X = (h M V0 / (lambda_d C_pad)) (K_pad / (4 E_rail I_rail))^(1/4).
///
/// `h` dip depth, m; `lambda_d` the dip WAVELENGTH of 000 Eq. (7), m (the dip spans
/// lambda_d/2; 000 Table 1 lists its quarter wavelength lambda_d/4 = 500 mm, so lambda_d = 2 m);
/// `m` wagon mass, kg; `v` speed, m/s; `c_pad` N s/m; `k_pad` N/m; `e` Pa; `i` m4 (vertical
/// bending of the rail). The root is the fourth root: (h/lambda_d) and M V0/C_pad (m) times
/// (K_pad/(4EI))^(1/4) (1/m) make X dimensionless.
#[allow(clippy::too_many_arguments)]
pub fn mandal_x(
    h: f64,
    lambda_d: f64,
    m: f64,
    v: f64,
    c_pad: f64,
    k_pad: f64,
    e: f64,
    i: f64,
) -> f64 {
    h * m * v / (lambda_d * c_pad) * (k_pad / (4.0 * e * i)).powf(0.25)
}

/// The intercept 000's text gives Eqs. (11) and (12) ("increased from 1.00 to 1.05 to impart a
/// conservative prediction").
pub const MANDAL_INTERCEPT_TEXT: f64 = 1.05;
/// The intercept 000's Fig. 12 fit and Table 3 rows use.
pub const MANDAL_INTERCEPT_TABLE: f64 = 1.00;

/// Mandal's impact factors (000 Eqs. 11 and 12): P1/P0 = 13 X + c, P2/P0 = 6 X + c, with the
/// intercept c = [`MANDAL_INTERCEPT_TEXT`] (1.05) or [`MANDAL_INTERCEPT_TABLE`] (1.00).
/// Dimensionless factors.
pub fn mandal_factors(x: f64, intercept: f64) -> (f64, f64) {
    (13.0 * x + intercept, 6.0 * x + intercept)
}

/// Steenbergen's step impact (002 Eqs. 2, 3, 14, 15): a rigid wheel of radius R rolling at V
/// onto a step of height u0 (u0 << R).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepImpact {
    /// Vertical wheel velocity imposed by the step, V sqrt(2 u0/R), m/s (Eq. 2).
    pub vertical_velocity: f64,
    /// Time to roll from first contact with the step edge to its top, sqrt(2 R u0)/V, s (Eq. 3).
    pub transit_time: f64,
    /// Contact compression amplitude V sqrt(2 m_w u0 / (k_h R)), m (Eq. 14).
    pub amplitude: f64,
    /// Dynamic force amplitude above the static load, V sqrt(2 u0 k_h m_w / R), N (Eq. 15).
    pub force: f64,
}

/// `v` m/s, `u0` step height m, `r` wheel radius m, `kh` contact stiffness N/m, `mw` wheel
/// mass kg. Eq. (15) is k_h times Eq. (14), and both are the vertical velocity of Eq. (2)
/// applied to the wheel mass on the contact spring (amplitude v/omega, omega = sqrt(k_h/m_w)).
pub fn steenbergen_step(v: f64, u0: f64, r: f64, kh: f64, mw: f64) -> StepImpact {
    StepImpact {
        vertical_velocity: v * (2.0 * u0 / r).sqrt(),
        transit_time: (2.0 * r * u0).sqrt() / v,
        amplitude: v * (2.0 * mw * u0 / (kh * r)).sqrt(),
        force: v * (2.0 * u0 * kh * mw / r).sqrt(),
    }
}

/// Winkler beam constant lambda = (k / (4 E I))^(1/4), 1/m (002 Eq. 19). `k` foundation modulus
/// per unit length of rail, N/m2 (a discrete support of stiffness k_p at spacing a gives
/// k = k_p/a); `e` Pa; `i` m4.
pub fn winkler_lambda(k: f64, e: f64, i: f64) -> f64 {
    (k / (4.0 * e * i)).powf(0.25)
}

/// Beam on elastic foundation under a point load P (REFERENCE.md, Hetenyi).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Boef {
    /// 1/m.
    pub lambda: f64,
    /// Deflection under the load P lambda / (2k), m.
    pub w0: f64,
    /// Bending moment under the load P / (4 lambda), N m.
    pub m0: f64,
    /// Rail-seat load P lambda a / 2 for sleeper spacing a, N (when a is given).
    pub rail_seat: Option<f64>,
}

/// `p` N, `k` N/m2, `e` Pa, `i` m4, `a` sleeper spacing m.
pub fn boef(p: f64, k: f64, e: f64, i: f64, a: Option<f64>) -> Boef {
    let lambda = winkler_lambda(k, e, i);
    Boef {
        lambda,
        w0: p * lambda / (2.0 * k),
        m0: p / (4.0 * lambda),
        rail_seat: a.map(|a| p * lambda * a / 2.0),
    }
}

/// Rail bending moment at a distance x from the load, (P/(4 lambda)) e^(-lambda x)
/// (cos lambda x - sin lambda x), N m (002 Eq. 18). `p` N, `lambda` 1/m, `x` m.
pub fn winkler_moment(p: f64, lambda: f64, x: f64) -> f64 {
    let lx = lambda * x.abs();
    p / (4.0 * lambda) * (-lx).exp() * (lx.cos() - lx.sin())
}

/// Joint-bar bending (002 Eqs. 19-23).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointBar {
    /// 1/m (Eq. 19).
    pub lambda: f64,
    /// Joint moment M_J = beta P2 / (4 lambda), N m (Eq. 20).
    pub moment: f64,
    /// Bar stress with the wheel over the joint S_J- = M_J c_J / I_J, Pa (Eq. 22).
    pub stress: f64,
    /// Bar stress with the wheel at x_rb from the joint, S_J+ = beta M_R(x_rb) c_J / I_J, Pa
    /// (Eq. 23), when x_rb is given.
    pub stress_at_x: Option<f64>,
    /// The upper bound of the joint efficiency (I_J / I_R)^(1/4) (Eq. 21).
    pub beta_max: f64,
}

/// Inputs of [`joint_bar`], SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointBarInput {
    /// Wheel load on the joint (002 uses P2), N.
    pub p2: f64,
    /// Joint efficiency beta (0.6-0.8 for a good joint, 002 section 4).
    pub beta: f64,
    /// Foundation modulus, N/m2.
    pub k: f64,
    /// Rail Young's modulus, Pa.
    pub e: f64,
    /// Rail vertical second moment of area I_R, m4.
    pub i_rail: f64,
    /// Distance of the bar's extreme fibre from its neutral axis c_J, m.
    pub c: f64,
    /// Second moment of area of the joint bars I_J, m4.
    pub i_bar: f64,
    /// Distance of the wheel from the joint for Eq. (23), m.
    pub x: Option<f64>,
}

pub fn joint_bar(j: &JointBarInput) -> JointBar {
    let lambda = winkler_lambda(j.k, j.e, j.i_rail);
    let moment = j.beta * j.p2 / (4.0 * lambda);
    JointBar {
        lambda,
        moment,
        stress: bar_stress(moment, j.c, j.i_bar),
        stress_at_x: j
            .x
            .map(|x| bar_stress(j.beta * winkler_moment(j.p2, lambda, x), j.c, j.i_bar)),
        beta_max: (j.i_bar / j.i_rail).powf(0.25),
    }
}

/// Bending stress S = M c / I, Pa (002 Eq. 22). `m` N m, `c` m, `i` m4.
pub fn bar_stress(m: f64, c: f64, i: f64) -> f64 {
    m * c / i
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> JenkinsInput {
        // The example (UK track constants m_t 245 kg, k_t 150 MN/m, c_t 55.5 kNs/m).
        JenkinsInput {
            p0: 100e3,
            two_alpha: 0.02,
            v: 27.78,
            mu: 1000.0,
            mt: 245.0,
            kt: 150e6,
            ct: 55.5e3,
            kh: 1.4e9,
            me: 60.0,
        }
    }

    #[test]
    fn jenkins_matches_hand_calculation() {
        // Hand: sqrt(1.4e9 * 60 / 1.06) = 281 505.4; 0.5556 * 281 505.4 = 156 404.4 -> P1 = 256 404 N.
        // Damping term 1 - pi 55.5e3 / (4 sqrt(150e6 * 1245)) = 1 - 0.100868 = 0.899132;
        // 0.5556 * sqrt(1000/1245) * 0.899132 * sqrt(1.5e11) = 173 399.1 -> P2 = 273 399 N.
        let f = jenkins(&example());
        assert!((f.p1 - 256_404.4).abs() < 1.0, "P1 {}", f.p1); // 6 digits of the hand value
        assert!((f.p2 - 273_399.1).abs() < 1.0, "P2 {}", f.p2);
    }

    #[test]
    fn jenkins_p2_without_damping_is_002_eq12() {
        // 002 Eq. (12): P2 = P0 + 2 alpha V sqrt(k_t m_w / (1 + m_t/m_w)).
        let mut i = example();
        i.ct = 0.0;
        let f = jenkins(&i);
        let eq12 = i.p0 + i.two_alpha * i.v * (i.kt * i.mu / (1.0 + i.mt / i.mu)).sqrt();
        assert!((f.p2 - eq12).abs() < 1e-9 * eq12); // same expression rearranged: round-off only
    }

    #[test]
    fn british_rail_is_sqrt_kt_mu() {
        // Hand: 0.5556 * sqrt(150e6 * 1000) = 0.5556 * 387 298.3 = 215 183.0 -> 315 183 N.
        let p1 = british_rail_p1(100e3, 0.02, 27.78, 150e6, 1000.0);
        assert!((p1 - 315_183.0).abs() < 1.0, "{p1}");
    }

    /// 000 Table 3 rows "Equation (11), P1" and "Equation (12), P2" for h = 0.4, 0.8, 1.2 mm
    /// at 25, 50, 75, 100 km/h.
    const TABLE3_EQ11_P1: [f64; 12] = [
        1.05, 1.11, 1.17, 1.22, 1.11, 1.22, 1.33, 1.43, 1.17, 1.33, 1.50, 1.66,
    ];
    const TABLE3_EQ12_P2: [f64; 12] = [
        1.03, 1.05, 1.08, 1.10, 1.05, 1.10, 1.15, 1.20, 1.08, 1.15, 1.22, 1.30,
    ];

    #[test]
    fn mandal_table3_uses_intercept_one() {
        // Eq. (10) makes X proportional to h V0; take its scale from the largest case
        // (h 1.2 mm, 100 km/h: P1 = 1.66 -> X = 0.66/13 with intercept 1.00) and rebuild the
        // table with the formula (X evaluated by `mandal_x` scaled from that case).
        let hv = |k: usize| {
            (
                (k / 4 + 1) as f64 * 0.4e-3,
                ((k % 4) + 1) as f64 * 25.0 / 3.6,
            )
        };
        // Any consistent parameter set: only ratios of X matter here.
        let x_of = |h: f64, v: f64| mandal_x(h, 2.0, 1e5, v, 65e3, 450e6, 210e9, 3.95e-5);
        let (h11, v11) = hv(11);
        let scale = (1.66 - MANDAL_INTERCEPT_TABLE) / 13.0 / x_of(h11, v11);
        for k in 0..12 {
            let (h, v) = hv(k);
            let x = scale * x_of(h, v);
            let (p1, p2) = mandal_factors(x, MANDAL_INTERCEPT_TABLE);
            // The table prints 2 decimals (+-0.005) and the scale carries the rounding of 1.66,
            // so rows built from one X agree within 0.005-0.01. Two entries are off by one unit
            // of the last digit against the others (P1 at h 0.8 mm, 100 km/h: 1.43 where 13X
            // gives 1.44; P2 at h 1.2 mm, 75 km/h: 1.22 where the P1 row's X gives 1.23), so the
            // tolerance is that unit, 0.01 (plus round-off).
            assert!(
                (p1 - TABLE3_EQ11_P1[k]).abs() <= 0.0101,
                "P1 case {k}: {p1}"
            );
            assert!(
                (p2 - TABLE3_EQ12_P2[k]).abs() <= 0.0101,
                "P2 case {k}: {p2}"
            );
            // The text's 1.05 misses every entry by more than rounding can explain.
            let (q1, q2) = mandal_factors(x, MANDAL_INTERCEPT_TEXT);
            assert!((q1 - TABLE3_EQ11_P1[k]).abs() > 0.035, "P1 case {k}: {q1}");
            assert!((q2 - TABLE3_EQ12_P2[k]).abs() > 0.035, "P2 case {k}: {q2}");
        }
    }

    #[test]
    fn mandal_x_hand_value() {
        // h 1.2 mm, lambda_d 2 m, M 1e5 kg, V 27.78 m/s, C 65 kNs/m, K 450 MN/m, E 210 GPa,
        // I 3.95e-5 m4: (1.2e-3 * 1e5 * 27.78 / (2 * 65e3)) = 0.0256431;
        // (450e6 / (4 * 210e9 * 3.95e-5))^(1/4) = 13.5624^(1/4) = 1.91904 -> X = 0.0492101.
        let x = mandal_x(1.2e-3, 2.0, 1e5, 27.78, 65e3, 450e6, 210e9, 3.95e-5);
        assert!((x - 0.0492101).abs() < 1e-6, "{x}"); // 6 digits of the hand value
    }

    #[test]
    fn steenbergen_hand_values() {
        // V 30 m/s, u0 1 mm, R 0.46 m, k_h 1.4 GN/m, m_w 1000 kg:
        // 30 sqrt(2e-3/0.46) = 1.978141 m/s; sqrt(2*0.46*1e-3)/30 = 1.011050 ms;
        // 30 sqrt(2e3 * 1e-3 / (1.4e9 * 0.46)) = 1.671835 mm; 30 sqrt(2e-3 * 1.4e12 / 0.46) = 2.340568 MN.
        let s = steenbergen_step(30.0, 1e-3, 0.46, 1.4e9, 1000.0);
        assert!((s.vertical_velocity - 1.978141).abs() < 1e-6);
        assert!((s.transit_time - 1.011050e-3).abs() < 1e-9);
        assert!((s.amplitude - 1.671835e-3).abs() < 1e-9);
        assert!((s.force - 2.340568e6).abs() < 1.0);
        // Internal consistency: force = k_h amplitude = velocity sqrt(k_h m_w).
        assert!((s.force - 1.4e9 * s.amplitude).abs() < 1e-9 * s.force);
        assert!(
            (s.force - s.vertical_velocity * (1.4e9f64 * 1000.0).sqrt()).abs() < 1e-9 * s.force
        );
    }

    #[test]
    fn boef_hand_values() {
        // 60E1 (I 3038 cm4), pads 100 MN/m at 0.6 m -> k = 166.67 MN/m2, E 210 GPa, P 100 kN:
        // lambda = (1.6667e8 / (4 * 2.1e11 * 3.038e-5))^(1/4) = 1.598621 1/m;
        // w0 = 1e5 * 1.598621 / 3.3333e8 = 0.479586 mm; M0 = 1e5 / 6.394483 = 15 638.48 N m;
        // rail seat 1e5 * 1.598621 * 0.6 / 2 = 47 958.6 N.
        let b = boef(100e3, 100e6 / 0.6, 210e9, 3038e-8, Some(0.6));
        assert!((b.lambda - 1.598621).abs() < 1e-6);
        assert!((b.w0 - 0.479586e-3).abs() < 1e-9);
        assert!((b.m0 - 15_638.48).abs() < 0.01);
        assert!((b.rail_seat.unwrap() - 47_958.6).abs() < 0.1);
        // The moment curve starts at M0 and first crosses zero at lambda x = pi/4.
        assert!((winkler_moment(100e3, b.lambda, 0.0) - b.m0).abs() < 1e-9 * b.m0);
        let x0 = std::f64::consts::FRAC_PI_4 / b.lambda;
        assert!(winkler_moment(100e3, b.lambda, x0).abs() < 1e-9 * b.m0);
    }

    #[test]
    fn joint_bar_hand_values() {
        // P2 150 kN, beta 0.7, same track as boef_hand_values (lambda 1.598621):
        // M_J = 0.7 * 1.5e5 / 6.394483 = 16 420.41 N m; c 0.05 m, I_J 4e-6 m4 ->
        // S = 16 420.41 * 0.05 / 4e-6 = 205.255 MPa; beta_max = (4e-6/3.038e-5)^(1/4) = 0.602377.
        let j = joint_bar(&JointBarInput {
            p2: 150e3,
            beta: 0.7,
            k: 100e6 / 0.6,
            e: 210e9,
            i_rail: 3038e-8,
            c: 0.05,
            i_bar: 4e-6,
            x: Some(0.0),
        });
        assert!((j.moment - 16_420.41).abs() < 0.01);
        assert!((j.stress - 205.255e6).abs() < 1e3);
        assert!((j.beta_max - 0.602377).abs() < 1e-6);
        // Eq. (23) at x = 0 is Eq. (22).
        assert!((j.stress_at_x.unwrap() - j.stress).abs() < 1e-9 * j.stress);
    }
}
