//! The 2D jointed-rail track of Girma's thesis (seed 003, section 3.3, Table 3.1 and the
//! ABAQUS deck of its appendix) as a generated deck: two rails joined by a joint bar, on
//! rail pads, sleepers and a Drucker-Prager ballast layer, with one to three rigid wheels
//! under a bogie mass rolling over the joint.
//!
//! The generator builds the model through `mesh::builder` and writes it with `deck::writer`:
//! plain ABAQUS keywords plus the documented railfe extensions (`reduce=MAX`,
//! `pressure-overclosure=HERTZ`, `*Rail Irregularity`). The deck is then read by the ordinary
//! reader, so what the user sees in the `.inp` is what runs.
//!
//! Geometry (x along the track, y up, metres; the ballast top is y = 0):
//! - Ballast: CPS4R from y = -ballast_depth to 0, under the whole track (and under the
//!   overhang of the end sleepers). Base fixed (dofs 1, 2); its top nodes held in x (the
//!   appendix's BC-5 on "top ballast", dofs 1 and 6).
//! - Sleepers: each a short B21 RECT beam along x of `sleeper_width` (the longitudinal
//!   base width), section (1.3, 0.18): 1.3 m out of plane (half a sleeper per rail) and
//!   0.18 m deep in the plane, as the appendix's `*Beam Section ... section=RECT 1.3, 0.18`
//!   with n1 = (0, 0, -1). The axis lies at y = 0.09, the bottom fibre on the ballast top.
//!   Dofs 1 and 6 held (the appendix's BC-4 on the sleeper set). The sleeper meets the
//!   ballast through a `no separation` penalty contact (bottom fibre on the CPS4R top
//!   edges), as the appendix's "IntProp-between sleeper and ballast"; its friction (mu = 30
//!   there) is moot with the sleeper's x held, so it is left out.
//! - Rail pads: a SPRINGA and a DASHPOTA in parallel from each rail seat node to the
//!   sleeper's centre node. A sleeper under the gap (supported joint) gets two half pads, one
//!   to each rail end.
//! - Rails: B21 I section, nodes on the section origin at y = 0.18 + pad_thickness + l
//!   (l = the section's origin height above the foot), so the foot sits pad_thickness above
//!   the sleeper top. RAIL-LEFT from x = 0 to joint_x - gap/2, RAIL-RIGHT from
//!   joint_x + gap/2 to track_length; the outer ends are held in x (pads carry no axial load).
//! - Joint bar: one B21 RECT bar (the appendix's single "rail joint bar" part) with its axis
//!   on the rails' axis: in a planar model the fishing zone between head and foot is centred
//!   on the rail's neutral axis (web centre 0.0745 m above the foot, centroid 0.0741 m), so
//!   bar and rail bend about the same line. It is joined to the rail at each bolt by a rigid
//!   `*MPC BEAM` between coincident nodes (the appendix joins its bar with four kinematic
//!   `*Coupling`s: a four-bolt bar). Bolts are evenly pitched: bolt i at
//!   joint_x - L/2 + (i + 1/2) L / n, or where `joint_bar_bolt_positions` puts them. Options
//!   (each documented in `PARAMETER_DOCS` with the appendix line it reads): `joint_bars`,
//!   `joint_bar_connection` (bolts, tied, pinned), `joint_bar_offset` (eccentric links),
//!   `rail_ends_joined` (a rigid link across the gap), `rail_rotation_held` (dof 6 of
//!   every rail node).
//! - Wheels: rigid 36-gon R2D2 rims (exact circles for the contact) with MASS and ROTARYI
//!   (a solid disc, m R^2 / 2: assumption) at the centre, standing on the rail top. The
//!   bogie: one node with MASS and ROTARYI bogie_height above the wheel centres, on one
//!   suspension SPRINGA + DASHPOTA per wheel (several wheels: the seats above each wheel move
//!   with the bogie as a rigid body).
//!
//! Loading and steps:
//! - Step `settle`: each wheel carries `wheel_load` as a `*Cload` on its centre (the
//!   appendix's `*Cload ..., 2, -125000.`; there is no gravity in the appendix), ramped by a
//!   smooth step over `settle_ramp` and then held, while wheels and bogie are held in x and
//!   the wheels in rotation. The pad dashpots damp the rest, so the wheel meets the joint in
//!   equilibrium. The bogie mass is inertia only: its 0.87 Hz bounce on the suspension is far
//!   slower than a run, so it behaves as a nearly fixed reference above the spring.
//! - Step `accelerate` (`accelerate_time`): velocity boundaries V on dof 1 of wheels and
//!   bogie and -V/R on the wheels' dof 6 (rolling in +x), ramped in by a smooth step (a jump
//!   from rest is an impulse that rings the track).
//! - Steps `run`, `cross`, `depart` (the rest of `run_time`): V held on dof 1, the wheels'
//!   rotation free, so they roll under friction as the thesis' wheel with its initial
//!   rolling speed does. (Holding -V/R would make the wheel, whose centre sits R - delta
//!   above the rail, creep at V delta / R and slide at mu N: a braking force of 37 kN on the
//!   rail. The appendix's BC-7 holds +V/R, which for travel in +x spins the wheel backwards
//!   so that it slides at 2V; holding that changes the bar peak by +3 %.) The three differ
//!   only in the history interval: `cross` covers the wheels within
//!   `joint_history_window` of the joint at `joint_history_interval` (10 us).
//!
//! Output: frames of S, MISES, PEEQ, U, V, A; history of the wheels, the bogie, the rail,
//! sleeper and ballast nodes near the joint, the joint bar's MISES (ABAQUS's, at each
//! element's integration point) and MISESEND (railfe's, at the element ends) as the bar's
//! largest and per element, the rails' largest MISES, the pad forces (S11) of the seats
//! within two sleeper spacings of the joint (elset JOINT-PADS), the wheel-rail CFN/CFS and
//! the energies.
//!
//! What the thesis fixes and what it leaves open (research/FIDELITY_2D.md):
//! - Its track is two 12 m rails, 24 m in all, "jointed at the middle" (003 Table 3.1,
//!   section 3.3), with no gap; the bar is one B21 RECT 0.034 x 0.087 part joined by four
//!   all-dof kinematic couplings; no bar-rail contact, no tie, no connector. The default
//!   here is that reading (`joint_bar_connection = "bolts"`, one bar, concentric, rail ends
//!   free) with a 10 mm gap.
//! - Not fixed by the appendix, and insensitive (bar peak within about +-8 % of 348 MPa):
//!   the gap (0.5-20 mm), bar length (0.4-0.9 m), bolt positions, offset, mesh, speed, the
//!   contact law. What changes the bar stress a lot is what the bar is: two bars (224 MPa),
//!   tied along its length (515), rail ends also joined (62), rail rotation held (126).
//! - The track is lightly damped (pad dashpots only: zeta ~ 0.02 for the 54-63 Hz
//!   wheel-on-track mode), so the low-frequency force rings for 100 ms and more after the
//!   joint.

use super::builder::ModelBuilder;
use crate::deck::zhai_hertz_constant;
use crate::error::DeckError;
use crate::model::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt::Write;

/// Where the joint sits relative to the sleepers.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum JointSupport {
    /// The joint midway between two sleepers (thesis' "suspended sleeper").
    Suspended,
    /// A sleeper under the joint (thesis' "supported sleeper").
    Supported,
}

/// The wheel-rail normal law.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ContactLaw {
    /// Hertz, F = C_H delta^1.5 with Zhai's C_H for the wheel radius (railfe extension).
    Hertz,
    /// Penalty HARD contact, as the appendix's `pressure-overclosure=HARD`.
    Hard,
}

/// How the joint bar is joined to the rails.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum JointBarConnection {
    /// A rigid all-dof `*MPC BEAM` link at each bolt (the appendix's four `*Coupling` +
    /// `*Kinematic` with no data lines, Constraint-3 to -6: every dof of a bar point tied to
    /// a rail point).
    Bolts,
    /// A rigid `*MPC BEAM` link at every rail node along the bar (the bar glued to the rail:
    /// the "one part model" sentence of 003 section 3, Strategy-1).
    Tied,
    /// At each bolt the rail node shares the coincident bar node's translations (a `*Tie`
    /// of the bolted rail nodes to the bar's node line), the rotation free: a bolt that does
    /// not clamp.
    Pinned,
}

/// Every parameter of the model, SI units. `Default` is the thesis model; `PARAMETER_DOCS`
/// gives each one's unit and source.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct JointedRail2dParams {
    pub track_length: f64,
    pub joint_x: f64,
    pub joint_gap: f64,
    pub joint_support: JointSupport,
    pub rail_section: [f64; 7],
    pub rail_density: f64,
    pub rail_young: f64,
    pub rail_poisson: f64,
    pub rail_element: f64,
    pub joint_bar_length: f64,
    pub joint_bar_bolts: usize,
    pub joint_bar_section: [f64; 2],
    pub joint_bars: usize,
    pub joint_bar_connection: JointBarConnection,
    pub joint_bar_offset: f64,
    pub joint_bar_bolt_positions: Vec<f64>,
    pub rail_ends_joined: bool,
    pub rail_rotation_held: bool,
    pub pad_stiffness: f64,
    pub pad_damping: f64,
    pub pad_thickness: f64,
    pub sleeper_spacing: f64,
    pub sleeper_width: f64,
    pub sleeper_section: [f64; 2],
    pub sleeper_elements: usize,
    pub sleeper_density: f64,
    pub sleeper_young: f64,
    pub sleeper_poisson: f64,
    pub ballast_depth: f64,
    pub ballast_thickness: f64,
    pub ballast_element: f64,
    pub ballast_density: f64,
    pub ballast_young: f64,
    pub ballast_poisson: f64,
    pub ballast_friction_angle: f64,
    pub ballast_flow_stress_ratio: f64,
    pub ballast_dilation_angle: f64,
    pub ballast_yield_stress: f64,
    pub wheels: usize,
    pub wheel_spacing: f64,
    pub wheel_radius: f64,
    pub wheel_mass: f64,
    pub wheel_load: f64,
    pub bogie_mass: f64,
    pub bogie_rotary_inertia: f64,
    pub bogie_height: f64,
    pub suspension_stiffness: f64,
    pub suspension_damping: f64,
    pub contact: ContactLaw,
    pub friction: f64,
    pub speed: f64,
    pub start_x: f64,
    pub run_time: f64,
    pub settle_time: f64,
    pub settle_ramp: f64,
    pub accelerate_time: f64,
    pub dip_depth: f64,
    pub dip_wavelength: f64,
    pub field_interval: f64,
    pub history_interval: f64,
    pub joint_history_interval: f64,
    pub joint_history_window: f64,
    pub bulk_viscosity: [f64; 2],
}

impl Default for JointedRail2dParams {
    fn default() -> Self {
        JointedRail2dParams {
            track_length: 24.0,
            joint_x: 12.0,
            joint_gap: 0.01,
            joint_support: JointSupport::Suspended,
            rail_section: [0.07401, 0.17, 0.146, 0.07, 0.028, 0.049, 0.0165],
            rail_density: 7800.0,
            rail_young: 210e9,
            rail_poisson: 0.3,
            rail_element: 0.05,
            joint_bar_length: 0.6,
            joint_bar_bolts: 4,
            joint_bar_section: [0.034, 0.087],
            joint_bars: 1,
            joint_bar_connection: JointBarConnection::Bolts,
            joint_bar_offset: 0.0,
            joint_bar_bolt_positions: Vec::new(),
            rail_ends_joined: false,
            rail_rotation_held: false,
            pad_stiffness: 100e6,
            pad_damping: 15e3,
            pad_thickness: 0.01,
            sleeper_spacing: 0.5,
            sleeper_width: 0.26,
            sleeper_section: [1.3, 0.18],
            sleeper_elements: 4,
            sleeper_density: 2500.0,
            sleeper_young: 35e9,
            sleeper_poisson: 0.22,
            ballast_depth: 0.3,
            ballast_thickness: 1.0,
            ballast_element: 0.05,
            ballast_density: 1600.0,
            ballast_young: 210e6,
            ballast_poisson: 0.3,
            ballast_friction_angle: 45.0,
            ballast_flow_stress_ratio: 0.8,
            ballast_dilation_angle: 15.0,
            ballast_yield_stress: 400e3,
            wheels: 1,
            wheel_spacing: 2.5,
            wheel_radius: 0.46,
            wheel_mass: 500.0,
            wheel_load: 125e3,
            bogie_mass: 62000.0,
            bogie_rotary_inertia: 619083.0,
            bogie_height: 1.0,
            suspension_stiffness: 1.834e6,
            suspension_damping: 7.5e3,
            contact: ContactLaw::Hertz,
            friction: 0.3,
            speed: 33.33,
            start_x: 6.0,
            run_time: 0.36,
            settle_time: 0.1,
            settle_ramp: 0.05,
            accelerate_time: 0.02,
            dip_depth: 0.0,
            dip_wavelength: 2.0,
            field_interval: 0.005,
            history_interval: 5e-5,
            joint_history_interval: 1e-5,
            joint_history_window: 0.5,
            bulk_viscosity: [0.06, 1.2],
        }
    }
}

/// (key, unit, meaning and source) of every parameter, in file order.
pub const PARAMETER_DOCS: &[(&str, &str, &str)] = &[
    ("track_length", "m", "length of the track, both rails: 2 x 12 m (003 Table 3.1, section 3.3)"),
    ("joint_x", "m", "position of the joint (the gap's centre): mid-length (003 section 3.3)"),
    ("joint_gap", "m", "gap between the rail ends: 10 mm, assumption. The thesis model has none: two 12 m rails 'jointed at the middle' (003 Table 3.1, section 3.3; its 5-20 mm is the literature review's, about insulated joints); a positive gap is needed here. Insensitive: 0.5 mm gives the same bar peak (343 vs 348 MPa) and P2, a lower P1 (139.6 vs 145.4 kN; FIDELITY_2D section 3)"),
    ("joint_support", "-", "\"suspended\" (joint midway between two sleepers) or \"supported\" (a sleeper under the joint); 003 section 4, position of the sleeper"),
    ("rail_section", "m", "ABAQUS I section l, h, b1, b2, t1, t2, t3 (003 appendix)"),
    ("rail_density", "kg/m^3", "rail and joint bar steel (003 Table 3.1)"),
    ("rail_young", "Pa", "steel Young's modulus (003 Table 3.1)"),
    ("rail_poisson", "-", "steel Poisson's ratio (003 Table 3.1)"),
    ("rail_element", "m", "largest B21 element length of rails and joint bar: assumption (a tenth of the sleeper spacing)"),
    ("joint_bar_length", "m", "joint bar length, centred on the joint: assumption (the thesis does not state it). Insensitive: 0.4-0.9 m give 338-355 MPa"),
    ("joint_bar_bolts", "-", "bolts, evenly pitched, half on each rail: 4 (the appendix joins its bar by four *Coupling, Constraint-3 to -6, ref node=m_Set-1xx, surface=s_Set-1xx_CNS_ with *Kinematic); ignored when joint_bar_bolt_positions is given"),
    ("joint_bar_section", "m", "RECT a (out of plane), b (in-plane depth) of ONE joint bar: 'rail joint bar' *Beam Section, section=RECT 0.034, 0.087, n1 = (0, 0, -1) (003 appendix)"),
    ("joint_bars", "-", "bars side by side, each of joint_bar_section: the planar bar is RECT joint_bars x a, b. 1: the appendix's single part, its 0.034 m the total thickness (two 17 mm plates); 2: 0.034 read as one of two plates (bar peak 224 instead of 348 MPa)"),
    ("joint_bar_connection", "-", "\"bolts\" (a rigid all-dof *MPC BEAM at each bolt: the appendix's *Coupling + *Kinematic without data lines, all dofs), \"tied\" (a rigid link at every rail node along the bar: 003 section 3 Strategy-1's 'one part model', not the appendix; 515 MPa) or \"pinned\" (translations shared at each bolt, rotation free; needs joint_bar_offset = 0)"),
    ("joint_bar_offset", "m", "bar axis above (+) or below (-) the rail axis, joined by eccentric rigid links: 0, assumption (the appendix's couplings do not say where the bar points lie; the fishing space between head and foot is centred 74.5 mm above the foot, the rail's axis 74 mm). Insensitive: -74 mm gives 337 MPa"),
    ("joint_bar_bolt_positions", "m", "bolt positions from the joint (the gap's centre), half on each rail, inside the bar; empty: joint_bar_bolts evenly pitched. The appendix does not give them (its coupling sets are not in the excerpt)"),
    ("rail_ends_joined", "-", "rail ends also joined across the gap by a rigid *MPC BEAM: false (the appendix's four couplings all join the bar; none joins the rail ends; true: 62 MPa)"),
    ("rail_rotation_held", "-", "hold dof 6 of every rail node: false. The appendix's BC-1 (Set-100) and BC-2 (Set-101) hold dofs 1 and 6 of sets the excerpt does not list; false reads them as the far rail ends (held in x here), true as the whole rails (003 section 3.1: 'DOFs 5 and 6 are arrested'), which suppresses rail bending (rail deflection 0.5 instead of 1.9 mm; bar 126 MPa)"),
    ("pad_stiffness", "N/m", "rail pad SPRINGA per rail seat (003 Table 3.1)"),
    ("pad_damping", "N s/m", "rail pad DASHPOTA per rail seat (003 Table 3.1)"),
    ("pad_thickness", "m", "gap between rail foot and sleeper top: geometry only, assumption"),
    ("sleeper_spacing", "m", "sleeper pitch (003 Table 3.1)"),
    ("sleeper_width", "m", "sleeper base width along the track: assumption (a typical concrete sleeper)"),
    ("sleeper_section", "m", "sleeper RECT a (out of plane: half a sleeper per rail), b (depth) (003 appendix)"),
    ("sleeper_elements", "-", "B21 elements per sleeper (even: the pad meets the centre node)"),
    ("sleeper_density", "kg/m^3", "sleeper concrete (003 Table 3.1)"),
    ("sleeper_young", "Pa", "sleeper concrete (003 Table 3.1)"),
    ("sleeper_poisson", "-", "sleeper concrete (003 Table 3.1)"),
    ("ballast_depth", "m", "ballast layer depth (003 Table 3.1)"),
    ("ballast_thickness", "m", "CPS4R plane stress thickness: 1 (the appendix's *Solid Section has an empty data line, ABAQUS's default 1)"),
    ("ballast_element", "m", "largest CPS4R element size: assumption"),
    ("ballast_density", "kg/m^3", "(003 Table 3.1)"),
    ("ballast_young", "Pa", "(003 Table 3.1)"),
    ("ballast_poisson", "-", "(003 Table 3.1)"),
    ("ballast_friction_angle", "deg", "*Drucker Prager beta (003 Table 3.1 and appendix)"),
    ("ballast_flow_stress_ratio", "-", "*Drucker Prager K (003 Table 3.1 and appendix)"),
    ("ballast_dilation_angle", "deg", "*Drucker Prager psi (003 Table 3.1 and appendix)"),
    ("ballast_yield_stress", "Pa", "*Drucker Prager Hardening compression yield stress, perfectly plastic (003 appendix)"),
    ("wheels", "-", "number of wheels, 1 to 3 (003 section 4: single and multiple wheels)"),
    ("wheel_spacing", "m", "distance between neighbouring wheels: assumption (a bogie wheelbase)"),
    ("wheel_radius", "m", "(003 section 3.3)"),
    ("wheel_mass", "kg", "per wheel (003 appendix *Mass); rotary inertia m R^2 / 2 (assumption)"),
    ("wheel_load", "N", "static load per wheel, a *Cload on the wheel centre (003 appendix; Table 3.1 lists 112.5 kN)"),
    ("bogie_mass", "kg", "car body 58400 + bogie 3600 (003 Table 3.1, appendix *Mass)"),
    ("bogie_rotary_inertia", "kg m^2", "617282 + 1801 (003 Table 3.1, appendix *Rotary Inertia)"),
    ("bogie_height", "m", "bogie node above the wheel centres: geometry only, assumption"),
    ("suspension_stiffness", "N/m", "primary 6500 and secondary 2555 kN/m in series (003 Eq. 3.4)"),
    ("suspension_damping", "N s/m", "10 and 30 kNs/m in series (003 Eq. 3.5)"),
    ("contact", "-", "wheel-rail normal law: \"hertz\" (Zhai's C_H for the wheel radius, railfe extension) or \"hard\" (penalty: the appendix's *Surface Interaction with *Surface Behavior, pressure-overclosure=HARD). Insensitive for the bar (346 vs 348 MPa) and P2; HARD's P1 spike is a penalty artefact (281 kN)"),
    ("friction", "-", "wheel-rail Coulomb coefficient (003 appendix); 0 for frictionless rolling"),
    ("speed", "m/s", "train speed, 120 km/h (003 appendix velocity BC 33.33; rolling V/R)"),
    ("start_x", "m", "leading wheel's position at the start; the others follow at wheel_spacing: assumption"),
    ("run_time", "s", "duration of the running step (the thesis runs 0.715 s over the whole track): assumption, the leading wheel ends 5.7 m past the joint"),
    ("settle_time", "s", "duration of the settling step (wheels standing): assumption"),
    ("settle_ramp", "s", "smooth-step ramp of the wheel load within the settling step: assumption"),
    ("accelerate_time", "s", "smooth-step ramp of the velocities at the start of the run: assumption"),
    ("dip_depth", "m", "Mandal's cosine dip depth at the joint (000 Eq. 7); 0: no dip"),
    ("dip_wavelength", "m", "Mandal's dip wavelength; the dip spans half of it, deepest at the joint (000 Eq. 7)"),
    ("field_interval", "s", "time between ParaView field frames"),
    ("history_interval", "s", "time between history rows, except while a wheel crosses the joint"),
    ("joint_history_interval", "s", "time between history rows while a wheel is within joint_history_window of the joint (step `cross`): 10 us resolves the ~1.7 kHz P1 spike of a gapped joint (FIDELITY_2D section 5: 50 us reads 145.4 kN where 10 us reads 142.3)"),
    ("joint_history_window", "m", "wheel travel either side of the joint covered by step `cross` (all wheels)"),
    ("bulk_viscosity", "-", "linear and quadratic bulk viscosity (003 appendix)"),
];

impl JointedRail2dParams {
    /// Parameters from TOML text; missing keys take their defaults. An unknown key or a bad
    /// value is an error with the file and line.
    pub fn from_toml(text: &str, file: &str) -> Result<JointedRail2dParams, DeckError> {
        let params: JointedRail2dParams = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count())
                .unwrap_or(0);
            DeckError::new(origin(file, line), None, e.message().to_string())
        })?;
        params.validate().map_err(|m| {
            let key = m.split([' ', ':']).next().unwrap_or("");
            let line = text
                .lines()
                .position(|l| {
                    l.trim_start()
                        .strip_prefix(key)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
                .map_or(0, |i| i + 1);
            DeckError::new(origin(file, line), None, m)
        })?;
        Ok(params)
    }

    /// Reject what would make a wrong or meaningless model. The message starts with the
    /// offending key.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("track_length", self.track_length),
            ("joint_gap", self.joint_gap),
            ("rail_density", self.rail_density),
            ("rail_young", self.rail_young),
            ("rail_element", self.rail_element),
            ("joint_bar_length", self.joint_bar_length),
            ("pad_stiffness", self.pad_stiffness),
            ("pad_thickness", self.pad_thickness),
            ("sleeper_spacing", self.sleeper_spacing),
            ("sleeper_width", self.sleeper_width),
            ("sleeper_density", self.sleeper_density),
            ("sleeper_young", self.sleeper_young),
            ("ballast_depth", self.ballast_depth),
            ("ballast_thickness", self.ballast_thickness),
            ("ballast_element", self.ballast_element),
            ("ballast_density", self.ballast_density),
            ("ballast_young", self.ballast_young),
            ("ballast_yield_stress", self.ballast_yield_stress),
            ("wheel_spacing", self.wheel_spacing),
            ("wheel_radius", self.wheel_radius),
            ("wheel_mass", self.wheel_mass),
            ("wheel_load", self.wheel_load),
            ("bogie_mass", self.bogie_mass),
            ("bogie_rotary_inertia", self.bogie_rotary_inertia),
            ("bogie_height", self.bogie_height),
            ("suspension_stiffness", self.suspension_stiffness),
            ("speed", self.speed),
            ("run_time", self.run_time),
            ("settle_time", self.settle_time),
            ("settle_ramp", self.settle_ramp),
            ("accelerate_time", self.accelerate_time),
            ("dip_wavelength", self.dip_wavelength),
            ("field_interval", self.field_interval),
            ("history_interval", self.history_interval),
            ("joint_history_interval", self.joint_history_interval),
            ("joint_history_window", self.joint_history_window),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{key} = {v} must be a positive number"));
            }
        }
        let non_negative = [
            ("pad_damping", self.pad_damping),
            ("suspension_damping", self.suspension_damping),
            ("friction", self.friction),
            ("dip_depth", self.dip_depth),
            ("ballast_dilation_angle", self.ballast_dilation_angle),
        ];
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{key} = {v} must be zero or positive"));
            }
        }
        for (key, section) in [
            ("rail_section", &self.rail_section[..]),
            ("joint_bar_section", &self.joint_bar_section[..]),
            ("sleeper_section", &self.sleeper_section[..]),
            ("bulk_viscosity", &self.bulk_viscosity[..]),
        ] {
            if section.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!(
                    "{key} = {section:?} must hold non-negative numbers"
                ));
            }
        }
        for (key, v) in [
            ("rail_poisson", self.rail_poisson),
            ("sleeper_poisson", self.sleeper_poisson),
            ("ballast_poisson", self.ballast_poisson),
        ] {
            if !(0.0..0.5).contains(&v) {
                return Err(format!("{key} = {v} must be in [0, 0.5)"));
            }
        }
        let [l, h, ..] = self.rail_section;
        if !(l > 0.0 && l < h) {
            return Err(format!(
                "rail_section: the origin height l = {l} must lie inside the height h = {h}"
            ));
        }
        if !(0.778..=1.0).contains(&self.ballast_flow_stress_ratio) {
            return Err(format!(
                "ballast_flow_stress_ratio = {} must be in [0.778, 1] (ABAQUS's linear Drucker-Prager)",
                self.ballast_flow_stress_ratio
            ));
        }
        if !(self.ballast_friction_angle > 0.0 && self.ballast_friction_angle < 90.0) {
            return Err(format!(
                "ballast_friction_angle = {} must be in (0, 90) degrees",
                self.ballast_friction_angle
            ));
        }
        if !(1..=3).contains(&self.wheels) {
            return Err(format!("wheels = {} must be 1, 2 or 3", self.wheels));
        }
        if self.wheels > 1 && self.wheel_spacing <= 2.0 * self.wheel_radius {
            return Err(format!(
                "wheel_spacing = {} must exceed the wheel diameter {}",
                self.wheel_spacing,
                2.0 * self.wheel_radius
            ));
        }
        if self.joint_bar_bolts < 2 || !self.joint_bar_bolts.is_multiple_of(2) {
            return Err(format!(
                "joint_bar_bolts = {} must be even and at least 2 (half on each rail)",
                self.joint_bar_bolts
            ));
        }
        if self.sleeper_elements < 2 || !self.sleeper_elements.is_multiple_of(2) {
            return Err(format!(
                "sleeper_elements = {} must be even and at least 2 (the pad meets the centre node)",
                self.sleeper_elements
            ));
        }
        if self.joint_bars < 1 {
            return Err("joint_bars = 0 must be at least 1".to_string());
        }
        if !self.joint_bar_offset.is_finite() {
            return Err(format!(
                "joint_bar_offset = {} must be a number",
                self.joint_bar_offset
            ));
        }
        if self.joint_bar_connection == JointBarConnection::Pinned && self.joint_bar_offset != 0.0 {
            return Err(format!(
                "joint_bar_connection = \"pinned\" shares the translations of coincident rail and bar nodes: it needs joint_bar_offset = 0 (not {})",
                self.joint_bar_offset
            ));
        }
        if self.rail_ends_joined && self.joint_bar_connection == JointBarConnection::Tied {
            return Err(
                "rail_ends_joined = true with joint_bar_connection = \"tied\": the rail ends are tied to the bar already".to_string(),
            );
        }
        // The bolts must be on the rails (beyond the gap), inside the bar, on both rails.
        let half_bar = 0.5 * self.joint_bar_length;
        let relative: Vec<f64> = self
            .bolt_positions()
            .iter()
            .map(|x| x - self.joint_x)
            .collect();
        if self.joint_bar_bolt_positions.is_empty() {
            let pitch = self.joint_bar_length / self.joint_bar_bolts as f64;
            if pitch / 2.0 <= self.joint_gap / 2.0 {
                return Err(format!(
                    "joint_bar_length = {}: the innermost bolts ({} m from the joint) fall in the gap of {} m",
                    self.joint_bar_length,
                    pitch / 2.0,
                    self.joint_gap
                ));
            }
        } else {
            let key = "joint_bar_bolt_positions";
            if relative.iter().any(|x| !x.is_finite()) {
                return Err(format!("{key} = {relative:?} must hold numbers"));
            }
            if let Some(x) = relative
                .iter()
                .find(|x| x.abs() <= 0.5 * self.joint_gap || x.abs() > half_bar + 1e-12)
            {
                return Err(format!(
                    "{key}: the bolt at {x} m from the joint is not on a rail inside the bar (rail ends at +-{} m, bar ends at +-{half_bar} m)",
                    0.5 * self.joint_gap
                ));
            }
            if !(relative.iter().any(|&x| x < 0.0) && relative.iter().any(|&x| x > 0.0)) {
                return Err(format!(
                    "{key} = {relative:?}: the bar needs a bolt on each rail"
                ));
            }
            if relative.windows(2).any(|w| w[1] - w[0] < 1e-6) {
                return Err(format!("{key} = {relative:?}: two bolts at one place"));
            }
        }
        let margin = self.sleeper_spacing;
        if !(self.joint_x - self.joint_bar_length / 2.0 >= margin
            && self.joint_x + self.joint_bar_length / 2.0 <= self.track_length - margin)
        {
            return Err(format!(
                "joint_x = {}: the joint bar must lie on the rails at least one sleeper spacing from their ends (track 0 to {})",
                self.joint_x, self.track_length
            ));
        }
        if self.sleeper_width >= self.sleeper_spacing {
            return Err(format!(
                "sleeper_width = {} must be below the spacing {}",
                self.sleeper_width, self.sleeper_spacing
            ));
        }
        if self.settle_ramp > self.settle_time {
            return Err(format!(
                "settle_ramp = {} must not exceed settle_time = {}",
                self.settle_ramp, self.settle_time
            ));
        }
        if self.accelerate_time >= self.run_time {
            return Err(format!(
                "accelerate_time = {} must be shorter than run_time = {}",
                self.accelerate_time, self.run_time
            ));
        }
        let last_start = self.start_x - (self.wheels - 1) as f64 * self.wheel_spacing;
        if last_start < margin {
            return Err(format!(
                "start_x = {}: the last wheel would start at x = {last_start}, less than one sleeper spacing from the track start",
                self.start_x
            ));
        }
        let end = self.lead_end_x();
        if end > self.track_length - margin {
            return Err(format!(
                "run_time = {}: the leading wheel would end at x = {end:.3}, beyond one sleeper spacing before the track end {}",
                self.run_time, self.track_length
            ));
        }
        Ok(())
    }

    /// Leading wheel's position at the end of the run (the smooth-step start lags a
    /// constant-speed wheel by V accelerate_time / 2).
    pub fn lead_end_x(&self) -> f64 {
        self.start_x + self.speed * (self.run_time - 0.5 * self.accelerate_time)
    }

    /// Rail ends at the joint: (left rail end, right rail start).
    pub fn rail_ends(&self) -> (f64, f64) {
        (
            self.joint_x - 0.5 * self.joint_gap,
            self.joint_x + 0.5 * self.joint_gap,
        )
    }

    /// Sleeper centres: a sleeper at the joint (supported) or the joint midway between two
    /// (suspended), at the pitch, over the whole track.
    pub fn sleeper_positions(&self) -> Vec<f64> {
        let s = self.sleeper_spacing;
        let reference = match self.joint_support {
            JointSupport::Supported => self.joint_x,
            JointSupport::Suspended => self.joint_x + 0.5 * s,
        };
        let tol = 1e-9 * self.track_length;
        let first = ((0.0 - reference - tol) / s).ceil() as i64;
        let last = ((self.track_length - reference + tol) / s).floor() as i64;
        (first..=last).map(|k| reference + k as f64 * s).collect()
    }

    /// Bolt positions along the joint bar (x, ascending): `joint_bar_bolt_positions` from the
    /// joint, or `joint_bar_bolts` evenly pitched.
    pub fn bolt_positions(&self) -> Vec<f64> {
        if !self.joint_bar_bolt_positions.is_empty() {
            let mut x: Vec<f64> = self
                .joint_bar_bolt_positions
                .iter()
                .map(|d| self.joint_x + d)
                .collect();
            x.sort_by(f64::total_cmp);
            return x;
        }
        let n = self.joint_bar_bolts;
        let pitch = self.joint_bar_length / n as f64;
        (0..n)
            .map(|i| self.joint_x - 0.5 * self.joint_bar_length + (i as f64 + 0.5) * pitch)
            .collect()
    }

    /// The joint bar's planar section: RECT (joint_bars x a, b).
    pub fn joint_bar_rect(&self) -> (f64, f64) {
        let [a, b] = self.joint_bar_section;
        (self.joint_bars as f64 * a, b)
    }

    /// Time, from the start of the accelerate step, at which the leading wheel centre
    /// reaches x (constant speed after the smooth-step start, which lags a constant-speed
    /// wheel by V accelerate_time / 2).
    fn time_at(&self, x: f64) -> f64 {
        (x - self.start_x) / self.speed + 0.5 * self.accelerate_time
    }

    /// The crossing step [start, end] (times from the start of the accelerate step): from
    /// the leading wheel `joint_history_window` before the joint to the last wheel as far
    /// past it, clipped to the running part of the run.
    pub fn crossing(&self) -> (f64, f64) {
        let w = self.joint_history_window;
        let last_behind = (self.wheels - 1) as f64 * self.wheel_spacing;
        let a = self.time_at(self.joint_x - w).max(self.accelerate_time);
        let b = self
            .time_at(self.joint_x + w + last_behind)
            .min(self.run_time);
        (a, b.max(a))
    }

    /// Height of the rail nodes (the section origin) above the ballast top.
    pub fn rail_y(&self) -> f64 {
        self.sleeper_section[1] + self.pad_thickness + self.rail_section[0]
    }

    /// Height of the rail top (the running surface).
    pub fn rail_top_y(&self) -> f64 {
        self.rail_y() + self.rail_section[1] - self.rail_section[0]
    }
}

fn origin(file: &str, line: usize) -> Origin {
    Origin {
        file: file.to_string(),
        line,
    }
}

/// The defaults as commented TOML (for `--print-defaults` and inputs/jointed_rail_2d.toml).
pub fn defaults_toml() -> String {
    let table = parameter_table(&JointedRail2dParams::default());
    let mut s = String::from(
        "# railfe mesh jointed-rail-2d: the 2D jointed-rail track of Girma's thesis\n\
         # (seed 003). Every key is optional; a missing key takes the value shown here.\n\
         # SI units. Sources: 003 = the thesis (Table 3.1, section 3.3, appendix deck);\n\
         # 000 = Mandal (the dip, Eq. 7). 'assumption' marks values the sources do not give.\n\n",
    );
    for (key, unit, doc) in PARAMETER_DOCS {
        let value = &table[*key];
        let _ = writeln!(s, "# {doc} [{unit}]\n{key} = {value}\n");
    }
    s
}

/// The parameters as a TOML table (key -> value).
fn parameter_table(p: &JointedRail2dParams) -> toml::Table {
    match toml::Value::try_from(p) {
        Ok(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    }
}

/// Sorted, deduplicated points subdivided so that no interval exceeds `h`.
fn subdivide(mut points: Vec<f64>, h: f64) -> Vec<f64> {
    points.sort_by(f64::total_cmp);
    let tol = 1e-9 * (1.0 + points.last().map_or(0.0, |x| x.abs()));
    points.dedup_by(|a, b| (*a - *b).abs() < tol);
    let mut out = Vec::new();
    for w in points.windows(2) {
        let n = ((w[1] - w[0]) / h - 1e-9).ceil().max(1.0) as usize;
        for i in 0..n {
            out.push(w[0] + (w[1] - w[0]) * i as f64 / n as f64);
        }
    }
    out.extend(points.last());
    out
}

/// Index of the point of `xs` nearest to x.
fn nearest(xs: &[f64], x: f64) -> usize {
    let mut best = 0;
    for (i, xi) in xs.iter().enumerate() {
        if (xi - x).abs() < (xs[best] - x).abs() {
            best = i;
        }
    }
    best
}

/// A line of B21 elements through the points at height y, added to `elset`; returns
/// (nodes, elements).
fn beam_line(b: &mut ModelBuilder, xs: &[f64], y: f64, elset: &str) -> (Vec<usize>, Vec<usize>) {
    let nodes = b.nodes(xs.iter().map(|&x| [x, y, 0.0]));
    let elements = b.elements(ElementType::B21, elset, nodes.windows(2));
    (nodes, elements)
}

/// B21 beam section of `material` with ABAQUS's default n1 = (0, 0, -1) for planar beams.
fn beam(material: usize, shape: BeamShape) -> Property {
    Property::Beam {
        material,
        shape,
        n1: [0.0, 0.0, -1.0],
    }
}

/// The rails and the joint bar.
struct Track {
    left_x: Vec<f64>,
    right_x: Vec<f64>,
    left_nodes: Vec<usize>,
    right_nodes: Vec<usize>,
}

impl Track {
    /// The rail node at (nearest to) x.
    fn node_at(&self, x: f64, left_end: f64) -> usize {
        if x <= left_end {
            self.left_nodes[nearest(&self.left_x, x)]
        } else {
            self.right_nodes[nearest(&self.right_x, x)]
        }
    }
}

/// The deck text: the model written by `deck::writer`, the parameters as a comment. The
/// parameters should have passed `validate`.
pub fn write_deck(p: &JointedRail2dParams) -> String {
    let written = build_model(p).and_then(|m| {
        crate::deck::writer::write_with_comment(&m, &comment(p)).map_err(|e| e.to_string())
    });
    // The model's names are the generator's own and its lists all have sets, whatever the
    // parameters: a failure here is a bug in this file, which the tests exercise.
    written.unwrap_or_else(|e| panic!("the jointed-rail generator is inconsistent: {e}"))
}

/// The comment after the heading: how the model is laid out and the parameters.
fn comment(p: &JointedRail2dParams) -> String {
    let mut s = String::from(
        "Generated by `railfe mesh jointed-rail-2d` (src/mesh/jointed_rail_2d.rs documents the model):\n\
         x along the track, y up, metres, the ballast top at y = 0. Rails RAIL-LEFT and RAIL-RIGHT\n\
         (B21 I), joint bar JOINTBAR (B21 RECT) joined at the BOLTS by *MPC BEAM, sleepers SLEEPERS\n\
         (B21 RECT) on rail pads PADS (SPRINGA + DASHPOTA), ballast BALLAST (CPS4R, Drucker-Prager),\n\
         rigid wheels RIM-k with WHEEL-MASS and WHEEL-INERTIA, bogie BOGIE on the SUSPENSION.\n\
         The HERTZ constant is Zhai's C_H for wheel_radius.\n\
         Parameters (TOML):\n",
    );
    let text = toml::to_string(p).unwrap_or_default();
    for line in text.lines() {
        let _ = writeln!(s, "  {line}");
    }
    s
}

/// The model of the track with its vehicle and steps.
pub fn build_model(p: &JointedRail2dParams) -> Result<Model, String> {
    let mut b = ModelBuilder::new(&format!(
        "2D jointed rail track (Girma's thesis, seed 003), generated by railfe {} (mesh jointed-rail-2d)",
        env!("CARGO_PKG_VERSION")
    ));
    materials(&mut b, p);
    let track = rails_and_joint_bar(&mut b, p);
    let (seats, sleeper_centres) = sleepers_and_pads(&mut b, p, &track);
    let (ballast_x, top) = ballast(&mut b, p, &seats);
    monitors(
        &mut b,
        p,
        &track,
        &seats,
        &sleeper_centres,
        &ballast_x,
        &top,
    );
    wheels_and_bogie(&mut b, p);
    contact(&mut b, p);
    // Ballast base fixed, ballast top and sleepers held in x (and the sleepers in rotation)
    // as the appendix's BC-4 and BC-5, rail ends in x.
    b.fix("BALLAST-BASE", (1, 2));
    b.fix("BALLAST-TOP", (1, 1));
    b.fix("SLEEPERS", (1, 1));
    b.fix("SLEEPERS", (6, 6));
    b.fix("RAIL-ENDS", (1, 1));
    if p.rail_rotation_held {
        // A rail node rigidly linked to another (an MPC BEAM slave) turns with its master:
        // hold the master's rotation instead (a boundary on a slave is refused).
        let slaves: Vec<usize> = b.model().mpcs.iter().map(|m| m.slave).collect();
        let masters: Vec<usize> = b.model().mpcs.iter().map(|m| m.master).collect();
        let rails: Vec<usize> = ["RAIL-LEFT", "RAIL-RIGHT"]
            .iter()
            .flat_map(|s| {
                b.model()
                    .nsets
                    .get(*s)
                    .map(|n| n.members.clone())
                    .unwrap_or_default()
            })
            .collect();
        let held: Vec<usize> = rails
            .into_iter()
            .filter(|n| !slaves.contains(n))
            .chain(masters)
            .collect();
        b.nset("RAIL-ROTATION", held);
        b.fix("RAIL-ROTATION", (6, 6));
    }
    steps(&mut b, p);
    b.finish()
}

fn materials(b: &mut ModelBuilder, p: &JointedRail2dParams) {
    b.material("STEEL", p.rail_density, p.rail_young, p.rail_poisson, None);
    b.material(
        "CONCRETE",
        p.sleeper_density,
        p.sleeper_young,
        p.sleeper_poisson,
        None,
    );
    let drucker_prager = Plasticity::DruckerPrager {
        friction_angle: p.ballast_friction_angle,
        flow_stress_ratio: p.ballast_flow_stress_ratio,
        dilation_angle: p.ballast_dilation_angle,
        hardening: DruckerPragerHardening {
            kind: DruckerPragerHardeningKind::Compression,
            table: vec![(p.ballast_yield_stress, 0.0)],
        },
    };
    b.material(
        "BALLAST",
        p.ballast_density,
        p.ballast_young,
        p.ballast_poisson,
        Some(drucker_prager),
    );
}

/// Rails (B21, I section) and the joint bar (B21, RECT) on the rails' axis, joined at the
/// bolts by rigid links, rail node (slave) to the coincident bar node.
fn rails_and_joint_bar(b: &mut ModelBuilder, p: &JointedRail2dParams) -> Track {
    let (left_end, right_start) = p.rail_ends();
    let seats = p.sleeper_positions();
    let bolts = p.bolt_positions();
    let half = 0.5 * p.joint_bar_length;
    let bar_ends = [p.joint_x - half, p.joint_x + half];
    let rail_points = |a: f64, z: f64| {
        let mut pts = vec![a, z];
        pts.extend(
            seats
                .iter()
                .chain(&bolts)
                .chain(&bar_ends)
                .filter(|&&x| x > a && x < z),
        );
        subdivide(pts, p.rail_element)
    };
    let left_x = rail_points(0.0, left_end);
    let right_x = rail_points(right_start, p.track_length);
    let y_rail = p.rail_y();
    let (left_nodes, left_elements) = beam_line(b, &left_x, y_rail, "RAIL-LEFT");
    let (right_nodes, right_elements) = beam_line(b, &right_x, y_rail, "RAIL-RIGHT");
    b.nset("RAIL-LEFT", left_nodes.iter().copied());
    b.nset("RAIL-RIGHT", right_nodes.iter().copied());
    b.elset("RAILS", left_elements.into_iter().chain(right_elements));
    let [l, h, b1, b2, t1, t2, t3] = p.rail_section;
    let steel = b.material_index("STEEL");
    let rail = BeamShape::I {
        l,
        h,
        b1,
        b2,
        t1,
        t2,
        t3,
    };
    b.property("RAILS", beam(steel, rail));
    let track = Track {
        left_x,
        right_x,
        left_nodes,
        right_nodes,
    };

    // The bar's nodes: its ends and bolts (tied: every rail node along it, so that each has
    // a bar node to tie to), subdivided to the element size.
    let on_bar = |x: &f64| (x - p.joint_x).abs() <= half + 1e-9;
    let mut bar_points = bar_ends.to_vec();
    bar_points.extend(&bolts);
    if p.joint_bar_connection == JointBarConnection::Tied {
        bar_points.extend(
            track
                .left_x
                .iter()
                .chain(&track.right_x)
                .filter(|x| on_bar(x)),
        );
    }
    let bar_x = subdivide(bar_points, p.rail_element);
    let (bar_nodes, _) = beam_line(b, &bar_x, y_rail + p.joint_bar_offset, "JOINTBAR");
    b.nset("JOINTBAR", bar_nodes.iter().copied());
    let (a, depth) = p.joint_bar_rect();
    b.property("JOINTBAR", beam(steel, BeamShape::Rect { a, b: depth }));
    // Rail node -> bar node links.
    let links: Vec<(usize, usize)> = match p.joint_bar_connection {
        JointBarConnection::Bolts | JointBarConnection::Pinned => bolts
            .iter()
            .map(|&x| (track.node_at(x, left_end), bar_nodes[nearest(&bar_x, x)]))
            .collect(),
        JointBarConnection::Tied => track
            .left_x
            .iter()
            .zip(&track.left_nodes)
            .chain(track.right_x.iter().zip(&track.right_nodes))
            .filter(|(x, _)| on_bar(x))
            .map(|(&x, &rail)| (rail, bar_nodes[nearest(&bar_x, x)]))
            .collect(),
    };
    for &(rail, bar) in &links {
        match p.joint_bar_connection {
            JointBarConnection::Bolts | JointBarConnection::Tied => b.mpc(MpcKind::Beam, rail, bar),
            // tied below, as one *Tie
            JointBarConnection::Pinned => {}
        }
    }
    b.nset("BOLTS", links.iter().map(|l| l.0));
    if p.joint_bar_connection == JointBarConnection::Pinned {
        // A *Tie of the bolted rail nodes (slave) to the bar's node line (master): each
        // lies on a bar node, so it takes that node's translations; tied beam nodes keep
        // their rotations (engine::tie), so the bolt is a pin.
        b.node_surface("BOLT-NODES", links.iter().map(|l| l.0));
        b.element_surface("JOINTBAR-LINE", "JOINTBAR", 1);
        b.tie("BOLT-PINS", "BOLT-NODES", "JOINTBAR-LINE", false, None);
    }
    if p.rail_ends_joined {
        let (last_left, first_right) = (
            track.left_nodes[track.left_nodes.len() - 1],
            track.right_nodes[0],
        );
        b.mpc(MpcKind::Beam, first_right, last_left);
    }
    track
}

/// Rail seats whose pad forces the history records: those within this many sleeper
/// spacings of the joint (4 seats at a suspended joint, 5 at a supported one).
pub const JOINT_SEATS: f64 = 2.0;

/// Sleepers (B21, RECT), bottom fibre on the ballast top, and the rail pads: SPRINGA +
/// DASHPOTA from each rail seat to the sleeper centre. Returns (sleeper positions, sleeper
/// centre nodes).
fn sleepers_and_pads(
    b: &mut ModelBuilder,
    p: &JointedRail2dParams,
    track: &Track,
) -> (Vec<f64>, Vec<usize>) {
    let (left_end, right_start) = p.rail_ends();
    let seats = p.sleeper_positions();
    let y_sleeper = 0.5 * p.sleeper_section[1];
    let mut centres = Vec::new();
    let mut sleeper_nodes = Vec::new();
    let mut pads_full = Vec::new(); // (rail node, sleeper node)
    let mut pads_half = Vec::new();
    // Seat x of each pad pair, in the order of pads_full and pads_half.
    let (mut full_x, mut half_x) = (Vec::new(), Vec::new());
    let mut seat_nodes = Vec::new();
    let n = p.sleeper_elements;
    let last_left = track.left_nodes[track.left_nodes.len() - 1];
    let first_right = track.right_nodes[0];
    for &xs in &seats {
        let xs_nodes: Vec<f64> = (0..=n)
            .map(|j| xs - 0.5 * p.sleeper_width + p.sleeper_width * j as f64 / n as f64)
            .collect();
        let (nodes, _) = beam_line(b, &xs_nodes, y_sleeper, "SLEEPERS");
        let centre = nodes[n / 2];
        centres.push(centre);
        sleeper_nodes.extend(nodes);
        if xs > left_end && xs < right_start {
            pads_half.push([last_left, centre]);
            pads_half.push([first_right, centre]);
            half_x.extend([xs, xs]);
            seat_nodes.extend([last_left, first_right]);
        } else {
            let rail = track.node_at(xs, left_end);
            pads_full.push([rail, centre]);
            full_x.push(xs);
            seat_nodes.push(rail);
        }
    }
    let concrete = b.material_index("CONCRETE");
    let [a, depth] = p.sleeper_section;
    b.property("SLEEPERS", beam(concrete, BeamShape::Rect { a, b: depth }));
    b.nset("SLEEPERS", sleeper_nodes);
    b.nset("SLEEPER-CENTRES", centres.iter().copied());
    b.nset("TRACK-TOP", seat_nodes);

    let mut groups = vec![("", p.pad_stiffness, p.pad_damping, pads_full, full_x)];
    if !pads_half.is_empty() {
        // The sleeper under the gap carries one half pad under each rail end.
        groups.push((
            "-HALF",
            0.5 * p.pad_stiffness,
            0.5 * p.pad_damping,
            pads_half,
            half_x,
        ));
    }
    let mut pads = Vec::new();
    let mut near = Vec::new();
    let is_near = |x: f64| (x - p.joint_x).abs() <= JOINT_SEATS * p.sleeper_spacing + 1e-9;
    for (suffix, stiffness, coefficient, pairs, xs) in groups {
        let springs = format!("PAD-SPRINGS{suffix}");
        let dashpots = format!("PAD-DASHPOTS{suffix}");
        let s = b.elements(ElementType::SPRINGA, &springs, &pairs);
        let d = b.elements(ElementType::DASHPOTA, &dashpots, &pairs);
        for (k, &x) in xs.iter().enumerate() {
            if is_near(x) {
                near.extend([s[k], d[k]]);
            }
        }
        pads.extend(s);
        pads.extend(d);
        b.property(&springs, Property::Spring { stiffness });
        b.property(&dashpots, Property::Dashpot { coefficient });
    }
    b.elset("PADS", pads);
    b.elset("JOINT-PADS", near);
    (seats, centres)
}

/// Ballast (CPS4R), top at y = 0, under the whole track and the end sleepers' overhang.
/// Returns (node x positions, top row nodes).
fn ballast(b: &mut ModelBuilder, p: &JointedRail2dParams, seats: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let x_min = (seats[0] - 0.5 * p.sleeper_width).min(0.0);
    let x_max = (seats[seats.len() - 1] + 0.5 * p.sleeper_width).max(p.track_length);
    let nx = ((x_max - x_min) / p.ballast_element - 1e-9).ceil().max(1.0) as usize;
    let ny = (p.ballast_depth / p.ballast_element - 1e-9).ceil().max(1.0) as usize;
    let xs: Vec<f64> = (0..=nx)
        .map(|i| x_min + (x_max - x_min) * i as f64 / nx as f64)
        .collect();
    let mut rows = Vec::new();
    for j in 0..=ny {
        let y = -p.ballast_depth * (1.0 - j as f64 / ny as f64);
        rows.push(b.nodes(xs.iter().map(|&x| [x, y, 0.0])));
    }
    let quads: Vec<[usize; 4]> = (0..ny)
        .flat_map(|j| {
            let (below, above) = (&rows[j], &rows[j + 1]);
            (0..nx).map(move |i| [below[i], below[i + 1], above[i + 1], above[i]])
        })
        .collect();
    let elements = b.elements(ElementType::CPS4R, "BALLAST", &quads);
    let material = b.material_index("BALLAST");
    b.property(
        "BALLAST",
        Property::Solid {
            material,
            thickness: p.ballast_thickness,
        },
    );
    let top = rows[ny].clone();
    b.nset("BALLAST-TOP", top.iter().copied());
    b.nset("BALLAST-BASE", rows[0].iter().copied());
    b.elset(
        "BALLAST-TOP-ELEMENTS",
        elements[(ny - 1) * nx..].iter().copied(),
    );
    (xs, top)
}

/// Node sets around the joint for the history output, and the rail ends.
fn monitors(
    b: &mut ModelBuilder,
    p: &JointedRail2dParams,
    track: &Track,
    seats: &[f64],
    sleeper_centres: &[usize],
    ballast_x: &[f64],
    ballast_top: &[usize],
) {
    let half = 0.5 * p.joint_bar_length;
    let joint_rail: Vec<usize> = track
        .left_x
        .iter()
        .zip(&track.left_nodes)
        .chain(track.right_x.iter().zip(&track.right_nodes))
        .filter(|(x, _)| (*x - p.joint_x).abs() <= half + 1e-9)
        .map(|(_, &n)| n)
        .collect();
    b.nset("JOINT-NODES", joint_rail);
    let near: Vec<usize> = (0..seats.len())
        .filter(|&k| (seats[k] - p.joint_x).abs() <= p.sleeper_spacing + 1e-9)
        .collect();
    b.nset("JOINT-SLEEPERS", near.iter().map(|&k| sleeper_centres[k]));
    b.nset(
        "JOINT-BALLAST",
        near.iter()
            .map(|&k| ballast_top[nearest(ballast_x, seats[k])]),
    );
    let last = track.right_nodes[track.right_nodes.len() - 1];
    b.nset("RAIL-ENDS", [track.left_nodes[0], last]);
}

/// Rigid R2D2 rims on the rail top with mass and rotary inertia at the centre, and the
/// bogie: a mass on one suspension spring-dashpot per wheel.
fn wheels_and_bogie(b: &mut ModelBuilder, p: &JointedRail2dParams) {
    let r = p.wheel_radius;
    let y_centre = p.rail_top_y() + r;
    let y_bogie = y_centre + p.bogie_height;
    let xs: Vec<f64> = (0..p.wheels)
        .map(|i| p.start_x - i as f64 * p.wheel_spacing)
        .collect();
    let sides = 36;
    let mut centres = Vec::new();
    for (w, &x) in xs.iter().enumerate() {
        let centre = b.node([x, y_centre, 0.0]);
        centres.push(centre);
        let rim = b.nodes((0..sides).map(|i| {
            let a = 2.0 * PI * i as f64 / sides as f64;
            [x + r * a.cos(), y_centre + r * a.sin(), 0.0]
        }));
        let k = w + 1;
        let rim_set = format!("RIM-{k}");
        let wheel_set = format!("WHEEL-{k}");
        b.elements(
            ElementType::R2D2,
            &rim_set,
            (0..sides).map(|i| [rim[i], rim[(i + 1) % sides]]),
        );
        b.elements(ElementType::MASS, "WHEEL-MASS", [[centre]]);
        b.elements(ElementType::ROTARYI, "WHEEL-INERTIA", [[centre]]);
        b.nset(&wheel_set, [centre]);
        b.rigid_body(centre, Some(&rim_set), None);
        b.element_surface(&format!("TREAD-{k}"), &rim_set, 1);
    }
    b.property("WHEEL-MASS", Property::Mass { mass: p.wheel_mass });
    b.property(
        "WHEEL-INERTIA",
        Property::RotaryInertia {
            inertia: [0.0, 0.0, 0.5 * p.wheel_mass * r * r, 0.0, 0.0, 0.0],
        },
    );
    b.nset("WHEEL", centres.iter().copied());

    let x_bogie = xs.iter().sum::<f64>() / xs.len() as f64;
    let bogie = b.node([x_bogie, y_bogie, 0.0]);
    let seats: Vec<usize> = if p.wheels == 1 {
        vec![bogie]
    } else {
        b.nodes(xs.iter().map(|&x| [x, y_bogie, 0.0]))
    };
    b.elements(ElementType::MASS, "BOGIE-MASS", [[bogie]]);
    b.property("BOGIE-MASS", Property::Mass { mass: p.bogie_mass });
    b.elements(ElementType::ROTARYI, "BOGIE-INERTIA", [[bogie]]);
    b.property(
        "BOGIE-INERTIA",
        Property::RotaryInertia {
            inertia: [0.0, 0.0, p.bogie_rotary_inertia, 0.0, 0.0, 0.0],
        },
    );
    b.nset("BOGIE", [bogie]);
    if p.wheels > 1 {
        // the seats above each wheel move with the bogie
        b.nset("BOGIE-SEATS", seats.iter().copied());
        b.rigid_body(bogie, None, Some("BOGIE-SEATS"));
    }
    let links: Vec<[usize; 2]> = seats.iter().zip(&centres).map(|(&s, &c)| [s, c]).collect();
    let mut suspension = b.elements(ElementType::SPRINGA, "SUSPENSION-SPRINGS", &links);
    suspension.extend(b.elements(ElementType::DASHPOTA, "SUSPENSION-DASHPOTS", &links));
    b.property(
        "SUSPENSION-SPRINGS",
        Property::Spring {
            stiffness: p.suspension_stiffness,
        },
    );
    b.property(
        "SUSPENSION-DASHPOTS",
        Property::Dashpot {
            coefficient: p.suspension_damping,
        },
    );
    b.elset("SUSPENSION", suspension);
}

/// Each wheel tread (slave) on the rail heads (master, top fibre); the sleeper bottom
/// fibre (slave) on the ballast top (master), no separation.
fn contact(b: &mut ModelBuilder, p: &JointedRail2dParams) {
    b.element_surface("RAIL-HEAD", "RAILS", 1);
    b.element_surface("SLEEPER-BOTTOM", "SLEEPERS", 2);
    b.element_surface("BALLAST-SURFACE", "BALLAST-TOP-ELEMENTS", 3);
    let law = match p.contact {
        ContactLaw::Hertz => PressureOverclosure::Hertz {
            constant: zhai_hertz_constant(p.wheel_radius),
        },
        ContactLaw::Hard => PressureOverclosure::Hard {
            no_separation: false,
        },
    };
    let friction = if p.friction > 0.0 { p.friction } else { 0.0 };
    b.interaction("WHEEL-RAIL", friction, law);
    b.interaction(
        "SLEEPER-BALLAST",
        0.0,
        PressureOverclosure::Hard {
            no_separation: true,
        },
    );
    let treads: Vec<String> = (1..=p.wheels).map(|k| format!("TREAD-{k}")).collect();
    let pairs: Vec<(&str, &str)> = treads.iter().map(|t| (t.as_str(), "RAIL-HEAD")).collect();
    b.contact_pairs("WHEEL-RAIL", "WHEEL-RAIL", &pairs);
    b.contact_pairs(
        "SLEEPER-BALLAST",
        "SLEEPER-BALLAST",
        &[("SLEEPER-BOTTOM", "BALLAST-SURFACE")],
    );
    if p.dip_depth > 0.0 {
        // Mandal's cosine dip (000 Eq. 7), deepest at the joint
        b.irregularity(
            "WHEEL-RAIL",
            IrregularityProfile::CosineDip {
                depth: p.dip_depth,
                wavelength: p.dip_wavelength,
                start: p.joint_x - 0.25 * p.dip_wavelength,
            },
        );
    }
}

/// Step 1 `settle`: the wheels stand while their load is ramped in and the track settles.
/// Step 2 `accelerate`: the wheels are brought to the speed, rolling (velocity boundaries,
/// smoothly ramped in). Step 3 `run`: the speed is held and the wheels turn freely, rolling
/// under friction (the thesis gives its wheel the rolling speed as an initial condition,
/// section 3.3); a prescribed V/R would make the wheel creep by V delta/R and slide at mu N.
fn steps(b: &mut ModelBuilder, p: &JointedRail2dParams) {
    use BoundaryKind::{Displacement, Velocity};
    let [b1, b2] = p.bulk_viscosity;
    let omega = -p.speed / p.wheel_radius;
    b.amplitude(
        "LOAD-RAMP",
        AmplitudeDefinition::SmoothStep,
        true,
        vec![(0.0, 0.0), (p.settle_ramp, 1.0)],
    );
    b.amplitude(
        "ACCELERATE",
        AmplitudeDefinition::SmoothStep,
        false,
        vec![(0.0, 0.0), (p.accelerate_time, 1.0)],
    );

    let mut settle = b.explicit_step("settle", p.settle_time);
    settle.explicit.bulk_viscosity = (b1, b2);
    settle.boundaries = vec![
        b.boundary("WHEEL", (1, 1), 0.0, Displacement, None),
        b.boundary("WHEEL", (6, 6), 0.0, Displacement, None),
        b.boundary("BOGIE", (1, 1), 0.0, Displacement, None),
    ];
    settle.cloads = vec![b.cload("WHEEL", 2, -p.wheel_load, Some("LOAD-RAMP"))];
    settle.field_outputs = vec![FieldOutput {
        interval: OutputInterval::TimeInterval(p.field_interval),
        node: vec![b.node_output(None, &["U", "V", "A"], None)],
        element: vec![b.element_output(None, &["S", "MISES", "PEEQ"], None)],
        contact: Vec::new(),
        envelope: false,
        origin: Origin::default(),
    }];
    let mut node = vec![
        b.node_output(Some("WHEEL"), &["U1", "U2", "V1", "V2"], None),
        b.node_output(Some("BOGIE"), &["U2"], None),
    ];
    for set in [
        "JOINT-NODES",
        "JOINT-SLEEPERS",
        "JOINT-BALLAST",
        "TRACK-TOP",
    ] {
        node.push(b.node_output(Some(set), &["U2", "A2"], None));
    }
    settle.history_outputs = vec![HistoryOutput {
        interval: OutputInterval::TimeInterval(p.history_interval),
        node,
        element: vec![
            b.element_output(Some("JOINTBAR"), &["MISES", "MISESEND"], Some(Reduce::Max)),
            b.element_output(Some("RAILS"), &["MISES"], Some(Reduce::Max)),
            // Per bar element (integration point and ends), and the pad forces (S11 of the
            // SPRINGA and DASHPOTA: their axial force) of the seats near the joint.
            b.element_output(Some("JOINTBAR"), &["MISES", "MISESEND"], None),
            b.element_output(Some("JOINT-PADS"), &["S11"], None),
        ],
        energy: ModelBuilder::all_energies(),
        contact: vec![b.contact_output("WHEEL-RAIL", &["CFN", "CFS"])],
        origin: Origin::default(),
    }];
    b.add_step(settle);

    let mut accelerate = b.explicit_step("accelerate", p.accelerate_time);
    accelerate.explicit.bulk_viscosity = (b1, b2);
    let ramp = Some("ACCELERATE");
    accelerate.boundaries = vec![
        b.boundary("WHEEL", (1, 1), p.speed, Velocity, ramp),
        b.boundary("WHEEL", (6, 6), omega, Velocity, ramp),
        b.boundary("BOGIE", (1, 1), p.speed, Velocity, ramp),
    ];
    b.add_step(accelerate);

    // The running part: `run` (approach), `cross` (the wheels within joint_history_window
    // of the joint, history every joint_history_interval), `depart`; the same boundaries in
    // each, so for the wheels it is one step. A part of zero length is left out.
    let (cross_a, cross_b) = p.crossing();
    let round = |t: f64| (t * 1e9).round() / 1e9;
    let parts = [
        (
            "run",
            round(cross_a - p.accelerate_time),
            p.history_interval,
        ),
        ("cross", round(cross_b - cross_a), p.joint_history_interval),
        ("depart", round(p.run_time - cross_b), p.history_interval),
    ];
    for (name, period, interval) in parts {
        if period <= 0.0 {
            continue;
        }
        let mut step = b.explicit_step(name, period);
        step.explicit.bulk_viscosity = (b1, b2);
        step.boundaries = vec![
            b.boundary("WHEEL", (1, 1), p.speed, Velocity, None),
            b.boundary("BOGIE", (1, 1), p.speed, Velocity, None),
        ];
        for h in &mut step.history_outputs {
            h.interval = OutputInterval::TimeInterval(interval);
        }
        b.add_step(step);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_is_documented_once() {
        let table = parameter_table(&JointedRail2dParams::default());
        let documented: Vec<&str> = PARAMETER_DOCS.iter().map(|d| d.0).collect();
        for key in table.keys() {
            assert!(documented.contains(&key.as_str()), "{key} has no doc line");
        }
        assert_eq!(documented.len(), table.len());
    }

    #[test]
    fn subdivision_keeps_the_key_points_and_the_size() {
        let pts = subdivide(vec![0.0, 1.0, 0.25, 0.25], 0.1);
        assert!(pts.iter().any(|x| (x - 0.25).abs() < 1e-15));
        assert_eq!(pts.first(), Some(&0.0));
        assert_eq!(pts.last(), Some(&1.0));
        // 0 to 0.25 in 3 intervals, 0.25 to 1 in 8: 12 points.
        assert_eq!(pts.len(), 12);
        assert!(pts.windows(2).all(|w| w[1] - w[0] <= 0.1 + 1e-12));
    }

    #[test]
    fn sleepers_straddle_or_carry_the_joint() {
        let mut p = JointedRail2dParams::default();
        let s = p.sleeper_positions();
        // Suspended: 0.25, 0.75, ..., 23.75: 48 sleepers, none at the joint.
        assert_eq!(s.len(), 48);
        assert!(s.iter().all(|x| (x - p.joint_x).abs() >= 0.25 - 1e-12));
        p.joint_support = JointSupport::Supported;
        let s = p.sleeper_positions();
        // Supported: 0, 0.5, ..., 24: 24 / 0.5 + 1 = 49 sleepers, one at the joint.
        assert_eq!(s.len(), 49);
        assert!(s.iter().any(|x| (x - p.joint_x).abs() < 1e-12));
    }

    #[test]
    fn bolts_are_pitched_evenly_about_the_joint() {
        let p = JointedRail2dParams::default();
        let b = p.bolt_positions();
        // 0.6 m bar, 4 bolts: pitch 0.15 m, at -0.225, -0.075, 0.075, 0.225 from the joint.
        let expected = [-0.225, -0.075, 0.075, 0.225];
        for (x, e) in b.iter().zip(expected) {
            assert!((x - p.joint_x - e).abs() < 1e-12, "{x}");
        }
    }
}
