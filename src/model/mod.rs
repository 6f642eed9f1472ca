//! The problem as plain data: what the deck says, flattened (parts and instances resolved to
//! global node and element indices), with no solver state in it.
//!
//! Conventions:
//! - Units are whatever the deck uses (consistent SI in the source decks); nothing is converted.
//! - Node and element *indices* (`usize`) point into `Model::nodes` / `Model::elements`;
//!   *labels* (`u64`) are the numbers written in the deck, unique within their instance.
//! - Degrees of freedom are numbered as in ABAQUS: 1, 2, 3 translations, 4, 5, 6 rotations.
//!   2D models live in the x-y plane and use dofs 1, 2 and 6.
//! - Stress and strain components are stored in ABAQUS order 11, 22, 33, 12, 13, 23,
//!   shear strains as engineering strains (gamma = 2 eps).
//! - Set, material, amplitude and surface names are looked up case-insensitively: map keys are
//!   upper case, the name as first written is kept for display.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Where a piece of input came from, for messages.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Origin {
    pub file: String,
    pub line: usize,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.file, self.line)
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Node {
    /// The label written in the deck.
    pub label: u64,
    /// Index into `Model::instances`, `None` for nodes defined outside any instance.
    pub instance: Option<usize>,
    /// Coordinates after instance translation/rotation; 2D models have z = 0.
    pub x: [f64; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ElementType {
    C3D8R,
    C3D8,
    CPS4R,
    B21,
    B31,
    SPRINGA,
    DASHPOTA,
    MASS,
    ROTARYI,
    R2D2,
    R3D4,
    /// A 2-node linear truss: the test-only family that shows what adding a family takes
    /// (`engine::blocks::truss`).
    #[cfg(test)]
    T3D2,
}

impl ElementType {
    pub const ALL: [ElementType; 11] = [
        ElementType::C3D8R,
        ElementType::C3D8,
        ElementType::CPS4R,
        ElementType::B21,
        ElementType::B31,
        ElementType::SPRINGA,
        ElementType::DASHPOTA,
        ElementType::MASS,
        ElementType::ROTARYI,
        ElementType::R2D2,
        ElementType::R3D4,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ElementType::C3D8R => "C3D8R",
            ElementType::C3D8 => "C3D8",
            ElementType::CPS4R => "CPS4R",
            ElementType::B21 => "B21",
            ElementType::B31 => "B31",
            ElementType::SPRINGA => "SPRINGA",
            ElementType::DASHPOTA => "DASHPOTA",
            ElementType::MASS => "MASS",
            ElementType::ROTARYI => "ROTARYI",
            ElementType::R2D2 => "R2D2",
            ElementType::R3D4 => "R3D4",
            #[cfg(test)]
            ElementType::T3D2 => "T3D2",
        }
    }

    /// Case-insensitive lookup of an ABAQUS element type name.
    pub fn from_name(name: &str) -> Option<ElementType> {
        let upper = name.trim().to_ascii_uppercase();
        #[cfg(test)]
        if upper == "T3D2" {
            return Some(ElementType::T3D2);
        }
        Self::ALL.into_iter().find(|t| t.name() == upper)
    }

    pub fn node_count(self) -> usize {
        match self {
            ElementType::C3D8R | ElementType::C3D8 => 8,
            ElementType::CPS4R | ElementType::R3D4 => 4,
            ElementType::B21
            | ElementType::B31
            | ElementType::SPRINGA
            | ElementType::DASHPOTA
            | ElementType::R2D2 => 2,
            #[cfg(test)]
            ElementType::T3D2 => 2,
            ElementType::MASS | ElementType::ROTARYI => 1,
        }
    }

    /// True for the element types of planar (x-y) models.
    pub fn is_planar(self) -> bool {
        matches!(
            self,
            ElementType::CPS4R | ElementType::B21 | ElementType::R2D2
        )
    }

    /// True when the element takes the property a keyword assigns (as the reader names it:
    /// "solid section", "beam section", "*Mass", ...), beyond the families the reader
    /// lists itself: the registration of a new family's section.
    pub fn takes(self, property: &str) -> bool {
        #[cfg(test)]
        if self == ElementType::T3D2 {
            return property == "solid section";
        }
        let _ = property;
        false
    }

    /// Rigid elements carry no stiffness; they only define the geometry of a rigid body.
    pub fn is_rigid(self) -> bool {
        matches!(self, ElementType::R2D2 | ElementType::R3D4)
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Element {
    pub label: u64,
    pub instance: Option<usize>,
    pub etype: ElementType,
    /// Node indices, in the deck's order.
    pub nodes: Vec<usize>,
    /// Index into `Model::properties`; `None` only for rigid elements.
    pub property: Option<usize>,
    pub origin: Origin,
}

/// What `*Solid Section`, `*Beam Section`, `*Spring`, `*Dashpot`, `*Mass` and
/// `*Rotary Inertia` assign to an element set.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Property {
    /// Continuum section; `thickness` is the plane-stress thickness (1.0 when not given).
    Solid { material: usize, thickness: f64 },
    Beam {
        material: usize,
        shape: BeamShape,
        /// Approximate direction of the first section axis n1 (default (0, 0, -1) for
        /// planar beams, as ABAQUS).
        n1: [f64; 3],
    },
    /// SPRINGA axial stiffness (force per length).
    Spring { stiffness: f64 },
    /// DASHPOTA axial coefficient (force per velocity).
    Dashpot { coefficient: f64 },
    /// Point mass (MASS element).
    Mass { mass: f64 },
    /// Rotary inertia I11, I22, I33, I12, I13, I23 about the node (ROTARYI element).
    RotaryInertia { inertia: [f64; 6] },
}

/// `*Beam Section, section=...` data, in the deck's units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BeamShape {
    /// `section=RECT`: width a (along n1... in the 1-direction), height b (2-direction).
    Rect { a: f64, b: f64 },
    /// `section=I`: l (distance from the section origin to the bottom), h (height),
    /// b1 (bottom flange width), b2 (top flange width), t1 (bottom flange thickness),
    /// t2 (top flange thickness), t3 (web thickness), as ABAQUS.
    I {
        l: f64,
        h: f64,
        b1: f64,
        b2: f64,
        t1: f64,
        t2: f64,
        t3: f64,
    },
    /// `section=CIRC`: radius r.
    Circ { r: f64 },
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Material {
    pub name: String,
    pub density: Option<f64>,
    pub elastic: Option<Elastic>,
    /// `*Damping, alpha=`: mass-proportional Rayleigh damping (1/s).
    pub damping_alpha: f64,
    pub plasticity: Option<Plasticity>,
    pub origin: Origin,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elastic {
    pub young: f64,
    pub poisson: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Plasticity {
    /// `*Plastic`: Mises yield, table of (yield stress, equivalent plastic strain).
    Mises {
        table: Vec<(f64, f64)>,
        hardening: MisesHardening,
    },
    /// `*Drucker Prager, shear criterion=LINEAR` with `*Drucker Prager Hardening`.
    DruckerPrager {
        /// Friction angle beta, degrees.
        friction_angle: f64,
        /// Flow-stress ratio K, 0.778 <= K <= 1.
        flow_stress_ratio: f64,
        /// Dilation angle psi, degrees.
        dilation_angle: f64,
        hardening: DruckerPragerHardening,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MisesHardening {
    Isotropic,
    Kinematic,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DruckerPragerHardening {
    pub kind: DruckerPragerHardeningKind,
    /// (yield stress, equivalent plastic strain), strain increasing. Empty until the
    /// `*Drucker Prager Hardening` keyword is read; a material without it is a deck error.
    pub table: Vec<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum DruckerPragerHardeningKind {
    Compression,
    Tension,
    Shear,
}

/// A named set, keyed by its upper-case name in the model's maps.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NamedSet {
    /// The name as first written (instance-qualified for sets inside instances: `Rail-1.Set-2`).
    pub name: String,
    /// Node or element indices, sorted, without duplicates.
    pub members: Vec<usize>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Surface {
    pub name: String,
    pub kind: SurfaceKind,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum SurfaceKind {
    /// Element faces: (element index, face number 1..6 for S1..S6; for quads and line
    /// elements the edge number; SPOS = 1, SNEG = 2 for R3D4).
    Element(Vec<(usize, u8)>),
    /// Node-based surface.
    Node(Vec<usize>),
}

/// `*Surface Interaction` with its `*Friction` and `*Surface Behavior`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SurfaceInteraction {
    pub name: String,
    /// Coulomb friction coefficient mu (0 when `*Friction` is absent).
    pub friction: f64,
    pub behavior: PressureOverclosure,
    /// railfe `rail surface=` on `*Surface Behavior`: how the 3D wheel-rail kernel
    /// interpolates the rail top between its nodes (Hermite unless the deck says LINEAR).
    #[serde(default)]
    pub rail_surface: RailSurface,
    /// railfe `contact point=` on `*Surface Behavior`: where the 3D wheel-rail kernel looks
    /// for the contact point (REFERENCE unless the deck says DEFORMED).
    #[serde(default)]
    pub contact_point: ContactPointSearch,
    pub origin: Origin,
}

/// `contact point=` of a HERTZ `*Surface Behavior` (a railfe extension): where the 3D
/// wheel-rail kernel looks for the contact point (`contact::wheel_rail_3d::ContactSearch`
/// says why REFERENCE is the default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactPointSearch {
    /// The point of the undeformed rail top deepest inside the wheel (the approach is then
    /// measured to the deformed surface at that material point).
    #[default]
    Reference,
    /// The point of the deformed rail top deepest inside the wheel.
    Deformed,
}

/// Interpolation of a solid rail's running surface for the 3D wheel-rail contact
/// (`contact::rail_surface::SurfaceScheme`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RailSurface {
    /// C1 bicubic Hermite through the nodes (no element-passing ripple).
    #[default]
    Hermite,
    /// The faces' bilinear shape functions (C0).
    Linear,
}

/// `*Surface Behavior, pressure-overclosure=...`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PressureOverclosure {
    /// HARD contact, enforced by penalty (`no separation` keeps closed contacts closed).
    Hard { no_separation: bool },
    /// TABULAR: (pressure, overclosure) pairs, overclosure increasing.
    Tabular {
        points: Vec<(f64, f64)>,
        no_separation: bool,
    },
    /// railfe extension HERTZ: F = C_H delta^1.5 for the whole contact (N/m^1.5); the reader
    /// computes C_H from Zhai's G = 3.86 R^-0.115 x 1e-8 when `wheel radius=R` is given.
    Hertz { constant: f64 },
}

/// `*Contact Pair, interaction=..., mechanical constraint=PENALTY[, cpset=...]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ContactPair {
    /// Name for output: the cpset, or `<slave>-<master>`.
    pub name: String,
    /// Index into `Model::interactions`.
    pub interaction: usize,
    /// Upper-case keys into `Model::surfaces`.
    pub slave: String,
    pub master: String,
    /// `*Contact Controls, scale penalty=` factor (1 by default).
    pub penalty_scale: f64,
    pub origin: Origin,
}

/// `*Tie`: the slave surface's nodes are bound to the master surface.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tie {
    pub name: String,
    pub slave: String,
    pub master: String,
    /// `position tolerance=`; `None` for the default (a fraction of the master facet size).
    pub position_tolerance: Option<f64>,
    /// `adjust=YES` (default): slave nodes are moved onto the master strain-free.
    pub adjust: bool,
    pub origin: Origin,
}

/// `*Coupling, constraint name=, ref node=, surface=` with `*Kinematic`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Coupling {
    pub name: String,
    pub ref_node: usize,
    pub surface: String,
    /// Constrained dofs 1..=6 (`*Kinematic` data lines; all six when none given).
    pub dofs: Vec<u8>,
    pub origin: Origin,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MpcKind {
    Beam,
    Tie,
}

/// `*MPC` BEAM or TIE between a slave and a master node.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Mpc {
    pub kind: MpcKind,
    pub slave: usize,
    pub master: usize,
    pub origin: Origin,
}

/// A vertical rail irregularity added to the wheel-rail gap (railfe `*Rail Irregularity`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum IrregularityProfile {
    /// Mandal's cosine dip (000_1317db0923a0a71d.txt Eq. 7): depth h, wavelength lambda_d
    /// (the dip spans lambda_d / 2, a quarter wavelength either side of the joint), starting
    /// at x0.
    CosineDip {
        depth: f64,
        wavelength: f64,
        start: f64,
    },
    /// Measured (x, elevation) table, elevation negative below the nominal rail top, linear
    /// interpolation, zero outside.
    Table(Vec<(f64, f64)>),
    /// A dipped (depth > 0) or peaked (depth < 0) joint: Mandal's profile of `CosineDip`
    /// with its V at `centre`, spanning `length` (so wavelength 2 length, start centre -
    /// length / 2), the depth signed.
    Joint {
        depth: f64,
        length: f64,
        centre: f64,
    },
    /// A height step of the rail top (the 3D wheel-rail kernel's geometric step): beyond `z`
    /// the rail top is `rise` higher (negative: lower).
    Step { z: f64, rise: f64 },
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RailIrregularity {
    /// Contact pair names it applies to (empty: every pair).
    pub pairs: Vec<String>,
    pub profile: IrregularityProfile,
    pub origin: Origin,
}

/// railfe `*Bolt Load` (or `*Pre-tension Section` + `*Cload`): a bolt (beam or connector
/// elements) pretensioned to a force in a step and then held at its length.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BoltLoad {
    pub name: String,
    pub elements: Vec<usize>,
    /// Pretension force (N); `None` with `fix` keeps the length reached in earlier steps.
    pub force: Option<f64>,
    /// Upper-case key into `Model::amplitudes` scaling the force over the step.
    #[serde(default)]
    pub amplitude: Option<String>,
    pub origin: Origin,
}

/// `*Contact Output` in a history block.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ContactRequest {
    /// Contact pair names (cpset or `<slave>-<master>`).
    pub pairs: Vec<String>,
    /// CFN, CFS, CPRESS, COPEN (history) or CFORCE (field).
    pub variables: Vec<String>,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RigidBody {
    pub ref_node: usize,
    /// Nodes moving with the body (from the elset's elements and/or the tie nset), without
    /// the reference node.
    pub nodes: Vec<usize>,
    /// The rigid elements of the body (R2D2/R3D4), if given by elset.
    pub elements: Vec<usize>,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Amplitude {
    pub name: String,
    pub definition: AmplitudeDefinition,
    /// `time=TOTAL TIME` instead of the default step time.
    pub total_time: bool,
    /// (time, value) pairs, time increasing.
    pub points: Vec<(f64, f64)>,
    pub origin: Origin,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AmplitudeDefinition {
    Tabular,
    SmoothStep,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoundaryKind {
    Displacement,
    Velocity,
}

/// One `*Boundary` data line, resolved to node indices.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Boundary {
    pub nodes: Vec<usize>,
    /// First and last dof, 1..=6 inclusive.
    pub first_dof: u8,
    pub last_dof: u8,
    /// Prescribed displacement (or velocity), scaled by the amplitude if any.
    pub value: f64,
    pub kind: BoundaryKind,
    /// Upper-case key into `Model::amplitudes`.
    pub amplitude: Option<String>,
    pub origin: Origin,
}

/// One `*Cload` data line, resolved to node indices.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cload {
    pub nodes: Vec<usize>,
    pub dof: u8,
    pub magnitude: f64,
    pub amplitude: Option<String>,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum DloadKind {
    /// GRAV: acceleration magnitude times the unit direction.
    Gravity { magnitude: f64, direction: [f64; 3] },
    /// BX/BY/BZ: force per unit volume (per unit area times thickness for plane stress,
    /// per unit length for beams) along dof 1, 2 or 3.
    Body { dof: u8, magnitude: f64 },
    /// Pressure P on element faces (positive into the element).
    Pressure {
        faces: Vec<(usize, u8)>,
        magnitude: f64,
    },
}

/// `*Dload` / `*Dsload` data line, resolved.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Dload {
    /// Elements the load acts on (all elements for GRAV without an elset: ABAQUS applies
    /// gravity to the whole model when the data line names no set).
    pub elements: Vec<usize>,
    pub kind: DloadKind,
    pub amplitude: Option<String>,
    pub origin: Origin,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum OutputInterval {
    /// `frequency=n`: every n increments (n = 0 means only at the end of the step).
    Frequency(usize),
    /// `number interval=n`: n evenly spaced times in the step.
    NumberInterval(usize),
    /// `time interval=dt`.
    TimeInterval(f64),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reduce {
    Max,
    Min,
    Mean,
}

/// `*Node Output` or `*Element Output` inside an `*Output` block.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OutputRequest {
    /// Set name as written (for column names), `None` for the whole model.
    pub set: Option<String>,
    /// Node or element indices the request covers.
    pub members: Vec<usize>,
    /// Variable keys as written upper case: `U`, `U2`, `RF`, `S`, `S11`, `MISES`, `E`, `LE11`, `PE`, ...
    pub variables: Vec<String>,
    /// railfe extension: one column per variable for the whole set.
    pub reduce: Option<Reduce>,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FieldOutput {
    pub interval: OutputInterval,
    pub node: Vec<OutputRequest>,
    pub element: Vec<OutputRequest>,
    /// `*Contact Output` requests (CFORCE).
    #[serde(default)]
    pub contact: Vec<ContactRequest>,
    /// railfe extension `*Output, field, envelope`: write the step's envelope (largest
    /// MISES, PEEQ and |U| over every increment, and when; `output::envelope`).
    #[serde(default)]
    pub envelope: bool,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HistoryOutput {
    pub interval: OutputInterval,
    pub node: Vec<OutputRequest>,
    pub element: Vec<OutputRequest>,
    /// `*Energy Output` variables (ALLKE, ALLIE, ...); empty means no energy columns.
    pub energy: Vec<String>,
    /// `*Contact Output` requests.
    #[serde(default)]
    pub contact: Vec<ContactRequest>,
    pub origin: Origin,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ExplicitStep {
    pub time_period: f64,
    /// `*Dynamic, Explicit, direct user control`: the fixed increment.
    pub fixed_increment: Option<f64>,
    /// Linear and quadratic bulk viscosity (0.06, 1.2 by default).
    pub bulk_viscosity: (f64, f64),
    /// `*Dynamic, Explicit` data field 4: the largest increment the automatic (stable)
    /// increment may take; `None`: no limit.
    #[serde(default)]
    pub max_increment: Option<f64>,
}

/// `*Frequency`: natural frequencies and mode shapes of the model about its reference
/// configuration, with the step's zero-valued boundary conditions.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrequencyStep {
    /// Number of eigenvalues wanted (data field 1).
    pub num_eigen: usize,
    /// Lowest and highest frequency of interest in Hz (fields 2 and 3; `None` when blank).
    pub min_frequency: Option<f64>,
    pub max_frequency: Option<f64>,
    /// Shift point in (cycles/time)^2 (field 4): the eigenvalues nearest to it are found.
    pub shift: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Step {
    pub name: String,
    /// The optional data line of `*Step` (free text).
    #[serde(default)]
    pub description: String,
    pub explicit: ExplicitStep,
    /// Set for a `*Frequency` step: it extracts modes instead of integrating in time, and
    /// `explicit` is unused.
    #[serde(default)]
    pub frequency: Option<FrequencyStep>,
    pub nlgeom: bool,
    /// Boundary conditions active in this step (ABAQUS propagation from earlier steps and
    /// `op=NEW` already resolved); model-level boundaries are in `Model::boundaries`.
    pub boundaries: Vec<Boundary>,
    /// Active concentrated loads (propagation resolved).
    pub cloads: Vec<Cload>,
    /// Active distributed loads (propagation resolved).
    pub dloads: Vec<Dload>,
    pub field_outputs: Vec<FieldOutput>,
    pub history_outputs: Vec<HistoryOutput>,
    /// Bolt pretension active in this step.
    #[serde(default)]
    pub bolt_loads: Vec<BoltLoad>,
    /// `*Global Damping, alpha=`: mass-proportional damping of every node and rigid body
    /// in this step (1/s), on top of the materials' `*Damping`; in force until redefined,
    /// as ABAQUS/Explicit carries it over. A damped step settles a model before the run.
    #[serde(default)]
    pub global_damping: f64,
    /// `*Restart, write`: when this step writes restart points (in force until redefined).
    #[serde(default)]
    pub restart: RestartRequest,
    /// `*Fixed Mass Scaling` and `*Variable Mass Scaling` in force in this step (carried
    /// over from the step before when the step defines none, as ABAQUS/Explicit does).
    #[serde(default)]
    pub mass_scaling: Vec<MassScaling>,
    pub origin: Origin,
}

/// How a mass scaling definition reaches its target increment (`type=`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MassScalingType {
    /// Scale only the elements whose stable increment is below the target, each to it.
    #[default]
    BelowMin,
    /// One factor for the whole set, so that its smallest element reaches the target.
    Uniform,
    /// Every element of the set scaled (up or down) to the target.
    SetEqualDt,
}

/// One `*Fixed Mass Scaling` or `*Variable Mass Scaling` definition of a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MassScaling {
    /// `*Variable Mass Scaling`: recomputed at the step start and after every this many
    /// increments (`frequency=`; `number interval=` is converted when the step starts).
    /// `None`: fixed, at the step start only.
    pub variable: Option<MassScalingInterval>,
    /// `factor=`: the elements' mass times this (fixed only), applied before `dt=`.
    pub factor: Option<f64>,
    /// `dt=`: the target element stable increment (s).
    pub dt: Option<f64>,
    pub kind: MassScalingType,
    /// `elset=`: the set's name (None: the whole model) and its elements.
    pub elset: Option<String>,
    pub elements: Option<Vec<usize>>,
    pub origin: Origin,
}

/// When a variable mass scaling is recomputed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MassScalingInterval {
    /// `frequency=N`: every N increments.
    Increments(u64),
    /// `number interval=N`: at N evenly spaced times of the step.
    Intervals(u32),
}

/// `*Restart, write`: restart points of a step, each overwriting the last (railfe keeps one
/// restart point per run, ABAQUS's `overlay`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum RestartRequest {
    #[default]
    None,
    /// `frequency=N`: after every N increments of the step.
    EveryIncrements(u64),
    /// `number interval=N`: at N evenly spaced times of the step (its end included).
    Intervals(u32),
}

/// One term of an `*Equation`: coefficient times the node's dof.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EquationTerm {
    pub node: usize,
    pub dof: u8,
    pub coefficient: f64,
}

/// `*Equation`: sum of coefficient x dof over the terms = 0. The first term's dof is the
/// one ABAQUS eliminates (its coefficient is non-zero). A data line naming a node set
/// stands for one equation per node of the set (in set order); they are expanded here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Equation {
    pub terms: Vec<EquationTerm>,
    pub origin: Origin,
}

/// `*Section Controls, hourglass=`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum HourglassControl {
    Stiffness,
    /// ABAQUS/Explicit's default for solids.
    RelaxStiffness,
    Enhanced,
    Viscous,
    Combined,
}

impl HourglassControl {
    /// The ABAQUS parameter value.
    pub fn name(self) -> &'static str {
        match self {
            HourglassControl::Stiffness => "STIFFNESS",
            HourglassControl::RelaxStiffness => "RELAX STIFFNESS",
            HourglassControl::Enhanced => "ENHANCED",
            HourglassControl::Viscous => "VISCOUS",
            HourglassControl::Combined => "COMBINED",
        }
    }
}

/// `*Section Controls` as railfe reads them (the controls that change its elements).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SectionControls {
    pub name: String,
    /// `None` when `hourglass=` is not given (railfe's default, stiffness).
    pub hourglass: Option<HourglassControl>,
    /// Scale factor of the hourglass stiffness for displacement dofs (data field 1,
    /// default 1).
    pub hourglass_scale: f64,
    pub origin: Origin,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct InitialVelocity {
    pub node: usize,
    pub dof: u8,
    pub value: f64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Model {
    pub heading: String,
    /// The top-level deck file.
    pub file: String,
    /// Instance names, in order of appearance (`Rail-1`, ...).
    pub instances: Vec<String>,
    pub nodes: Vec<Node>,
    pub elements: Vec<Element>,
    pub properties: Vec<Property>,
    pub materials: Vec<Material>,
    pub nsets: BTreeMap<String, NamedSet>,
    pub elsets: BTreeMap<String, NamedSet>,
    pub surfaces: BTreeMap<String, Surface>,
    pub rigid_bodies: Vec<RigidBody>,
    pub interactions: Vec<SurfaceInteraction>,
    pub contact_pairs: Vec<ContactPair>,
    pub ties: Vec<Tie>,
    pub couplings: Vec<Coupling>,
    pub mpcs: Vec<Mpc>,
    pub irregularities: Vec<RailIrregularity>,
    pub amplitudes: BTreeMap<String, Amplitude>,
    pub initial_velocities: Vec<InitialVelocity>,
    /// Model-level boundary conditions (displacement, usually zero), active in every step.
    pub boundaries: Vec<Boundary>,
    /// `*Equation` linear constraints, node sets expanded.
    #[serde(default)]
    pub equations: Vec<Equation>,
    /// `*Section Controls` by upper-case name.
    #[serde(default)]
    pub section_controls: BTreeMap<String, SectionControls>,
    /// The controls a section names (`*Solid Section, controls=`): index into `properties`
    /// -> key into `section_controls`.
    #[serde(default)]
    pub property_controls: BTreeMap<usize, String>,
    pub steps: Vec<Step>,
    /// Things accepted but not acted upon (`*Restart`, `nlgeom=YES`, ...), with origin.
    pub warnings: Vec<String>,
}

impl Model {
    /// Display name of a node for output columns: `N12`, or `Rail-1.N12` inside an instance.
    pub fn node_name(&self, index: usize) -> String {
        let n = &self.nodes[index];
        match n.instance {
            Some(i) => format!("{}.N{}", self.instances[i], n.label),
            None => format!("N{}", n.label),
        }
    }

    /// The section controls of a property (`*Solid Section, controls=`), if it names any.
    pub fn controls_of(&self, property: usize) -> Option<&SectionControls> {
        self.property_controls
            .get(&property)
            .and_then(|k| self.section_controls.get(k))
    }

    /// The factor on railfe's hourglass stiffness for the elements of a property: the
    /// scale factor of its `*Section Controls`, 1 without.
    pub fn hourglass_scale(&self, property: usize) -> f64 {
        self.controls_of(property)
            .map_or(1.0, |c| c.hourglass_scale)
    }

    /// Display name of an element for output columns: `E7`, or `Rail-1.E7`.
    pub fn element_name(&self, index: usize) -> String {
        let e = &self.elements[index];
        match e.instance {
            Some(i) => format!("{}.E{}", self.instances[i], e.label),
            None => format!("E{}", e.label),
        }
    }

    /// True when every element is planar (CPS4R, B21, R2D2 and point elements) and all
    /// nodes lie in z = 0.
    pub fn is_planar(&self) -> bool {
        let planar_elements = self.elements.iter().all(|e| {
            e.etype.is_planar()
                || matches!(
                    e.etype,
                    ElementType::SPRINGA
                        | ElementType::DASHPOTA
                        | ElementType::MASS
                        | ElementType::ROTARYI
                )
        });
        let any_planar = self.elements.iter().any(|e| e.etype.is_planar());
        planar_elements && any_planar && self.nodes.iter().all(|n| n.x[2] == 0.0)
    }
}
