//! The 3D insulated-rail-joint generator (issue 10): its parameter file and validation, and
//! the deck it writes, read back by railfe's own reader: the section (V1), the masses (V3),
//! the named parts, the joint's bolts and end-post, the fasteners' seat stiffness, the
//! vehicle's static equilibrium, and the CI case's size and stable increment.

mod common;
use common::amplitude_at;
use railfe::element::hex8;
use railfe::mesh::irj_3d::*;
use railfe::mesh::profile::Moments;
use railfe::model::*;
use std::collections::BTreeMap;
use std::path::Path;

fn read(p: &Irj3dParams) -> Model {
    p.validate()
        .unwrap_or_else(|e| panic!("invalid parameters: {e}"));
    let deck = write_deck(p).unwrap_or_else(|e| panic!("generator failed: {e}"));
    railfe::deck::reader::read_str(&deck, "irj_3d.inp")
        .unwrap_or_else(|e| panic!("generated deck rejected: {e}"))
}

fn set(m: &Model, name: &str, nodes: bool) -> Vec<usize> {
    let sets = if nodes { &m.nsets } else { &m.elsets };
    sets.get(name)
        .unwrap_or_else(|| panic!("no set {name}"))
        .members
        .clone()
}

fn corners(m: &Model, e: usize) -> [[f64; 3]; 8] {
    std::array::from_fn(|k| m.nodes[m.elements[e].nodes[k]].x)
}

/// Mass of an element set: density x volume of its continuum elements.
fn mass_of(m: &Model, elset: &str) -> f64 {
    set(m, elset, false)
        .iter()
        .map(|&e| {
            let el = &m.elements[e];
            let Some(Property::Solid { material, .. }) = el.property.map(|i| &m.properties[i])
            else {
                panic!("element {e} of {elset} has no solid section")
            };
            let rho = m.materials[*material].density.unwrap();
            rho * hex8::geometry(&corners(m, e)).unwrap().volume
        })
        .sum()
}

/// A small model for the mesh checks: the CI case's track with the given changes.
fn ci() -> Irj3dParams {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/irj_3d_ci.toml"),
    )
    .unwrap();
    Irj3dParams::from_toml(&text, "inputs/irj_3d_ci.toml").unwrap()
}

/// A short track for the C80: 16.2 m, the joint midway between the sleepers at 7.5 and 8.1 m,
/// the last axle starting 1 m from the track start (the wagon's axles span 10.04 m).
fn c80_short() -> Irj3dParams {
    let mut p = ci();
    p.track.length = 16.2;
    p.irj.z = 7.8;
    p.vehicle.model = VehicleModel::C80;
    p.run.start_last_axle_z = 1.0;
    p.run.travel = 1.0;
    p
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn defaults_round_trip_through_toml() {
    let text = defaults_toml();
    assert_eq!(
        Irj3dParams::from_toml(&text, "defaults.toml").unwrap(),
        Irj3dParams::default()
    );
    assert_eq!(
        Irj3dParams::from_toml("", "empty.toml").unwrap(),
        Irj3dParams::default()
    );
    // One changed value keeps the others.
    let p = Irj3dParams::from_toml("[irj]\nbar_interface = \"contact\"\n", "x.toml").unwrap();
    assert_eq!(p.irj.bar_interface, BarInterface::Contact);
    assert_eq!(p.irj.bolt_count, 6);
    // The shipped parameter file is the defaults (and what --print-defaults prints).
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/irj_3d.toml"))
            .unwrap();
    assert!(
        shipped == text,
        "inputs/irj_3d.toml is not `railfe mesh irj-3d --print-defaults`"
    );
    // The CI case reads and changes what it says.
    let c = ci();
    assert_eq!(
        (c.track.length, c.irj.z, c.mesh.fine_size, c.irj.rails),
        (8.1, 4.2, 0.010, IrjRails::Left)
    );
}

#[test]
fn unknown_keys_and_bad_values_are_errors_with_file_and_line() {
    let e = Irj3dParams::from_toml("[mesh]\nfine_size = 0.01\nfine_sise = 0.01\n", "p.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("p.toml:3") && e.contains("fine_sise"), "{e}");
    let e = Irj3dParams::from_toml("[irj]\nbolt_count = \"six\"\n", "p.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("p.toml:2"), "{e}");
    let cases = [
        ("[mesh]\n\nfine_size = 0.0", 3, "mesh.fine_size"),
        ("[irj]\nbolt_count = 5", 2, "irj.bolt_count"),
        (
            "[irj]\nrails = \"left\"\nbolt_z = [0.0, 0.1, 0.2, 0.3, 0.4, 0.45]",
            3,
            "irj.bolt_z",
        ),
        (
            "[track]\nvoided_sleepers = [99]",
            2,
            "track.voided_sleepers",
        ),
        ("[run]\ntravel = 40.0", 2, "run.travel"),
        ("[vehicle]\nwheel_radius = -0.42", 2, "vehicle.wheel_radius"),
        ("[fastener]\ncolumns = 1", 2, "fastener.columns"),
        ("[track]\nrail_profile = \"UIC54\"", 2, "track.rail_profile"),
        ("[irj]\nbar_thickness = 0.08", 2, "irj.bar_thickness"),
    ];
    for (text, line, key) in cases {
        let e = Irj3dParams::from_toml(text, "bad.toml")
            .expect_err(text)
            .to_string();
        assert!(
            e.starts_with(&format!("bad.toml:{line}")) && e.contains(key),
            "{text}: {e}"
        );
    }
}

/// V1 (IRJ3D.md §7.2): the meshed 60E1 section of the generated rail, read back from the
/// deck (the quads of the first station's slice), against EN 13674-1 within 2 %.
#[test]
fn v1_the_meshed_60e1_section_has_the_en_constants() {
    let mut p = ci();
    p.track.rail_profile = "60E1".into();
    p.mesh.fine_size = 0.008;
    let m = read(&p);
    let x_c = 0.5 * p.rail_centre_spacing();
    let y_seat = p.track.sleeper_size[2] + p.track.pad_gap;
    let mut mo = Moments::default();
    for &e in &set(&m, "L-RAIL-LEFT", false) {
        let x = corners(&m, e);
        if x[0][2] == 0.0 {
            let quad: [[f64; 2]; 4] = std::array::from_fn(|k| [x[k][0] - x_c, x[k][1] - y_seat]);
            mo += Moments::of_polygon(&quad);
        }
    }
    let s = mo.properties(0.172, 0.0);
    // EN 13674-1 (IRJ3D.md §2.1, REFERENCE.md): A 76.70 cm², I_x 3038.3 cm⁴, I_y 512.3 cm⁴,
    // NA 80.9 mm; 2 % is the brief's tolerance for a meshed section (chords and sharpened
    // small fillets).
    for (what, got, want) in [
        ("A", s.area, 76.70e-4),
        ("I_x", s.i_x, 3038.3e-8),
        ("I_y", s.i_y, 512.3e-8),
        ("NA", s.centroid[1], 80.9e-3),
    ] {
        assert!(rel(got, want) < 0.02, "{what}: {got} vs {want}");
    }
}

/// No inverted or badly shaped element anywhere in the default model: every C3D8R corner's
/// scaled Jacobian is above 0.3, the section mesher's floor (tests/mesh_profile.rs); the
/// sleepers and ballast are boxes and the bars parallelograms.
#[test]
fn the_default_model_has_no_degenerate_element() {
    let m = read(&Irj3dParams::default());
    let mut worst = f64::INFINITY;
    for (e, el) in m.elements.iter().enumerate() {
        if el.etype == ElementType::C3D8R {
            worst = worst.min(railfe::mesh::sweep::hex_scaled_jacobian(&corners(&m, e)));
        }
    }
    assert!(worst > 0.3, "min scaled Jacobian {worst}");
    // Xiao's mesh (IRJ3D.md §1.2): no rail element longer than 8 mm within 0.6 m of the
    // end-post, none longer than 0.15 m elsewhere.
    let st = rail_stations(&Irj3dParams::default()).unwrap();
    for w in st.windows(2) {
        let (zm, len) = (0.5 * (w[0] + w[1]), w[1] - w[0]);
        let limit = if (zm - 21.6).abs() < 0.6 { 0.008 } else { 0.15 };
        assert!(len <= limit * (1.0 + 1e-9), "slice at {zm}: {len}");
    }
}

/// V3 (IRJ3D.md §7.2): masses from the read-back model within 0.5 % of their closed forms.
#[test]
fn v3_masses_are_the_closed_forms() {
    let p = c80_short();
    let m = read(&p);
    let t = &p.track;
    // The continuous rail (x < 0; the IRJ is on the other): A x rho of the profile polygon
    // (CHN75 equivalent: 94.35 cm² x 7850 = 74.1 kg/m).
    let a = p.profile().unwrap().properties().area;
    let per_m = mass_of(&m, "R-RAIL") / t.length;
    assert!(
        rel(per_m, a * t.rail_rho) < 0.005,
        "rail {per_m} kg/m vs {}",
        a * t.rail_rho
    );
    assert!(rel(a * t.rail_rho, 74.1) < 0.005);
    // A sleeper: 2.6 x 0.26 x 0.22 x 2520 = 374.8 kg.
    let sleeper = mass_of(&m, "SLEEPER-1");
    assert!(rel(sleeper, 374.8) < 0.005, "{sleeper}");
    // The ballast block: 4.5 x 0.4 x L x 2400 (186.6 t on 43.2 m).
    let ballast = mass_of(&m, "BALLAST");
    assert!(
        rel(ballast, 4.5 * 0.4 * t.length * 2400.0) < 0.005,
        "{ballast}"
    );
    // The C80: 91.4 + 2 x 1.242 + 4 x 1.257 = 98.9 t (IRJ3D.md §1.3).
    let vehicle: f64 = m
        .elements
        .iter()
        .filter_map(|el| match el.property.map(|i| &m.properties[i]) {
            Some(Property::Mass { mass }) => Some(*mass),
            _ => None,
        })
        .sum();
    assert!(rel(vehicle, 98.9e3) < 0.005, "{vehicle}");
}

/// The named parts a user finds in the deck and in ParaView, with the expected counts; the
/// bolts at their positions; the end-post layers; the running surface as one grid per rail.
#[test]
fn parts_bolts_end_post_and_running_surface() {
    let p = Irj3dParams::default();
    let m = read(&p);
    let zj = p.irj.z;
    for pre in ["R", "L"] {
        for s in [
            "RAIL-LEFT",
            "RAIL-RIGHT",
            "ENDPOST",
            "BAR-IN",
            "BAR-OUT",
            "RAIL",
            "RAIL-NEAR-JOINT",
        ] {
            assert!(
                !set(&m, &format!("{pre}-{s}"), false).is_empty(),
                "{pre}-{s}"
            );
        }
        assert!(m.surfaces.contains_key(&format!("{pre}-RAIL-TOP")));
    }
    for s in [
        "RAIL-LEFT",
        "RAIL-RIGHT",
        "RAILS",
        "ENDPOST",
        "BAR-IN",
        "BAR-OUT",
        "BARS",
        "BOLTS",
        "SLEEPERS",
        "BALLAST",
        "FASTENERS",
        "WHEEL-1",
        "WHEEL-2",
    ] {
        assert!(!set(&m, s, false).is_empty(), "{s}");
    }
    // 72 sleepers at 0.3 ... 42.9 m (IRJ3D.md §1.1).
    assert!(m.elsets.contains_key("SLEEPER-72") && !m.elsets.contains_key("SLEEPER-73"));
    assert_eq!(
        m.ties
            .iter()
            .filter(|t| t.name.starts_with("SLEEPER-"))
            .count(),
        72
    );
    // Bolts: 6 per IRJ rail at irj.z + bolt_z, on the bolt-hole line, each a B31 beam
    // whose two ends are couplings.
    let bolts = set(&m, "BOLTS", false);
    assert_eq!(bolts.len(), 2 * 6 * 4);
    assert_eq!(set(&m, "BOLT-MID", false).len(), 12);
    let profile = p.profile().unwrap();
    let y_bolt = p.track.sleeper_size[2] + p.track.pad_gap + profile.key().bolt_hole_height;
    for pre in ["R", "L"] {
        for (i, dz) in p.irj.bolt_z.iter().enumerate() {
            let els = set(&m, &format!("{pre}-BOLT-{}", i + 1), false);
            assert_eq!(els.len(), 4);
            for &e in &els {
                for &n in &m.elements[e].nodes {
                    let x = m.nodes[n].x;
                    assert!(
                        (x[2] - (zj + dz)).abs() < 1e-12 && (x[1] - y_bolt).abs() < 1e-12,
                        "{x:?}"
                    );
                }
            }
        }
    }
    assert_eq!(m.couplings.len(), 24);
    for c in &m.couplings {
        let SurfaceKind::Node(n) = &m.surfaces[&c.surface].kind else {
            panic!()
        };
        // An M24 washer (44 mm) on an 8 mm mesh covers about (44 / 8)^2 pi / 4 = 24 nodes.
        assert!(n.len() >= 9, "{}: {} nodes", c.name, n.len());
        assert_eq!(c.dofs, vec![1, 2, 3, 4, 5, 6]);
    }
    // Bolt loads: the preload 1050 / (0.22 x 0.024) = 198.9 kN, ramped, then fixed.
    let settle = &m.steps[0];
    assert_eq!(settle.bolt_loads.len(), 12);
    for b in &settle.bolt_loads {
        assert!(rel(b.force.unwrap(), 198.9e3) < 1e-3);
        assert_eq!(b.amplitude.as_deref(), Some("BOLT-RAMP"));
    }
    assert!(m.steps[1].bolt_loads.iter().all(|b| b.force.is_none()));
    // End-post: 6 mm in two layers of 3 mm, the section's quads in each, both rails.
    let ep = set(&m, "ENDPOST", false);
    let mut zs: Vec<f64> = ep
        .iter()
        .flat_map(|&e| corners(&m, e).map(|x| x[2]))
        .collect();
    zs.sort_by(f64::total_cmp);
    zs.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    assert_eq!(zs.len(), 3, "{zs:?}");
    assert!((zs[0] - (zj - 0.003)).abs() < 1e-12 && (zs[2] - (zj + 0.003)).abs() < 1e-12);
    assert!((zs[1] - zs[0] - 0.003).abs() < 1e-12);
    let quads = railfe::mesh::section_mesh::mesh_rail_section(&profile, p.mesh.fine_size)
        .unwrap()
        .quads
        .len();
    assert_eq!(ep.len(), 2 * 2 * quads);
    // The end-post shares its nodes with both rail ends: the nodes of its end faces are rail
    // nodes, as many as the section has at each face, per rail.
    let rail_nodes: std::collections::HashSet<usize> = set(&m, "RAILS", false)
        .iter()
        .flat_map(|&e| m.elements[e].nodes.clone())
        .collect();
    let ep_nodes: std::collections::HashSet<usize> = ep
        .iter()
        .flat_map(|&e| m.elements[e].nodes.clone())
        .collect();
    let shared = ep_nodes.iter().filter(|n| rail_nodes.contains(n)).count();
    let section_nodes = railfe::mesh::section_mesh::mesh_rail_section(&profile, p.mesh.fine_size)
        .unwrap()
        .nodes
        .len();
    assert_eq!(shared, 2 * 2 * section_nodes);
    assert!(ep_nodes
        .iter()
        .filter(|n| rail_nodes.contains(n))
        .all(|&n| (m.nodes[n].x[2] - zj).abs() > 0.0029));
    // The running surface: per rail one grid of the crown's columns, a row per slice but
    // the end-post's layers (left out on an IRJ rail; a rail without one has a single
    // station at the joint instead of the end-post's layers + 1): stations - 1 - layers.
    let stations = rail_stations(&p).unwrap().len();
    let rows = stations - 1 - p.mesh.endpost_layers;
    for pre in ["R", "L"] {
        let SurfaceKind::Element(faces) = &m.surfaces[&format!("{pre}-RAIL-TOP")].kind else {
            panic!()
        };
        assert_eq!(
            faces.len() % rows,
            0,
            "{pre}: {} faces, {rows} rows",
            faces.len()
        );
        assert!(faces.iter().all(|(e, _)| ep.binary_search(e).is_err()));
        let cols = faces.len() / rows;
        assert!((4..=20).contains(&cols), "{cols} columns");
        let top = p.track.sleeper_size[2] + p.track.pad_gap + profile.key().height;
        for &(e, f) in faces {
            let local = hex8::face_nodes(f).unwrap();
            assert!(local
                .iter()
                .all(|&k| m.nodes[m.elements[e].nodes[k]].x[1] > top - 0.02));
        }
    }
    // Wheels: R3D4 treads with chord sagitta under 0.01 mm: ceil(pi / acos(1 - s / R)) = 456
    // facets round, 2 across; each the slave of its pair, WHEEL-RAIL-1 on the left rail.
    assert_eq!(wheel_facets(0.42, 1e-5), 456);
    assert!(0.42 * (1.0 - (std::f64::consts::PI / 456.0).cos()) < 1e-5);
    assert_eq!(set(&m, "WHEEL-1", false).len(), 456 * 2);
    let pairs: Vec<(&str, &str, &str)> = m
        .contact_pairs
        .iter()
        .map(|c| (c.name.as_str(), c.slave.as_str(), c.master.as_str()))
        .collect();
    assert_eq!(
        pairs,
        vec![
            ("WHEEL-RAIL-1", "WHEEL-1", "L-RAIL-TOP"),
            ("WHEEL-RAIL-2", "WHEEL-2", "R-RAIL-TOP")
        ]
    );
    let i = &m.interactions[m.contact_pairs[0].interaction];
    assert_eq!(i.friction, 0.3);
    assert_eq!(
        i.behavior,
        PressureOverclosure::Hertz {
            constant: p.hertz_constant()
        }
    );
    // Zhai's G at R = 0.42 m: 4.2649e-8 m/N^(2/3), C_H = 1.1353e11 N/m^1.5 (IRJ3D.md §1.4).
    assert!(rel(p.contact.hertz_g, 4.2649e-8) < 1e-4 && rel(p.hertz_constant(), 1.1353e11) < 1e-4);
    // The damaged joint's dip on both pairs (both rails have an IRJ).
    assert_eq!(m.irregularities.len(), 2);
    for (r, pair) in m
        .irregularities
        .iter()
        .zip(["WHEEL-RAIL-1", "WHEEL-RAIL-2"])
    {
        assert_eq!(r.pairs, vec![pair]);
        assert_eq!(
            r.profile,
            IrregularityProfile::CosineDip {
                depth: 0.43e-3,
                wavelength: 2.0,
                start: zj - 0.5
            }
        );
    }
}

/// The rail-bar interface switches between a *Tie (glued) and a frictional contact pair.
#[test]
fn bar_interface_switches_between_tie_and_contact() {
    let mut p = ci();
    let m = read(&p);
    assert!(m.ties.iter().any(|t| t.name == "L-BAR-TIE"
        && t.slave == "L-BAR-FISHING"
        && t.master == "L-RAIL-FISHING"));
    assert!(!m.contact_pairs.iter().any(|c| c.name.contains("BAR")));
    // Only the left rail has an IRJ in the CI case; the dip is on its wheel's pair only.
    assert!(!m.elsets.contains_key("R-ENDPOST") && m.elsets.contains_key("L-ENDPOST"));
    assert_eq!(m.irregularities[0].pairs, vec!["WHEEL-RAIL-1"]);
    p.irj.bar_interface = BarInterface::Contact;
    let deck = write_deck(&p).unwrap();
    let m = railfe::deck::reader::read_str(&deck, "x.inp").unwrap();
    assert!(!m.ties.iter().any(|t| t.name.contains("BAR")));
    let c = m
        .contact_pairs
        .iter()
        .find(|c| c.name == "L-BAR-RAIL")
        .expect("bar contact pair");
    let i = &m.interactions[c.interaction];
    assert_eq!(i.friction, 0.3);
    assert_eq!(
        i.behavior,
        PressureOverclosure::Hard {
            no_separation: false
        }
    );
    assert!(deck.contains("*Contact Pair, interaction=BAR-RAIL"));
}

/// `irj.rails = "none"`: the plain track a joint is compared with. No end-post, bars,
/// bolts, bar ties or joint irregularity; both rails are continuous through the fine zone
/// (one station at the absent joint, no 3 mm slices), with the same element count per
/// rail as the continuous rail of the CI case; the model prepares.
#[test]
fn a_plain_track_has_no_joint() {
    let mut p = ci();
    p.irj.rails = IrjRails::None;
    let m = read(&p);
    for s in ["ENDPOST", "BARS", "BOLTS", "BAR-IN", "BAR-OUT"] {
        assert!(
            m.elsets.get(s).is_none_or(|e| e.members.is_empty()),
            "{s} in a plain track"
        );
    }
    assert!(m.ties.iter().all(|t| !t.name.contains("BAR")));
    assert!(m.irregularities.is_empty());
    let joint = read(&ci());
    let rail = |m: &Model, pre: &str| {
        set(m, &format!("{pre}-RAIL-LEFT"), false).len()
            + set(m, &format!("{pre}-RAIL-RIGHT"), false).len()
    };
    // The CI case's right rail (x < 0, prefix R) carries no IRJ.
    assert_eq!(rail(&m, "R"), rail(&joint, "R"));
    assert_eq!(rail(&m, "L"), rail(&joint, "R"));
    railfe::engine::prepare(&m).unwrap();
}

/// Each rail seat's springs and dashpots add up to diag(kh, kv, kl) and diag(ch, cv, cl) in
/// (x, y, z): sum over the seat of k n n^T (a SPRINGA's stiffness along its unit axis n).
#[test]
fn each_seat_has_the_fastener_stiffness_and_damping() {
    let p = ci();
    let m = read(&p);
    let sleeper_of: BTreeMap<usize, usize> = (1..=13)
        .flat_map(|k| {
            let els = set(&m, &format!("SLEEPER-{k}"), false);
            els.into_iter()
                .flat_map(|e| m.elements[e].nodes.clone())
                .map(move |n| (n, k))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut seats: BTreeMap<(usize, bool, bool), [[f64; 3]; 3]> = BTreeMap::new();
    for el in &m.elements {
        let value = match el.property.map(|i| &m.properties[i]) {
            Some(Property::Spring { stiffness }) if el.etype == ElementType::SPRINGA => *stiffness,
            Some(Property::Dashpot { coefficient }) => *coefficient,
            _ => continue,
        };
        let (a, b) = (m.nodes[el.nodes[0]].x, m.nodes[el.nodes[1]].x);
        let Some(&k) = sleeper_of.get(&el.nodes[1]) else {
            continue;
        };
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let l2 = d.iter().map(|c| c * c).sum::<f64>();
        let entry = seats
            .entry((k, a[0] > 0.0, el.etype == ElementType::DASHPOTA))
            .or_default();
        for i in 0..3 {
            for j in 0..3 {
                entry[i][j] += value * d[i] * d[j] / l2;
            }
        }
    }
    let f = &p.fastener;
    assert_eq!(seats.len(), 13 * 2 * 2);
    for ((k, left, dashpot), mat) in seats {
        let want = if dashpot {
            [f.ch, f.cv, f.cl]
        } else {
            [f.kh, f.kv, f.kl]
        };
        for (i, row) in mat.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                let w = if i == j { want[i] } else { 0.0 };
                assert!(
                    (v - w).abs() <= 1e-9 * want[1],
                    "sleeper {k} left {left} dashpot {dashpot}: [{i}][{j}] = {v} vs {w}"
                );
            }
        }
    }
}

/// The closed-form preloads (arithmetic on the read-back model): for each rigid body,
/// gravity on its masses + the settle's *Cloads on its nodes + its wheels' static loads P
/// at the crown under them sum to zero, forces and moments about the reference node; the
/// wheel load is the C80's weight share, 98.9 t x 9.81 / 8 = 121.3 kN (IRJ3D.md §1.3).
/// Every wheel starts WHEEL_LIFT above the crown's centre-line node.
#[test]
fn every_vehicle_body_starts_in_equilibrium() {
    for p in [c80_short(), ci()] {
        let m = read(&p);
        let settle = &m.steps[0];
        let g = match &settle.dloads[0].kind {
            DloadKind::Gravity {
                magnitude,
                direction,
            } => direction.map(|d| d * magnitude),
            _ => panic!("no gravity"),
        };
        let wheel_load = p.wheel_load();
        assert!(rel(wheel_load, 121.3e3) < 0.005, "{wheel_load}");
        let nominal_crown =
            p.track.sleeper_size[2] + p.track.pad_gap + p.profile().unwrap().key().height;
        let x_rail = 0.5 * p.rail_centre_spacing();
        let mut bodies = 0;
        for rb in &m.rigid_bodies {
            let r0 = m.nodes[rb.ref_node].x;
            let mut f = [0.0; 3];
            let mut mo = [0.0; 3];
            let mut add = |at: [f64; 3], force: [f64; 3]| {
                let r = [at[0] - r0[0], at[1] - r0[1], at[2] - r0[2]];
                for k in 0..3 {
                    f[k] += force[k];
                }
                mo[0] += r[1] * force[2] - r[2] * force[1];
                mo[1] += r[2] * force[0] - r[0] * force[2];
                mo[2] += r[0] * force[1] - r[1] * force[0];
            };
            let mut mass = 0.0;
            let nodes: Vec<usize> = std::iter::once(rb.ref_node)
                .chain(rb.nodes.iter().copied())
                .collect();
            for el in m
                .elements
                .iter()
                .filter(|el| el.etype == ElementType::MASS && nodes.contains(&el.nodes[0]))
            {
                let Some(Property::Mass { mass: mm }) = el.property.map(|i| &m.properties[i])
                else {
                    panic!()
                };
                mass += mm;
                add(m.nodes[el.nodes[0]].x, g.map(|c| c * mm));
            }
            for c in &settle.cloads {
                for &n in c.nodes.iter().filter(|n| nodes.contains(n)) {
                    let mut force = [0.0; 3];
                    force[(c.dof - 1) as usize] = c.magnitude;
                    add(m.nodes[n].x, force);
                }
            }
            // Preloaded springs (the C80's secondary nests): a SPRINGA from a to b with
            // axial force T (tension positive) pulls b towards a and a towards b.
            for bolt in &settle.bolt_loads {
                let Some(t) = bolt.force else { continue };
                for &e in &bolt.elements {
                    let el = &m.elements[e];
                    if el.etype != ElementType::SPRINGA {
                        continue;
                    }
                    let (a, bn) = (el.nodes[0], el.nodes[1]);
                    let (xa, xb) = (m.nodes[a].x, m.nodes[bn].x);
                    let d = [xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]];
                    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let n = d.map(|c| c / l);
                    if nodes.contains(&a) {
                        add(xa, n.map(|c| t * c));
                    }
                    if nodes.contains(&bn) {
                        add(xb, n.map(|c| -t * c));
                    }
                }
            }
            // Wheels: the tread's lowest node stands WHEEL_LIFT above the crown's centre-line
            // node under it (the reader refuses an initial overclosure); the balance holds with
            // the static wheel load P at that node, the contact force the settle brings in.
            let treads: Vec<usize> = rb
                .elements
                .iter()
                .copied()
                .filter(|&e| m.elements[e].etype == ElementType::R3D4)
                .collect();
            if !treads.is_empty() {
                for side in [-1.0, 1.0] {
                    let lowest = treads
                        .iter()
                        .flat_map(|&e| m.elements[e].nodes.clone())
                        .map(|n| m.nodes[n].x)
                        .filter(|x| (x[0] - side * x_rail).abs() < 1e-9)
                        .map(|x| x[1])
                        .fold(f64::INFINITY, f64::min);
                    let crown = set(&m, "CROWN-UNDER-WHEELS", true)
                        .iter()
                        .map(|&n| m.nodes[n].x)
                        .find(|x| {
                            (x[0] - side * x_rail).abs() < 1e-9 && (x[2] - r0[2]).abs() < 1e-9
                        })
                        .unwrap_or_else(|| panic!("no crown node under the wheel at {r0:?}"));
                    // The section's crown node is the profile's top to its arc sampling: the
                    // polygon's chords stay within 0.005 mm of the arcs (profile.rs
                    // CHORD_TOLERANCE, in mm).
                    assert!(
                        (crown[1] - nominal_crown).abs() <= 5e-6,
                        "crown node at {} vs the profile's {nominal_crown}",
                        crown[1]
                    );
                    let lift = lowest - crown[1];
                    assert!((lift - WHEEL_LIFT).abs() < 1e-12, "lift {lift}");
                    add([side * x_rail, crown[1], r0[2]], [0.0, wheel_load, 0.0]);
                }
            }
            let scale = mass * 9.81;
            assert!(
                f.iter().all(|c| c.abs() <= 1e-9 * scale),
                "body at {r0:?}: force {f:?}"
            );
            assert!(
                mo.iter().all(|c| c.abs() <= 1e-9 * scale),
                "body at {r0:?}: moment {mo:?}"
            );
            bodies += 1;
        }
        assert_eq!(
            bodies,
            if p.vehicle.model == VehicleModel::C80 {
                7
            } else {
                1
            }
        );
    }
}

/// The CI case: its size, and the stable increment railfe computes for it, set by the steel
/// (the end-post's two 3 mm layers do not set it, as the module doc computes); every tie's
/// slave nodes are tied; the wheel pairs are the 3D wheel-rail contact.
#[test]
fn ci_case_size_and_stable_increment() {
    let p = ci();
    let m = read(&p);
    let mut by: BTreeMap<&str, usize> = BTreeMap::new();
    for el in &m.elements {
        *by.entry(el.etype.name()).or_default() += 1;
    }
    println!(
        "CI case: {} nodes, {} elements {by:?}",
        m.nodes.len(),
        m.elements.len()
    );
    for s in [
        "RAILS",
        "ENDPOST",
        "BARS",
        "SLEEPERS",
        "BALLAST",
        "FASTENERS",
    ] {
        println!("  {s}: {}", set(&m, s, false).len());
    }
    let (engine, state) = railfe::engine::prepare(&m).unwrap();
    // Every tie slave node is tied: the bars' nodes on a rail facet edge used to miss
    // contact::geometry::project_on_quad's 1e-13 step test at z of metres on 10 mm facets.
    let tied: std::collections::HashSet<u32> = engine.ties.slaves.iter().copied().collect();
    for t in &m.ties {
        let slaves = railfe::engine::prepare::surface_nodes(&m, &m.surfaces[&t.slave]);
        let untied = slaves
            .iter()
            .filter(|&&n| !tied.contains(&(n as u32)))
            .count();
        println!("tie {}: {} slaves, {untied} untied", t.name, slaves.len());
        assert_eq!(untied, 0, "{}: {untied} of {}", t.name, slaves.len());
    }
    let (dt, at) = railfe::run::first_step_increment(&engine, &state, &m, 0.9).unwrap();
    let e = at.element.unwrap();
    println!(
        "stable increment {dt:.4e} s, set by element {} in {:?}",
        m.element_name(e),
        m.elsets
            .iter()
            .filter(|(_, s)| s.members.binary_search(&e).is_ok())
            .map(|(k, _)| k.clone())
            .collect::<Vec<_>>()
    );
    // Steel c_d = sqrt(E (1 - nu) / ((1 + nu)(1 - 2 nu) rho)) = 6001 m/s: a 10 mm cube's
    // breathing mode (1.36 x 2 c_d / L, README) gives 0.9 x 2 / (2.72 c_d / L) = 1.10 us;
    // the section's smaller edges (down to about 0.6 h) bring it lower.
    let c_steel = (210e9 * 0.7 / (1.3 * 0.4 * 7850.0f64)).sqrt();
    assert!(
        dt < 0.9 * 0.010 / (1.36 * c_steel) && dt > 0.3 * 0.9 * 0.010 / (1.36 * c_steel),
        "{dt}"
    );
    assert!(
        !set(&m, "ENDPOST", false).contains(&e),
        "the end-post sets the increment"
    );
}

// ------------------------------------------------------------------------------------------
// Runs of the generated deck (written to a file, read by `deck::read`, run by `run::run`).

/// history.csv of a run: header and rows.
struct History {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl History {
    fn read(dir: &Path) -> History {
        History::read_file(&dir.join("history.csv"))
    }
    fn read_file(path: &Path) -> History {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(|h| h.trim_matches('"').to_string())
            .collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        History { header, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[i]).collect()
    }
    /// The columns whose name starts with `prefix`.
    fn cols(&self, prefix: &str) -> Vec<String> {
        self.header
            .iter()
            .filter(|h| h.starts_with(prefix))
            .cloned()
            .collect()
    }
    /// Value of a column at the last row at or before time t.
    fn at(&self, name: &str, t: f64) -> f64 {
        let time = self.col("time");
        let i = time.partition_point(|&s| s <= t * (1.0 + 1e-9)).max(1) - 1;
        self.col(name)[i]
    }
}

/// Write the deck of `p` to `<target tmp>/<name>/<name>.inp`, read it back and run it (the
/// steps after `keep_steps` dropped); the output directory.
fn run_generated(
    p: &Irj3dParams,
    name: &str,
    keep_steps: usize,
) -> (std::path::PathBuf, railfe::output::summary::Summary, Model) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let deck = dir.join(format!("{name}.inp"));
    std::fs::write(&deck, write_deck(p).unwrap()).unwrap();
    let mut model = railfe::deck::read(&deck).unwrap_or_else(|e| panic!("deck error: {e}"));
    model.steps.truncate(keep_steps);
    let mut opts = railfe::run::RunOptions::new(dir.clone(), name);
    opts.threads = 2;
    opts.quiet = true;
    let out = railfe::run::run(model.clone(), &opts).unwrap_or_else(|e| panic!("run error: {e}"));
    println!(
        "{name}: {} elements, {} increments, dt {:.4e}-{:.4e} s, wall {:.1} s, {:.1} ns per element-increment, energy error {:.2e}",
        out.summary.elements,
        out.summary.increments,
        out.summary.dt_min,
        out.summary.dt_max,
        out.summary.wall_time_s,
        out.summary.ns_per_element_increment,
        out.summary.max_energy_error
    );
    (dir, out.summary, model)
}

/// The BOEF influence factor eta(x) = exp(-x) (cos x + sin x) of the deflection (and the
/// support reaction) at lambda x from a point load (Hetenyi).
fn eta(x: f64) -> f64 {
    (-x).exp() * (x.cos() + x.sin())
}

/// Failed checks, collected so that a run reports every figure before it fails.
#[derive(Default)]
struct Checks(Vec<String>);

impl Checks {
    fn check(&mut self, ok: bool, what: String) {
        println!("{} {what}", if ok { "ok    " } else { "FAILED" });
        if !ok {
            self.0.push(what);
        }
    }
    fn done(self) {
        assert!(self.0.is_empty(), "failed: {:#?}", self.0);
    }
}

/// The settle's checks shared by both runs: wheel loads, the Hertz approach of the wheel
/// on the continuous rail (wheel 2, right rail), bolts. `t` is the settle's end.
fn static_checks(p: &Irj3dParams, h: &History, m: &Model, t: f64, c: &mut Checks) {
    let load = p.wheel_load();
    // Each wheel carries the weight share P = 121.3 kN (IRJ3D.md §1.3; a wheelset free to
    // roll shares its axle load equally whatever the rails' stiffness, unless friction
    // holds the roll): 1 % (the issue; a critically damped settle leaves 0.2 % of a mode's
    // initial amplitude after 8.4 / omega, inputs/irj_3d_ci.toml).
    let mut sum = 0.0;
    for pair in ["WHEEL-RAIL-1", "WHEEL-RAIL-2"] {
        let f = h.at(&format!("CFN:{pair}"), t);
        sum += f;
        c.check(
            rel(f, load) < 0.01,
            format!(
                "wheel load {pair}: {f:.1} N vs P = {load:.1} N ({:+.2} %)",
                100.0 * (f / load - 1.0)
            ),
        );
    }
    // Their sum is the axle load 2P, whatever holds the split (vertical equilibrium): 1 %.
    c.check(
        rel(sum, 2.0 * load) < 0.01,
        format!(
            "axle load {sum:.1} N vs 2P = {:.1} N ({:+.2} %)",
            2.0 * load,
            100.0 * (sum / (2.0 * load) - 1.0)
        ),
    );
    // Hertz approach of the wheel on the continuous rail: the kernel's own, -COPEN (the
    // approach to the rail top averaged over the contact patch, `ContactSearch`), against
    // the closed form (P / C_H)^(2/3) = 104.5 um (IRJ3D.md §1.4); 2 %: 1.5 x the load's 1 %
    // (delta ~ F^(2/3)) plus 0.5 % for the settle's residual motion.
    let closed = p.hertz_approach();
    assert!(rel(closed, 104.5e-6) < 0.005, "{closed}");
    let delta = -h.at("COPEN:WHEEL-RAIL-2", t);
    c.check(
        rel(delta, closed) < 0.02,
        format!(
            "Hertz approach of wheel 2: {:.2} um vs (P / C_H)^(2/3) = {:.2} um",
            delta * 1e6,
            closed * 1e6
        ),
    );
    // The same from the motions, to the crown node under the wheel: the tread started
    // WHEEL_LIFT above it, delta_node = u_crown - (u_centre + UR3 x_wheel) - WHEEL_LIFT.
    // Reported, not checked: the node sinks below the patch mean by the rail mesh's own
    // dent under the contact force (the FE rail's share of the local deformation, which a
    // finer mesh makes deeper), so delta_node < delta.
    let centre = set(m, "WHEELSETS", true)[0];
    let crown = set(m, "CROWN-WHEEL-2", true)[0];
    let x_wheel = m.nodes[crown].x[0] - m.nodes[centre].x[0];
    let u_c = h.at(&format!("U2:{}", m.node_name(crown)), t);
    let u_w = h.at(&format!("U2:{}", m.node_name(centre)), t);
    let th = h.at(&format!("UR3:{}", m.node_name(centre)), t);
    let node = u_c - (u_w + th * x_wheel) - WHEEL_LIFT;
    println!(
        "approach of wheel 2 to the crown node under it {:.2} um (the node's dent below the patch mean {:.2} um)",
        node * 1e6,
        (delta - node) * 1e6
    );
    // Bolt forces: the settle holds the preload T / (K D) = 1050 / (0.22 x 0.024) = 198.9 kN
    // (seed 004 §5.1) in every bolt once the ramp is over; 1 % (the issue).
    let preload = p.bolt_preload();
    assert!(rel(preload, 198.9e3) < 0.001, "{preload}");
    let bolts = h.cols("SF1:");
    assert_eq!(bolts.len(), 6);
    for b in &bolts {
        let f = h.at(b, t);
        c.check(
            rel(f, preload) < 0.01,
            format!("bolt {b}: {f:.1} N vs {preload:.1} N"),
        );
    }
}

/// Static equilibrium after the settle, the wheelset standing on the joint (the CI case's
/// deck with the axle over the end-post, settle step only): wheel loads, Hertz approach,
/// bolts; the continuous rail's deflection and rail-seat loads against the
/// beam-on-elastic-foundation bracket; the joint's deflection against the continuous
/// rail's.
///
/// The settle is longer and less damped than the CI deck's (0.04 s at alpha = 500 1/s
/// instead of 0.025 s at 748): standing on the joint, the wheel over the 0.43 mm dip sinks
/// further than the other, and the wheelset's roll towards equal loads is the settle's
/// slowest motion, overdamped under the mass-proportional damping (its rate falls as
/// 1 / alpha): at 25 ms and alpha = 748 it was still creeping at 0.3 urad/ms with the
/// loads at -1.12 / +1.11 %. Measured 2026-12-25 (AMD EPYC, 2 threads, other jobs
/// running): 56 632 increments in 1058 s; loads -0.62 / +0.60 %, approach 104.92 um, bolts
/// 198.9 kN, continuous rail 0.726 mm, seats 44.2 kN, joint deflection ratio 1.016.
/// `cargo test --release --test mesh_irj_3d -- --ignored static_equilibrium --nocapture`.
#[test]
#[ignore]
fn static_equilibrium_with_the_wheelset_on_the_joint() {
    let mut p = ci();
    p.run.start_last_axle_z = p.irj.z;
    p.run.settle_time = 0.04;
    p.run.settle_alpha = Some(500.0);
    let (dir, summary, m) = run_generated(&p, "irj3d_static", 1);
    let h = History::read(&dir);
    let t = p.run.settle_time;
    let mut c = Checks::default();
    c.check(
        summary.max_energy_error < 0.01,
        format!("energy balance error {:.2e}", summary.max_energy_error),
    );
    static_checks(&p, &h, &m, t, &mut c);
    // The continuous (right) rail under wheel 2, midway between the sleepers at 3.9 and
    // 4.5 m: the foot's deflection inside the BOEF bracket (IRJ3D.md §1.8, V5:
    // P lambda / (2k) for the two ballast stiffnesses, 0.62-0.71 mm), 15 % (V5: the
    // ballast is a continuum, not a Winkler bed, and the support is discrete).
    let boef = p.boef();
    let (lo, hi) = p.boef_deflection();
    assert!(
        rel(lo, 0.62e-3) < 0.03 && rel(hi, 0.71e-3) < 0.03,
        "{lo} {hi}"
    );
    let foot = set(&m, "FOOT-WHEEL-2", true)[0];
    let w = -h.at(&format!("U2:{}", m.node_name(foot)), t);
    c.check(
        w > 0.85 * lo && w < 1.15 * hi,
        format!(
            "continuous rail deflection {:.3} mm, BOEF {:.3}-{:.3} mm",
            w * 1e3,
            lo * 1e3,
            hi * 1e3
        ),
    );
    // Its two seats, 0.3 m either side of the wheel: each carries P lambda a / 2 x
    // eta(lambda a / 2) (the 48-50 kN bracket of a seat under the wheel times the BOEF
    // influence at 0.3 m), kv x (mean U2 of the seat's sleeper nodes - of its rail nodes); 15 %.
    let kv = p.fastener.kv;
    let a = p.track.sleeper_spacing;
    let bracket = boef.map(|b| b.seat_load * eta(b.lambda * 0.5 * a));
    let (s_lo, s_hi) = (bracket[0].min(bracket[1]), bracket[0].max(bracket[1]));
    assert!(boef
        .iter()
        .all(|b| b.seat_load > 47e3 && b.seat_load < 51e3));
    for (k, z) in p.sleeper_positions().iter().enumerate() {
        if (z - p.irj.z).abs() > 0.5 * a + 1e-9 {
            continue;
        }
        let rail = h.at(&format!("U2:mean(R-SEAT-{}-RAIL)", k + 1), t);
        let sleeper = h.at(&format!("U2:mean(R-SEAT-{}-SLEEPER)", k + 1), t);
        let load = kv * (sleeper - rail);
        c.check(
            load > 0.85 * s_lo && load < 1.15 * s_hi,
            format!(
                "seat R-{} at z {z:.2} m: {:.2} kN, BOEF {:.2}-{:.2} kN",
                k + 1,
                load / 1e3,
                s_lo / 1e3,
                s_hi / 1e3
            ),
        );
    }
    // The joint's deflection (left rail, the foot 50 mm either side of the end-post) between
    // the continuous rail's at the same z (right rail) and twice it: 1 for a joint as stiff
    // as the rail, 2 for a free hinge (IRJ3D.md V6; BOEF: a hinge doubles w0).
    let foot_u2 = |name: &str| h.at(&format!("U2:{}", m.node_name(set(&m, name, true)[0])), t);
    let mean = |pre: &str| {
        0.5 * (foot_u2(&format!("{pre}-FOOT-M050")) + foot_u2(&format!("{pre}-FOOT-P050")))
    };
    let (joint, plain) = (-mean("L"), -mean("R"));
    c.check(
        joint > plain && joint < 2.0 * plain,
        format!(
            "joint deflection {:.3} mm, continuous {:.3} mm, ratio {:.3}",
            joint * 1e3,
            plain * 1e3,
            joint / plain
        ),
    );
    c.done();
}

/// The end-post crossing of the CI case (inputs/irj_3d_ci.toml: one wheelset, 8.1 m of
/// track, 10 mm mesh, 60 km/h). The static state at the end of the settle (wheel loads,
/// Hertz approach, bolts, the continuous rail's seat load under the wheel over a sleeper),
/// then the crossing: P1/P2 of the wheel on the IRJ rail, the bars' and the rail's peak von
/// Mises, energy balance, hourglass energy, bolts, the joint's deflection.
///
/// 101 763 increments of 67 090 elements: 1505 s on the shared 2-core AMD EPYC with two
/// other builds running (227 ns per element-increment; validation/README.md gives the
/// figures it measured). The longest test of the suite, and the one that runs the 3D joint
/// end to end: `cargo test --release --test mesh_irj_3d ci_crossing -- --nocapture`.
#[test]
fn ci_crossing() {
    let p = ci();
    let (dir, summary, m) = run_generated(&p, "irj3d_ci", 3);
    let h = History::read(&dir);
    let u = &p.run;
    let t_settle = u.settle_time;
    let mut c = Checks::default();
    static_checks(&p, &h, &m, t_settle, &mut c);
    c.done();
    // The right wheel stands over the sleeper at 3.9 m on the continuous rail: its seat
    // carries P lambda a / 2 (IRJ3D.md §1.8: 48-50 kN), kv x the seat's mean U2 difference;
    // 15 % (V5).
    let boef = p.boef();
    let (s_lo, s_hi) = (
        boef[0].seat_load.min(boef[1].seat_load),
        boef[0].seat_load.max(boef[1].seat_load),
    );
    let k = p
        .sleeper_positions()
        .iter()
        .position(|z| (z - u.start_last_axle_z).abs() < 1e-9)
        .expect("the CI wheelset starts over a sleeper")
        + 1;
    let seat = p.fastener.kv
        * (h.at(&format!("U2:mean(R-SEAT-{k}-SLEEPER)"), t_settle)
            - h.at(&format!("U2:mean(R-SEAT-{k}-RAIL)"), t_settle));
    println!(
        "seat under the right wheel: {:.2} kN, BOEF {:.2}-{:.2} kN",
        seat / 1e3,
        s_lo / 1e3,
        s_hi / 1e3
    );
    assert!(seat > 0.85 * s_lo && seat < 1.15 * s_hi, "{seat}");
    let (lo, hi) = p.boef_deflection();
    let foot = set(&m, "FOOT-WHEEL-2", true)[0];
    let w = -h.at(&format!("U2:{}", m.node_name(foot)), t_settle);
    println!(
        "continuous rail deflection over the sleeper {:.3} mm, BOEF {:.3}-{:.3} mm",
        w * 1e3,
        lo * 1e3,
        hi * 1e3
    );
    assert!(w > 0.85 * lo && w < 1.15 * hi, "{w}");

    // The crossing: the wheel reaches the joint at t_j (the launch's smooth step covers
    // V T / 2).
    let t_run = t_settle + u.launch_time;
    let t_j = t_run + (p.irj.z - (u.start_last_axle_z + 0.5 * u.speed * u.launch_time)) / u.speed;
    let time = h.col("time");
    let f = h.col("CFN:WHEEL-RAIL-1");
    let load = p.wheel_load();
    let first = time.partition_point(|&s| s < t_run);
    let (ts, fs) = (&time[first..], &f[first..]);
    let opts = railfe::post::impact::ImpactOptions {
        start: Some(t_j - 2e-3),
        static_load: Some(load),
        ..Default::default()
    };
    let peaks = railfe::post::impact::impact_peaks(ts, fs, &opts).unwrap();
    let fmax = fs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "joint at t = {t_j:.4} s: P1 {:.1} kN at {:.4} s ({:.3} P0), P2 {:.1} kN at {:.4} s ({:.3} P0), largest {:.1} kN",
        peaks.p1.value / 1e3,
        peaks.p1.time,
        peaks.p1.factor,
        peaks.p2.value / 1e3,
        peaks.p2.time,
        peaks.p2.factor,
        fmax / 1e3
    );
    // Bounds: at least the lumped wheel-track model's peak over the same 0.43 mm, 1 m dip at
    // 60 km/h, 123.4 kN (IRJ3D.md §1.8; the FE joint adds its stiffness step), less 3 % (the
    // V7 agreement of the 3D contact with that model); at most Xiao's 207 kN at 60 km/h over
    // the sharper measured profile (seed 004 Fig. 24), plus 15 % (V10).
    assert!(fmax > 0.97 * 123.4e3, "{fmax}");
    assert!(
        peaks.p1.value < 1.15 * 207e3 && peaks.p2.value < 1.15 * 207e3,
        "{peaks:?}"
    );
    // Peak von Mises over the crossing: the bars below their 520 MPa yield and the rail near
    // the joint below 780 MPa, the levels Xiao's plate and rail reach only at 0.55 and
    // 0.85 mm deep joints (seed 004 Fig. 22; this one is 0.43 mm).
    let after = |name: &str| {
        h.col(name)[first..]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (bar_in, bar_out, rail) = (
        after("MISES:max(BAR-IN)"),
        after("MISES:max(BAR-OUT)"),
        after("MISES:max(RAIL-NEAR-JOINT)"),
    );
    println!(
        "peak von Mises: bar in {:.1} MPa, bar out {:.1} MPa, rail near the joint {:.1} MPa, end-post {:.1} MPa",
        bar_in / 1e6,
        bar_out / 1e6,
        rail / 1e6,
        after("MISES:max(ENDPOST)") / 1e6
    );
    assert!(bar_in.max(bar_out) < 520e6 && rail < 780e6);
    assert!(rail > 0.0 && bar_in > 0.0);
    // Energy balance (DESIGN.md: the first health check; IRJ3D.md V14: < 1 %) and hourglass
    // energy < 5 % of the internal energy at the end.
    let ie = *h.col("ALLIE").last().unwrap();
    let ae = *h.col("ALLAE").last().unwrap();
    println!(
        "energy balance error {:.3e}; hourglass {:.3e} J of internal {:.3e} J ({:.2} %)",
        summary.max_energy_error,
        ae,
        ie,
        100.0 * ae / ie
    );
    assert!(
        summary.max_energy_error < 0.01,
        "{}",
        summary.max_energy_error
    );
    assert!(ae < 0.05 * ie, "{ae} vs {ie}");
    // The bolts keep their preload within 2 % through the crossing (fixed at their length
    // from the launch on; glued bars carry the joint's load, IRJ3D.md §2.3).
    let preload = p.bolt_preload();
    for b in h.cols("SF1:") {
        let c = h.col(&b);
        let worst = c[first..]
            .iter()
            .map(|v| (v / preload - 1.0).abs())
            .fold(0.0, f64::max);
        println!(
            "bolt {b}: largest deviation from the preload {:.3} %",
            100.0 * worst
        );
        assert!(worst < 0.02, "{b}: {worst}");
    }
    // The joint's deflection as the wheel passes (foot 50 mm either side of the end-post,
    // the IRJ rail) against the continuous rail's at the same stations under the other wheel
    // of the axle: between 1 and 2 (IRJ3D.md V6).
    let peak = |pre: &str, at: &str| {
        let n = set(&m, &format!("{pre}-FOOT-{at}"), true)[0];
        -h.col(&format!("U2:{}", m.node_name(n)))[first..]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    };
    for at in ["M050", "P050"] {
        let (joint, plain) = (peak("L", at), peak("R", at));
        println!(
            "peak deflection at {at}: joint {:.3} mm, continuous {:.3} mm, ratio {:.3}",
            joint * 1e3,
            plain * 1e3,
            joint / plain
        );
        assert!(
            joint > plain && joint < 2.0 * plain,
            "{at}: {joint} vs {plain}"
        );
    }
}

/// The C80 wagon standing on the short track (`c80_short`: 16.2 m, four wheelsets, the
/// joint midway between two sleepers), settle (40 ms) and launch: every wheel load, the
/// primary boxes' and the secondary nests' static deflections, the car body at rest, the
/// bolts.
///
/// The launch is shortened to 10 ms (the test needs the car body free on its held nests
/// for a while, not a gentle start); every body's dof 3 follows the same prescribed
/// velocity, so the launch itself loads no suspension.
/// `cargo test --release --test mesh_irj_3d -- --ignored c80 --nocapture`.
#[test]
#[ignore]
fn c80_static_equilibrium_and_suspension_deflections() {
    let mut p = c80_short();
    p.run.launch_time = 0.01;
    // The default model's settle length: with the CI deck's 25 ms the four wheelsets'
    // loads were still creeping in (up 0.7 kN over its last 2.5 ms, at -0.5 to -1.3 %).
    p.run.settle_time = 0.04;
    let (dir, summary, m) = run_generated(&p, "irj3d_c80_static", 2);
    let h = History::read(&dir);
    let v = &p.vehicle;
    let t_settle = p.run.settle_time;
    let t_launch = t_settle + p.run.launch_time;
    // Static values: means over the step's last millisecond. The rails ring at 1.7-2 kHz
    // (+-1 kN in a wheel load at 0.1 ms samples, the settle's alpha damps a mode at
    // alpha / 2 whatever its frequency, and the rail head's local modes are the last to
    // go); a whole number of those periods within 1 ms averages them out to a few %.
    let mean_before = |col: &str, t: f64| {
        let time = h.col("time");
        let c = h.col(col);
        let idx: Vec<usize> = (0..time.len())
            .filter(|&i| time[i] > t - 1e-3 - 1e-9 && time[i] <= t + 1e-9)
            .collect();
        idx.iter().map(|&i| c[i]).sum::<f64>() / idx.len() as f64
    };
    let mut c = Checks::default();
    // Energy balance over the settle: ETOTAL against the work put in (gravity, the
    // preloads and pretensions), 1 % (IRJ3D.md V14), not the summary's error, which the
    // launch's 14 MJ of prescribed motion would dilute. All eight wheels of this case
    // stand on the coarse rail cells (0.15 m), where the crown's humps made the contact
    // point hop (1.25 % until commit 410b1f0; 2.65e-6 after it).
    let energy = History::read_file(&dir.join("energy.csv"));
    let (etotal, allwk) = (energy.at("ETOTAL", t_settle), energy.at("ALLWK", t_settle));
    c.check(
        etotal.abs() < 0.01 * allwk,
        format!(
            "energy balance over the settle: ETOTAL {etotal:.1} J of ALLWK {allwk:.1} J ({:.2e}); summary {:.2e}",
            etotal / allwk,
            summary.max_energy_error
        ),
    );
    // Every wheel carries the weight share P = M g / 8 = 121.3 kN (IRJ3D.md §1.3): 1 %
    // (the issue).
    let load = p.wheel_load();
    let pairs = h.cols("CFN:WHEEL-RAIL-");
    assert_eq!(pairs.len(), 8);
    for pair in &pairs {
        let f = mean_before(pair, t_settle);
        c.check(
            rel(f, load) < 0.01,
            format!(
                "wheel load {pair}: {:.2} kN vs P = {:.2} kN ({:+.2} %)",
                f / 1e3,
                load / 1e3,
                100.0 * (f / load - 1.0)
            ),
        );
    }
    let g = v.gravity;
    // Suspension deflections: a spring's compression is its compressive force over its
    // stiffness. Closed forms: a secondary nest carries M_c g / 4 (45.8 mm at 4.89 MN/m),
    // a primary box (M_c / 8 + M_t / 4) g (IRJ3D.md §1.3, the vehicle's statics); 2 % (the
    // issue). The primary's S11 is its change from the preload its *Cloads carry (the
    // generator's history doc), the secondary's its whole force (a pretensioned nest).
    let groups = [
        (
            "SECONDARY-SPRINGS",
            v.secondary_kv,
            0.25 * v.car_body_mass * g,
            0.0,
        ),
        (
            "PRIMARY-SPRINGS",
            v.primary_kv,
            (0.125 * v.car_body_mass + 0.25 * v.bogie_mass) * g,
            (0.125 * v.car_body_mass + 0.25 * v.bogie_mass) * g,
        ),
    ];
    for (group, k, static_force, cload) in groups {
        let closed = static_force / k;
        let members = &m.elsets[group].members;
        assert_eq!(
            members.len(),
            if group == "PRIMARY-SPRINGS" { 8 } else { 4 }
        );
        for &e in members {
            let col = format!("S11:{}", m.element_name(e));
            // The secondary also at the launch's end: the car body free on the held nests.
            // Not the primary: the 10 ms launch (a peak acceleration of 1.875 V / T = 3100 m/s^2 on every
            // body's dof 3) sets the wheelsets bouncing, +-10 % in the wheel loads.
            let times: &[(&str, f64)] = if group == "SECONDARY-SPRINGS" {
                &[("settle", t_settle), ("launch", t_launch)]
            } else {
                &[("settle", t_settle)]
            };
            for &(when, t) in times {
                let compression = (cload - mean_before(&col, t)) / k;
                c.check(
                    rel(compression, closed) < 0.02,
                    format!(
                        "{group} {col} at the {when}'s end: deflection {:.3} mm vs {:.3} mm ({:+.2} %)",
                        compression * 1e3,
                        closed * 1e3,
                        100.0 * (compression / closed - 1.0)
                    ),
                );
            }
        }
    }
    // The car body at rest in equilibrium on its nests through the settle and after it,
    // free on the held nests: its vertical speed stays below what 1 % of a nest's force
    // (k_2 x 0.46 mm) would give it in a quarter of its 2.3 Hz period, 0.46 mm x omega =
    // 6.7 mm/s.
    let car = m
        .rigid_bodies
        .iter()
        .find(|rb| {
            rb.nodes
                .iter()
                .any(|n| m.nsets["CAR-BODY-SPRING-ENDS"].members.contains(n))
        })
        .expect("the car body's rigid body")
        .ref_node;
    let v2 = h.col(&format!("V2:{}", m.node_name(car)));
    let vmax = v2.iter().map(|x| x.abs()).fold(0.0, f64::max);
    c.check(
        vmax < 6.7e-3,
        format!("car body's largest vertical speed {:.3} mm/s", vmax * 1e3),
    );
    let preload = p.bolt_preload();
    for b in h.cols("SF1:") {
        let f = h.at(&b, t_settle);
        c.check(
            rel(f, preload) < 0.01,
            format!("bolt {b}: {f:.1} N vs {preload:.1} N"),
        );
    }
    c.done();
}

/// Smooth rolling on the generated rail: a plain track (`irj.rails = "none"`) with the
/// default 8 mm fine zone, one wheelset at 60 km/h over the fine zone, the contact force's
/// component at the element-passing frequency V / h over 32 cells after the launch (the
/// issue: below 2 % of the static load).
///
/// The settle is cut to 15 ms (the load is in to 2.4 %: 1 - (1 + w t) exp(-w t) at w =
/// 374 rad/s, inputs/irj_3d_ci.toml), which moves the force's mean, not its 2 kHz
/// content; the window starts 20 mm after the launch, whose end rings the rail head at
/// 1.7-1.8 kHz (five Hann bins below V / h: leakage below 1e-3 of that ringing).
///
/// FAILS today (issue 10 open): measured 2026-12-25 (AMD EPYC, 2 threads, another run
/// on the cores; 107 270 elements, 113 432 increments, 2234 s), both wheels 2.51 % of P
/// in a sharp line at 2100 Hz = V / 7.94 mm (the window's stations are 7.94 mm, one 6.25
/// mm next to a rail-seat edge), 0.03 % at 2 V / h, everything else in 0.5-5 kHz below
/// 0.9 %. The block of `tests/wheel_rail_3d.rs` (8 mm, the same kernel) stays below 2 %:
/// on the generated rail V / h lies just above the wheel's mode on the rail head's local
/// mass (1.7-1.8 kHz), which amplifies the passing ripple.
/// `cargo test --release --test mesh_irj_3d -- --ignored smooth_rolling --nocapture`.
#[test]
#[ignore]
fn smooth_rolling_on_the_generated_8_mm_rail() {
    let mut p = ci();
    p.irj.rails = IrjRails::None;
    p.mesh.fine_size = 0.008;
    p.irregularity.depth = 0.0;
    let u = &mut p.run;
    // The fine zone is 3.6-4.8 m; the launch's smooth step covers V T / 2 = 0.167 m.
    u.start_last_axle_z = 3.65;
    u.settle_time = 0.015;
    u.history_interval = 2e-5;
    let cells = 32.0;
    let h_fine = p.mesh.fine_size;
    let z_launch = p.run.start_last_axle_z + 0.5 * p.run.speed * p.run.launch_time;
    let (z_a, z_b) = (z_launch + 0.02, z_launch + 0.02 + cells * h_fine);
    p.run.travel = z_b - z_launch + 0.01;
    assert!(z_b < p.irj.z + p.mesh.fine_half_length - 0.1);
    let (dir, summary, m) = run_generated(&p, "irj3d_rolling_8mm", 3);
    let h = History::read(&dir);
    let u = &p.run;
    let t_run = u.settle_time + u.launch_time;
    let (t_a, t_b) = (
        t_run + (z_a - z_launch) / u.speed,
        t_run + (z_b - z_launch) / u.speed,
    );
    // The rail's stations under the window (those of the right rail's nodes): their spacing
    // is h = 8 mm, shortened where a key station (a rail-seat edge, a bolt position of the
    // absent joint) ends an interval, so the passing line lies between V / h_max and
    // V / h_min: the largest amplitude over that band is the ripple.
    let mut zs: Vec<f64> = ["R-RAIL-LEFT", "R-RAIL-RIGHT"]
        .iter()
        .flat_map(|s| set(&m, s, false))
        .flat_map(|e| m.elements[e].nodes.clone())
        .map(|n| m.nodes[n].x[2])
        .filter(|&z| z >= z_a - 1e-9 && z <= z_b + 1e-9)
        .collect();
    zs.sort_by(f64::total_cmp);
    zs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let gaps: Vec<f64> = zs.windows(2).map(|w| w[1] - w[0]).collect();
    let (h_min, h_max) = gaps
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
    println!(
        "window {z_a:.3}-{z_b:.3} m ({t_a:.4}-{t_b:.4} s): {} stations, spacing {:.3}-{:.3} mm",
        zs.len(),
        h_min * 1e3,
        h_max * 1e3
    );
    assert!(h_max <= h_fine + 1e-9 && h_min > 0.5 * h_fine);
    let time = h.col("time");
    let load = p.wheel_load();
    for pair in ["WHEEL-RAIL-1", "WHEEL-RAIL-2"] {
        let f = h.col(&format!("CFN:{pair}"));
        let (f_lo, f_hi) = (u.speed / h_max, u.speed / h_min);
        let n = 40;
        let amp = |scale: f64| {
            (0..=n)
                .map(|i| {
                    let fr = scale * (f_lo + (f_hi - f_lo) * i as f64 / n as f64);
                    amplitude_at(&time, &f, fr, t_a, t_b)
                })
                .fold(0.0, f64::max)
                / load
        };
        let (first, second) = (amp(1.0), amp(2.0));
        let idx: Vec<usize> = (0..time.len())
            .filter(|&i| time[i] >= t_a && time[i] < t_b)
            .collect();
        let mean = idx.iter().map(|&i| f[i]).sum::<f64>() / idx.len() as f64;
        let (lo, hi) = idx
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &i| {
                (a.min(f[i]), b.max(f[i]))
            });
        println!(
            "{pair}: mean {:.2} kN, range {:.2}-{:.2} kN; ripple at V/h ({f_lo:.0}-{f_hi:.0} Hz) {:.3} % of P, at 2V/h {:.3} %",
            mean / 1e3,
            lo / 1e3,
            hi / 1e3,
            100.0 * first,
            100.0 * second
        );
        assert!(first < 0.02, "{pair}: {first}");
    }
    println!(
        "{} elements, {} increments, {:.1} s, {:.1} ns per element-increment",
        summary.elements, summary.increments, summary.wall_time_s, summary.ns_per_element_increment
    );
}

/// The 3D wheel at rest on the coarse rail cells (0.15 m, outside the fine zone) must not
/// create energy: the CI deck with its wheelset started over the sleeper at 1.5 m, the
/// settle only (8 ms). ETOTAL against the settle's work ALLWK: below 1e-3 (on the fine
/// zone the same settle keeps 1.5e-4: 0.07 J of 451 J, `ci_crossing`'s energy.csv).
///
/// Until commit 410b1f0 it failed: ETOTAL 21.4 J of 433 J (4.95e-2) at 12 ms, and 66 J of
/// 413 J at 7 ms frictionless: the crown's three-point Hermite tangents made two humps 2 um
/// high beside the top node, between which the contact point hopped as the wheelset's roll
/// changed sign (`rail_surface::Tangents`). Measured 2026-12-25 (AMD EPYC, 2 threads, other
/// jobs on the cores) with the chord tangents at 12 ms: 0.065 J of 434.1 J (1.50e-4),
/// 16 836 increments, 236 s.
#[test]
fn a_wheelset_at_rest_on_the_coarse_cells_creates_no_energy() {
    let mut p = ci();
    p.run.start_last_axle_z = 1.5;
    p.run.settle_time = 0.008;
    assert!(
        (p.run.start_last_axle_z - p.irj.z).abs() > p.mesh.fine_half_length + 0.5,
        "the wheelset must stand on the coarse zone"
    );
    let (dir, _summary, _m) = run_generated(&p, "irj3d_coarse_rest", 1);
    let energy = History::read_file(&dir.join("energy.csv"));
    let t = p.run.settle_time;
    let (etotal, allwk) = (energy.at("ETOTAL", t), energy.at("ALLWK", t));
    println!(
        "coarse cells at rest: ETOTAL {etotal:.3} J of ALLWK {allwk:.1} J ({:.2e})",
        etotal / allwk
    );
    assert!(etotal.abs() < 1e-3 * allwk, "{etotal} of {allwk}");
}
