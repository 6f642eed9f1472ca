//! The vehicle: rigid bodies with their masses, the wheels' R3D4 treads, the suspensions
//! with their static preloads, placed at the static equilibrium.

use super::params::{Irj3dParams, VehicleModel};
use super::track::Layout;
use crate::mesh::builder::ModelBuilder;
use crate::model::*;
use std::f64::consts::PI;

/// Offset of a horizontal suspension spring's second node from its first (geometry only:
/// a SPRINGA acts along the line of its nodes).
const HORIZONTAL_SPRING_LENGTH: f64 = 0.1;

pub(super) struct Vehicle {
    /// Reference nodes: the car body and bogies (C80), then the wheelsets, leading first.
    pub bodies: Vec<(String, usize)>,
    pub wheelsets: Vec<usize>,
    /// Wheel surfaces in wheel order with the index of the rail they run on ([x < 0, x > 0]).
    pub wheels: Vec<(String, usize)>,
    /// Static loads on dof 2: (node, force): primary spring preloads (equal and opposite
    /// pairs) or the wheelset's axle load.
    pub loads: Vec<(usize, f64)>,
    /// Springs pretensioned by a `*Bolt Load` in the settle, then held at the length they
    /// reached: (element set, axial force, tension positive). The C80's secondary nests.
    pub preloads: Vec<(String, f64)>,
}

/// Number of facets round a wheel so that the chord sagitta R (1 - cos(pi / n)) stays
/// below `sagitta`; even, so that a ring node sits at the bottom of the wheel, on the
/// tread circle the contact kernel uses.
pub fn wheel_facets(radius: f64, sagitta: f64) -> usize {
    let n = (PI / (1.0 - sagitta / radius).acos()).ceil() as usize;
    n + n % 2
}

/// The wheel's clearance above the crown at the start (m): the reader refuses a wheel that
/// starts inside the rail, and 1 um is 1 % of the static Hertz approach (104.5 um).
pub const WHEEL_LIFT: f64 = 1e-6;

/// Height of the wheel centres at the start: the tread WHEEL_LIFT above the meshed crown's
/// centre-line node (the highest point of the undeformed running surface, where a
/// cylindrical wheel first touches it). The settle step then lowers the vehicle onto the
/// track under its weight (see the module doc of `irj_3d`).
pub(super) fn wheel_centre_y(p: &Irj3dParams, lay: &Layout) -> f64 {
    lay.y_crown + WHEEL_LIFT + p.vehicle.wheel_radius
}

fn mass_and_inertia(b: &mut ModelBuilder, name: &str, node: usize, mass: f64, inertia: [f64; 3]) {
    let (m, j) = (format!("{name}-MASS"), format!("{name}-INERTIA"));
    b.elements(ElementType::MASS, &m, [[node]]);
    b.property(&m, Property::Mass { mass });
    b.elements(ElementType::ROTARYI, &j, [[node]]);
    b.property(
        &j,
        Property::RotaryInertia {
            inertia: [inertia[0], inertia[1], inertia[2], 0.0, 0.0, 0.0],
        },
    );
    b.nset(name, [node]);
    b.nset("VEHICLE", [node]);
}

/// A wheel tread of R3D4 facets round the axle (x) through (x_c, y, z): a cylinder of radius
/// R, or a cone r = R - conicity s with s towards the field side. Facet normals (SPOS) point
/// away from the axle.
fn tread(b: &mut ModelBuilder, p: &Irj3dParams, name: &str, centre: [f64; 3]) {
    let v = &p.vehicle;
    let n = wheel_facets(v.wheel_radius, p.mesh.wheel_sagitta);
    let nw = p.mesh.wheel_width_facets;
    let field = centre[0].signum();
    let mut rings = Vec::new();
    for i in 0..=nw {
        let s = p.mesh.wheel_width * (i as f64 / nw as f64 - 0.5);
        let r = v.wheel_radius - v.wheel_conicity * field * s;
        rings.push(b.nodes((0..n).map(|j| {
            let a = 2.0 * PI * j as f64 / n as f64;
            [
                centre[0] + s,
                centre[1] + r * a.cos(),
                centre[2] + r * a.sin(),
            ]
        })));
    }
    let mut quads = Vec::new();
    for i in 0..nw {
        for j in 0..n {
            let j1 = (j + 1) % n;
            quads.push([rings[i][j], rings[i][j1], rings[i + 1][j1], rings[i + 1][j]]);
        }
    }
    b.elements(ElementType::R3D4, name, quads);
    b.element_surface(name, name, 1);
}

pub(super) fn vehicle(b: &mut ModelBuilder, p: &Irj3dParams, lay: &Layout) -> Vehicle {
    let v = &p.vehicle;
    let g = v.gravity;
    let y_w = wheel_centre_y(p, lay);
    let y_b = y_w + v.frame_above_axle;
    let y_seat = y_b + v.bolster_above_frame;
    let spacing = p.rail_centre_spacing();
    let rail_x = [-0.5 * spacing, 0.5 * spacing];
    let axles = p.axle_z();
    let mut out = Vehicle {
        bodies: Vec::new(),
        wheelsets: Vec::new(),
        wheels: Vec::new(),
        loads: Vec::new(),
        preloads: Vec::new(),
    };
    let mut k = 0;
    let mut wheelset_refs = Vec::new();
    for (a, &z) in axles.iter().enumerate() {
        let name = format!("WHEELSET-{}", a + 1);
        let node = b.node([0.0, y_w, z]);
        mass_and_inertia(b, &name, node, v.wheelset_mass, v.wheelset_inertia);
        let set = format!("{name}-WHEELS");
        // Wheel order: the wheel on the left rail (x > 0) first.
        for r in [1, 0] {
            k += 1;
            let wheel = format!("WHEEL-{k}");
            tread(b, p, &wheel, [rail_x[r], y_w, z]);
            let els = b.model().elsets[&wheel].members.clone();
            b.elset(&set, els);
            out.wheels.push((wheel, r));
        }
        b.nset("WHEELSETS", [node]);
        wheelset_refs.push((name, node, set, z));
        out.wheelsets.push(node);
    }
    match v.model {
        VehicleModel::Wheelset => {
            let (name, node, set, _) = &wheelset_refs[0];
            b.rigid_body(*node, Some(set), None);
            out.loads.push((*node, -p.axle_load()));
            out.bodies.push((name.clone(), *node));
        }
        VehicleModel::C80 => c80(b, p, &wheelset_refs, y_w, y_b, y_seat, &mut out),
    }
    let _ = g;
    out
}

/// Car body, bogies, suspensions of the C80, with the preloads of the static equilibrium:
/// each secondary nest carries M_c g / 4, each primary box (M_c / 8 + M_t / 4) g.
///
/// The primary preloads are equal and opposite `*Cload`s on the box's ends, the
/// secondary ones a compressive pretension of the nest (a `*Bolt Load` on its SPRINGA,
/// held at the length reached from the launch on). Why the two differ: in the settle the
/// track sinks by about 1 mm under the wheels, and the bodies must follow it. A bogie on
/// its primary boxes (2 x 160 MN/m, 1.24 t: 81 Hz) does, within the settle; the car body
/// on its nests (4 x 4.89 MN/m, 91.4 t: 2.3 Hz) cannot: under the settle's
/// mass-proportional damping (alpha ~ 750 1/s, set for the track's modes) it creeps with
/// the time constant alpha / omega^2 ~ 3.5 s, so an elastic nest would lose k x 1 mm =
/// 4.4 kN of its 224 kN (2 %, and 1.8 % of every wheel load) by the settle's end. A nest
/// that holds its force while the bogie sinks leaves the car body in equilibrium at
/// rest; held at that length from the launch on, it is the elastic nest about the
/// static state.
fn c80(
    b: &mut ModelBuilder,
    p: &Irj3dParams,
    wheelsets: &[(String, usize, String, f64)],
    y_w: f64,
    y_b: f64,
    y_seat: f64,
    out: &mut Vehicle,
) {
    let v = &p.vehicle;
    let g = v.gravity;
    let f_secondary = 0.25 * v.car_body_mass * g;
    let f_primary = (0.125 * v.car_body_mass + 0.25 * v.bogie_mass) * g;
    let z_c = 0.5 * (wheelsets[0].3 + wheelsets[3].3);
    let half_centres = 0.5 * v.bogie_centres;
    let car = b.node([0.0, y_seat + v.body_above_bolster, z_c]);
    mass_and_inertia(b, "CAR-BODY", car, v.car_body_mass, v.car_body_inertia);
    out.bodies.push(("CAR-BODY".into(), car));
    let e = HORIZONTAL_SPRING_LENGTH;
    let d = v.spring_half_span;
    let mut vertical_p = Vec::new();
    let mut vertical_s = Vec::new();
    let mut horizontal_p = Vec::new();
    let mut horizontal_s = Vec::new();
    let mut car_nodes = Vec::new();
    for (i, z_b) in [z_c + half_centres, z_c - half_centres]
        .into_iter()
        .enumerate()
    {
        let name = format!("BOGIE-{}", i + 1);
        let bogie = b.node([0.0, y_b, z_b]);
        mass_and_inertia(b, &name, bogie, v.bogie_mass, v.bogie_inertia);
        out.bodies.push((name.clone(), bogie));
        let mut bogie_nodes = Vec::new();
        // Secondary nests: bogie node below, car body node above.
        for s in [-1.0, 1.0] {
            let x = s * d;
            let lower = b.node([x, y_b, z_b]);
            let upper = b.node([x, y_seat, z_b]);
            let lat = b.node([x + s * e, y_b, z_b]);
            let lon = b.node([x, y_b, z_b + e]);
            bogie_nodes.push(lower);
            car_nodes.extend([upper, lat, lon]);
            vertical_s.push([lower, upper]);
            horizontal_s.extend([[lower, lat], [lower, lon]]);
        }
        // Primary boxes of this bogie's two wheelsets.
        for (_, ws, _, z_a) in wheelsets
            .iter()
            .filter(|w| (w.3 - z_b).abs() < half_centres)
        {
            let mut ws_nodes = Vec::new();
            for s in [-1.0, 1.0] {
                let x = s * d;
                let lower = b.node([x, y_w, *z_a]);
                let upper = b.node([x, y_b, *z_a]);
                let lat = b.node([x + s * e, y_w, *z_a]);
                let lon = b.node([x, y_w, *z_a + e]);
                ws_nodes.push(lower);
                bogie_nodes.extend([upper, lat, lon]);
                vertical_p.push([lower, upper]);
                horizontal_p.extend([[lower, lat], [lower, lon]]);
                out.loads.push((upper, f_primary));
                out.loads.push((lower, -f_primary));
            }
            let wname = wheelsets.iter().find(|w| w.1 == *ws).unwrap();
            let tie = format!("{}-SPRING-ENDS", wname.0);
            b.nset(&tie, ws_nodes);
            b.rigid_body(*ws, Some(&wname.2), Some(&tie));
            out.bodies.push((wname.0.clone(), *ws));
        }
        let tie = format!("{name}-SPRING-ENDS");
        b.nset(&tie, bogie_nodes);
        b.rigid_body(bogie, None, Some(&tie));
    }
    b.nset("CAR-BODY-SPRING-ENDS", car_nodes);
    b.rigid_body(car, None, Some("CAR-BODY-SPRING-ENDS"));
    let groups: [(&str, &[[usize; 2]], Property); 4] = [
        (
            "PRIMARY-SPRINGS",
            &vertical_p,
            Property::Spring {
                stiffness: v.primary_kv,
            },
        ),
        (
            "PRIMARY-HORIZONTAL",
            &horizontal_p,
            Property::Spring {
                stiffness: v.primary_kh,
            },
        ),
        (
            "SECONDARY-SPRINGS",
            &vertical_s,
            Property::Spring {
                stiffness: v.secondary_kv,
            },
        ),
        (
            "SECONDARY-HORIZONTAL",
            &horizontal_s,
            Property::Spring {
                stiffness: v.secondary_kh,
            },
        ),
    ];
    for (set, pairs, prop) in groups {
        let els = b.elements(ElementType::SPRINGA, set, pairs);
        b.elset("SUSPENSION", els);
        b.property(set, prop);
    }
    out.preloads
        .push(("SECONDARY-SPRINGS".to_string(), -f_secondary));
    for (set, pairs, c) in [
        ("PRIMARY-DASHPOTS", &vertical_p, v.primary_cv),
        ("SECONDARY-DASHPOTS", &vertical_s, v.secondary_cv),
    ] {
        if c > 0.0 {
            let els = b.elements(ElementType::DASHPOTA, set, pairs);
            b.elset("SUSPENSION", els);
            b.property(set, Property::Dashpot { coefficient: c });
        }
    }
}
