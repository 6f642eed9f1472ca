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

fn read_frames(pvd: &Path) -> Vec<serde_json::Value> {
    let out = Command::new(PYTHON)
        .args(["-c", READER, pvd.to_str().unwrap()])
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
