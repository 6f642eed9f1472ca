//! The joint bars and bolts of each IRJ rail, and the rail-bar interface.

use super::params::{BarInterface, Irj3dParams};
use super::track::{Layout, Rail};
use crate::mesh::builder::ModelBuilder;
use crate::mesh::profile::{JointBar, Side};
use crate::mesh::section_mesh::{mesh_joint_bar, Tag};
use crate::mesh::sweep::{sweep, Surface};
use crate::model::*;

/// Elements per bolt beam.
const BOLT_ELEMENTS: usize = 4;

/// Position tolerance of the glued bars' *Tie (m). The bars' fishing faces are meshed
/// apart from the rail's at the same target size, so the two polygons of a fishing line
/// differ by their chords' offsets, up to about half a millimetre; ABAQUS's default
/// tolerance (5 % of a master face's size) is smaller than that on the end-post's 3 mm
/// faces, so the bar nodes over the end-post went untied. 1 mm ties them and nothing
/// else: the nearest other rail surface, the web, is `bar_web_clearance` (8 mm) away.
const BAR_TIE_TOLERANCE: f64 = 1e-3;

/// Bars (BAR-IN gauge side, BAR-OUT field side), the rail-bar tie or contact, the bolts
/// (B31 from outer face to outer face, each end coupled to the washer footprint). Returns
/// the bolts' element sets in order.
pub(super) fn joints(
    b: &mut ModelBuilder,
    p: &Irj3dParams,
    lay: &Layout,
    rails: &[Rail; 2],
) -> Result<Vec<String>, String> {
    let profile = p.profile()?;
    let pair = JointBar::pair(&profile, p.bar_params()).map_err(|e| e.0)?;
    let key = *profile.key();
    let zj = lay.z_joint;
    let (z0, z1) = (zj - 0.5 * p.irj.bar_length, zj + 0.5 * p.irj.bar_length);
    let mut bolts = Vec::new();
    let mut interface_pairs: Vec<(String, String)> = Vec::new();
    for rail in rails.iter().filter(|r| r.irj) {
        let pre = rail.prefix;
        // The piece holding the whole bar span (the fine one).
        let piece = rail
            .pieces
            .iter()
            .find(|pc| pc.station(z0).is_some() && pc.station(z1).is_some())
            .ok_or("the joint bars must lie in one rail piece (the fine zone)")?;
        // The rail's stations over the bar, but across the gap: the bar is not cut there
        // (3 mm slices of steel would set the increment).
        let stations: Vec<f64> = piece
            .mesh
            .stations
            .iter()
            .copied()
            .filter(|&z| z >= z0 - 1e-9 && z <= z1 + 1e-9)
            .collect();
        let stations = super::track::continuous(&stations, zj, 0.5 * p.irj.endpost_thickness);
        // The gauge side faces the track centre line (x = 0).
        let gauge = if rail.x_c > 0.0 {
            Side::Left
        } else {
            Side::Right
        };
        let mut bar_fishing = Vec::new();
        let mut outer_x = [0.0; 2];
        let mut washers: Vec<Vec<(usize, [f64; 3])>> = Vec::new();
        for (i, name) in ["IN", "OUT"].iter().enumerate() {
            let bar = pair
                .iter()
                .find(|bar| (bar.side == gauge) == (i == 0))
                .unwrap();
            let section = mesh_joint_bar(bar, p.mesh.fine_size).map_err(|e| e.0)?;
            let mesh = sweep(&section, &stations).map_err(|e| e.0)?;
            let node0 = b.model().nodes.len();
            b.nodes(
                mesh.nodes
                    .iter()
                    .map(|x| [rail.x_c + x[0], lay.y_seat + x[1], x[2]]),
            );
            let set = format!("{pre}-BAR-{name}");
            let elem0 = b.model().elements.len();
            b.elements(
                ElementType::C3D8R,
                &set,
                mesh.hexes.iter().map(|h| h.map(|n| node0 + n)),
            );
            let all: Vec<usize> = (elem0..elem0 + mesh.hexes.len()).collect();
            b.elset(&format!("BAR-{name}"), all.iter().copied());
            b.elset("BARS", all);
            // Fishing faces: the top on the head fishing surface where the head is over
            // it (the bar's outer top corner stands beyond the head), the bottom on the foot.
            let head_reach = key.head_fishing[gauge_index(bar.side)].outer[0].abs() + 1e-6;
            let on_head = |e: usize, face: u8| {
                let el = &b.model().elements[elem0 + e];
                let local = crate::element::hex8::face_nodes(face).unwrap();
                local
                    .iter()
                    .all(|&k| (b.model().nodes[el.nodes[k]].x[0] - rail.x_c).abs() <= head_reach)
            };
            for tag in [Tag::BarTop, Tag::BarBottom] {
                if let Some(fs) = mesh.surface(Surface::Section(tag)) {
                    for f in &fs.faces {
                        if tag == Tag::BarBottom || on_head(f.element, f.face) {
                            bar_fishing.push((elem0 + f.element, f.face));
                        }
                    }
                }
            }
            outer_x[i] = rail.x_c + bar.outer_top[0];
            let outer = section
                .boundary(Tag::BarOuter)
                .map(|bd| bd.nodes())
                .unwrap_or_default();
            let top_bottom: Vec<usize> = [Tag::BarTop, Tag::BarBottom]
                .iter()
                .flat_map(|t| {
                    section
                        .boundary(*t)
                        .map(|bd| bd.nodes())
                        .unwrap_or_default()
                })
                .collect();
            let mut w = Vec::new();
            for k in 0..stations.len() {
                for &n in &outer {
                    let id = node0 + mesh.node(k, n);
                    let x = b.model().nodes[id].x;
                    w.push((id, x));
                    if top_bottom.contains(&n) {
                        w.last_mut().unwrap().1[0] = f64::NAN; // never in a washer
                    }
                }
            }
            washers.push(w);
        }
        // Rail-bar interface.
        let mut rail_fishing = Vec::new();
        for side in Side::BOTH {
            for tag in [Tag::HeadFishing(side), Tag::FootFishing(side)] {
                for (e, face) in piece.faces(Surface::Section(tag)) {
                    let k = piece.slice_of(e - piece.elem0);
                    if piece.mesh.stations[k] >= z0 - 1e-9
                        && piece.mesh.stations[k + 1] <= z1 + 1e-9
                    {
                        rail_fishing.push((e, face));
                    }
                }
            }
        }
        let (slave, master) = (format!("{pre}-BAR-FISHING"), format!("{pre}-RAIL-FISHING"));
        b.face_surface(&slave, bar_fishing);
        b.face_surface(&master, rail_fishing);
        interface_pairs.push((slave, master));
        // Bolts.
        let y = lay.y_seat + key.bolt_hole_height;
        let r_w = 0.5 * p.irj.washer_diameter;
        for (i, dz) in p.irj.bolt_z.iter().enumerate() {
            let z = zj + dz;
            let (xa, xb) = (outer_x[0].min(outer_x[1]), outer_x[0].max(outer_x[1]));
            let nodes = b.nodes(
                (0..=BOLT_ELEMENTS)
                    .map(|k| [xa + (xb - xa) * k as f64 / BOLT_ELEMENTS as f64, y, z]),
            );
            let set = format!("{pre}-BOLT-{}", i + 1);
            let els = b.elements(ElementType::B31, &set, nodes.windows(2));
            b.elset("BOLTS", els.iter().copied());
            b.elset("BOLT-MID", [els[BOLT_ELEMENTS / 2]]);
            bolts.push(set.clone());
            for end in [nodes[0], nodes[BOLT_ELEMENTS]] {
                let ex = b.model().nodes[end].x[0];
                // The bar whose outer face the end sits on: IN (0) or OUT (1).
                let i_bar = if (ex - outer_x[0]).abs() < (ex - outer_x[1]).abs() {
                    0
                } else {
                    1
                };
                let footprint: Vec<usize> = washers[i_bar]
                    .iter()
                    .filter(|(_, x)| {
                        (x[0] - ex).abs() < 1e-6 && (x[1] - y).hypot(x[2] - z) <= r_w + 1e-9
                    })
                    .map(|(n, _)| *n)
                    .collect();
                if footprint.len() < 3 {
                    return Err(format!("bolt {} of rail {pre}: its washer covers {} bar nodes; refine the mesh or enlarge irj.washer_diameter", i + 1, footprint.len()));
                }
                let which = ["IN", "OUT"][i_bar];
                let surf = format!("{set}-WASHER-{which}");
                b.node_surface(&surf, footprint);
                b.coupling(&format!("{set}-{which}"), end, &surf);
            }
        }
        let _ = Side::Left;
    }
    if interface_pairs.is_empty() {
        return Ok(bolts);
    }
    match p.irj.bar_interface {
        BarInterface::Tie => {
            for (s, m) in &interface_pairs {
                b.tie(
                    &format!("{}-TIE", s.trim_end_matches("-FISHING")),
                    s,
                    m,
                    true,
                    Some(BAR_TIE_TOLERANCE),
                );
            }
        }
        BarInterface::Contact => {
            b.interaction(
                "BAR-RAIL",
                p.irj.bar_friction,
                PressureOverclosure::Hard {
                    no_separation: false,
                },
            );
            for (s, m) in &interface_pairs {
                b.contact_pairs(
                    &format!("{}-RAIL", s.trim_end_matches("-FISHING")),
                    "BAR-RAIL",
                    &[(s.as_str(), m.as_str())],
                );
            }
        }
    }
    Ok(bolts)
}

fn gauge_index(s: Side) -> usize {
    match s {
        Side::Left => 0,
        Side::Right => 1,
    }
}
