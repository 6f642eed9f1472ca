//! The 3D insulated rail joint of Xiao et al. 2021 (seed 004; ../shared/research/IRJ3D.md is
//! the sourced brief of every parameter) as a generated deck: solid rails with their real
//! profile, the fibre-glass end-post, two joint bars bolted through the web, fasteners,
//! sleepers on a ballast block, and a wheelset or the whole C80 wagon standing at its static
//! equilibrium, then rolling over the joint.
//!
//! The generator builds the model through `mesh::builder` and writes it with `deck::writer`
//! (plain ABAQUS keywords plus the documented railfe extensions); the deck is read by the
//! ordinary reader. Parameters: [`Irj3dParams`] (`inputs/irj_3d.toml`, `--print-defaults`).
//!
//! Axes (IRJ3D.md §7.1): x lateral, y up, z along the track; origin on the ballast top under
//! the track centre line at the track start. The rail at x > 0 is the left rail in the
//! direction of travel (+z), prefix `L-`; the one at x < 0 the right rail, `R-`.
//!
//! Parts (element sets; the prefix is the track rail):
//! - Rails `R-RAIL-LEFT`, `R-RAIL-RIGHT` (z below / above the end-post), unions `RAIL-LEFT`,
//!   `RAIL-RIGHT`, `RAILS`; C3D8R, the section mesh (`section_mesh::mesh_rail_section`)
//!   swept along z (`sweep::sweep`). Running surface `R-RAIL-TOP`: one structured element
//!   surface per rail, rows = z stations, columns across the crown by increasing x; on an
//!   IRJ rail the end-post's top faces are left out, so the 3D wheel-rail contact bridges
//!   the 6 mm gap between the two rail ends (C0 across it). The contact is a point force on
//!   the surface's nodes: on the end-post's own top nodes (4.5 GPa, 3 mm from the steel) it
//!   would dent the fibre-glass by about F / (E h) = 121 kN / (4.5 GPa x 10 mm) = 2.7 mm,
//!   where the real contact patch (about 15 mm long, IRJ3D.md §1.4) spans the gap and rests
//!   on the rail ends. Under each wheel at the start: `CROWN-WHEEL-k` (the crown's
//!   centre-line node; the section mesh has one) and `FOOT-WHEEL-k` (the foot-base centre
//!   node), in `CROWN-UNDER-WHEELS` and `FOOT-UNDER-WHEELS`: the rails get a station under
//!   every axle's start position. Rail-foot monitors `R-FOOT-M300`, `-M050`,
//!   `-P050`, `-P300`: the foot-base centre node at the station nearest z_joint -300, -50,
//!   +50, +300 mm (on the foot, what a displacement transducer on the foot measures, free
//!   of the wheel's local indentation). `RAIL-NEAR-JOINT`: rail elements within 0.1 m of
//!   the end-post faces.
//! - End-post `R-ENDPOST` (`ENDPOST`): the rail section swept through the gap in
//!   `mesh.endpost_layers` layers of fibre-glass, sharing its nodes with both rail ends.
//!   Two layers: 3 mm of fibre-glass (c_d = sqrt(E (1 - nu) / ((1 + nu)(1 - 2 nu) rho)) =
//!   2029 m/s) give 3e-3 / 2029 = 1.48 us; the 8 mm steel (c_d = 6001 m/s) gives 1.33 us
//!   for a cube and about 1.0 us at its smallest section edges (5.8-6 mm), so the steel
//!   sets the increment; three layers (0.99 us) would compete with it.
//! - Joint bars `R-BAR-IN` (gauge side), `R-BAR-OUT` (field side), unions `BAR-IN`,
//!   `BAR-OUT`, `BARS`: `JointBar::pair` sections (IRJ3D.md §2.3) meshed by
//!   `mesh_joint_bar` and swept through the rail's stations over `bar_length`. Interface
//!   (`irj.bar_interface`): "tie" binds the bar's fishing faces `R-BAR-FISHING` (the top
//!   where the head is over it: the bar's outer top corner stands beyond the head) to the
//!   rail's `R-RAIL-FISHING` (`*Tie R-BAR-TIE`); "contact" makes them a penalty contact
//!   pair `R-BAR-RAIL` with `*Friction` `bar_friction`.
//! - Bolts `R-BOLT-k` (`BOLTS`; middle elements `BOLT-MID` for the SF1 history): B31 CIRC
//!   beams at the bolt-hole height from outer face to outer face, each end a `*Coupling`
//!   (kinematic) reference node of the bar's outer-face nodes within the washer footprint
//!   (node surface `R-BOLT-k-WASHER-IN/OUT`). Pretension P = T / (K_b D) = 198.9 kN by
//!   `*Bolt Load` ramped by a smooth step over `run.bolt_ramp` in the settle, then `fix`ed
//!   (the nut holds the length; the bolt is elastic). With the glued bars the preload is
//!   carried into the tie (IRJ3D.md §5 item 6: mechanically redundant, kept for the bars'
//!   stress).
//! - Fasteners `FASTENERS` (`FASTENER-SPRINGS-n`, `FASTENER-DASHPOTS-n`): per rail seat,
//!   SPRINGA + DASHPOTA from rail-foot nodes (`fastener.columns` across the foot x
//!   `fastener.rows` stations in the seat) to the sleeper-top nodes under them, across
//!   `track.pad_gap`. A SPRINGA acts along its nodes' line, so the vertical springs join
//!   each rail node to the node below; lateral and longitudinal stiffness come from crossed
//!   pairs (the rail node of a column to the sleeper node of its mirror column, and back;
//!   likewise rows), whose vertical share is taken off the vertical springs: the seat's
//!   stiffness matrix is exactly diag(kh, kv, kl), with no cross terms, spread over
//!   columns x rows nodes (no single-node forces). Node sets `R-SEAT-k-RAIL` and
//!   `R-SEAT-k-SLEEPER` (sleeper k): the seat's rail and sleeper nodes; kv times the
//!   difference of their mean U2 is the rail-seat load.
//! - Sleepers `SLEEPER-k` (`SLEEPERS`), k = 1 at `first_sleeper_z`: C3D8R blocks whose grid
//!   lines pass under the fastener nodes. Each is bonded to the ballast by `*Tie SLEEPER-k`
//!   (bottom `SLEEPER-k-BOTTOM` on `BALLAST-UNDER-k`); a voided sleeper is lifted
//!   `void_gap` off the ballast (it hangs on its fasteners) and meets it through the
//!   frictionless penalty contact `VOID-k`. `SLEEPERS-AT-JOINT`: the top node under each
//!   rail of the two sleepers nearest the joint.
//! - Ballast `BALLAST`: a C3D8R block, elastic or Drucker-Prager; base fixed, ends held in
//!   z, as the rail ends (seed 004 §5.2).
//! - Vehicle: rigid bodies (`*Rigid Body`) with MASS and ROTARYI on their reference nodes
//!   (`WHEELSET-n`, `BOGIE-n`, `CAR-BODY`, all in `VEHICLE`); wheels `WHEEL-k` (elset and
//!   surface), R3D4 treads round the axle through the wheelset's reference node (a cylinder
//!   of R, or a cone with `wheel_conicity`), enough facets round the circumference that the
//!   chord sagitta stays below `mesh.wheel_sagitta`; wheel 2n-1 of wheelset n is on the left
//!   rail. The C80's suspensions (`SUSPENSION`): per axle box and per spring nest a vertical
//!   SPRINGA + DASHPOTA and two horizontal SPRINGA (lateral, longitudinal) between nodes of
//!   the two bodies.
//! - Contact: each wheel is the slave of its own `*Contact Pair` (cpset WHEEL-RAIL:
//!   WHEEL-RAIL-1, -2, ... in wheel order) with its rail's running surface as master; `*Surface Behavior,
//!   pressure-overclosure=HERTZ` with C_H = G^-1.5 (Zhai's G) and `*Friction`: a rigid
//!   R3D4 body of revolution on a structured C3D8R face, which the engine reads as the 3D
//!   wheel-rail contact (contact/wheel_rail_3d.rs, README "3D wheel on a solid rail").
//!   Irregularity on the pairs of the IRJ rails: a concave joint as `*Rail Irregularity,
//!   type=COSINE DIP` (depth, wavelength 2 x length, start: spanning `length` centred on
//!   the end-post), a convex one as the mirrored shape in a TABLE; a height step across the
//!   end-post as a TABLE ramp over the end-post (`type=STEP`, a geometric step met at its
//!   corner, is the other way to write it).
//!
//! The fine-coarse join (`mesh.fine_coarse_join`): "graded" by default. Both keep the fine
//! section (8 mm: 191 quads on CHN75) within `fine_half_length` of the end-post, so the
//! stable increment, set by the fine section's smallest edges, is the same (about 1 us).
//! "graded" sweeps that section along the whole rail with the station length growing by
//! `grading_ratio` (1.2) up to `coarse_length`: 454 slices a rail, 86.7k hexes a rail on the
//! 43.2 m track. "tie" uses a 20 mm section (42 quads) outside the fine zone: 150 fine slices
//! plus 280 coarse, 40.4k hexes a rail, and ties the fine end faces to the coarse ones. The
//! tie saves 2 x 46k hexes (about 30 % of the default model) but splits the running surface
//! into three grids of different column counts, and the wheels of the C80 (all but the one
//! crossing the joint are in the coarse zone) would roll over the tied interface, where the
//! fine top is the chord of the coarse top: a kink under a rolling Hertz contact. The 3D
//! contact kernel walks one structured grid per rail, so "graded" is the default; "tie" is
//! kept for static and stiffness studies (its wheels are paired with every top piece).
//!
//! Initial state and steps. A free-fall settle of the wagon takes seconds (the car body's
//! bounce on its secondary suspension is 1.5-2.3 Hz, IRJ3D.md §5 item 4), so the vehicle's
//! suspensions start with their static forces in closed form:
//! - each primary spring starts at its length with its static preload as a pair of
//!   equal and opposite `*Cload`s on its end nodes (a preloaded linear spring F = F0 +
//!   k (l - l0)): (M_c / 8 + M_t / 4) g per axle box; each secondary nest is pretensioned
//!   in compression to M_c g / 4 by a `*Bolt Load` through the settle and held at the
//!   length reached from the launch on (the same preloaded linear spring about the
//!   settled state); with `vehicle = "wheelset"` the car body's and bogie's share
//!   (M_c / 4 + M_t / 2) g is a constant `*Cload` on the axle (a sprung mass on an
//!   infinitely soft suspension). With the static wheel load P = M g / 8 = 121.3 kN on
//!   every wheel each body is in equilibrium (tested to 1e-9).
//! - every wheel starts `WHEEL_LIFT` (1 um) above the undeformed crown (the reader refuses
//!   an initial overclosure), so its contact force is zero at t = 0, and the settle lowers
//!   the vehicle by the Hertz approach delta_H = (P / C_H)^(2/3) = 104.5 um plus the
//!   track's deflection (the beam-on-elastic-foundation bracket of IRJ3D.md V5:
//!   0.62-0.71 mm). With the wheelset this costs nothing (its load is a constant force);
//!   the bogies follow on their stiff primary boxes (81 Hz) within the settle, while the
//!   C80's car body on its soft nests (2.3 Hz) could not (under the settle's damping it
//!   creeps with a time constant of seconds): an elastic nest would lose k_2 (delta_H +
//!   w0) = 3.7-4.4 kN (1.6-2 % of its static load) by the settle's end. The pretensioned
//!   nest holds its force while the bogie sinks, so the car body stays at rest in
//!   equilibrium (vehicle.rs).
//! - Step 1 `settle` (`settle_time`, 0.04 s): gravity (`*Dload GRAV`), the preloads, the
//!   bolt ramp (`bolt_ramp`, 10 ms), the vehicle held at rest in z and spin, and
//!   `*Global Damping, alpha=` 2 omega_1, critical for the slowest track mode that must
//!   settle: the wheel's unsprung mass (M_w / 2 = 628.5 kg) on the track's static point
//!   stiffness P / w0 in series with the linearised Hertz spring 1.5 P / delta_H, omega_1 =
//!   sqrt(166 MN/m / 628.5 kg) = 514 rad/s (82 Hz), alpha = 1028 1/s. The track's own
//!   participating mass lowers the true mode (67 Hz with the 245 kg of the §1.8 lumped
//!   track), so it is slightly overdamped (zeta 1.2), the safe side; every faster mode
//!   decays at alpha / 2. After the 10 ms ramp, 30 ms are 15 / omega_1: the residual of
//!   the slowest mode is below 1e-4 of the static deflection.
//! - Step 2 `launch` (`launch_time`): `*Global Damping, alpha=0`; dof 3 of every body's
//!   reference node and the wheelsets' spin (UR1 = +V / R: rolling towards +z with the
//!   contact below the axle) prescribed by `*Boundary, type=VELOCITY` with a smooth step
//!   from 0 to V; the bolts fixed at their length.
//! - Step 3 `run` (`travel` / V): V held on dof 3 (the paper's wagon runs at constant
//!   speed), the spin freed (a prescribed V / R on a wheel whose centre sits R - delta
//!   above the rail would creep and slide at mu N, see the 2D generator).
//! - All steps: the bodies are guided laterally (dof 1) and in yaw (dof 5): there is no
//!   flange; roll and pitch are free. In the settle the wheelsets are not guided
//!   laterally: a wheelset whose wheels sink by different amounts rolls, its contact points
//!   then move sideways by R x roll, and held laterally the wheels' stick friction resists
//!   the roll and holds the axle load's split off equal (-2.2 / +1.5 % at the CI joint);
//!   free, it rolls over the rails as a standing wheelset does. From the launch on they are
//!   guided where the settle left them (a velocity boundary of 0).
//!
//! Output: history every `history_interval` (1e-4 s): CFN, CFS and COPEN of every wheel pair, U2
//! of the rail-foot monitors, of `SLEEPERS-AT-JOINT`, `CROWN-UNDER-WHEELS` and
//! `FOOT-UNDER-WHEELS`, the mean U2 of the seats' rail and sleeper nodes under the wheels at
//! the start, U2, V2 and UR3 of the vehicle's reference nodes, SF1 of `BOLT-MID` (the bolt forces), `reduce=MAX` MISES of BAR-IN,
//! BAR-OUT, RAIL-NEAR-JOINT and ENDPOST, every energy; field frames every
//! `field_interval` with U, S, MISES.

mod joint;
mod params;
mod steps;
mod track;
mod vehicle;

pub use params::*;
pub use track::rail_stations;
pub use vehicle::{wheel_facets, WHEEL_LIFT};

use crate::mesh::builder::ModelBuilder;
use crate::model::Model;
use std::fmt::Write;

/// The model of the track with its vehicle and steps. The parameters should have passed
/// `validate`; what the mesh cannot honour (key stations too close, a washer without nodes)
/// is an error naming it.
pub fn build_model(p: &Irj3dParams) -> Result<Model, String> {
    let mut b = ModelBuilder::new(&format!(
        "3D insulated rail joint (Xiao et al. 2021, seed 004), generated by railfe {} (mesh irj-3d)",
        env!("CARGO_PKG_VERSION")
    ));
    let profile = p.profile()?;
    let mut lay = track::Layout::new(p, profile.key().height);
    steps::materials(&mut b, p);
    let rails = track::rails(&mut b, p, &mut lay)?;
    let bolts = joint::joints(&mut b, p, &lay, &rails)?;
    track::sleepers_ballast_fasteners(&mut b, p, &lay, &rails);
    let vehicle = vehicle::vehicle(&mut b, p, &lay);
    steps::sections(&mut b, p, rails.iter().any(|r| r.irj), !bolts.is_empty());
    steps::wheel_rail(&mut b, p, &lay, &rails, &vehicle);
    steps::supports(&mut b);
    steps::steps(&mut b, p, &vehicle, &bolts);
    b.finish()
}

/// The deck text: the model written by `deck::writer`, the parameters as a comment.
pub fn write_deck(p: &Irj3dParams) -> Result<String, String> {
    let m = build_model(p)?;
    crate::deck::writer::write_with_comment(&m, &comment(p, &m)).map_err(|e| e.to_string())
}

/// The comment after the heading: the model's size, the closed forms it was built from and
/// the parameters.
fn comment(p: &Irj3dParams, m: &Model) -> String {
    let (lo, hi) = p.boef_deflection();
    let mut s = format!(
        "Generated by `railfe mesh irj-3d` (src/mesh/irj_3d.rs documents the model): x lateral,\n\
         y up, z along the track, metres. {} nodes, {} elements.\n\
         Bolt preload T / (K D) = {:.1} N; wheel load {:.1} N; Hertz C_H = {:.6e} N/m^1.5 and\n\
         static approach {:.3e} m; BOEF static rail deflection {:.3e}-{:.3e} m (wheels placed 1 um\n\
         above the undeformed rail); settle damping alpha = {:.1} 1/s.\n\
         Parameters (TOML):\n",
        m.nodes.len(),
        m.elements.len(),
        p.bolt_preload(),
        p.wheel_load(),
        p.hertz_constant(),
        p.hertz_approach(),
        lo,
        hi,
        p.settle_alpha()
    );
    let text = toml::to_string(p).unwrap_or_default();
    for line in text.lines() {
        let _ = writeln!(s, "  {line}");
    }
    s
}
