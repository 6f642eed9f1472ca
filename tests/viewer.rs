//! What a ParaView user sees of the default 2D track (issue 16), read back with VTK's own
//! reader: every frame tags its cells with `PART` (names in the field data's `PART_NAMES`)
//! and the deck's element sets (`SET_<name>`), so the joint bar is one Threshold away; and
//! the envelope frame of each step holds the peak the frames miss, equal to the history's
//! `MISES:max(JOINTBAR)` peak when the history samples every increment.

mod common;
use common::*;
use railfe::mesh::jointed_rail_2d::{build_model, JointedRail2dParams};
use railfe::model::OutputInterval;
use std::path::Path;
use std::process::Command;

const PYTHON: &str = "/usr/bin/python3";

/// Per frame of a .pvd: time, and per cell PART, the part's name, ELEMENT_ID, the
/// SET_JOINTBAR flag and MISES (or MISES_MAX and MISES_MAX_TIME in an envelope frame),
/// as JSON (floats as IEEE bit patterns, so they come back exactly).
const READER: &str = r#"
import json, os, struct, sys
import xml.etree.ElementTree as ET
import vtk

def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]

pvd = sys.argv[1]
frames = []
for ds in ET.parse(pvd).getroot().iter("DataSet"):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(os.path.dirname(pvd), ds.get("file")))
    r.Update()
    g = r.GetOutput()
    cd = g.GetCellData()
    names = g.GetFieldData().GetAbstractArray("PART_NAMES")
    def column(name):
        a = cd.GetArray(name)
        return None if a is None else [a.GetComponent(c, 0) for c in range(g.GetNumberOfCells())]
    frame = {
        "time": bits(float(ds.get("timestep"))),
        "part_names": [names.GetValue(i) for i in range(names.GetNumberOfValues())],
        "part": [int(p) for p in column("PART")],
        "part_type": cd.GetArray("PART").GetDataTypeAsString(),
        "element_id": [int(e) for e in column("ELEMENT_ID")],
        "set_jointbar": [int(f) for f in column("SET_JOINTBAR")],
        "set_names": sorted(cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())
                            if cd.GetArrayName(i).startswith("SET_")),
    }
    for name in ["MISES", "MISES_MAX", "MISES_MAX_TIME"]:
        v = column(name)
        if v is not None:
            frame[name] = [bits(x) for x in v]
    pd = g.GetPointData()
    if pd.GetArray("NODE_ID") is not None:
        ids = pd.GetArray("NODE_ID")
        frame["node_id"] = [int(ids.GetValue(i)) for i in range(g.GetNumberOfPoints())]
    for name in ["U", "U_DEFORMABLE"]:
        a = pd.GetArray(name)
        if a is not None:
            frame[name] = [bits(a.GetComponent(p, c)) for p in range(g.GetNumberOfPoints())
                           for c in range(3)]
    frames.append(frame)
print(json.dumps(frames))
"#;

/// Run a VTK reader script (READER, DUMPER) on a .pvd with Debian's python3-vtk9: its JSON.
fn run_reader(script: &str, pvd: &Path) -> Vec<serde_json::Value> {
    let out = Command::new(PYTHON)
        .args(["-c", script, pvd.to_str().unwrap()])
        .output()
        .expect("run /usr/bin/python3");
    assert!(
        out.status.success(),
        "VTK could not read {} (install VTK with `apt-get install python3-vtk9`): {}",
        pvd.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn read_frames(pvd: &Path) -> Vec<serde_json::Value> {
    run_reader(READER, pvd)
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|b| f64::from_bits(b.as_u64().unwrap()))
        .collect()
}

fn ints(v: &serde_json::Value) -> Vec<i64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_i64().unwrap())
        .collect()
}

/// The largest value of `values` over the cells flagged in `flags`, and the cell.
fn max_over(values: &[f64], flags: &[i64]) -> (f64, usize) {
    values
        .iter()
        .zip(flags)
        .enumerate()
        .filter(|(_, (_, &f))| f == 1)
        .map(|(c, (&v, _))| (v, c))
        .fold((f64::NEG_INFINITY, 0), |m, x| if x.0 > m.0 { x } else { m })
}

#[test]
fn the_joint_bar_is_one_part_and_the_envelope_holds_the_history_peak() {
    // The default track with the wheel starting 1.2 m before the joint and running 0.5 m
    // past it (as tests/jointed_rail_2d.rs), the envelope requested, and the history
    // reduced to the joint bar's and rails' MISES, the contact force and the energies,
    // sampled every increment.
    let mut p = JointedRail2dParams::default();
    let approach = 1.2;
    p.start_x = p.joint_x - approach - 0.5 * p.speed * p.accelerate_time;
    p.run_time = p.accelerate_time + (approach + 0.5) / p.speed;
    p.field_interval = 0.005;
    let mut model = build_model(&p).unwrap();
    for step in &mut model.steps {
        for f in &mut step.field_outputs {
            f.envelope = true;
        }
        for h in &mut step.history_outputs {
            h.interval = OutputInterval::Frequency(1);
            h.node.clear();
        }
    }
    let deck = railfe::deck::writer::write(&model).unwrap();
    assert!(deck.contains("*Output, field, time interval=0.005, envelope"));
    let dir = out_dir("viewer_short");
    let out = run_deck(&deck, &dir, "short", 2);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    assert_eq!(
        out.summary.files.envelope_pvd.as_deref(),
        Some(dir.join("short_envelope.pvd").to_str().unwrap())
    );

    // Parts and sets, on every frame.
    let model = railfe::deck::read(&dir.join("short.inp")).unwrap();
    let jointbar: Vec<i64> = model.elsets["JOINTBAR"]
        .members
        .iter()
        .map(|&e| model.elements[e].label as i64)
        .collect();
    assert!(!jointbar.is_empty(), "the generator's joint bar");
    let frames = read_frames(&dir.join("short.pvd"));
    assert!(frames.len() > 10, "{} frames", frames.len());
    let pvd = std::fs::read_to_string(dir.join("short.pvd")).unwrap();
    for f in &frames {
        let names: Vec<&str> = f["part_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        for part in ["RAILS", "JOINTBAR", "SLEEPERS", "BALLAST", "RIM-1"] {
            assert!(names.contains(&part), "{part} not in {names:?}");
        }
        assert_eq!(f["part_type"], "int");
        let bar = names.iter().position(|&n| n == "JOINTBAR").unwrap() as i64;
        let (part, ids, flag) = (
            ints(&f["part"]),
            ints(&f["element_id"]),
            ints(&f["set_jointbar"]),
        );
        let by_part: Vec<i64> = (0..part.len())
            .filter(|&c| part[c] == bar)
            .map(|c| ids[c])
            .collect();
        let by_set: Vec<i64> = (0..flag.len())
            .filter(|&c| flag[c] == 1)
            .map(|c| ids[c])
            .collect();
        assert_eq!(by_part, jointbar, "PART == JOINTBAR cells");
        assert_eq!(by_set, jointbar, "SET_JOINTBAR cells");
        let sets = f["set_names"].as_array().unwrap();
        assert_eq!(sets.len(), model.elsets.len(), "{sets:?}");
        // The .pvd names the ids too.
        assert!(pvd.contains(&format!("{bar} = JOINTBAR")), "{pvd}");
    }

    // U_DEFORMABLE: U on the track's nodes (bit for bit), 0 on the wheel's, which have
    // travelled metres by the last frame.
    let last = frames.last().unwrap();
    let (u, ud) = (floats(&last["U"]), floats(&last["U_DEFORMABLE"]));
    let ids = ints(&last["node_id"]);
    let wheel_nodes: Vec<i64> = model
        .elsets
        .iter()
        .filter(|(name, _)| name.starts_with("RIM-"))
        .flat_map(|(_, set)| set.members.iter())
        .flat_map(|&e| model.elements[e].nodes.iter())
        .chain(model.nsets["WHEEL"].members.iter())
        .map(|&n| model.nodes[n].label as i64)
        .collect();
    let bar_nodes: Vec<i64> = model.elsets["JOINTBAR"]
        .members
        .iter()
        .flat_map(|&e| model.elements[e].nodes.iter())
        .map(|&n| model.nodes[n].label as i64)
        .collect();
    assert!(!wheel_nodes.is_empty() && !bar_nodes.is_empty());
    for (p, id) in ids.iter().enumerate() {
        let (a, b) = (&u[3 * p..3 * p + 3], &ud[3 * p..3 * p + 3]);
        if wheel_nodes.contains(id) {
            assert!(
                a[0].abs() > 1.0 && b == [0.0; 3],
                "wheel node {id}: U {a:?}, U_DEFORMABLE {b:?}"
            );
        } else if bar_nodes.contains(id) {
            assert!(
                a == b && a[1] < 0.0,
                "joint-bar node {id}: U {a:?}, U_DEFORMABLE {b:?}"
            );
        }
    }

    // The envelope: one frame per step at the step's end; its joint-bar peak is the
    // history's (sampled every increment) over the same states, to 1e-9.
    let h = Table::read(&dir.join("history.csv"));
    let (t, mises) = (h.time(), h.column("MISES:max(JOINTBAR)"));
    let envelope = read_frames(&dir.join("short_envelope.pvd"));
    // One frame per step: settle, accelerate and the running steps (the generator splits
    // the run where the wheel crosses the joint, for its finer history).
    assert_eq!(
        envelope.len(),
        model.steps.len(),
        "one envelope frame per step"
    );
    assert!(envelope.len() >= 3);
    let mut start = 0.0;
    for (k, e) in envelope.iter().enumerate() {
        let end = f64::from_bits(e["time"].as_u64().unwrap());
        let flags = ints(&e["set_jointbar"]);
        let (peak, cell) = max_over(&floats(&e["MISES_MAX"]), &flags);
        let when = floats(&e["MISES_MAX_TIME"])[cell];
        let (h_peak, h_when) = (0..t.len())
            .filter(|&i| t[i] >= start && t[i] <= end)
            .map(|i| (mises[i], t[i]))
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |m, x| if x.0 > m.0 { x } else { m },
            );
        // The largest joint-bar stress in any field frame of the step.
        let in_frames = frames
            .iter()
            .filter(|f| {
                let ft = f64::from_bits(f["time"].as_u64().unwrap());
                ft >= start && ft <= end
            })
            .map(|f| max_over(&floats(&f["MISES"]), &ints(&f["set_jointbar"])).0)
            .fold(f64::NEG_INFINITY, f64::max);
        eprintln!(
            "step {k}: envelope joint bar {:.3} MPa at {when:.6} s (element {}), history {:.3} MPa at {h_when:.6} s, frames {:.3} MPa ({:+.1} %)",
            peak / 1e6,
            ints(&e["element_id"])[cell],
            h_peak / 1e6,
            in_frames / 1e6,
            100.0 * (in_frames / peak - 1.0)
        );
        assert!(
            (peak - h_peak).abs() <= 1e-9 * h_peak.abs(),
            "step {k}: envelope {peak} vs history {h_peak}"
        );
        assert_eq!(when, h_when, "step {k}: time of the peak");
        assert!(in_frames <= peak, "a frame above its envelope");
        start = end;
    }
}

/// Every array of each frame of a .pvd, as JSON: the DataSet's file and time, the points,
/// and each point and cell array flattened (floats as IEEE bit patterns).
const DUMPER: &str = r#"
import json, os, struct, sys
import xml.etree.ElementTree as ET
import vtk

def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]

def arrays(data, n):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        k = a.GetNumberOfComponents()
        values = [a.GetComponent(t, c) for t in range(n) for c in range(k)]
        out[a.GetName()] = [bits(v) for v in values]
    return out

pvd = sys.argv[1]
frames = []
for ds in ET.parse(pvd).getroot().iter("DataSet"):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(os.path.dirname(pvd), ds.get("file")))
    r.Update()
    g = r.GetOutput()
    n, m = g.GetNumberOfPoints(), g.GetNumberOfCells()
    pts = g.GetPoints()
    frames.append({
        "file": ds.get("file"),
        "time": bits(float(ds.get("timestep"))),
        "points": [bits(pts.GetPoint(p)[c]) for p in range(n) for c in range(3)],
        "cells": [[g.GetCell(c).GetPointId(j) for j in range(g.GetCell(c).GetNumberOfPoints())]
                  for c in range(m)],
        "cell_types": [g.GetCellType(c) for c in range(m)],
        "point_data": arrays(g.GetPointData(), n),
        "cell_data": arrays(g.GetCellData(), m),
    })
print(json.dumps(frames))
"#;

fn dump_frames(pvd: &Path) -> Vec<serde_json::Value> {
    run_reader(DUMPER, pvd)
}

#[test]
fn beams_are_drawn_with_their_sections_and_each_max_column_has_its_peak_frame() {
    // The default track, the wheel starting 0.4 m before the joint and running 0.2 m past
    // it, frames every 5 ms with UR, the beams drawn with their sections.
    let mut p = JointedRail2dParams::default();
    let approach = 0.4;
    p.start_x = p.joint_x - approach - 0.5 * p.speed * p.accelerate_time;
    p.run_time = p.accelerate_time + (approach + 0.2) / p.speed;
    p.field_interval = 0.005;
    let mut model = build_model(&p).unwrap();
    for step in &mut model.steps {
        for f in &mut step.field_outputs {
            f.node[0].variables.push("UR".to_string());
        }
    }
    let deck = railfe::deck::writer::write(&model).unwrap();
    let dir = out_dir("viewer_profiles");
    std::fs::write(dir.join("profiles.inp"), &deck).unwrap();
    let model = railfe::deck::read(&dir.join("profiles.inp")).unwrap();
    let mut opts = railfe::run::RunOptions::new(dir.clone(), "profiles");
    opts.threads = 2;
    opts.quiet = true;
    opts.beam_profiles = true;
    let out = railfe::run::run(model.clone(), &opts).unwrap();
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let files = &out.summary.files;
    assert_eq!(
        files.profiles_pvd.as_deref(),
        Some(dir.join("profiles_profiles.pvd").to_str().unwrap())
    );
    assert_eq!(
        files.peaks_pvd.as_deref(),
        Some(dir.join("profiles_peaks.pvd").to_str().unwrap())
    );

    let frames = dump_frames(&dir.join("profiles.pvd"));
    let profiles = dump_frames(&dir.join("profiles_profiles.pvd"));
    assert_eq!(profiles.len(), frames.len(), "one profile frame per frame");
    assert!(frames.len() >= 5, "{} frames", frames.len());

    // The sections of the generator: the rail's I and the sleepers' RECT.
    let section = |set: &str| -> railfe::model::BeamShape {
        let e = model.elsets[set].members[0];
        match &model.properties[model.elements[e].property.unwrap()] {
            railfe::model::Property::Beam { shape, .. } => shape.clone(),
            other => panic!("{set}: {other:?}"),
        }
    };
    let rail = section("RAILS");
    let top = railfe::element::section::top_fibre(&rail);
    let railfe::model::BeamShape::I { l, .. } = rail else {
        panic!("the rail is an I section")
    };
    let railfe::model::BeamShape::Rect { b: depth, .. } = section("SLEEPERS") else {
        panic!("the sleepers are RECT")
    };
    let node_y: std::collections::HashMap<i64, f64> = model
        .nodes
        .iter()
        .map(|n| (n.label as i64, n.x[1]))
        .collect();
    let ballast_top = model.elsets["BALLAST"]
        .members
        .iter()
        .flat_map(|&e| model.elements[e].nodes.iter())
        .map(|&n| model.nodes[n].x[1])
        .fold(f64::NEG_INFINITY, f64::max);

    for (f, pf) in frames.iter().zip(&profiles) {
        assert_eq!(f["time"], pf["time"], "the profile frame's time");
        let points = floats(&pf["points"]);
        let pd = &pf["point_data"];
        let cd = &pf["cell_data"];
        let node_of = floats(&pd["NODE_ID"]);
        let (u, ur) = (floats(&pd["U"]), floats(&pd["UR"]));
        let cells: Vec<Vec<usize>> = pf["cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                c.as_array()
                    .unwrap()
                    .iter()
                    .map(|i| i.as_u64().unwrap() as usize)
                    .collect()
            })
            .collect();
        let flag = |name: &str| floats(&cd[name]);
        let (rails, sleepers) = (flag("SET_RAILS"), flag("SET_SLEEPERS"));
        // Reference geometry: the rail's top fibre is h - l above its axis, its bottom l
        // below; the sleepers' bottom is on the ballast's top, their top a depth above it.
        let mut rail_top = f64::NEG_INFINITY;
        let mut rail_bottom = f64::INFINITY;
        let (mut sleeper_bottom, mut sleeper_top) = (f64::INFINITY, f64::NEG_INFINITY);
        for (c, nodes) in cells.iter().enumerate() {
            for &v in nodes {
                let y = points[3 * v + 1];
                let axis = node_y[&(node_of[v] as i64)];
                if rails[c] == 1.0 {
                    rail_top = rail_top.max(y - axis);
                    rail_bottom = rail_bottom.min(y - axis);
                }
                if sleepers[c] == 1.0 {
                    sleeper_bottom = sleeper_bottom.min(y);
                    sleeper_top = sleeper_top.max(y);
                }
            }
        }
        assert!(
            (rail_top - top).abs() <= 1e-12,
            "rail top {rail_top} vs {top}"
        );
        assert!(
            (rail_bottom + l).abs() <= 1e-12,
            "rail bottom {rail_bottom} vs -{l}"
        );
        assert!(
            (sleeper_bottom - ballast_top).abs() <= 1e-12,
            "sleeper bottom {sleeper_bottom} vs ballast top {ballast_top}"
        );
        assert!((sleeper_top - sleeper_bottom - depth).abs() <= 1e-12);
        // Deformed: each vertex is its node's displacement plus its reference offset from
        // the node turned by the node's rotation UR3 (the section stays rigid).
        let node_u: std::collections::HashMap<i64, [f64; 3]> = {
            let ids = floats(&f["point_data"]["NODE_ID"]);
            let fu = floats(&f["point_data"]["U"]);
            ids.iter()
                .enumerate()
                .map(|(p, &id)| (id as i64, [fu[3 * p], fu[3 * p + 1], fu[3 * p + 2]]))
                .collect()
        };
        let model_x: std::collections::HashMap<i64, [f64; 3]> =
            model.nodes.iter().map(|n| (n.label as i64, n.x)).collect();
        let mut worst: f64 = 0.0;
        for v in 0..node_of.len() {
            let id = node_of[v] as i64;
            let x0 = model_x[&id];
            let d = [
                points[3 * v] - x0[0],
                points[3 * v + 1] - x0[1],
                points[3 * v + 2] - x0[2],
            ];
            let (s, c) = ur[3 * v + 2].sin_cos();
            let turned = [c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]];
            let un = node_u[&id];
            for i in 0..3 {
                let expected = un[i] + turned[i] - d[i];
                worst = worst.max((u[3 * v + i] - expected).abs());
            }
        }
        assert!(
            worst <= 1e-15,
            "vertex U off the turned section by {worst} m"
        );
        // The cells carry their element's values (bit for bit) and part.
        let fid = floats(&f["cell_data"]["ELEMENT_ID"]);
        let by_id: std::collections::HashMap<i64, usize> = fid
            .iter()
            .enumerate()
            .map(|(c, &id)| (id as i64, c))
            .collect();
        let pid = floats(&cd["ELEMENT_ID"]);
        for name in ["MISES", "S", "PART", "SET_JOINTBAR"] {
            let (main, prof) = (floats(&f["cell_data"][name]), floats(&cd[name]));
            let k = main.len() / fid.len();
            for (c, id) in pid.iter().enumerate() {
                let e = by_id[&(*id as i64)];
                assert_eq!(
                    prof[k * c..k * c + k],
                    main[k * e..k * e + k],
                    "{name} of element {id}"
                );
            }
        }
    }
    let last = profiles.last().unwrap();
    let mises = floats(&last["cell_data"]["MISES"]);
    assert!(
        mises.iter().any(|&m| m > 1e6),
        "the profiles carry stresses"
    );
    eprintln!(
        "profiles: {} cells, {} points; rail top {top} m above its axis, sleepers' bottom at the ballast top {ballast_top} m",
        mises.len(),
        floats(&last["points"]).len() / 3
    );

    // The peak frames: the one of MISES:max(JOINTBAR) holds the history's peak at its time.
    let peaks = dump_frames(&dir.join("profiles_peaks.pvd"));
    let stats = &out.summary.history;
    let max_columns: Vec<&str> = stats
        .iter()
        .map(|c| c.name.as_str())
        .filter(|n| n.contains(":max("))
        .collect();
    assert_eq!(peaks.len(), max_columns.len(), "{max_columns:?}");
    let column = "MISES:max(JOINTBAR)";
    let s = stats.iter().find(|c| c.name == column).unwrap();
    let h = Table::read(&dir.join("history.csv"));
    let (t, v) = (h.time(), h.column(column));
    let i = (0..t.len()).fold(0, |m, i| if v[i] > v[m] { i } else { m });
    assert_eq!((v[i], t[i]), (s.max, s.time_of_max), "history vs summary");
    let frame = peaks
        .iter()
        .find(|f| f["file"] == "profiles_peak_MISES_max_JOINTBAR.vtu")
        .expect("the joint bar's peak frame");
    let when = f64::from_bits(frame["time"].as_u64().unwrap());
    let bar = floats(&frame["cell_data"]["SET_JOINTBAR"]);
    let peak = floats(&frame["cell_data"]["MISES"])
        .iter()
        .zip(&bar)
        .filter(|(_, &f)| f == 1.0)
        .map(|(&m, _)| m)
        .fold(f64::NEG_INFINITY, f64::max);
    let in_frames = frames
        .iter()
        .map(|f| {
            floats(&f["cell_data"]["MISES"])
                .iter()
                .zip(floats(&f["cell_data"]["SET_JOINTBAR"]))
                .filter(|(_, f)| *f == 1.0)
                .map(|(&m, _)| m)
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .fold(f64::NEG_INFINITY, f64::max);
    eprintln!(
        "peak frame of {column}: {:.3} MPa at {when:.6} s; history {:.3} MPa at {:.6} s; largest in the 5 ms frames {:.3} MPa",
        peak / 1e6,
        s.max / 1e6,
        s.time_of_max,
        in_frames / 1e6
    );
    assert!(
        (peak - s.max).abs() <= 1e-9 * s.max.abs(),
        "{peak} vs {}",
        s.max
    );
    assert_eq!(when, s.time_of_max, "the peak frame's time");
    assert!(in_frames <= peak);
    // Its beams drawn with their sections: the bar's solids carry the same peak.
    let solids = dump_frames(&dir.join("profiles_peaks_profiles.pvd"));
    assert_eq!(solids.len(), peaks.len());
    let solid = solids
        .iter()
        .find(|f| f["file"] == "profiles_peak_MISES_max_JOINTBAR_profiles.vtu")
        .unwrap();
    assert_eq!(solid["time"], frame["time"]);
    let bar = floats(&solid["cell_data"]["SET_JOINTBAR"]);
    let solid_peak = floats(&solid["cell_data"]["MISES"])
        .iter()
        .zip(&bar)
        .filter(|(_, &f)| f == 1.0)
        .map(|(&m, _)| m)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(solid_peak, peak, "the peak on the bar's solids");
    // The other MAX columns' frames hold their peaks too (the rails' MISES).
    let rails = peaks
        .iter()
        .find(|f| f["file"] == "profiles_peak_MISES_max_RAILS.vtu")
        .unwrap();
    let s = stats.iter().find(|c| c.name == "MISES:max(RAILS)").unwrap();
    let flags = floats(&rails["cell_data"]["SET_RAILS"]);
    let peak = floats(&rails["cell_data"]["MISES"])
        .iter()
        .zip(&flags)
        .filter(|(_, &f)| f == 1.0)
        .map(|(&m, _)| m)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (peak - s.max).abs() <= 1e-9 * s.max.abs(),
        "{peak} vs {}",
        s.max
    );
    assert_eq!(
        f64::from_bits(rails["time"].as_u64().unwrap()),
        s.time_of_max
    );
}
