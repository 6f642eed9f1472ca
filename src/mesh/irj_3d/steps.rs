//! Materials, wheel-rail contact and irregularities, boundary conditions, the three steps
//! and the output requests.

use super::params::{BallastModel, Irj3dParams};
use super::track::{Layout, Rail};
use super::vehicle::Vehicle;
use crate::contact::irregularity::cosine_dip;
use crate::mesh::builder::ModelBuilder;
use crate::model::*;

pub(super) fn materials(b: &mut ModelBuilder, p: &Irj3dParams) {
    let (t, j) = (&p.track, &p.irj);
    b.material("RAIL-STEEL", t.rail_rho, t.rail_e, t.rail_nu, None);
    b.material("FIBREGLASS", j.endpost_rho, j.endpost_e, j.endpost_nu, None);
    b.material("BAR-STEEL", j.bar_rho, j.bar_e, j.bar_nu, None);
    b.material("BOLT-STEEL", j.bolt_rho, j.bolt_e, j.bolt_nu, None);
    b.material("CONCRETE", t.sleeper_rho, t.sleeper_e, t.sleeper_nu, None);
    let plastic =
        (t.ballast_model == BallastModel::DruckerPrager).then(|| Plasticity::DruckerPrager {
            friction_angle: t.ballast_friction_angle,
            flow_stress_ratio: t.ballast_flow_stress_ratio,
            dilation_angle: t.ballast_dilation_angle,
            hardening: DruckerPragerHardening {
                kind: DruckerPragerHardeningKind::Compression,
                table: vec![(t.ballast_yield_stress, 0.0)],
            },
        });
    b.material("BALLAST", t.ballast_rho, t.ballast_e, t.ballast_nu, plastic);
}

/// Solid and beam sections of every part.
pub(super) fn sections(b: &mut ModelBuilder, p: &Irj3dParams, has_endpost: bool, has_bars: bool) {
    for (set, mat) in [
        ("RAILS", "RAIL-STEEL"),
        ("ENDPOST", "FIBREGLASS"),
        ("BARS", "BAR-STEEL"),
        ("SLEEPERS", "CONCRETE"),
        ("BALLAST", "BALLAST"),
    ] {
        if (set == "ENDPOST" && !has_endpost) || (set == "BARS" && !has_bars) {
            continue;
        }
        let material = b.material_index(mat);
        b.property(
            set,
            Property::Solid {
                material,
                thickness: 1.0,
            },
        );
    }
    if has_bars {
        let material = b.material_index("BOLT-STEEL");
        b.property(
            "BOLTS",
            Property::Beam {
                material,
                shape: BeamShape::Circ {
                    r: 0.5 * p.irj.bolt_diameter,
                },
                n1: [0.0, 0.0, -1.0],
            },
        );
    }
}

/// Each wheel (slave) on its rail's running surface (master), pairs WHEEL-RAIL-1, WHEEL-RAIL-2, ... in
/// wheel order; the joint irregularity on the pairs of the IRJ rails.
pub(super) fn wheel_rail(
    b: &mut ModelBuilder,
    p: &Irj3dParams,
    lay: &Layout,
    rails: &[Rail; 2],
    vehicle: &Vehicle,
) {
    b.interaction(
        "WHEEL-RAIL",
        p.contact.friction,
        PressureOverclosure::Hertz {
            constant: p.hertz_constant(),
        },
    );
    // The contact point: the kernel's default search on the undeformed rail top, the
    // approach measured to the deformed top averaged over a Hertz-weighted patch
    // (contact/wheel_rail_3d.rs, `ContactSearch`), so the point force's dent on the 8-10 mm
    // steel mesh does not pull the contact point off the loaded nodes.
    let masters: Vec<String> = vehicle
        .wheels
        .iter()
        .map(|(_, r)| format!("{}-RAIL-TOP", rails[*r].prefix))
        .collect();
    let pairs: Vec<(&str, &str)> = vehicle
        .wheels
        .iter()
        .zip(&masters)
        .map(|((w, _), m)| (w.as_str(), m.as_str()))
        .collect();
    b.contact_pairs("WHEEL-RAIL", "WHEEL-RAIL", &pairs);
    // Under each wheel at the start: the crown's centre-line node (`CROWN-WHEEL-k`, all in
    // `CROWN-UNDER-WHEELS`), where the static wheel touches the rail.
    let axles = p.axle_z();
    for (k, (_, r)) in vehicle.wheels.iter().enumerate() {
        if let Some((piece, station)) = rails[*r].locate(axles[k / 2]) {
            let node = piece.node(station, Rail::crown_centre(piece));
            b.nset(&format!("CROWN-WHEEL-{}", k + 1), [node]);
            b.nset("CROWN-UNDER-WHEELS", [node]);
            let foot = piece.node(station, Rail::foot_centre(piece));
            b.nset(&format!("FOOT-WHEEL-{}", k + 1), [foot]);
            b.nset("FOOT-UNDER-WHEELS", [foot]);
        }
    }
    let names = b.cpset("WHEEL-RAIL");
    let on_irj: Vec<String> = vehicle
        .wheels
        .iter()
        .zip(&names)
        .filter(|((_, r), _)| rails[*r].irj)
        .map(|(_, n)| n.clone())
        .collect();
    if on_irj.is_empty() {
        return;
    }
    let (zj, r) = (lay.z_joint, &p.irregularity);
    // One *Rail Irregularity per pair: a deck names one pair or one whole cpset.
    let add = |b: &mut ModelBuilder, profile: IrregularityProfile| {
        for pair in &on_irj {
            b.irregularity_on(std::slice::from_ref(pair), profile.clone());
        }
    };
    let start = zj - 0.5 * r.length;
    if r.depth < 0.0 {
        add(
            b,
            IrregularityProfile::CosineDip {
                depth: -r.depth,
                wavelength: 2.0 * r.length,
                start,
            },
        );
    } else if r.depth > 0.0 {
        // A convex joint: the cosine dip's shape mirrored, tabulated at the straightedge's
        // 2 mm (seed 004 §2).
        let n = ((r.length / 0.002).ceil() as usize).max(8);
        let table = (0..=n)
            .map(|i| {
                let z = start + r.length * i as f64 / n as f64;
                (z, -cosine_dip(z, r.depth, 2.0 * r.length, start))
            })
            .collect();
        add(b, IrregularityProfile::Table(table));
    }
    if r.step != 0.0 {
        // The rail top beyond the end-post raised by `step`, ramped over the end-post.
        let h = 0.5 * p.irj.endpost_thickness;
        add(
            b,
            IrregularityProfile::Table(vec![
                (zj - h, 0.0),
                (zj + h, r.step),
                (p.track.length, r.step),
            ]),
        );
    }
}

fn one_node_boundary(
    node: usize,
    dof: u8,
    value: f64,
    kind: BoundaryKind,
    amplitude: Option<&str>,
) -> Boundary {
    Boundary {
        nodes: vec![node],
        first_dof: dof,
        last_dof: dof,
        value,
        kind,
        amplitude: amplitude.map(|a| a.to_ascii_uppercase()),
        origin: Origin::default(),
    }
}

/// Model boundaries: ballast base fixed, ballast and rail ends held along z (seed 004 §5.2).
pub(super) fn supports(b: &mut ModelBuilder) {
    b.fix("BALLAST-BASE", (1, 3));
    b.fix("BALLAST-ENDS", (3, 3));
    b.fix("RAIL-ENDS", (3, 3));
}

/// Step 1 `settle`, 2 `launch`, 3 `run` (see the module doc of `irj_3d`).
pub(super) fn steps(b: &mut ModelBuilder, p: &Irj3dParams, vehicle: &Vehicle, bolts: &[String]) {
    use BoundaryKind::{Displacement, Velocity};
    let u = &p.run;
    let (b1, b2) = (u.bulk_viscosity[0], u.bulk_viscosity[1]);
    let omega = u.speed / p.vehicle.wheel_radius;
    b.amplitude(
        "BOLT-RAMP",
        AmplitudeDefinition::SmoothStep,
        false,
        vec![(0.0, 0.0), (u.bolt_ramp, 1.0)],
    );
    b.amplitude(
        "LAUNCH",
        AmplitudeDefinition::SmoothStep,
        false,
        vec![(0.0, 0.0), (u.launch_time, 1.0)],
    );
    let refs: Vec<usize> = vehicle.bodies.iter().map(|x| x.1).collect();
    // Every body guided laterally (dof 1) and in yaw (dof 5): the model has no flange. In
    // the settle the wheelsets are free laterally: a wheelset whose wheels sink by different
    // amounts (the joint's rail is softer or stiffer than the plain one) rolls about the
    // axle's axis, and its contact points then move sideways by R x roll; held laterally,
    // the wheels' stick friction resists that and holds the split of the axle load off
    // equal (-2.2 / +1.5 % at the CI joint). Free, the wheelset rolls over the rails, held
    // by the friction (and on the C80 by the primary springs). From the launch on they are
    // guided again where the settle left them (velocity 0, not position 0).
    let guided = |out: &mut Vec<Boundary>, settle: bool| {
        for &n in &refs {
            let wheelset = vehicle.wheelsets.contains(&n);
            match (wheelset, settle) {
                (false, _) => out.push(one_node_boundary(n, 1, 0.0, Displacement, None)),
                (true, false) => out.push(one_node_boundary(n, 1, 0.0, Velocity, None)),
                (true, true) => {}
            }
            out.push(one_node_boundary(n, 5, 0.0, Displacement, None));
        }
    };

    let mut settle = b.explicit_step("settle", u.settle_time);
    settle.explicit.bulk_viscosity = (b1, b2);
    settle.global_damping = p.settle_alpha();
    let mut bc = Vec::new();
    guided(&mut bc, true);
    for &n in &refs {
        bc.push(one_node_boundary(n, 3, 0.0, Displacement, None));
    }
    for &n in &vehicle.wheelsets {
        bc.push(one_node_boundary(n, 4, 0.0, Displacement, None));
    }
    settle.boundaries = bc;
    let all: Vec<usize> = (0..b.model().elements.len()).collect();
    settle.dloads = vec![Dload {
        elements: all,
        kind: DloadKind::Gravity {
            magnitude: p.vehicle.gravity,
            direction: [0.0, -1.0, 0.0],
        },
        amplitude: None,
        origin: Origin::default(),
    }];
    settle.cloads = vehicle
        .loads
        .iter()
        .map(|&(n, f)| Cload {
            nodes: vec![n],
            dof: 2,
            magnitude: f,
            amplitude: None,
            origin: Origin::default(),
        })
        .collect();
    settle.bolt_loads = bolts
        .iter()
        .map(|set| BoltLoad {
            name: set.clone(),
            elements: b.model().elsets[&set.to_ascii_uppercase()].members.clone(),
            force: Some(p.bolt_preload()),
            amplitude: Some("BOLT-RAMP".into()),
            origin: Origin::default(),
        })
        .chain(vehicle.preloads.iter().map(|(set, force)| BoltLoad {
            name: set.clone(),
            elements: b.model().elsets[set].members.clone(),
            force: Some(*force),
            amplitude: None,
            origin: Origin::default(),
        }))
        .collect();
    settle.field_outputs = vec![FieldOutput {
        interval: OutputInterval::TimeInterval(u.field_interval),
        node: vec![b.node_output(None, &["U"], None)],
        element: vec![b.element_output(None, &["S", "MISES"], None)],
        contact: Vec::new(),
        envelope: false,
        origin: Origin::default(),
    }];
    settle.history_outputs = vec![history(b, p, bolts)];
    b.add_step(settle);

    let mut launch = b.explicit_step("launch", u.launch_time);
    launch.explicit.bulk_viscosity = (b1, b2);
    launch.global_damping = 0.0;
    let mut bc = Vec::new();
    guided(&mut bc, false);
    for &n in &refs {
        bc.push(one_node_boundary(n, 3, u.speed, Velocity, Some("LAUNCH")));
    }
    for &n in &vehicle.wheelsets {
        bc.push(one_node_boundary(n, 4, omega, Velocity, Some("LAUNCH")));
    }
    launch.boundaries = bc;
    // Tightened: the bolts (and preloaded suspension springs) keep the length reached and
    // are elastic from here on.
    for bl in &mut launch.bolt_loads {
        bl.force = None;
        bl.amplitude = None;
    }
    b.add_step(launch);

    let mut run = b.explicit_step("run", u.travel / u.speed);
    run.explicit.bulk_viscosity = (b1, b2);
    let mut bc = Vec::new();
    guided(&mut bc, false);
    for &n in &refs {
        bc.push(one_node_boundary(n, 3, u.speed, Velocity, None));
    }
    run.boundaries = bc;
    b.add_step(run);
}

/// The history: wheel-rail forces, rail foot U2 at +-50 and +-300 mm from the end-post,
/// sleeper U2 under the joint, the vehicle's U2, bolt and suspension spring forces, peak
/// von Mises of the joint's parts, energies.
fn history(b: &mut ModelBuilder, p: &Irj3dParams, bolts: &[String]) -> HistoryOutput {
    let mut node = Vec::new();
    for pre in ["R", "L"] {
        for at in ["M300", "M050", "P050", "P300"] {
            node.push(b.node_output(Some(&format!("{pre}-FOOT-{at}")), &["U2"], None));
        }
    }
    node.push(b.node_output(Some("SLEEPERS-AT-JOINT"), &["U2"], None));
    for set in ["CROWN-UNDER-WHEELS", "FOOT-UNDER-WHEELS"] {
        if b.model().nsets.contains_key(set) {
            node.push(b.node_output(Some(set), &["U2"], None));
        }
    }
    // The seats nearest the wheels at the start (within half a sleeper spacing: the seat
    // under a wheel over a sleeper, the two either side of one between sleepers): mean U2
    // of their rail and sleeper nodes.
    let reach = 0.5 * p.track.sleeper_spacing + 1e-9;
    for (k, zk) in p.sleeper_positions().iter().enumerate() {
        if p.axle_z().iter().all(|z| (z - zk).abs() > reach) {
            continue;
        }
        for pre in ["R", "L"] {
            for part in ["RAIL", "SLEEPER"] {
                let set = format!("{pre}-SEAT-{}-{part}", k + 1);
                if b.model().nsets.contains_key(&set) {
                    node.push(b.node_output(Some(&set), &["U2"], Some(Reduce::Mean)));
                }
            }
        }
    }
    node.push(b.node_output(Some("VEHICLE"), &["U2", "V2", "UR3"], None));
    let mut element = Vec::new();
    if !bolts.is_empty() {
        element.push(b.element_output(Some("BOLT-MID"), &["SF1"], None));
        for set in ["BAR-IN", "BAR-OUT", "RAIL-NEAR-JOINT"] {
            element.push(b.element_output(Some(set), &["MISES"], Some(Reduce::Max)));
        }
    }
    // The suspension springs' axial force (S11, tension positive): a secondary nest's is
    // its whole force (pretensioned); a primary box's is its change from the static
    // preload its *Cloads carry.
    for set in ["PRIMARY-SPRINGS", "SECONDARY-SPRINGS"] {
        if b.model().elsets.contains_key(set) {
            element.push(b.element_output(Some(set), &["S11"], None));
        }
    }
    if b.model().elsets.contains_key("ENDPOST") {
        element.push(b.element_output(Some("ENDPOST"), &["MISES"], Some(Reduce::Max)));
    }
    let _ = p;
    HistoryOutput {
        interval: OutputInterval::TimeInterval(p.run.history_interval),
        node,
        element,
        energy: ModelBuilder::all_energies(),
        contact: vec![b.contact_output("WHEEL-RAIL", &["CFN", "CFS", "COPEN"])],
        origin: Origin::default(),
    }
}
