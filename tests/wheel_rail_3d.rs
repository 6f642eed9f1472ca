//! The 3D wheel-rail contact, kernel and deck.
//!
//! Kernel: element-passing ripple (IRJ3D.md §5.1): a wheel rolled (prescribed motion, no
//! dynamics) at a constant approach over a rail top bent to a smooth curve, with the rail
//! top interpolated by the C0 face shape functions (`Linear`) and by the C1 Hermite scheme,
//! at 8 mm and 150 mm element length. The wheel centre follows the offset curve of the exact
//! rail-top curve at distance R - delta0, so the exact approach is delta0 everywhere; any
//! variation of the computed approach is the interpolation's. Run with `--nocapture` to see
//! the table.
//!
//! Deck (through `railfe::run`, decks written here): a rigid R3D4 wheel (a cylinder of 72
//! facets around, the reference node on the axle at the tape circle) on a short C3D8R rail
//! block with a crowned top (R 300 mm) on a fixed base, `*Surface Behavior,
//! pressure-overclosure=HERTZ`: the static Hertz approach, a cosine dip against the lumped
//! mass-Hertz system (IRJ3D.md §7.2 V7), the ripple of smooth rolling with both schemes, and
//! the errors of a wheel that is not a body of revolution and of an unstructured rail top.

mod common;
use common::*;

use railfe::contact::hertz;
use railfe::contact::rail_surface::{RailTopGrid, SurfaceScheme};
use railfe::contact::wheel_rail_3d::{
    evaluate, ContactSearch, RailProfile, Tread, Wheel, WheelPose, WheelRailLaw, WheelRailState,
};

/// Xiao's wheel and static wheel load (IRJ3D.md §1.4).
const R: f64 = 0.42;
const P: f64 = 121.3e3;
/// Rail curvature under the wheel, M / EI = 23 kN m / 9.43 MN m^2 (IRJ3D.md §5.1).
const KAPPA: f64 = 23e3 / 9.43e6;
/// Curvature gradient under the wheel: the shear jump of a beam under a point load,
/// P / (2 EI) (Winkler beam, REFERENCE.md), with EI = 9.43 MN m^2.
const KAPPA_GRADIENT: f64 = P / (2.0 * 9.43e6);
const TOP: f64 = 0.7;
const Z0: f64 = 21.6;
const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A rail-top curve y(z) - TOP and its slope.
type Curve = dyn Fn(f64) -> (f64, f64);

struct Roll {
    /// Peak-to-peak variation of the approach (m) and of the force over P.
    ripple: f64,
    force_ripple: f64,
    delta0: f64,
}

/// Rolls the wheel over the two cells either side of Z0 (a node) on a rail top of element
/// length h whose nodes lie on `curve`, sampling every cell at its nodes, its middle, the
/// Hermite error's extremes u* = (3 - sqrt 3) / 6 and 1 - u*, and 60 more points.
fn roll(h: f64, curve: &Curve, scheme: SurfaceScheme) -> Roll {
    let c_h = hertz::zhai_constant(R);
    let delta0 = (P / c_h).powf(2.0 / 3.0);
    // Crowned head (R 300 mm), node column at the crown top x = 0 (the contact's column).
    let xs: Vec<f64> = (0..5).map(|i| -0.016 + 0.008 * i as f64).collect();
    let rows = 9;
    let mut x0 = Vec::new();
    let mut u = Vec::new();
    for j in 0..rows {
        let z = Z0 + h * (j as f64 - 4.0);
        for &x in &xs {
            let crown = x * x / (0.3 + (0.09 - x * x).sqrt());
            x0.push([x, TOP - crown, z]);
            u.push([0.0, curve(z).0, 0.0]);
        }
    }
    let grid = RailTopGrid::new((0..x0.len()).collect(), xs.len(), &x0, &[], scheme).unwrap();
    let wheel = Wheel::new(
        Tread::Cylinder { radius: R },
        [1.0, 0.0, 0.0],
        [-0.07, 0.07],
    )
    .unwrap();
    // The exact minimiser on the deformed top: these closed forms are the geometry of the
    // offset curve (the default REFERENCE search measures at the point under the centre
    // instead; on this bent rail that differs by R slope^2 / 2 at the cell edges: 0.1 nm at
    // 8 mm, 30 nm at 0.15 m).
    let law = WheelRailLaw {
        c_h,
        mu: 0.0,
        window: [0.0; 2],
        search: ContactSearch::Deformed,
    };
    let zero = vec![[0.0; 3]; x0.len()];
    let u_star = (3.0 - 3f64.sqrt()) / 6.0;
    let mut params: Vec<f64> = vec![0.0, 0.5, u_star, 1.0 - u_star, 1.0];
    params.extend((1..=60).map(|i| i as f64 / 61.0));
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut f_lo, mut f_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for cell in [-1.0, 0.0] {
        for &t in &params {
            let z = Z0 + h * (cell + t);
            let (y, s) = curve(z);
            // Offset curve: the point on the rail top plus (R - delta0) along its normal.
            let k = (1.0 + s * s).sqrt();
            let centre = [0.0, TOP + y + (R - delta0) / k, z - (R - delta0) * s / k];
            let pose = WheelPose {
                centre,
                rotation: IDENTITY,
                centre_increment: [0.0; 3],
                rotation_increment: [0.0; 3],
            };
            let res = evaluate(
                &grid,
                &wheel,
                &pose,
                &WheelRailState::default(),
                &law,
                &RailProfile::FLAT,
                &x0,
                &u,
                &zero,
            );
            assert!(res.cfn > 0.0, "h {h}, z {z}: no contact");
            lo = lo.min(res.delta);
            hi = hi.max(res.delta);
            f_lo = f_lo.min(res.cfn);
            f_hi = f_hi.max(res.cfn);
        }
    }
    Roll {
        ripple: hi - lo,
        force_ripple: (f_hi - f_lo) / P,
        delta0,
    }
}

/// Rail top sagging on a circular arc of curvature KAPPA with its lowest point at Z0
/// (written without cancellation: rho - sqrt(rho^2 - d^2) = d^2 / (rho + sqrt(...))).
fn arc(z: f64) -> (f64, f64) {
    let rho = 1.0 / KAPPA;
    let d = z - Z0;
    let root = (rho * rho - d * d).sqrt();
    (d * d / (rho + root), d / root)
}

/// Rail top on a cubic: curvature KAPPA at Z0 growing by KAPPA_GRADIENT per metre.
fn cubic(z: f64) -> (f64, f64) {
    let d = z - Z0;
    (
        KAPPA * d * d / 2.0 + KAPPA_GRADIENT * d * d * d / 6.0,
        KAPPA * d + KAPPA_GRADIENT * d * d / 2.0,
    )
}

#[test]
fn the_c1_rail_top_removes_the_element_passing_ripple() {
    println!("shape  h (mm)  scheme    approach ripple (m)  force ripple / P   closed form (m)");
    for h in [0.008, 0.15] {
        // Arc, Linear: the wheel sees the chords. Exact: centre at D = rho - R + delta0 from
        // the arc's centre, chords subtending theta = 2 asin(L / (2 rho)) (L the chord):
        // approach delta0 + rho (1 - cos(theta/2)) on a chord's bisector, delta0 + (R -
        // delta0)(1 - cos(theta/2)) over a node (touching both chords), so the ripple is
        // D (1 - cos(theta/2)) = 2 D sin^2(theta/4) ~ kappa h^2 / 8. Tolerance 1e-5 relative:
        // the ripple is 2e-8 m at 8 mm and the approach is computed from coordinates of
        // order 1 (rounding 1e-16 m, 5e-9 relative) and the two chords either side of Z0
        // differ in length by (h kappa)^2 (1e-12).
        let rho = 1.0 / KAPPA;
        let chord = (h * h + (arc(Z0 + h).0 - arc(Z0).0).powi(2)).sqrt();
        let theta = 2.0 * (chord / (2.0 * rho)).asin();
        let lin = roll(h, &arc, SurfaceScheme::Linear);
        let d = rho - R + lin.delta0;
        let closed = 2.0 * d * (theta / 4.0).sin().powi(2);
        row("arc", h, "linear", &lin, closed);
        assert!(
            ((lin.ripple - closed) / closed).abs() < 1e-5,
            "{} vs {closed}",
            lin.ripple
        );
        // The brief's estimate kappa h^2 / 8 (7.0 um at 0.15 m, 0.02 um at 8 mm), to the
        // wheel's share R kappa = 1e-3 of D.
        assert!((lin.ripple / (KAPPA * h * h / 8.0) - 1.0).abs() < 1.1e-3);
        // Arc, Hermite: three-point tangents are exact for the parabola, so only the arc's
        // quartic term d^4 / (8 rho^3) is in error, by about h^3 |y'''| / 6 (y''' = 3 d /
        // rho^3 at d <= h): 1e-11 m at 0.15 m, 1e-19 at 8 mm. Bound: 1e-4 of the Linear ripple
        // (and rounding, 1e-15 m, at 8 mm).
        let her = roll(h, &arc, SurfaceScheme::Hermite);
        row("arc", h, "hermite", &her, 0.0);
        assert!(her.ripple < 1e-4 * lin.ripple + 1e-15, "{}", her.ripple);

        // Cubic, Hermite: the three-point tangent of a cubic is off by h^2 y''' / 6 exactly,
        // so the interpolant is off by (h^3 y''' / 6) u (1 - u)(1 - 2u) in every cell, whose
        // peak-to-peak is sqrt(3) h^3 y''' / 54 (extremes at u* and 1 - u*, sampled). The
        // approach follows the height error to (slope^2 ~ 1e-7) and to the second order in
        // the error's slope: 1e-4 relative allowed (rounding 1e-16 m is 1e-6 of the 1.6e-10 m
        // at 8 mm).
        let her = roll(h, &cubic, SurfaceScheme::Hermite);
        let closed = 3f64.sqrt() * h * h * h * KAPPA_GRADIENT / 54.0;
        row("cubic", h, "hermite", &her, closed);
        assert!(
            ((her.ripple - closed) / closed).abs() < 1e-4,
            "{} vs {closed}",
            her.ripple
        );
        // Cubic, Linear: chords again, kappa(z) h^2 / 8 with kappa varying by KAPPA_GRADIENT
        // h over a cell (58 % at 0.15 m): reported, and far above the Hermite figure.
        let lin = roll(h, &cubic, SurfaceScheme::Linear);
        row("cubic", h, "linear", &lin, KAPPA * h * h / 8.0);
        assert!(
            her.ripple < 0.2 * lin.ripple,
            "{} vs {}",
            her.ripple,
            lin.ripple
        );
    }
}

fn row(shape: &str, h: f64, scheme: &str, r: &Roll, closed: f64) {
    println!(
        "{shape:6} {:6.0}  {scheme:8}  {:18.3e}  {:16.3e}  {:14.3e}",
        h * 1e3,
        r.ripple,
        r.force_ripple,
        closed
    );
}

// ---------- decks ----------

/// Xiao's wheel load (IRJ3D.md §1.6 V4: 121.3 kN per wheel).
const LOAD: f64 = 121.3e3;
const G: f64 = 9.81;
/// The wheel's reference node label.
const HUB: u64 = 90000;
/// Tread: 72 facets around, 70 mm wide (two rings at x = +-35 mm).
const AROUND: usize = 72;
const HALF_WIDTH: f64 = 0.035;
/// Rail-head crown radius (60E1's R 300 mm top arc).
const CROWN: f64 = 0.3;
const MU_STATIC: f64 = 0.3;

/// A C3D8R block standing for the rail: `cols` elements of `hx` across (x centred on 0),
/// `layers` through `depth` (base fixed), `rows` of `hz` along z from 0; its top crowned
/// (R 300 mm about x = 0, top at y = TOP).
#[derive(Clone, Copy)]
struct RailBlock {
    cols: usize,
    hx: f64,
    layers: usize,
    depth: f64,
    rows: usize,
    hz: f64,
    /// Young's modulus and density (the steel's, or scaled for a stiff rail).
    young: f64,
    density: f64,
    /// Mass-proportional damping alpha (1/s).
    alpha: f64,
}

impl RailBlock {
    fn node(&self, i: usize, j: usize, k: usize) -> usize {
        1 + i + (self.cols + 1) * (j + (self.layers + 1) * k)
    }

    fn crown_drop(x: f64) -> f64 {
        x * x / (CROWN + (CROWN * CROWN - x * x).sqrt())
    }

    fn deck(&self) -> String {
        let mut d = String::from("*Node\n");
        for k in 0..=self.rows {
            for j in 0..=self.layers {
                for i in 0..=self.cols {
                    let x = self.hx * (i as f64 - 0.5 * self.cols as f64);
                    let top = TOP - Self::crown_drop(x);
                    let bottom = TOP - self.depth;
                    let y = bottom + (top - bottom) * j as f64 / self.layers as f64;
                    let z = self.hz * k as f64;
                    d += &format!("{}, {x:.17e}, {y:.17e}, {z:.17e}\n", self.node(i, j, k));
                }
            }
        }
        d += "*Element, type=C3D8R, elset=RAIL\n";
        let mut top = Vec::new();
        let mut e = 1;
        for k in 0..self.rows {
            for j in 0..self.layers {
                for i in 0..self.cols {
                    let c = [
                        self.node(i, j, k),
                        self.node(i + 1, j, k),
                        self.node(i + 1, j + 1, k),
                        self.node(i, j + 1, k),
                        self.node(i, j, k + 1),
                        self.node(i + 1, j, k + 1),
                        self.node(i + 1, j + 1, k + 1),
                        self.node(i, j + 1, k + 1),
                    ];
                    d += &format!("{e}, {}\n", c.map(|n| n.to_string()).join(", "));
                    if j + 1 == self.layers {
                        top.push(e);
                    }
                    e += 1;
                }
            }
        }
        d += "*Elset, elset=TOPEL\n";
        for chunk in top.chunks(16) {
            d += &format!(
                "{}\n",
                chunk
                    .iter()
                    .map(|e| e.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        d += "*Nset, nset=BASE\n";
        let base: Vec<String> = (0..=self.rows)
            .flat_map(|k| (0..=self.cols).map(move |i| (i, k)))
            .map(|(i, k)| self.node(i, 0, k).to_string())
            .collect();
        for chunk in base.chunks(16) {
            d += &format!("{}\n", chunk.join(", "));
        }
        d += &format!(
            "*Solid Section, elset=RAIL, material=RAILSTEEL\n\
             *Material, name=RAILSTEEL\n*Density\n{:e}\n*Elastic\n{:e}, 0.3\n",
            self.density, self.young
        );
        if self.alpha > 0.0 {
            d += &format!("*Damping, alpha={:e}\n", self.alpha);
        }
        d += "*Surface, type=ELEMENT, name=HEAD\nTOPEL, S5\n";
        d
    }
}

/// The wheel: a rigid R3D4 cylinder of radius R about an axle along x through its
/// reference node HUB at (0, TOP + R + lift, z), touching the crown top when lift = 0;
/// `radii(s)` gives each ring's radius (R for a cylinder), `stretch` scales the tread's y
/// extent (1: round).
fn wheel_deck(z: f64, lift: f64, mass: f64, radii: &dyn Fn(f64) -> f64, stretch: f64) -> String {
    let c = [0.0, TOP + R + lift, z];
    let mut d = format!(
        "*Node\n{HUB}, {:.17e}, {:.17e}, {:.17e}\n",
        c[0], c[1], c[2]
    );
    let rings = [-HALF_WIDTH, HALF_WIDTH];
    for (ring, &s) in rings.iter().enumerate() {
        let r = radii(s);
        for i in 0..AROUND {
            let a = 2.0 * std::f64::consts::PI * i as f64 / AROUND as f64;
            // Angle 0 straight down: the bottom node is the touching point.
            let (y, zz) = (c[1] - stretch * r * a.cos(), c[2] + r * a.sin());
            d += &format!(
                "{}, {:.17e}, {y:.17e}, {zz:.17e}\n",
                HUB + 1 + (ring * AROUND + i) as u64,
                c[0] + s
            );
        }
    }
    d += "*Element, type=R3D4, elset=TREADEL\n";
    for i in 0..AROUND {
        let n = |ring: usize, k: usize| HUB + 1 + (ring * AROUND + k % AROUND) as u64;
        d += &format!(
            "{}, {}, {}, {}, {}\n",
            HUB + 1 + i as u64,
            n(0, i),
            n(0, i + 1),
            n(1, i + 1),
            n(1, i)
        );
    }
    // Rotary inertia of a 0.42 m disc of the mass (m R^2 / 2 about the axle, half across).
    let j = 0.5 * mass * R * R;
    d += &format!(
        "*Element, type=MASS, elset=WM\n{}, {HUB}\n*Mass, elset=WM\n{mass:e}\n\
         *Element, type=ROTARYI, elset=WI\n{}, {HUB}\n*Rotary Inertia, elset=WI\n{j:e}, {:e}, {:e}\n\
         *Nset, nset=WHEEL\n{HUB}\n*Rigid Body, ref node=WHEEL, elset=TREADEL\n\
         *Surface, type=ELEMENT, name=TREAD\nTREADEL, SPOS\n",
        HUB + 1000,
        HUB + 1001,
        0.5 * j,
        0.5 * j
    );
    d
}

/// The pair: HERTZ with Zhai's constant for R (`wheel radius=`), `surface` the rail-surface
/// parameter text (", rail surface=LINEAR" or ""), friction `mu`.
fn pair_deck(surface: &str, mu: f64) -> String {
    let friction = if mu > 0.0 {
        format!("*Friction\n{mu}\n")
    } else {
        String::new()
    };
    format!(
        "*Surface Interaction, name=WRI\n{friction}\
         *Surface Behavior, pressure-overclosure=HERTZ, wheel radius={R}{surface}\n\
         *Contact Pair, interaction=WRI, mechanical constraint=PENALTY, cpset=WR\nTREAD, HEAD\n"
    )
}

fn cylinder(_s: f64) -> f64 {
    R
}

/// Zhai's Hertz constant for R (what `wheel radius=` gives).
fn c_h() -> f64 {
    hertz::zhai_constant(R)
}

struct History {
    t: Vec<f64>,
    cfn: Vec<f64>,
    cfs: Vec<f64>,
    cpress: Vec<f64>,
    uy: Vec<f64>,
    vy: Vec<f64>,
    energy_error: f64,
    wall: f64,
}

fn run_wheel(name: &str, deck: &str, threads: usize) -> History {
    let dir = out_dir(name);
    let start = std::time::Instant::now();
    let out = run_deck(deck, &dir, "wheel", threads);
    let wall = start.elapsed().as_secs_f64();
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    History {
        t: h.time(),
        cfn: h.column("CFN:WR"),
        cfs: h.column("CFS:WR"),
        cpress: h.column("CPRESS:WR"),
        uy: h.column(&format!("U2:N{HUB}")),
        vy: h.column(&format!("V2:N{HUB}")),
        energy_error: out.summary.max_energy_error,
        wall,
    }
}

// ---------- static ----------

#[test]
fn a_wheel_resting_under_gravity_settles_at_the_hertz_approach() {
    // A rigid wheel of mass M = P / g (121.3 kN, Xiao's wheel load) on a 0.2 m steel block
    // (8 mm elements, 4 layers over 40 mm, base fixed), gravity ramped by a smooth step over
    // 10 ms, a vertical dashpot of 2 sqrt(k_H M) (critical at the full load's Hertz tangent
    // k_H = 1.5 P / delta0) from the hub to a fixed node 1 m above, and mass-proportional
    // damping on the rail; friction 0.3 (the wheel held in x, z and rotation: no slip).
    let mass = LOAD / G;
    let delta0 = (LOAD / c_h()).powf(2.0 / 3.0);
    let k_h = 1.5 * LOAD / delta0;
    let c = 2.0 * (k_h * mass).sqrt();
    let rail = RailBlock {
        cols: 8,
        hx: 0.008,
        layers: 4,
        depth: 0.04,
        rows: 25,
        hz: 0.008,
        young: 2.1e11,
        density: 7850.0,
        alpha: 2000.0,
    };
    let zc = 0.1 + 0.5 * rail.hz; // mid-cell: the load shared by two rows
    let t_end = 0.06;
    let mut d = String::from("*Heading\n3D wheel at rest\n");
    d += &rail.deck();
    d += &wheel_deck(zc, 0.0, mass, &cylinder, 1.0);
    d += &format!(
        "*Node\n{}, 0., {:.17e}, {zc:.17e}\n*Nset, nset=SKY\n{}\n\
         *Element, type=DASHPOTA, elset=DAMPER\n{}, {HUB}, {}\n*Dashpot, elset=DAMPER\n{c:e}\n",
        HUB + 2000,
        TOP + R + 1.0,
        HUB + 2000,
        HUB + 2002,
        HUB + 2000
    );
    d += &pair_deck("", MU_STATIC);
    d += &format!(
        "*Boundary\nBASE, 1, 3\nSKY, 1, 3\nWHEEL, 1, 1\nWHEEL, 3, 6\n\
         *Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 0.01, 1\n\
         *Step, name=settle\n*Dynamic, Explicit\n, {t_end}\n\
         *Dload, amplitude=RAMP\nWM, GRAV, {G}, 0., -1., 0.\n\
         *Output, history, frequency=20\n*Node Output, nset=WHEEL\nU2, V2\n\
         *Contact Output, cpset=WR\nCFN, CFS, CPRESS\n*Energy Output\n*End Step\n"
    );
    let h = run_wheel("wr3d_static", &d, 2);
    let n = h.t.len() - 1;
    let (cfn, vy) = (h.cfn[n], h.vy[n]);
    // The kernel's approach from its outputs: CPRESS = CFN / (pi R delta).
    let delta = cfn / (std::f64::consts::PI * R * h.cpress[n]);
    let rail = -h.uy[n] - delta;
    println!(
        "static: CFN {cfn:.1} N (M g {LOAD}), approach {:.3} um (Hertz {:.3} um), rail \
         deflection {:.3} um, residual velocity {vy:.2e} m/s (dashpot {:.1} N), CFS {:.3e} N, \
         energy error {:.2e}, wall {:.1} s",
        delta * 1e6,
        delta0 * 1e6,
        rail * 1e6,
        -c * vy,
        h.cfs[n],
        h.energy_error,
        h.wall
    );
    // Equilibrium: CFN = M g less the dashpot's c v (the residual motion, 1e-6 m/s: ~10 N,
    // 1e-4 of the load) within 1 %; the approach is the Hertz law's for that force,
    // (CFN / C_H)^(2/3), and so (M g / C_H)^(2/3) within 2 % (2/3 of the force's 1 %, plus
    // the rail's deflection, which the approach measures from and so leaves out).
    assert!((cfn / LOAD - 1.0).abs() < 0.01, "{cfn}");
    assert!((delta / delta0 - 1.0).abs() < 0.02, "{delta} vs {delta0}");
    assert!((cfn - c * vy - LOAD).abs() < 1e-3 * LOAD, "{cfn} {vy}");
    // Held in x and z, the wheel's friction only takes up the rail top's Poisson spread:
    // far below mu N. The energy balance closes (dashpot, damping and contact included).
    assert!(h.cfs[n] < 0.01 * MU_STATIC * cfn, "{}", h.cfs[n]);
    assert!(h.energy_error < 1e-3, "{}", h.energy_error);
}

// ---------- the cosine dip against the lumped model (V7) ----------

/// Xiao's wheel mass (IRJ3D.md §1.8: 628.5 kg) and 60 km/h.
const WHEEL_MASS: f64 = 628.5;
const SPEED: f64 = 60.0 / 3.6;

/// ABAQUS's SMOOTH STEP from 0 to 1 over [0, t1].
fn smooth_step(t: f64, t1: f64) -> f64 {
    let x = (t / t1).clamp(0.0, 1.0);
    x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
}

/// The lumped system: a wheel mass pressed by P (ramped over `ramp`) on the Hertz spring
/// over a rigid rail whose top follows `profile(z)` (negative below nominal), with a
/// vertical dashpot `damper` to a frame moving with it, the wheel at z0 + V t:
/// m y'' = -P a(t) - c y' + C_H max(-y + r(z), 0)^1.5, from rest touching, y = r(z0).
/// RK4 with step h; the contact force at the times `at`, linearly between steps.
fn lumped_force(
    profile: &dyn Fn(f64) -> f64,
    z0: f64,
    ramp: f64,
    damper: f64,
    at: &[f64],
    h: f64,
) -> Vec<f64> {
    let ch = c_h();
    let force = |y: f64, t: f64| ch * (-y + profile(z0 + SPEED * t)).max(0.0).powf(1.5);
    let rate = |s: [f64; 2], t: f64| {
        [
            s[1],
            (-LOAD * smooth_step(t, ramp) - damper * s[1] + force(s[0], t)) / WHEEL_MASS,
        ]
    };
    let mut out = Vec::with_capacity(at.len());
    // At rest touching the (dipped) rail top.
    let (mut s, mut t) = ([profile(z0), 0.0], 0.0);
    let mut f_prev = force(s[0], t);
    for &ta in at {
        while t + h <= ta {
            let k1 = rate(s, t);
            let k2 = rate(
                [s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]],
                t + 0.5 * h,
            );
            let k3 = rate(
                [s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]],
                t + 0.5 * h,
            );
            let k4 = rate([s[0] + h * k3[0], s[1] + h * k3[1]], t + h);
            for i in 0..2 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += h;
            f_prev = force(s[0], t);
        }
        // The next step's force for the interpolation (without advancing).
        let k1 = rate(s, t);
        let k2 = rate(
            [s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]],
            t + 0.5 * h,
        );
        let k3 = rate(
            [s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]],
            t + 0.5 * h,
        );
        let k4 = rate([s[0] + h * k3[0], s[1] + h * k3[1]], t + h);
        let y1 = s[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
        let f_next = force(y1, t + h);
        out.push(f_prev + (f_next - f_prev) * (ta - t) / h);
    }
    out
}

/// A wheel rolling at SPEED (no spin, frictionless) pressed by LOAD ramped over `ramp`,
/// with a vertical dashpot `damper` to a node moving along with it, on `rail`, with
/// `irregularity` deck lines; history every `every` seconds.
#[allow(clippy::too_many_arguments)]
fn rolling_deck(
    rail: &RailBlock,
    z0: f64,
    lift: f64,
    ramp: f64,
    damper: f64,
    t_end: f64,
    surface: &str,
    irregularity: &str,
    every: f64,
) -> String {
    let mut d = String::from("*Heading\n3D wheel rolling\n");
    d += &rail.deck();
    d += &wheel_deck(z0, lift, WHEEL_MASS, &cylinder, 1.0);
    // The dashpot's far end 1 m above the hub, moving along with it (a vertical line; its
    // motion is prescribed, the mass only satisfies the mass check).
    d += &format!(
        "*Node\n{sky}, 0., {:.17e}, {z0:.17e}\n*Nset, nset=SKY\n{sky}\n\
         *Element, type=DASHPOTA, elset=DAMPER\n{}, {HUB}, {sky}\n*Dashpot, elset=DAMPER\n{damper:e}\n\
         *Element, type=MASS, elset=SKYM\n{}, {sky}\n*Mass, elset=SKYM\n1.\n",
        TOP + R + lift + 1.0,
        HUB + 2002,
        HUB + 2003,
        sky = HUB + 2000,
    );
    d += &pair_deck(surface, 0.0);
    d += irregularity;
    d += &format!(
        "*Boundary\nBASE, 1, 3\nWHEEL, 1, 1\nWHEEL, 4, 6\n\
         SKY, 1, 2\n*Initial Conditions, type=VELOCITY\nWHEEL, 3, {SPEED:e}\nSKY, 3, {SPEED:e}\n\
         *Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, {ramp:e}, 1\n\
         *Step, name=roll\n*Dynamic, Explicit\n, {t_end:e}\n\
         *Boundary, type=VELOCITY\nWHEEL, 3, 3, {SPEED:e}\nSKY, 3, 3, {SPEED:e}\n\
         *Cload, amplitude=RAMP\nWHEEL, 2, -{LOAD:e}\n\
         *Output, history, time interval={every:e}\n*Node Output, nset=WHEEL\nU2, V2\n\
         *Contact Output, cpset=WR\nCFN, CFS, CPRESS\n*Energy Output\n*End Step\n"
    );
    d
}

#[test]
fn a_cosine_dip_gives_the_force_of_the_lumped_mass_hertz_system() {
    // IRJ3D.md §7.2 V7 with the brief's dip (d = 0.9 mm over l = 0.35 m at 60 km/h, its
    // §1.8 table), the wheel of §1.8 (628.5 kg) pressed by its static load 121.3 kN (a
    // constant force: the sprung mass on a soft suspension), on a rail 100 times as stiff
    // and as heavy as steel (the same wave speeds, so the same increment) on a rigid base.
    // The dip is `type=JOINT` (Mandal's V, its cusp at the centre: the P1 impact).
    let rail = RailBlock {
        cols: 6,
        hx: 0.008,
        layers: 2,
        depth: 0.04,
        rows: 56,
        hz: 0.008,
        young: 100.0 * 2.1e11,
        density: 100.0 * 7850.0,
        alpha: 0.0,
    };
    let (depth, length, centre) = (0.43e-3, 1.0, 0.25);
    let (z0, ramp) = (centre - 0.2, 0.004);
    let damper = damper();
    let t_end = 0.35 / SPEED;
    let joint = format!("*Rail Irregularity, type=JOINT, pair=WR\n{depth}, {length}, {centre}\n");
    let profile = |z: f64| railfe::contact::irregularity::joint(z, depth, length, centre);
    let d = rolling_deck(
        &rail,
        z0,
        profile(z0),
        ramp,
        damper,
        t_end,
        "",
        &joint,
        2e-5,
    );
    let h = run_wheel("wr3d_dip", &d, 2);
    let lumped = lumped_force(&profile, z0, ramp, damper, &h.t, 1e-6);
    let t_dip = (centre - 0.05 - z0) / SPEED;
    let (mut peak_fe, mut peak_lumped, mut worst) = (0.0_f64, 0.0_f64, 0.0_f64);
    for ((&t, &fe), &lm) in h.t.iter().zip(&h.cfn).zip(&lumped) {
        if t >= t_dip {
            peak_fe = peak_fe.max(fe);
            peak_lumped = peak_lumped.max(lm);
            worst = worst.max((fe - lm).abs());
        }
    }
    // The rail's own compliance under load, before the compared window: the wheel's drop
    // minus the kernel's approach (delta = CFN / (pi R CPRESS)) and the dip there.
    let i0 = h.t.iter().position(|&t| t >= 0.9 * t_dip).unwrap();
    let delta = h.cfn[i0] / (std::f64::consts::PI * R * h.cpress[i0]);
    // w = -y - delta + r(z): y the hub's rise from touching the nominal top.
    let z_i0 = z0 + SPEED * h.t[i0];
    let rail_deflection = -h.uy[i0] - delta + profile(z_i0) - profile(z0);
    println!(
        "dip: peak CFN {:.1} kN (lumped {:.1} kN), largest difference {:.2} kN, rail \
         deflection {:.3} um at {:.1} kN (k_rail {:.3e} N/m), energy error {:.2e}, wall {:.1} s",
        peak_fe / 1e3,
        peak_lumped / 1e3,
        worst / 1e3,
        rail_deflection * 1e6,
        h.cfn[i0] / 1e3,
        h.cfn[i0] / rail_deflection,
        h.energy_error,
        h.wall
    );
    // The FE rail adds its compliance c_rail in series with the Hertz spring: the contact
    // stiffness at the peak, k_H = 1.5 F / delta (1.9 GN/m at 160 kN), falls by k_H c_rail
    // (2 % here), the dynamic part of the force by about half that, and the wheel's mode
    // shifts by as much, which a few periods after the cusp turns into a phase lag. With
    // the rail's inertia and the Hermite top of a deforming rail, 3 % of the peak (the
    // brief's V7 tolerance) holds the peak and every sample of the history after the dip's
    // start; the rail's own share is printed (k_rail).
    let k_h = 1.5 * peak_lumped / (peak_lumped / c_h()).powf(2.0 / 3.0);
    assert!(k_h * rail_deflection / h.cfn[i0] < 0.03);
    assert!(
        (peak_fe / peak_lumped - 1.0).abs() < 0.03,
        "{peak_fe} vs {peak_lumped}"
    );
    assert!(worst < 0.03 * peak_lumped, "{worst} of {peak_lumped}");
    // The dip's dynamics is there: the peak about 37 % above the static load (IRJ3D.md §1.8's
    // 2-DOF gives 123.4 kN for this dip on a real track; a rigid one is harsher).
    assert!(peak_lumped > 1.2 * LOAD, "{peak_lumped}");
    assert!(h.energy_error < 1e-3, "{}", h.energy_error);
}

// ---------- smooth rolling: the element-passing ripple ----------

struct Ripple {
    /// Amplitudes at V / h and 2 V / h over P.
    first: f64,
    second: f64,
    /// The rail's deflection under the wheel over the contact force (m/N).
    compliance: f64,
    cfn: Vec<f64>,
}

/// The plain rail at 60 km/h: its ripple over 16 cells after the start transient.
fn roll_plain(name: &str, stiffness: f64, surface: &str, threads: usize) -> Ripple {
    let rail = RailBlock {
        cols: 6,
        hx: 0.008,
        layers: 2,
        depth: 0.04,
        rows: 40,
        hz: 0.008,
        young: stiffness * 2.1e11,
        density: stiffness * 7850.0,
        alpha: 0.0,
    };
    let (z0, ramp) = (0.04 + 0.5 * rail.hz, 0.004);
    let f_pass = SPEED / rail.hz;
    let (a, b) = (0.009, 0.009 + 16.0 / f_pass);
    let d = rolling_deck(&rail, z0, 0.0, ramp, damper(), b + 1e-4, surface, "", 5e-6);
    let dir = out_dir(name);
    let out = run_deck(&d, &dir, "wheel", threads);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    let (t, cfn) = (h.time(), h.column("CFN:WR"));
    let (uy, cpress) = (h.column(&format!("U2:N{HUB}")), h.column("CPRESS:WR"));
    // Mean over the window of the rail's deflection w = -y - delta (delta from CPRESS).
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= a && t[i] < b).collect();
    let compliance = idx
        .iter()
        .map(|&i| (-uy[i] - cfn[i] / (std::f64::consts::PI * R * cpress[i])) / cfn[i])
        .sum::<f64>()
        / idx.len() as f64;
    Ripple {
        first: amplitude_at(&t, &cfn, f_pass, a, b) / LOAD,
        second: amplitude_at(&t, &cfn, 2.0 * f_pass, a, b) / LOAD,
        compliance,
        cfn,
    }
}

/// The vertical dashpot of the rolling runs: 0.2 of critical at the static Hertz tangent.
fn damper() -> f64 {
    let k_h = 1.5 * LOAD / (LOAD / c_h()).powf(2.0 / 3.0);
    0.2 * 2.0 * (k_h * WHEEL_MASS).sqrt()
}

#[test]
fn smooth_rolling_on_an_8_mm_mesh_ripples_by_the_rail_s_local_compliance() {
    // A plain steel rail with the generator's fine-zone mesh (8 mm) rolled over at 60 km/h
    // under 121.3 kN: the contact force's components at the element-passing frequency
    // V / h = 2083 Hz and at 2 V / h over 16 cells after the start transient.
    //
    // What ripples is the FE rail's local stiffness under the wheel: the patch-averaged
    // compression of the mesh under the patch-spread load (`rail_surface::Patch`, 16 x 16
    // mm on this mesh) still varies a little with the patch's position over the node rows,
    // so the approach, and the force, vary at V / h. The bound: below 2 % of P on
    // steel, for both rail-top schemes (the rail is straight along z, so the Linear top has
    // no kinks in its reference shape; the deformed one is averaged over the patch).
    let steel_h = roll_plain("wr3d_roll_hermite", 1.0, "", 2);
    let steel_l = roll_plain("wr3d_roll_linear", 1.0, ", rail surface=LINEAR", 2);
    let stiff_h = roll_plain("wr3d_roll_stiff", 10.0, "", 2);
    for (what, r) in [
        ("steel hermite", &steel_h),
        ("steel linear", &steel_l),
        ("x10 hermite", &stiff_h),
    ] {
        println!(
            "rolling {what}: ripple at V/h {:.3e} of P, at 2V/h {:.3e}, rail compliance {:.3e} m/N",
            r.first, r.second, r.compliance
        );
    }
    assert!(steel_h.first < 0.02, "{}", steel_h.first);
    assert!(steel_l.first < 0.02, "{}", steel_l.first);
    // 1/E: the compliance variation is 10 times smaller on the stiffer rail, the force
    // ripple by the series stiffness k_s = 1 / (1/k_H + c_rail) of each (c_rail measured,
    // k_H = 1.5 P / delta0). Tolerance 15 %: the wheel and rail respond a little to the
    // ripple at 2 kHz (the wheel's Hertz mode is at 265 Hz).
    let k_h = 1.5 * LOAD / (LOAD / c_h()).powf(2.0 / 3.0);
    let k_s = |c: f64| 1.0 / (1.0 / k_h + c);
    let predicted = 10.0 * k_s(steel_h.compliance) / k_s(stiff_h.compliance);
    let ratio = steel_h.first / stiff_h.first;
    assert!(
        (ratio / predicted - 1.0).abs() < 0.15,
        "{ratio} vs {predicted}"
    );
    // One thread or two: the same bits (contact is evaluated in pair order, serially).
    let single = roll_plain("wr3d_roll_one_thread", 1.0, "", 1);
    assert!(
        single
            .cfn
            .iter()
            .zip(&steel_h.cfn)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "1 and 2 threads differ"
    );
}

// ---------- bad input ----------

/// The error of running `deck` (read, prepare): the message.
fn run_error(name: &str, deck: &str) -> String {
    let dir = out_dir(name);
    let path = dir.join("bad.inp");
    std::fs::write(&path, deck).unwrap();
    let model = match railfe::deck::read(&path) {
        Ok(m) => m,
        Err(e) => return e.to_string(),
    };
    let mut opts = railfe::run::RunOptions::new(dir.clone(), "bad");
    opts.quiet = true;
    match railfe::run::run(model, &opts) {
        Ok(_) => panic!("{name}: the deck ran"),
        Err(e) => e.to_string(),
    }
}

fn short_deck(wheel: &str, surface_lines: &str) -> String {
    let rail = RailBlock {
        cols: 4,
        hx: 0.008,
        layers: 1,
        depth: 0.02,
        rows: 6,
        hz: 0.008,
        young: 2.1e11,
        density: 7850.0,
        alpha: 0.0,
    };
    let mut d = String::from("*Heading\nbad\n");
    d += &rail.deck().replace(
        "*Surface, type=ELEMENT, name=HEAD\nTOPEL, S5\n",
        surface_lines,
    );
    d += wheel;
    d += &pair_deck("", 0.0);
    d += "*Boundary\nBASE, 1, 3\n*Step\n*Dynamic, Explicit\n, 1e-5\n*End Step\n";
    d
}

#[test]
fn a_wheel_that_is_not_round_or_a_rail_top_that_is_not_a_grid_is_refused_by_name() {
    let head = "*Surface, type=ELEMENT, name=HEAD\nTOPEL, S5\n";
    let round = wheel_deck(0.024, 0.0, WHEEL_MASS, &cylinder, 1.0);
    // A tread 1 % taller than wide (an ellipse about the axle): not a body of revolution.
    let oval = wheel_deck(0.024, 0.0, WHEEL_MASS, &cylinder, 1.01);
    let e = run_error("wr3d_bad_oval", &short_deck(&oval, head));
    println!("{e}");
    assert!(
        e.contains("pair 'WR'") && e.contains("not on a cylinder or cone"),
        "{e}"
    );
    // The rail top with one face missing (element 2 of the top layer): a row of cells
    // only partly covered.
    let holed = "*Elset, elset=HOLED\n1, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24\n\
                 *Surface, type=ELEMENT, name=HEAD\nHOLED, S5\n";
    let e = run_error("wr3d_bad_holed", &short_deck(&round, holed));
    println!("{e}");
    assert!(
        e.contains("pair 'WR'") && e.contains("not a structured grid") && e.contains("3 of the 4"),
        "{e}"
    );
    // The rail top with a side face (S6, x = -16 mm, of element 1): two nodes one above
    // the other in plan.
    let sided = "*Elset, elset=SIDE\n1\n*Surface, type=ELEMENT, name=HEAD\nTOPEL, S5\nSIDE, S6\n";
    let e = run_error("wr3d_bad_side", &short_deck(&round, sided));
    println!("{e}");
    assert!(
        e.contains("pair 'WR'") && e.contains("not a structured grid in plan"),
        "{e}"
    );
    // A height step of 0.1 mm 6 mm ahead of the touching wheel: the tread there is only
    // 6^2 / (2 R) = 43 um above the nominal top, so the raised corner starts inside it.
    let step = short_deck(&round, head) + "*Rail Irregularity, type=STEP, pair=WR\n0.03, 1e-4\n";
    let e = run_error("wr3d_bad_step", &step);
    println!("{e}");
    assert!(
        e.contains("WR") && e.contains("start inside the master surface"),
        "{e}"
    );
    // And the same deck with the plain top runs (the errors are the geometry's).
    let dir = out_dir("wr3d_good_short");
    let _ = run_deck(&short_deck(&round, head), &dir, "good", 1);
}
