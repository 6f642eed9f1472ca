//! Element strain output (issue 15): E, LE (the same small strain: railfe's elements are
//! small-strain) and PE, in history and VTK field output, against closed forms.

mod common;
use common::*;

/// One 0.1 m C3D8R cube on rollers (X0, Y0, Z0) pulled slowly in z by a smooth-step
/// velocity ramp on Z1; `material` is the deck's material block, named M.
fn pulled_cube(name: &str, material: &str, velocity: f64, period: f64, extra: &str) -> Table {
    let deck = format!(
        "*Heading\n{name}\n{}*Solid Section, elset=ALL, material=M\n{material}*Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, {}, 1\n*Step\n*Dynamic, Explicit\n, {period}\n*Boundary\nZ0, 3, 3\nX0, 1, 1\nY0, 2, 2\n*Boundary, type=VELOCITY, amplitude=RAMP\nZ1, 3, 3, {velocity}\n*Output, history, time interval={}\n*Element Output, elset=ALL\nS, E, LE33, PE\n*Node Output, nset=Z1\nU\n{extra}*End Step\n",
        hex_grid("C3D8R", [1, 1, 1], [0.1, 0.1, 0.1]),
        period / 5.0,
        period / 100.0,
    );
    let dir = out_dir(name);
    let out = run_deck(&deck, &dir, name, 1);
    assert!(out.aborted.is_none());
    Table::read(&dir.join("history.csv"))
}

fn last(h: &Table, column: &str) -> f64 {
    *h.column(column).last().unwrap()
}

#[test]
fn elastic_bar_in_tension_has_the_uniaxial_strains() {
    let (young, nu) = (2.1e11, 0.3);
    let h = pulled_cube(
        "strain_elastic",
        &format!("*Material, name=M\n*Density\n7800.\n*Elastic\n{young:e}, {nu}\n"),
        0.1,
        1e-3,
        "",
    );
    let (e11, e22, e33) = (last(&h, "E11:E1"), last(&h, "E22:E1"), last(&h, "E33:E1"));
    let s33 = last(&h, "S33:E1");
    // Kinematics: the one-point strain of a cube stretched by u3 of its top face is
    // u3 / L exactly, and u1 / L across it (N8 is the corner x = y = z = 0.1 m); to
    // round-off, 1e-12 of the strain.
    let (u1, u3) = (last(&h, "U1:N8"), last(&h, "U3:N8"));
    assert!(
        ((e33 - u3 / 0.1) / e33).abs() < 1e-12,
        "E33 {e33} vs u3/L {}",
        u3 / 0.1
    );
    assert!(
        ((e11 - u1 / 0.1) / e11).abs() < 1e-12,
        "E11 {e11} vs u1/L {}",
        u1 / 0.1
    );
    // Uniaxial stress (Hooke): E33 = sigma/E, E11 = E22 = -nu sigma/E. The slow pull
    // (ramp 2e-4 s, 50 times the cube's lateral period 2L/c ~ 4e-5 s) leaves lateral
    // inertia stresses below 0.5 % of sigma_33: tolerance 0.5 %.
    let eps = s33 / young;
    assert!(
        ((e33 - eps) / eps).abs() < 0.005,
        "E33 {e33} vs sigma/E {eps}"
    );
    for (name, v) in [("E11", e11), ("E22", e22)] {
        assert!(
            ((v + nu * eps) / (nu * eps)).abs() < 0.005,
            "{name} {v} vs -nu sigma/E {}",
            -nu * eps
        );
    }
    // LE is the same small strain, bit for bit.
    assert_eq!(h.column("LE33:E1"), h.column("E33:E1"));
    // Elastic: the plastic strain is exactly zero, and no shear.
    for c in ["PE11", "PE22", "PE33", "PE12", "PE13", "PE23"] {
        assert!(
            h.column(&format!("{c}:E1")).iter().all(|&v| v == 0.0),
            "{c}"
        );
    }
    for c in ["E12", "E13", "E23"] {
        assert!(last(&h, &format!("{c}:E1")).abs() < 1e-12 * e33, "{c}");
    }
}

#[test]
fn mises_bar_in_tension_has_the_plastic_strain_of_linear_hardening() {
    // The cube of tests/plasticity.rs's Mises case: sy = 520 MPa, H = 2 GPa (table 520 MPa
    // at 0, 540 MPa at 0.01), E = 210 GPa. Closed form with eps = u3 / L:
    // sigma = (sy + H eps) / (1 + H/E), PE33 = eps - sigma/E = PEEQ, and isochoric flow
    // PE11 = PE22 = -PE33/2; within 0.5 % as there (the lateral inertia of the pull).
    let (young, nu, sy, hh) = (2.1e11, 0.3, 5.2e8, 2e9);
    let h = pulled_cube(
        "strain_mises",
        "*Material, name=M\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n*Plastic\n5.2e8, 0.\n5.4e8, 0.01\n",
        1.0,
        1e-3,
        "*Element Output, elset=ALL\nPEEQ\n",
    );
    let eps = last(&h, "U3:N8") / 0.1;
    let sigma = (sy + hh * eps) / (1.0 + hh / young);
    let ep = eps - sigma / young;
    let (p11, p22, p33) = (
        last(&h, "PE11:E1"),
        last(&h, "PE22:E1"),
        last(&h, "PE33:E1"),
    );
    assert!(((p33 - ep) / ep).abs() < 0.005, "PE33 {p33} vs {ep}");
    for (name, v) in [("PE11", p11), ("PE22", p22)] {
        assert!(
            ((v + 0.5 * ep) / (0.5 * ep)).abs() < 0.005,
            "{name} {v} vs {}",
            -0.5 * ep
        );
    }
    // Uniaxial: PEEQ equals the axial plastic strain (same 0.5 %).
    let peeq = last(&h, "PEEQ:E1");
    assert!(
        ((p33 - peeq) / peeq).abs() < 0.005,
        "PE33 {p33} vs PEEQ {peeq}"
    );
    // Total = elastic + plastic: the lateral strain is -nu sigma/E - ep/2 (0.5 %).
    let e11 = last(&h, "E11:E1");
    let lateral = -nu * sigma / young - 0.5 * ep;
    assert!(
        ((e11 - lateral) / lateral).abs() < 0.005,
        "E11 {e11} vs {lateral}"
    );
}

/// The ballast block of tests/plasticity.rs (Drucker-Prager beta 45, K 0.8, psi 15,
/// compression yield 400 kPa, E 210 MPa) compressed in one C3D8R or one CPS4R.
fn compressed_ballast(etype: &str) -> (Table, std::path::PathBuf) {
    let planar = etype == "CPS4R";
    let mesh = if planar {
        "*Node\n1, 0, 0\n2, 0.1, 0\n3, 0.1, 0.1\n4, 0, 0.1\n*Element, type=CPS4R, elset=ALL\n1, 1, 2, 3, 4\n*Nset, nset=BOTTOM\n1, 2\n*Nset, nset=TOP\n3, 4\n*Nset, nset=LEFT\n1, 4\n".to_string()
    } else {
        hex_grid("C3D8R", [1, 1, 1], [0.1, 0.1, 0.1])
    };
    let supports = if planar {
        "*Boundary\nBOTTOM, 2, 2\nLEFT, 1, 1\n*Boundary, type=VELOCITY, amplitude=RAMP\nTOP, 2, 2, -0.05\n"
    } else {
        "*Boundary\nZ0, 3, 3\nX0, 1, 1\nY0, 2, 2\n*Boundary, type=VELOCITY, amplitude=RAMP\nZ1, 3, 3, -0.05\n"
    };
    let deck = format!(
        "*Heading\nballast strains\n{mesh}*Solid Section, elset=ALL, material=BALLAST\n1.\n*Material, name=BALLAST\n*Density\n1600.\n*Elastic\n2.1e8, 0.3\n*Drucker Prager\n45., 0.8, 15.\n*Drucker Prager Hardening\n400000., 0.\n*Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 0.005, 1\n*Step\n*Dynamic, Explicit\n, 0.025\n{supports}*Output, history, time interval=1e-4\n*Element Output, elset=ALL\nS, PE, E, PEEQ\n*Output, field, number interval=2\n*Element Output\nLE, PE, S\n*End Step\n"
    );
    let dir = out_dir(&format!("strain_ballast_{etype}"));
    let out = run_deck(&deck, &dir, "ballast", 1);
    assert!(out.aborted.is_none());
    (Table::read(&dir.join("history.csv")), dir)
}

#[test]
fn drucker_prager_block_in_compression_dilates_by_the_flow_rule_in_3d_and_plane_stress() {
    // Uniaxial compression on the compression meridian (t = q): G = t - p tan(psi), so
    // dG/dsigma = dq/dsigma + tan(psi)/3 I = 3/2 S/q + tan(psi)/3 I, and sigma_axial =
    // -sigma_c, S = sigma_c (1/3, -2/3, 1/3) on (lateral, axial, lateral) gives the axial d_eps_pl = -(1 - tan(psi)/3) d_lambda and each lateral one
    // (1/2 + tan(psi)/3) d_lambda; PEEQ = (1 - tan(psi)/3) d_lambda (type=COMPRESSION,
    // src/material/drucker_prager.rs). So PE_axial = -PEEQ and every lateral PE (in plane
    // stress PE33 too, recovered from the dilatancy tan(psi)/c) is
    // PEEQ (1/2 + tan(psi)/3) / (1 - tan(psi)/3). Tolerances: 0.5 % (the dynamic pull, as
    // tests/plasticity.rs); the axial PE against PEEQ is the same flow rule twice.
    let t = 15f64.to_radians().tan();
    let lateral_ratio = (0.5 + t / 3.0) / (1.0 - t / 3.0);
    for etype in ["C3D8R", "CPS4R"] {
        let (h, dir) = compressed_ballast(etype);
        let peeq = last(&h, "PEEQ:E1");
        assert!(peeq > 1e-3, "{etype}: the block yields (PEEQ {peeq})");
        let (axial, laterals) = if etype == "CPS4R" {
            ("PE22:E1", vec!["PE11:E1", "PE33:E1"])
        } else {
            ("PE33:E1", vec!["PE11:E1", "PE22:E1"])
        };
        let pa = last(&h, axial);
        assert!(
            ((pa + peeq) / peeq).abs() < 0.005,
            "{etype}: {axial} {pa} vs -PEEQ {peeq}"
        );
        for c in laterals {
            let v = last(&h, c);
            let expected = lateral_ratio * peeq;
            assert!(
                ((v - expected) / expected).abs() < 0.005,
                "{etype}: {c} {v} vs {expected}"
            );
        }
        // The field output carries LE and PE as 6-component cell arrays equal to the
        // history's last row (written at the step end; same numbers, shears zero here).
        let frames = cell_arrays_of_last_frame(&dir, "ballast");
        let le = &frames.iter().find(|(n, _)| n == "LE").expect("LE array").1;
        let pe = &frames.iter().find(|(n, _)| n == "PE").expect("PE array").1;
        assert_eq!(le.len(), 6);
        assert_eq!(pe.len(), 6);
        let e_col = |k: &str| last(&h, &format!("E{k}:E1"));
        let p_col = |k: &str| last(&h, &format!("PE{k}:E1"));
        for (i, k) in ["11", "22", "33"].iter().enumerate() {
            assert_eq!(le[i], e_col(k), "{etype}: LE{k}");
            assert_eq!(pe[i], p_col(k), "{etype}: PE{k}");
        }
    }
}

/// The cell arrays of the last frame of `<dir>/<job>.pvd` (read with vtkio).
fn cell_arrays_of_last_frame(dir: &std::path::Path, job: &str) -> Vec<(String, Vec<f64>)> {
    use vtkio::model::{Attribute, DataSet, Vtk};
    let mut frames: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "vtu")
                && p.file_name().unwrap().to_string_lossy().starts_with(job)
        })
        .collect();
    frames.sort();
    let vtk = Vtk::import(frames.last().expect("a VTK frame")).unwrap();
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("unstructured grid expected")
    };
    let piece = pieces[0].load_piece_data(None).unwrap();
    piece
        .data
        .cell
        .iter()
        .filter_map(|a| match a {
            Attribute::DataArray(d) => d
                .data
                .clone()
                .into_vec::<f64>()
                .map(|v| (d.name.clone(), v)),
            _ => None,
        })
        .collect()
}
