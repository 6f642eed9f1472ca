//! The generator's parameters: the TOML file's sections and keys, their defaults (Xiao's
//! model, IRJ3D.md §7.1), units and sources, validation with file:line errors, and the
//! closed-form quantities the model is built from (bolt preload, Hertz constant and
//! approach, wheel loads, the beam-on-elastic-foundation bracket, the settle damping).

use crate::error::DeckError;
use crate::mesh::profile::{JointBar, JointBarParams, Point, RailProfile};
use crate::model::Origin;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Which rails of the track carry an insulated joint.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum IrjRails {
    /// The rail at x > 0 (the left rail in the direction of travel, +z).
    Left,
    /// The rail at x < 0.
    Right,
    Both,
    /// No joint: a plain track, both rails continuous (the fine zone stays around `irj.z`),
    /// the reference a joint is compared with.
    None,
}

/// The rail-bar interface.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum BarInterface {
    /// Glued: `*Tie` of the bars' fishing faces to the rail's (Xiao's case).
    Tie,
    /// Bolted, unglued: node-to-surface penalty contact with Coulomb friction.
    Contact,
}

/// How the fine zone meets the coarse rail.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum FineCoarseJoin {
    /// One section mesh along the whole rail, stations graded from fine to coarse.
    Graded,
    /// A coarser section outside the fine zone, `*Tie`d to the fine one.
    Tie,
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum VehicleModel {
    /// One wheelset; the car body's and bogie's share of the C80's weight is a constant load
    /// on the axle.
    Wheelset,
    /// The whole C80 wagon: car body, two bogies, four wheelsets, two suspension stages.
    C80,
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum BallastModel {
    Elastic,
    DruckerPrager,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct TrackParams {
    pub length: f64,
    pub rail_profile: String,
    pub rail_table: Vec<[f64; 2]>,
    pub rail_e: f64,
    pub rail_nu: f64,
    pub rail_rho: f64,
    pub gauge: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rail_centre_spacing: Option<f64>,
    pub sleeper_spacing: f64,
    pub first_sleeper_z: f64,
    pub sleeper_size: [f64; 3],
    pub sleeper_e: f64,
    pub sleeper_nu: f64,
    pub sleeper_rho: f64,
    pub ballast_width: f64,
    pub ballast_depth: f64,
    pub ballast_e: f64,
    pub ballast_nu: f64,
    pub ballast_rho: f64,
    pub ballast_model: BallastModel,
    pub ballast_friction_angle: f64,
    pub ballast_flow_stress_ratio: f64,
    pub ballast_dilation_angle: f64,
    pub ballast_yield_stress: f64,
    pub pad_gap: f64,
    pub voided_sleepers: Vec<usize>,
    pub void_gap: f64,
}

impl Default for TrackParams {
    fn default() -> Self {
        TrackParams {
            length: 43.2,
            rail_profile: "CHN75".into(),
            rail_table: Vec::new(),
            rail_e: 210e9,
            rail_nu: 0.3,
            rail_rho: 7850.0,
            gauge: 1.435,
            rail_centre_spacing: None,
            sleeper_spacing: 0.6,
            first_sleeper_z: 0.3,
            sleeper_size: [2.6, 0.26, 0.22],
            sleeper_e: 38.3e9,
            sleeper_nu: 0.2,
            sleeper_rho: 2520.0,
            ballast_width: 4.5,
            ballast_depth: 0.4,
            ballast_e: 200e6,
            ballast_nu: 0.25,
            ballast_rho: 2400.0,
            ballast_model: BallastModel::Elastic,
            ballast_friction_angle: 45.0,
            ballast_flow_stress_ratio: 0.8,
            ballast_dilation_angle: 15.0,
            ballast_yield_stress: 400e3,
            pad_gap: 0.010,
            voided_sleepers: Vec::new(),
            void_gap: 0.0015,
        }
    }
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct FastenerParams {
    pub kv: f64,
    pub cv: f64,
    pub kh: f64,
    pub ch: f64,
    pub kl: f64,
    pub cl: f64,
    pub seat_length: f64,
    pub columns: usize,
    pub rows: usize,
}

impl Default for FastenerParams {
    fn default() -> Self {
        FastenerParams {
            kv: 100e6,
            cv: 6e4,
            kh: 30e6,
            ch: 5e4,
            kl: 20e6,
            cl: 5e4,
            seat_length: 0.15,
            columns: 0,
            rows: 0,
        }
    }
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct IrjParams {
    pub z: f64,
    pub rails: IrjRails,
    pub endpost_thickness: f64,
    pub endpost_e: f64,
    pub endpost_nu: f64,
    pub endpost_rho: f64,
    pub bar_length: f64,
    pub bar_e: f64,
    pub bar_nu: f64,
    pub bar_rho: f64,
    pub bar_thickness: f64,
    pub bar_web_clearance: f64,
    pub liner_thickness: f64,
    pub bar_interface: BarInterface,
    pub bar_friction: f64,
    pub bolt_count: usize,
    pub bolt_z: Vec<f64>,
    pub bolt_diameter: f64,
    pub bolt_torque: f64,
    pub nut_factor: f64,
    pub washer_diameter: f64,
    pub bolt_e: f64,
    pub bolt_nu: f64,
    pub bolt_rho: f64,
}

impl Default for IrjParams {
    fn default() -> Self {
        IrjParams {
            z: 21.6,
            rails: IrjRails::Both,
            endpost_thickness: 0.006,
            endpost_e: 4.5e9,
            endpost_nu: 0.19,
            endpost_rho: 1200.0,
            bar_length: 1.0,
            bar_e: 200e9,
            bar_nu: 0.3,
            bar_rho: 7800.0,
            bar_thickness: 0.028,
            bar_web_clearance: 0.008,
            liner_thickness: 0.0,
            bar_interface: BarInterface::Tie,
            bar_friction: 0.3,
            bolt_count: 6,
            bolt_z: vec![-0.41, -0.25, -0.09, 0.09, 0.25, 0.41],
            bolt_diameter: 0.024,
            bolt_torque: 1050.0,
            nut_factor: 0.22,
            washer_diameter: 0.044,
            bolt_e: 210e9,
            bolt_nu: 0.3,
            bolt_rho: 7850.0,
        }
    }
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct IrregularityParams {
    pub depth: f64,
    pub length: f64,
    pub step: f64,
}

impl Default for IrregularityParams {
    fn default() -> Self {
        IrregularityParams {
            depth: -0.43e-3,
            length: 1.0,
            step: 0.0,
        }
    }
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct MeshParams {
    pub fine_size: f64,
    pub fine_half_length: f64,
    pub coarse_length: f64,
    pub coarse_section_size: f64,
    pub fine_coarse_join: FineCoarseJoin,
    pub grading_ratio: f64,
    pub endpost_layers: usize,
    pub sleeper_size: f64,
    pub ballast_size: f64,
    pub wheel_sagitta: f64,
    pub wheel_width: f64,
    pub wheel_width_facets: usize,
}

impl Default for MeshParams {
    fn default() -> Self {
        MeshParams {
            fine_size: 0.008,
            fine_half_length: 0.6,
            coarse_length: 0.15,
            coarse_section_size: 0.02,
            fine_coarse_join: FineCoarseJoin::Graded,
            grading_ratio: 1.2,
            endpost_layers: 2,
            sleeper_size: 0.1,
            ballast_size: 0.15,
            wheel_sagitta: 1e-5,
            wheel_width: 0.14,
            wheel_width_facets: 2,
        }
    }
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    pub model: VehicleModel,
    pub gravity: f64,
    pub car_body_mass: f64,
    pub car_body_inertia: [f64; 3],
    pub bogie_mass: f64,
    pub bogie_inertia: [f64; 3],
    pub wheelset_mass: f64,
    pub wheelset_inertia: [f64; 3],
    pub wheel_radius: f64,
    pub wheel_conicity: f64,
    pub bogie_centres: f64,
    pub wheelbase: f64,
    pub primary_kv: f64,
    pub primary_cv: f64,
    pub primary_kh: f64,
    pub secondary_kv: f64,
    pub secondary_cv: f64,
    pub secondary_kh: f64,
    pub spring_half_span: f64,
    pub frame_above_axle: f64,
    pub bolster_above_frame: f64,
    pub body_above_bolster: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        VehicleParams {
            model: VehicleModel::Wheelset,
            gravity: 9.81,
            car_body_mass: 91400.0,
            car_body_inertia: [1.0e6, 1.05e6, 1.17e5],
            bogie_mass: 1242.0,
            bogie_inertia: [527.0, 915.0, 440.0],
            wheelset_mass: 1257.0,
            wheelset_inertia: [100.0, 700.0, 700.0],
            wheel_radius: 0.42,
            wheel_conicity: 0.0,
            bogie_centres: 8.21,
            wheelbase: 1.83,
            primary_kv: 160e6,
            primary_cv: 4e3,
            primary_kh: 3.6e6,
            secondary_kv: 4.89e6,
            secondary_cv: 50e3,
            secondary_kh: 6.5e6,
            spring_half_span: 0.978,
            frame_above_axle: 0.14,
            bolster_above_frame: 0.081,
            body_above_bolster: 1.415,
        }
    }
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ContactParams {
    pub hertz_g: f64,
    pub friction: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            hertz_g: zhai_g(0.42),
            friction: 0.3,
        }
    }
}

/// Zhai's G = 3.86 R^-0.115 x 1e-8 m/N^(2/3) (seed 004 Eq. 5, worn tread).
pub fn zhai_g(radius: f64) -> f64 {
    3.86 * radius.powf(-0.115) * 1e-8
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct RunParams {
    pub speed: f64,
    pub start_last_axle_z: f64,
    pub launch_time: f64,
    pub travel: f64,
    pub settle_time: f64,
    pub bolt_ramp: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settle_alpha: Option<f64>,
    pub history_interval: f64,
    pub field_interval: f64,
    pub bulk_viscosity: [f64; 2],
}

impl Default for RunParams {
    fn default() -> Self {
        RunParams {
            speed: 16.667,
            start_last_axle_z: 5.0,
            launch_time: 0.1,
            travel: 17.6,
            settle_time: 0.04,
            bolt_ramp: 0.01,
            settle_alpha: None,
            history_interval: 1e-4,
            field_interval: 0.005,
            bulk_viscosity: [0.06, 1.2],
        }
    }
}

/// Every parameter, SI units. `Default` is Xiao's model (IRJ3D.md §7.1) with one wheelset;
/// `PARAMETER_DOCS` gives each key's unit and source.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Irj3dParams {
    pub track: TrackParams,
    pub fastener: FastenerParams,
    pub irj: IrjParams,
    pub irregularity: IrregularityParams,
    pub mesh: MeshParams,
    pub vehicle: VehicleParams,
    pub contact: ContactParams,
    pub run: RunParams,
}

/// Section headers with their one-line description, in file order.
pub const SECTIONS: &[(&str, &str)] = &[
    ("track", "rails, sleepers, ballast (x lateral, y up, z along the track; origin on the ballast top under the track centre line at the track start)"),
    ("fastener", "rail pads and fastenings: spring-dashpots per rail seat, spread over node pairs of the seat"),
    ("irj", "the insulated rail joint: end-post, joint bars, bolts"),
    ("irregularity", "vertical rail-top irregularity at the joint, on the wheel-rail pairs of the IRJ rails"),
    ("mesh", "element sizes"),
    ("vehicle", "the C80 wagon (IRJ3D.md §3; Xiao's Table 1 units read as MN/m and kN s/m: printed MN/mm and kN s/mm would make the secondary suspension 0.05 mm soft)"),
    ("contact", "wheel-rail contact"),
    ("run", "steps and output"),
];

/// (section, key, unit, meaning and source) of every parameter, in file order. Sources:
/// [S] Xiao et al. 2021 (seed 004) as IRJ3D.md quotes it, [V] a public source named in
/// IRJ3D.md, [C]/[D] computed or derived there, [U] an assumption.
pub const PARAMETER_DOCS: &[(&str, &str, &str, &str)] = &[
    ("track", "length", "m", "track length, both rails and the ballast block [S Table 2]"),
    ("track", "rail_profile", "-", "\"CHN75\" [S] (IRJ3D.md §2.2 calibrated equivalent, not the TB/T 2344 drawing), \"CHN60\" (equivalent), \"60E1\" (EN 13674-1, §2.1) or \"table\" (rail_table)"),
    ("track", "rail_table", "m", "boundary points [x, y] of a user profile (x = 0 on the rail's centre line), used when rail_profile = \"table\""),
    ("track", "rail_e", "Pa", "rail steel Young's modulus [S Table 2]"),
    ("track", "rail_nu", "-", "rail steel Poisson's ratio [S Table 2]"),
    ("track", "rail_rho", "kg/m^3", "rail steel density [S Table 2]"),
    ("track", "gauge", "m", "track gauge [S §5.1]"),
    ("track", "rail_centre_spacing", "m", "distance between the rails' centre lines; absent: gauge + head width (1.510 m for CHN75) [D]"),
    ("track", "sleeper_spacing", "m", "sleeper pitch [S §2, §5.1]"),
    ("track", "first_sleeper_z", "m", "centre of the first sleeper [U]"),
    ("track", "sleeper_size", "m", "sleeper length (x), width (z), height (y): a concrete prism [S Table 2]"),
    ("track", "sleeper_e", "Pa", "concrete [S Table 2]"),
    ("track", "sleeper_nu", "-", "concrete [S Table 2]"),
    ("track", "sleeper_rho", "kg/m^3", "concrete [S Table 2] (374.8 kg a sleeper)"),
    ("track", "ballast_width", "m", "ballast block width (x); its length is the track's [S Table 2]"),
    ("track", "ballast_depth", "m", "ballast block depth (y) [S Table 2]"),
    ("track", "ballast_e", "Pa", "[S Table 2]"),
    ("track", "ballast_nu", "-", "[S Table 2]"),
    ("track", "ballast_rho", "kg/m^3", "[S Table 2] (high for bulk ballast, but Xiao's value)"),
    ("track", "ballast_model", "-", "\"elastic\" (Xiao: linear elastic) or \"drucker-prager\" (the 2D generator's parameters below)"),
    ("track", "ballast_friction_angle", "deg", "Drucker-Prager beta (seed 003 Table 3.1, as mesh jointed-rail-2d)"),
    ("track", "ballast_flow_stress_ratio", "-", "Drucker-Prager K (seed 003)"),
    ("track", "ballast_dilation_angle", "deg", "Drucker-Prager psi (seed 003)"),
    ("track", "ballast_yield_stress", "Pa", "Drucker-Prager compression yield stress, perfectly plastic (seed 003 appendix)"),
    ("track", "pad_gap", "m", "gap between the rail seat and the sleeper top bridged by the fastener springs [U]"),
    ("track", "voided_sleepers", "-", "sleeper numbers (1 = the first, at first_sleeper_z) lifted void_gap off the ballast: they hang on their fasteners and meet the ballast through frictionless penalty contact (pairs VOID-k) [D: needed to reach Xiao's 2.38 mm, IRJ3D.md §1.8]"),
    ("track", "void_gap", "m", "gap under a voided sleeper (about the damaged-IRJ sleeper movement) [D]"),
    ("fastener", "kv", "N/m", "vertical stiffness per rail seat [S §5.1]"),
    ("fastener", "cv", "N s/m", "vertical damping per rail seat [S §5.1]"),
    ("fastener", "kh", "N/m", "lateral stiffness per rail seat [V code]"),
    ("fastener", "ch", "N s/m", "lateral damping per rail seat [V code]"),
    ("fastener", "kl", "N/m", "longitudinal stiffness per rail seat [U: any 10-30 MN/m stops rail drift]"),
    ("fastener", "cl", "N s/m", "longitudinal damping per rail seat [U]"),
    ("fastener", "seat_length", "m", "rail-seat length along z the fastener spreads over (x the foot width) [U]"),
    ("fastener", "columns", "-", "rail-foot node columns per seat carrying springs, evenly across the foot; 0: every foot-base node (the default: a dashpot c on a node of mass m limits the increment to m / c, so the seat's damping must be shared by enough nodes; 3 columns x 3 rows on the 8 mm rail give 0.25 us) [U]"),
    ("fastener", "rows", "-", "rail-foot node rows (z stations) per seat carrying springs, evenly among the stations in the seat; 0: every station [U]"),
    ("irj", "z", "m", "end-post centre: mid-track, midway between two sleepers [S §5.1]"),
    ("irj", "rails", "-", "rails with an IRJ: \"both\", \"left\" (x > 0: left in the direction of travel +z), \"right\", or \"none\" (a plain track, the reference for a joint) [U: Xiao silent]"),
    ("irj", "endpost_thickness", "m", "fibre-glass end-post [S Table 2]"),
    ("irj", "endpost_e", "Pa", "[S Table 2]"),
    ("irj", "endpost_nu", "-", "[S Table 2]"),
    ("irj", "endpost_rho", "kg/m^3", "[S Table 2]"),
    ("irj", "bar_length", "m", "joint bar length, centred on the end-post [S §5.1]"),
    ("irj", "bar_e", "Pa", "[S Table 2]"),
    ("irj", "bar_nu", "-", "[S Table 2]"),
    ("irj", "bar_rho", "kg/m^3", "[S Table 2]"),
    ("irj", "bar_thickness", "m", "bar thickness between its vertical faces [C §2.3: 28 mm, 27 mm on 60E1]"),
    ("irj", "bar_web_clearance", "m", "gap between the web face and the bar's inner face [C §2.3]"),
    ("irj", "liner_thickness", "m", "insulating liner between bar and fishing surfaces (0: the bar on the fishing line) [S: tied]"),
    ("irj", "bar_interface", "-", "\"tie\" (glued, Xiao: *Tie of the bars' fishing faces to the rail's) or \"contact\" (unglued: penalty contact with bar_friction) [S]; [U]"),
    ("irj", "bar_friction", "-", "rail-bar Coulomb coefficient with bar_interface = \"contact\" [U]"),
    ("irj", "bolt_count", "-", "M24 bolts through bars and web [S §5.1]"),
    ("irj", "bolt_z", "m", "bolt positions relative to irj.z, bolt_count of them (pitch 160 mm, 90 mm from the bar ends) [U §2.3]"),
    ("irj", "bolt_diameter", "m", "nominal diameter D; the beam bolt is a CIRC section of radius D/2 [S §5.1]"),
    ("irj", "bolt_torque", "N m", "tightening torque T [S §5.1]"),
    ("irj", "nut_factor", "-", "K_b: preload P = T / (K_b D) = 198.9 kN [S §5.1]"),
    ("irj", "washer_diameter", "m", "footprint on the bar's outer face that each bolt end is coupled to (ISO 7089 M24 washer: 44 mm) [V]"),
    ("irj", "bolt_e", "Pa", "bolt steel [U]"),
    ("irj", "bolt_nu", "-", "bolt steel [U]"),
    ("irj", "bolt_rho", "kg/m^3", "bolt steel [U]"),
    ("irregularity", "depth", "m", "joint depth: negative concave (a cosine dip, *Rail Irregularity COSINE DIP), positive convex (the mirrored shape as a TABLE); 0: none. Xiao: damaged IRJ -0.43 mm, new +0.3 mm [S §2]"),
    ("irregularity", "length", "m", "length of the dip or bump, centred on the end-post (the 1 m straightedge) [D]"),
    ("irregularity", "step", "m", "height difference across the end-post (rail top beyond it raised by step); 0: none. Written as a TABLE ramp over the end-post until *Rail Irregularity, type=STEP is read [U]"),
    ("mesh", "fine_size", "m", "element size of the rail section, bars and end-post zone and rail length within fine_half_length of the end-post [S §5.1: 8 mm; cases 5, 10 mm]"),
    ("mesh", "fine_half_length", "m", "half length of the fine zone [S §5.1]"),
    ("mesh", "coarse_length", "m", "element length along the rail away from the joint [S §5.1]"),
    ("mesh", "coarse_section_size", "m", "section element size of the coarse rail with fine_coarse_join = \"tie\" [U]"),
    ("mesh", "fine_coarse_join", "-", "\"graded\" (one section mesh, stations graded by grading_ratio: the running surface is one structured grid per rail) or \"tie\" (a coarse_section_size section tied to the fine zone); see src/mesh/irj_3d.rs"),
    ("mesh", "grading_ratio", "-", "largest ratio of neighbouring element lengths leaving the fine zone (graded) [U]"),
    ("mesh", "endpost_layers", "-", "elements through the end-post: 2 (3 mm of fibre-glass: 1.5 us against about 1 us for the 8 mm steel, so the end-post does not set the increment)"),
    ("mesh", "sleeper_size", "m", "largest sleeper element edge [U]"),
    ("mesh", "ballast_size", "m", "largest ballast element edge [U]"),
    ("mesh", "wheel_sagitta", "m", "largest chord sagitta of the wheel facets round the circumference (0.01 mm: 456 facets at R 0.42 m)"),
    ("mesh", "wheel_width", "m", "wheel tread width, centred on the rail's centre line [U]"),
    ("mesh", "wheel_width_facets", "-", "facets across the tread width [U]"),
    ("vehicle", "model", "-", "\"wheelset\" (one wheelset; the car body's and bogie's share of the weight is a constant *Cload on the axle: a sprung mass on an infinitely soft suspension, which the car body on its 2 Hz secondary is above the track modes) or \"c80\" (the wagon) [S §5.1]"),
    ("vehicle", "gravity", "m/s^2", "[C]"),
    ("vehicle", "car_body_mass", "kg", "[S Table 1]"),
    ("vehicle", "car_body_inertia", "kg m^2", "pitch (about x), yaw (about y), roll (about z) [C §1.3: Zhai's set scaled to 12 m]"),
    ("vehicle", "bogie_mass", "kg", "one rigid bogie [S Table 1]"),
    ("vehicle", "bogie_inertia", "kg m^2", "pitch, yaw, roll [C §3; the yaw 1242 (2.2^2 + 2.0^2) / 12 is an estimate, U]"),
    ("vehicle", "wheelset_mass", "kg", "[S Table 1]"),
    ("vehicle", "wheelset_inertia", "kg m^2", "spin (about the axle, x), yaw, roll [V code: J_wy 100, J_wx = J_wz 700]"),
    ("vehicle", "wheel_radius", "m", "[S Table 1, Eq. 2]"),
    ("vehicle", "wheel_conicity", "-", "tread cone: r = R - conicity s, s towards the field side (0: a cylinder) [U]"),
    ("vehicle", "bogie_centres", "m", "distance between the bogie centres [D §1.3]"),
    ("vehicle", "wheelbase", "m", "bogie wheelbase [D §1.3]"),
    ("vehicle", "primary_kv", "N/m", "primary vertical stiffness per axle box, 8 boxes [S Table 1, units read as MN/m]"),
    ("vehicle", "primary_cv", "N s/m", "primary vertical damping per axle box [S Table 1, kN s/m]"),
    ("vehicle", "primary_kh", "N/m", "primary lateral and longitudinal stiffness per axle box [V code]"),
    ("vehicle", "secondary_kv", "N/m", "secondary vertical stiffness per spring nest, 4 nests (static deflection 45.8 mm) [S Table 1, MN/m]"),
    ("vehicle", "secondary_cv", "N s/m", "secondary vertical damping per nest [S Table 1, kN s/m]"),
    ("vehicle", "secondary_kh", "N/m", "secondary lateral and longitudinal stiffness per nest [V code]"),
    ("vehicle", "spring_half_span", "m", "lateral half span of the axle boxes and spring nests [V code]"),
    ("vehicle", "frame_above_axle", "m", "bogie centre of mass above the axle (primary spring length) [V code H_tw]"),
    ("vehicle", "bolster_above_frame", "m", "car body's seat on the secondary above the bogie centre (secondary spring length) [V code |H_Bt|]"),
    ("vehicle", "body_above_bolster", "m", "car body centre of mass above its seat [V code H_cB]"),
    ("contact", "hertz_g", "m/N^(2/3)", "Zhai's G: C_H = G^-1.5 of *Surface Behavior, pressure-overclosure=HERTZ; 3.86 R^-0.115 x 1e-8 at R = 0.42 m [S Eq. 5 + C]"),
    ("contact", "friction", "-", "wheel-rail Coulomb coefficient [S §5.2]"),
    ("run", "speed", "m/s", "train speed, 60 km/h [S; case 8.333]"),
    ("run", "start_last_axle_z", "m", "z of the last (rearmost) axle at the start [C §5 item 10]"),
    ("run", "launch_time", "s", "smooth-step ramp of the vehicle's speed (dof 3 of every body) and the wheelsets' spin from 0 to V in step 2 \"launch\" [U]"),
    ("run", "travel", "m", "distance run at speed V in step 3 \"run\" [C §5 item 10]"),
    ("run", "settle_time", "s", "step 1 \"settle\": bolt ramp, then the track settles under gravity and the wheel loads with *Global Damping [U]"),
    ("run", "bolt_ramp", "s", "smooth-step ramp of the bolt pretension in step 1 [U]"),
    ("run", "settle_alpha", "1/s", "*Global Damping alpha of step 1; absent: 2 omega_1, critical for the wheel bouncing on the track's static stiffness (see src/mesh/irj_3d.rs)"),
    ("run", "history_interval", "s", "time between history rows"),
    ("run", "field_interval", "s", "time between ParaView frames"),
    ("run", "bulk_viscosity", "-", "linear and quadratic bulk viscosity (ABAQUS/Explicit's defaults)"),
];

fn origin(file: &str, line: usize) -> Origin {
    Origin {
        file: file.to_string(),
        line,
    }
}

/// The 1-based line of `key` in `section` of a TOML text (0 when absent).
pub fn key_line(text: &str, section: &str, key: &str) -> usize {
    let mut current = String::new();
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if let Some(h) = t.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            current = h.trim().to_string();
            continue;
        }
        let assigns = |k: &str| {
            t.strip_prefix(k)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        };
        if (current == section && assigns(key))
            || (current.is_empty() && assigns(&format!("{section}.{key}")))
        {
            return i + 1;
        }
    }
    0
}

/// The 1-based line of the `[section]` header (0 when absent).
pub fn section_line(text: &str, section: &str) -> usize {
    text.lines()
        .position(|l| {
            l.trim()
                .strip_prefix('[')
                .and_then(|h| h.strip_suffix(']'))
                .is_some_and(|h| h.trim() == section)
        })
        .map_or(0, |i| i + 1)
}

/// A validation failure: the offending "section.key" and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub section: &'static str,
    pub key: &'static str,
    pub message: String,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}: {}", self.section, self.key, self.message)
    }
}

fn bad(section: &'static str, key: &'static str, message: impl Into<String>) -> Invalid {
    Invalid {
        section,
        key,
        message: message.into(),
    }
}

impl Irj3dParams {
    /// Parameters from TOML text; missing keys take their defaults. An unknown key or a bad
    /// value is an error with the file and line.
    pub fn from_toml(text: &str, file: &str) -> Result<Irj3dParams, DeckError> {
        let params: Irj3dParams = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count())
                .unwrap_or(0);
            DeckError::new(origin(file, line), None, e.message().to_string())
        })?;
        params.validate().map_err(|e| {
            // The key's line, else its section's header (a default that conflicts with a
            // value given elsewhere in the section).
            let line = match key_line(text, e.section, e.key) {
                0 => section_line(text, e.section),
                n => n,
            };
            DeckError::new(origin(file, line), None, e.to_string())
        })?;
        Ok(params)
    }

    /// Reject what would make a wrong or meaningless model.
    pub fn validate(&self) -> Result<(), Invalid> {
        let (t, f, j, r, m, v, c, u) = (
            &self.track,
            &self.fastener,
            &self.irj,
            &self.irregularity,
            &self.mesh,
            &self.vehicle,
            &self.contact,
            &self.run,
        );
        let positive: &[(&'static str, &'static str, f64)] = &[
            ("track", "length", t.length),
            ("track", "rail_e", t.rail_e),
            ("track", "rail_rho", t.rail_rho),
            ("track", "gauge", t.gauge),
            ("track", "sleeper_spacing", t.sleeper_spacing),
            ("track", "sleeper_e", t.sleeper_e),
            ("track", "sleeper_rho", t.sleeper_rho),
            ("track", "ballast_width", t.ballast_width),
            ("track", "ballast_depth", t.ballast_depth),
            ("track", "ballast_e", t.ballast_e),
            ("track", "ballast_rho", t.ballast_rho),
            ("track", "ballast_yield_stress", t.ballast_yield_stress),
            ("track", "pad_gap", t.pad_gap),
            ("track", "void_gap", t.void_gap),
            ("fastener", "kv", f.kv),
            ("fastener", "kh", f.kh),
            ("fastener", "kl", f.kl),
            ("fastener", "seat_length", f.seat_length),
            ("irj", "endpost_thickness", j.endpost_thickness),
            ("irj", "endpost_e", j.endpost_e),
            ("irj", "endpost_rho", j.endpost_rho),
            ("irj", "bar_length", j.bar_length),
            ("irj", "bar_e", j.bar_e),
            ("irj", "bar_rho", j.bar_rho),
            ("irj", "bar_thickness", j.bar_thickness),
            ("irj", "bolt_diameter", j.bolt_diameter),
            ("irj", "bolt_torque", j.bolt_torque),
            ("irj", "nut_factor", j.nut_factor),
            ("irj", "washer_diameter", j.washer_diameter),
            ("irj", "bolt_e", j.bolt_e),
            ("irj", "bolt_rho", j.bolt_rho),
            ("irregularity", "length", r.length),
            ("mesh", "fine_size", m.fine_size),
            ("mesh", "fine_half_length", m.fine_half_length),
            ("mesh", "coarse_length", m.coarse_length),
            ("mesh", "coarse_section_size", m.coarse_section_size),
            ("mesh", "sleeper_size", m.sleeper_size),
            ("mesh", "ballast_size", m.ballast_size),
            ("mesh", "wheel_sagitta", m.wheel_sagitta),
            ("mesh", "wheel_width", m.wheel_width),
            ("vehicle", "gravity", v.gravity),
            ("vehicle", "car_body_mass", v.car_body_mass),
            ("vehicle", "bogie_mass", v.bogie_mass),
            ("vehicle", "wheelset_mass", v.wheelset_mass),
            ("vehicle", "wheel_radius", v.wheel_radius),
            ("vehicle", "bogie_centres", v.bogie_centres),
            ("vehicle", "wheelbase", v.wheelbase),
            ("vehicle", "primary_kv", v.primary_kv),
            ("vehicle", "primary_kh", v.primary_kh),
            ("vehicle", "secondary_kv", v.secondary_kv),
            ("vehicle", "secondary_kh", v.secondary_kh),
            ("vehicle", "spring_half_span", v.spring_half_span),
            ("vehicle", "frame_above_axle", v.frame_above_axle),
            ("vehicle", "bolster_above_frame", v.bolster_above_frame),
            ("vehicle", "body_above_bolster", v.body_above_bolster),
            ("contact", "hertz_g", c.hertz_g),
            ("run", "speed", u.speed),
            ("run", "launch_time", u.launch_time),
            ("run", "travel", u.travel),
            ("run", "settle_time", u.settle_time),
            ("run", "bolt_ramp", u.bolt_ramp),
            ("run", "history_interval", u.history_interval),
            ("run", "field_interval", u.field_interval),
        ];
        for &(s, k, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(s, k, format!("{x} must be a positive number")));
            }
        }
        let non_negative: &[(&'static str, &'static str, f64)] = &[
            ("fastener", "cv", f.cv),
            ("fastener", "ch", f.ch),
            ("fastener", "cl", f.cl),
            ("irj", "liner_thickness", j.liner_thickness),
            ("irj", "bar_web_clearance", j.bar_web_clearance),
            ("irj", "bar_friction", j.bar_friction),
            ("track", "ballast_dilation_angle", t.ballast_dilation_angle),
            ("track", "first_sleeper_z", t.first_sleeper_z),
            ("vehicle", "primary_cv", v.primary_cv),
            ("vehicle", "secondary_cv", v.secondary_cv),
            ("vehicle", "wheel_conicity", v.wheel_conicity),
            ("contact", "friction", c.friction),
            ("run", "start_last_axle_z", u.start_last_axle_z),
        ];
        for &(s, k, x) in non_negative {
            if !(x.is_finite() && x >= 0.0) {
                return Err(bad(s, k, format!("{x} must be zero or positive")));
            }
        }
        for (s, k, x) in [
            ("track", "rail_nu", t.rail_nu),
            ("track", "sleeper_nu", t.sleeper_nu),
            ("track", "ballast_nu", t.ballast_nu),
            ("irj", "endpost_nu", j.endpost_nu),
            ("irj", "bar_nu", j.bar_nu),
            ("irj", "bolt_nu", j.bolt_nu),
        ] {
            if !(0.0..0.5).contains(&x) {
                return Err(bad(s, k, format!("{x} must be in [0, 0.5)")));
            }
        }
        for (s, k, xs) in [
            ("track", "sleeper_size", &t.sleeper_size[..]),
            ("vehicle", "car_body_inertia", &v.car_body_inertia[..]),
            ("vehicle", "bogie_inertia", &v.bogie_inertia[..]),
            ("vehicle", "wheelset_inertia", &v.wheelset_inertia[..]),
        ] {
            if xs.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(bad(s, k, format!("{xs:?} must hold positive numbers")));
            }
        }
        if u.bulk_viscosity
            .iter()
            .any(|x| !(x.is_finite() && *x >= 0.0))
        {
            return Err(bad(
                "run",
                "bulk_viscosity",
                "must hold non-negative numbers",
            ));
        }
        if !r.depth.is_finite() || !r.step.is_finite() {
            return Err(bad(
                "irregularity",
                "depth",
                "depth and step must be finite",
            ));
        }
        if let Some(s) = t.rail_centre_spacing {
            if !(s.is_finite() && s > 0.0) {
                return Err(bad(
                    "track",
                    "rail_centre_spacing",
                    format!("{s} must be a positive number"),
                ));
            }
        }
        if let Some(a) = u.settle_alpha {
            if !(a.is_finite() && a >= 0.0) {
                return Err(bad(
                    "run",
                    "settle_alpha",
                    format!("{a} must be zero or positive"),
                ));
            }
        }
        let profile = self
            .profile()
            .map_err(|e| bad("track", "rail_profile", e))?;
        JointBar::pair(&profile, self.bar_params())
            .map_err(|e| bad("irj", "bar_thickness", e.0))?;
        if !(0.778..=1.0).contains(&t.ballast_flow_stress_ratio) {
            return Err(bad(
                "track",
                "ballast_flow_stress_ratio",
                "must be in [0.778, 1] (ABAQUS's linear Drucker-Prager)",
            ));
        }
        if !(t.ballast_friction_angle > 0.0 && t.ballast_friction_angle < 90.0) {
            return Err(bad(
                "track",
                "ballast_friction_angle",
                "must be in (0, 90) degrees",
            ));
        }
        if t.sleeper_size[1] >= t.sleeper_spacing {
            return Err(bad(
                "track",
                "sleeper_size",
                "the sleeper width (z) must be below the spacing",
            ));
        }
        if f.seat_length > t.sleeper_size[1] {
            return Err(bad(
                "fastener",
                "seat_length",
                "the rail seat must fit on the sleeper width",
            ));
        }
        if f.columns == 1 || f.rows == 1 {
            return Err(bad(
                "fastener",
                if f.columns == 1 { "columns" } else { "rows" },
                "at least 2 (or 0: all)",
            ));
        }
        let spacing = self.rail_centre_spacing();
        let foot = profile.key().foot_width;
        if t.sleeper_size[0] < spacing + foot {
            return Err(bad(
                "track",
                "sleeper_size",
                "the sleeper must be longer than the rail centre spacing plus a foot width",
            ));
        }
        if t.ballast_width < t.sleeper_size[0] {
            return Err(bad(
                "track",
                "ballast_width",
                "the ballast block must be wider than the sleeper length",
            ));
        }
        let sleepers = self.sleeper_positions();
        if sleepers.len() < 3 {
            return Err(bad(
                "track",
                "length",
                "the track must hold at least 3 sleepers",
            ));
        }
        for &k in &t.voided_sleepers {
            if k == 0 || k > sleepers.len() {
                return Err(bad(
                    "track",
                    "voided_sleepers",
                    format!("sleeper {k} does not exist (1 to {})", sleepers.len()),
                ));
            }
        }
        if t.void_gap >= t.pad_gap {
            return Err(bad(
                "track",
                "void_gap",
                "must be below pad_gap (the voided sleeper is lifted towards the rail)",
            ));
        }
        if j.bolt_z.len() != j.bolt_count {
            return Err(bad(
                "irj",
                "bolt_count",
                format!(
                    "{} bolts but {} positions in bolt_z",
                    j.bolt_count,
                    j.bolt_z.len()
                ),
            ));
        }
        let half_bar = 0.5 * j.bar_length;
        let washer = 0.5 * j.washer_diameter;
        for &z in &j.bolt_z {
            if !(z.is_finite()
                && z.abs() >= 0.5 * j.endpost_thickness + washer
                && z.abs() <= half_bar - washer)
            {
                return Err(bad("irj", "bolt_z", format!("bolt at {z}: its washer must lie on one rail end, on the bar (|z| in [{:.4}, {:.4}])", 0.5 * j.endpost_thickness + washer, half_bar - washer)));
            }
        }
        if j.endpost_thickness >= 0.5 * j.bar_length {
            return Err(bad(
                "irj",
                "endpost_thickness",
                "must be below half the bar length",
            ));
        }
        if m.endpost_layers < 1 {
            return Err(bad("mesh", "endpost_layers", "at least 1"));
        }
        if m.wheel_width_facets < 1 {
            return Err(bad("mesh", "wheel_width_facets", "at least 1"));
        }
        if m.coarse_length < m.fine_size || m.coarse_section_size < m.fine_size {
            return Err(bad(
                "mesh",
                "coarse_length",
                "coarse sizes must not be below fine_size",
            ));
        }
        if !(m.grading_ratio.is_finite() && m.grading_ratio > 1.0 && m.grading_ratio <= 2.0) {
            return Err(bad("mesh", "grading_ratio", "must be in (1, 2]"));
        }
        if m.fine_half_length < half_bar {
            return Err(bad(
                "mesh",
                "fine_half_length",
                "the fine zone must hold the joint bars (at least bar_length / 2)",
            ));
        }
        if m.wheel_sagitta >= 0.01 * v.wheel_radius {
            return Err(bad(
                "mesh",
                "wheel_sagitta",
                "must be well below the wheel radius",
            ));
        }
        if j.z - m.fine_half_length < t.sleeper_spacing
            || j.z + m.fine_half_length > t.length - t.sleeper_spacing
        {
            return Err(bad("irj", "z", format!("the fine zone must lie on the track at least one sleeper spacing from its ends (track 0 to {})", t.length)));
        }
        if v.wheel_conicity >= 0.5 {
            return Err(bad("vehicle", "wheel_conicity", "must be below 0.5"));
        }
        if v.spring_half_span <= 0.0 {
            return Err(bad("vehicle", "spring_half_span", "must be positive"));
        }
        if v.model == VehicleModel::C80 && v.wheelbase >= v.bogie_centres {
            return Err(bad("vehicle", "wheelbase", "must be below bogie_centres"));
        }
        if u.bolt_ramp >= u.settle_time {
            return Err(bad("run", "bolt_ramp", "must be shorter than settle_time"));
        }
        let margin = t.sleeper_spacing;
        if u.start_last_axle_z < margin {
            return Err(bad("run", "start_last_axle_z", format!("the last axle must start at least one sleeper spacing ({margin} m) from the track start")));
        }
        let end = self.lead_axle_end_z();
        if end > t.length - margin {
            return Err(bad("run", "travel", format!("the leading axle would end at z = {end:.3}, beyond one sleeper spacing before the track end {}", t.length)));
        }
        Ok(())
    }

    pub fn profile(&self) -> Result<RailProfile, String> {
        let t = &self.track;
        if t.rail_profile.eq_ignore_ascii_case("table") {
            let pts: Vec<Point> = t.rail_table.to_vec();
            RailProfile::from_table("table", &pts).map_err(|e| e.0)
        } else {
            RailProfile::named(&t.rail_profile).map_err(|e| e.0)
        }
    }

    pub fn bar_params(&self) -> JointBarParams {
        JointBarParams {
            thickness: self.irj.bar_thickness,
            web_clearance: self.irj.bar_web_clearance,
            liner: self.irj.liner_thickness,
        }
    }

    /// Rail centre spacing: given, or gauge + head width (IRJ3D.md §7.1).
    pub fn rail_centre_spacing(&self) -> f64 {
        self.track.rail_centre_spacing.unwrap_or_else(|| {
            self.track.gauge + self.profile().map_or(0.075, |p| p.key().head_width)
        })
    }

    /// Sleeper centres z: from first_sleeper_z at the pitch while the sleeper lies on the track.
    pub fn sleeper_positions(&self) -> Vec<f64> {
        let t = &self.track;
        let half = 0.5 * t.sleeper_size[1];
        let mut out = Vec::new();
        let mut k = 0;
        loop {
            let z = t.first_sleeper_z + k as f64 * t.sleeper_spacing;
            if z + half > t.length + 1e-9 {
                break;
            }
            if z - half >= -1e-9 {
                out.push(z);
            }
            k += 1;
        }
        out
    }

    /// Bolt preload P = T / (K_b D) (seed 004 §5.1): 198.9 kN by default.
    pub fn bolt_preload(&self) -> f64 {
        self.irj.bolt_torque / (self.irj.nut_factor * self.irj.bolt_diameter)
    }

    /// Hertz constant C_H = G^-1.5 (N/m^1.5).
    pub fn hertz_constant(&self) -> f64 {
        self.contact.hertz_g.powf(-1.5)
    }

    /// Axles: 1 (wheelset) or 4 (C80).
    pub fn axles(&self) -> usize {
        match self.vehicle.model {
            VehicleModel::Wheelset => 1,
            VehicleModel::C80 => 4,
        }
    }

    /// The C80's total mass (car body, two bogies, four wheelsets): 98.9 t.
    pub fn wagon_mass(&self) -> f64 {
        let v = &self.vehicle;
        v.car_body_mass + 2.0 * v.bogie_mass + 4.0 * v.wheelset_mass
    }

    /// Static load of one wheel: an eighth of the C80's weight (121.3 kN), the same in both
    /// vehicle models (the wheelset carries a quarter of car body and bogies on its axle).
    pub fn wheel_load(&self) -> f64 {
        self.wagon_mass() * self.vehicle.gravity / 8.0
    }

    /// The constant axle load of `vehicle = "wheelset"`: the car body's quarter and the
    /// bogie's half, (M_c / 4 + M_t / 2) g.
    pub fn axle_load(&self) -> f64 {
        let v = &self.vehicle;
        (0.25 * v.car_body_mass + 0.5 * v.bogie_mass) * v.gravity
    }

    /// Static Hertz approach (P / C_H)^(2/3): 104.5 um at 121.3 kN.
    pub fn hertz_approach(&self) -> f64 {
        (self.wheel_load() / self.hertz_constant()).powf(2.0 / 3.0)
    }

    /// The beam-on-elastic-foundation bracket of the static rail deflection under one wheel
    /// far from the joint (IRJ3D.md §1.8, V5): pads in series with the ballast under half a
    /// sleeper (constrained modulus E_c x half-sleeper area / depth, without and with a 2x
    /// load spread), smeared over the pitch; EI of the profile. (w_low, w_high) in metres.
    pub fn boef_deflection(&self) -> (f64, f64) {
        let b = self.boef();
        (b[0].deflection, b[1].deflection)
    }

    pub fn boef(&self) -> [Boef; 2] {
        let t = &self.track;
        let (e, nu) = (t.ballast_e, t.ballast_nu);
        let constrained = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let half_area = 0.5 * t.sleeper_size[0] * t.sleeper_size[1];
        let kb = constrained * half_area / t.ballast_depth;
        let ei = t.rail_e * self.profile().map_or(0.0, |p| p.properties().i_x);
        let p = self.wheel_load();
        [2.0 * kb, kb].map(|kb| {
            let seat = 1.0 / (1.0 / self.fastener.kv + 1.0 / kb);
            let k = seat / t.sleeper_spacing;
            let lambda = (k / (4.0 * ei)).powf(0.25);
            Boef {
                seat_stiffness: seat,
                modulus: k,
                lambda,
                deflection: p * lambda / (2.0 * k),
                seat_load: p * lambda * t.sleeper_spacing / 2.0,
            }
        })
    }

    /// omega_1 of the settle: the unsprung mass of one wheel (half a wheelset, plus a
    /// quarter bogie with the C80) on the track's static point stiffness P / w0 (the mean
    /// of the BOEF bracket) in series with the linearised Hertz spring 1.5 P / delta_H.
    pub fn settle_omega(&self) -> f64 {
        let (lo, hi) = self.boef_deflection();
        let p = self.wheel_load();
        let k_track = p / (0.5 * (lo + hi));
        let k_hertz = 1.5 * p / self.hertz_approach();
        let k = 1.0 / (1.0 / k_track + 1.0 / k_hertz);
        let mut m = 0.5 * self.vehicle.wheelset_mass;
        if self.vehicle.model == VehicleModel::C80 {
            m += 0.25 * self.vehicle.bogie_mass;
        }
        (k / m).sqrt()
    }

    /// *Global Damping alpha of the settle: given, or 2 omega_1 (critical for that mode).
    pub fn settle_alpha(&self) -> f64 {
        self.run
            .settle_alpha
            .unwrap_or_else(|| 2.0 * self.settle_omega())
    }

    /// Axle positions at the start, leading (largest z) first.
    pub fn axle_z(&self) -> Vec<f64> {
        let last = self.run.start_last_axle_z;
        match self.vehicle.model {
            VehicleModel::Wheelset => vec![last],
            VehicleModel::C80 => {
                let (a, b) = (
                    0.5 * self.vehicle.bogie_centres,
                    0.5 * self.vehicle.wheelbase,
                );
                let centre = last + a + b;
                vec![
                    centre + a + b,
                    centre + a - b,
                    centre - a + b,
                    centre - a - b,
                ]
            }
        }
    }

    /// Leading axle's z at the end of the run (the smooth-step launch covers V T / 2).
    pub fn lead_axle_end_z(&self) -> f64 {
        let u = &self.run;
        self.axle_z()[0] + 0.5 * u.speed * u.launch_time + u.travel
    }

    /// The track rails that carry an IRJ, as [rail at x < 0, rail at x > 0].
    pub fn irj_on(&self) -> [bool; 2] {
        match self.irj.rails {
            IrjRails::Right => [true, false],
            IrjRails::Left => [false, true],
            IrjRails::Both => [true, true],
            IrjRails::None => [false, false],
        }
    }
}

/// One end of the beam-on-elastic-foundation bracket.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boef {
    /// Pad in series with the ballast under half a sleeper (N/m).
    pub seat_stiffness: f64,
    /// Foundation modulus k (N/m^2).
    pub modulus: f64,
    pub lambda: f64,
    /// w0 = P lambda / (2 k).
    pub deflection: f64,
    /// Rail-seat load P lambda a / 2.
    pub seat_load: f64,
}

/// The defaults as commented TOML (for `--print-defaults` and inputs/irj_3d.toml).
pub fn defaults_toml() -> String {
    let p = Irj3dParams::default();
    let table = match toml::Value::try_from(&p) {
        Ok(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    };
    let mut s = String::from(
        "# railfe mesh irj-3d: the 3D insulated rail joint of Xiao et al. 2021 (seed 004;\n\
         # ../shared/research/IRJ3D.md is the sourced brief, §7.1 the parameter table).\n\
         # Every key is optional; a missing key takes the value shown here. SI units.\n\
         # Sources: [S] Xiao, [V] a public source named in IRJ3D.md, [C]/[D] computed or derived\n\
         # there, [U] an assumption. A commented key has no fixed default: it is computed.\n",
    );
    let _ = writeln!(
        s,
        "#\n# With these defaults: bolt preload T / (K D) = {:.1} kN; wheel load {:.2} kN (C80 98.9 t / 8);\n\
         # Hertz C_H = {:.4e} N/m^1.5, static approach {:.1} um; BOEF rail deflection {:.3}-{:.3} mm;\n\
         # settle damping 2 omega_1 = {:.0} 1/s; car body on the secondary: static deflection {:.1} mm.",
        p.bolt_preload() / 1e3,
        p.wheel_load() / 1e3,
        p.hertz_constant(),
        p.hertz_approach() * 1e6,
        p.boef_deflection().0 * 1e3,
        p.boef_deflection().1 * 1e3,
        p.settle_alpha(),
        0.25 * p.vehicle.car_body_mass * p.vehicle.gravity / p.vehicle.secondary_kv * 1e3,
    );
    for (section, about) in SECTIONS {
        let _ = writeln!(s, "\n# ---- {about}\n[{section}]\n");
        let values = table.get(*section).and_then(|v| v.as_table());
        for (sec, key, unit, doc) in PARAMETER_DOCS.iter().filter(|d| d.0 == *section) {
            let _ = writeln!(s, "# {doc} [{unit}]");
            match values.and_then(|t| t.get(*key)) {
                Some(v) => {
                    let _ = writeln!(s, "{key} = {v}\n");
                }
                None => {
                    let computed = match (*sec, *key) {
                        ("track", "rail_centre_spacing") => format!("{}", p.rail_centre_spacing()),
                        ("run", "settle_alpha") => format!("{:.1}", p.settle_alpha()),
                        _ => String::from("..."),
                    };
                    let _ = writeln!(s, "# {key} = {computed}\n");
                }
            }
        }
    }
    s
}
