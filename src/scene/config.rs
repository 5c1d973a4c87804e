//! The typed scene: what a scene file says, in SI units, checked while it is read.
//!
//! Field names carry their unit (`thickness_m`, `density_kg_m3`); dimensionless numbers
//! (concentration, probabilities, friction and restitution coefficients, Cb) have none.
//! Every table refuses keys it does not know. The layout is version 1 of the format.

use serde::{Deserialize, Serialize};

use super::bounded::{
    Finite, NonNegative, OpenFraction, PoissonRatio, Positive, Probability, Restitution,
};
use super::flow::Flow;

/// The scene format version this build reads.
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// A whole scene: the tank, the water, the ship, the ice, the contact materials, the time
/// control, the flow model and the outputs.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Format version; must be [`SCENE_FORMAT_VERSION`].
    pub version: u32,
    /// Short name, used in output folders and reports.
    pub name: String,
    /// Free text: where the numbers come from.
    #[serde(default)]
    pub description: String,
    /// Seed of every random choice (ice field layout and yaw). `--seed` overrides it.
    pub seed: u64,
    /// The towing tank (or the computational domain).
    pub tank: Tank,
    /// Water properties.
    #[serde(default)]
    pub water: Water,
    /// The ship; a scene without one is an ice-only scene.
    pub ship: Option<Ship>,
    /// The pack ice.
    pub ice: Ice,
    /// Contact law and per-pair materials.
    pub contact: Contact,
    /// Time stepping.
    #[serde(default)]
    pub time: Time,
    /// How the ice resistance is measured.
    #[serde(default)]
    pub resistance: Resistance,
    /// How the water moves.
    #[serde(default)]
    pub flow: Flow,
    /// What is written.
    #[serde(default)]
    pub output: Output,
}

/// The tank. Frame: x from the upstream end (0) towards the downstream end (`length_m`),
/// y = 0 on the centreline (walls at +-`width_m`/2), z = 0 on the calm free surface.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Length, m.
    pub length_m: Positive,
    /// Width, m.
    pub width_m: Positive,
    /// Water depth below the calm free surface, m.
    pub water_depth_m: Positive,
    /// Height of the air above the calm free surface (CFD domain), m.
    pub air_height_m: Positive,
}

/// Water properties. The default is fresh water at 15 deg C (ITTC 7.5-02-01-03, 2011):
/// density 999.10 kg/m^3, kinematic viscosity 1.1386e-6 m^2/s.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Density, kg/m^3.
    pub density_kg_m3: Positive,
    /// Kinematic viscosity, m^2/s.
    pub kinematic_viscosity_m2_s: Positive,
    /// Temperature the two values above belong to, deg C (recorded in the outputs).
    pub temperature_c: Finite,
}

impl Default for Water {
    fn default() -> Self {
        Water {
            density_kg_m3: Positive::new(999.10).expect("constant"),
            kinematic_viscosity_m2_s: Positive::new(1.1386e-6).expect("constant"),
            temperature_c: Finite::new(15.0).expect("constant"),
        }
    }
}

/// The ship: its hull, where it starts, its speeds and which degrees of freedom move.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ship {
    /// The hull shape.
    pub hull: Hull,
    /// Ship speeds of the resistance runs, m/s.
    pub speeds_mps: Vec<Positive>,
    /// x of the bow (forward end of Loa) at t = 0, m in the tank frame.
    pub start_bow_x_m: Positive,
    /// Height of the centre of gravity above the keel, m; absent: 0.55 D, an assumed value
    /// for a laden bulker model (set it to the model's ballasted KG).
    pub kg_m: Option<Positive>,
    /// Heave of G at t = 0 from floating level at the design draft, m (up positive, so a
    /// sinkage is negative), as the run's time series reports it. With heave `fixed` the
    /// ship sails at it (a resistance run at a measured sinkage); free, it starts there.
    #[serde(default = "zero")]
    pub start_heave_m: Finite,
    /// Pitch at t = 0, rad (bow down positive): with pitch `fixed`, the trim it sails at.
    #[serde(default = "zero")]
    pub start_pitch_rad: Finite,
    /// Mode of each degree of freedom.
    #[serde(default)]
    pub dof: DofModes,
}

fn zero() -> Finite {
    Finite::new(0.0).expect("constant")
}

/// The hull shape.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Hull {
    /// A parametric full-form hull from main particulars and form coefficients.
    Parametric {
        /// Length over all, m.
        loa_m: Positive,
        /// Length between perpendiculars, m.
        lpp_m: Positive,
        /// Moulded breadth, m.
        beam_m: Positive,
        /// Moulded depth, m.
        depth_m: Positive,
        /// Design draft, m.
        draft_m: Positive,
        /// Target block coefficient V / (Lpp B T) at the design draft.
        #[serde(default = "default_block_coefficient")]
        block_coefficient: OpenFraction,
        /// Target midship section coefficient (sets the bilge radius).
        #[serde(default = "default_midship_coefficient")]
        midship_coefficient: OpenFraction,
        /// Mesh resolution: number of stations along the hull.
        #[serde(default = "default_stations")]
        stations: usize,
    },
    /// A closed triangle mesh from an STL file (ASCII or binary), in metres, body frame.
    Stl {
        /// Path to the STL file; relative paths are relative to the scene file.
        path: std::path::PathBuf,
        /// Design draft, m.
        draft_m: Positive,
    },
}

fn default_block_coefficient() -> OpenFraction {
    OpenFraction::new(0.85).expect("constant")
}

fn default_midship_coefficient() -> OpenFraction {
    OpenFraction::new(0.99).expect("constant")
}

fn default_stations() -> usize {
    120
}

/// How one degree of freedom of the ship behaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DofMode {
    /// Held at its initial value.
    Fixed,
    /// Follows a prescribed history (surge: constant speed).
    Prescribed,
    /// Integrated from the forces.
    Free,
}

/// Modes of the six degrees of freedom. The default is the resistance set-up of the paper:
/// surge prescribed, heave and pitch free, the rest fixed.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DofModes {
    /// Translation along x.
    pub surge: DofMode,
    /// Translation along y.
    pub sway: DofMode,
    /// Translation along z.
    pub heave: DofMode,
    /// Rotation about x.
    pub roll: DofMode,
    /// Rotation about y.
    pub pitch: DofMode,
    /// Rotation about z.
    pub yaw: DofMode,
}

impl Default for DofModes {
    fn default() -> Self {
        DofModes {
            surge: DofMode::Prescribed,
            sway: DofMode::Fixed,
            heave: DofMode::Free,
            roll: DofMode::Fixed,
            pitch: DofMode::Free,
            yaw: DofMode::Fixed,
        }
    }
}

/// The pack ice: material, floe model, the field and its size classes.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ice {
    /// Floe thickness h, m.
    pub thickness_m: Positive,
    /// Ice density, kg/m^3.
    pub density_kg_m3: Positive,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: Positive,
    /// Poisson's ratio.
    pub poisson_ratio: PoissonRatio,
    /// How a floe is represented in the DEM.
    #[serde(default)]
    pub floe_model: FloeModel,
    /// Composite model: largest distance between neighbouring spheres, as a fraction of the
    /// thickness (1: touching spheres, a scalloped rim; 0.5 smooths it with about 4x the
    /// spheres).
    #[serde(default = "default_sphere_spacing")]
    pub composite_sphere_spacing: Positive,
    /// Drag and damping coefficients of the water on the floes.
    #[serde(default)]
    pub hydrodynamics: Hydrodynamics,
    /// Where and how densely the floes are generated.
    pub field: IceField,
    /// Floe size classes (paper Tab. 2). Probabilities must sum to 1.
    pub classes: Vec<FloeClassSpec>,
}

/// Drag and damping of the water on a floe (see `fluid::floe_forces` for the model and the
/// sources of the defaults).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Hydrodynamics {
    /// Form drag coefficient of the submerged edges, C_d.
    pub form_drag_coefficient: NonNegative,
    /// Skin friction coefficient of the bottom, C_f.
    pub skin_friction_coefficient: NonNegative,
    /// Drag coefficient of the plate moving normal to itself (heave, roll, pitch), C_z.
    pub vertical_drag_coefficient: NonNegative,
    /// Linear heave damping as a fraction of critical.
    pub heave_damping_ratio: NonNegative,
    /// The pressure-gradient (Froude-Krylov) force of the water's acceleration and of the
    /// free surface's slope (docs/dem.md).
    #[serde(default = "default_true")]
    pub pressure_gradient: bool,
    /// The added mass of a floating plate, heave and horizontal (docs/dem.md).
    #[serde(default = "default_true")]
    pub added_mass: bool,
}

pub(super) fn default_true() -> bool {
    true
}

impl Default for Hydrodynamics {
    /// The engine's defaults (`fluid::floe_forces::HydroCoefficients`, with their sources),
    /// written out so that the scene format imports nothing of the engine; a test in
    /// `run::world` keeps the two equal.
    fn default() -> Self {
        let nn = |v| NonNegative::new(v).expect("default coefficients are non-negative");
        Hydrodynamics {
            form_drag_coefficient: nn(1.0),
            skin_friction_coefficient: nn(0.004),
            vertical_drag_coefficient: nn(1.2),
            heave_damping_ratio: nn(0.1),
            pressure_gradient: true,
            added_mass: true,
        }
    }
}

/// DEM representation of a floe.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FloeModel {
    /// The paper's composite particle: a rigid clump of spheres of diameter h.
    #[default]
    Composite,
    /// One rectangle swept by a sphere of radius h/2.
    RoundedPlate,
}

/// The generation area and its target concentration. The area is centred on the tank
/// centreline and starts at `x_start_m`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IceField {
    /// Upstream edge of the area, m in the tank frame.
    pub x_start_m: NonNegative,
    /// Length of the area along x, m.
    pub length_m: Positive,
    /// Width of the area along y, m.
    pub width_m: Positive,
    /// Target area concentration C (ice area / generation area).
    pub concentration: OpenFraction,
    /// Spacing of the lattice of generation points, m (paper §3.2 step 2).
    #[serde(default = "default_lattice_spacing")]
    pub lattice_spacing_m: Positive,
    /// Least clearance between two generated floes, m.
    #[serde(default = "default_min_gap")]
    pub min_gap_m: NonNegative,
}

fn default_sphere_spacing() -> Positive {
    Positive::new(1.0).expect("constant")
}

fn default_lattice_spacing() -> Positive {
    Positive::new(0.005).expect("constant")
}

fn default_min_gap() -> NonNegative {
    NonNegative::new(0.0).expect("constant")
}

/// One floe size class: a rectangle `length_m` x `width_m` drawn with `probability`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FloeClassSpec {
    /// Side along the floe's own x axis, m.
    pub length_m: Positive,
    /// Side along the floe's own y axis, m.
    pub width_m: Positive,
    /// Probability of the class (by count).
    pub probability: Probability,
}

/// Contact law and materials per pair type.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Normal (and matching tangential) stiffness model.
    #[serde(default)]
    pub model: ContactModel,
    /// Floe against floe.
    pub ice_ice: PairMaterial,
    /// Floe against the hull.
    pub ship_ice: PairMaterial,
    /// Floe against the tank walls and floor; the ice-ice values when absent.
    pub wall_ice: Option<PairMaterial>,
    /// Young's modulus of the hull, Pa; absent means a rigid hull.
    pub hull_youngs_modulus_pa: Option<Positive>,
    /// Poisson's ratio of the hull (used with `hull_youngs_modulus_pa`).
    #[serde(default = "default_hull_poisson")]
    pub hull_poisson_ratio: PoissonRatio,
}

fn default_hull_poisson() -> PoissonRatio {
    PoissonRatio::new(0.3).expect("constant")
}

/// The contact stiffness model.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactModel {
    /// Hertz normal and Mindlin tangential stiffness from E, nu, R* and the overlap.
    #[default]
    HertzMindlin,
    /// Constant normal and tangential spring stiffness.
    Linear {
        /// Normal stiffness K_n, N/m.
        normal_stiffness_n_per_m: Positive,
        /// Tangential stiffness K_t, N/m.
        tangential_stiffness_n_per_m: Positive,
    },
}

/// Friction and restitution of one pair type.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PairMaterial {
    /// Coulomb friction coefficient C_fs.
    pub friction: NonNegative,
    /// Normal coefficient of restitution.
    pub normal_restitution: Restitution,
    /// Tangential coefficient of restitution.
    pub tangential_restitution: Restitution,
}

/// How the ice resistance is measured: over the window from the moment the whole hull is
/// in the ice until the bow leaves it, or, with `target_ci95_fraction`, until the 95 %
/// interval has narrowed to that fraction of the mean (looked at every 0.1 s of the window,
/// once it spans `min_window_m`), or, with `bow_stretch_m`, while the bow sails a stretch of
/// the field fixed in advance (the speed ends at its end).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct Resistance {
    /// Stop a speed once the 95 % half-width of its ice resistance is at most this fraction
    /// of the mean; absent: sail until the bow leaves the ice.
    pub target_ci95_fraction: Option<OpenFraction>,
    /// The shortest window the rule may stop at, m sailed; absent: the ship's length.
    pub min_window_m: Option<Positive>,
    /// The window as the bow's tank x from and to, m: every speed averages over the same
    /// floes, and none stops on what its own resistance did (unlike the precision rule,
    /// which it excludes). The whole hull must be in the ice at its start, the bow in the
    /// ice at its end.
    pub bow_stretch_m: Option<[NonNegative; 2]>,
}

/// Time stepping.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct Time {
    /// A fixed DEM step, s; absent means the computed stable step. A step above the stable
    /// limit is refused.
    pub dt_s: Option<Positive>,
    /// Fraction of the critical step used for the automatic step.
    pub dt_safety_factor: OpenFraction,
    /// Simulated time per speed, s; absent means until the bow has left the ice area.
    pub duration_s: Option<Positive>,
    /// Interval of the fluid coupling, s: the fluid forces on the floes are evaluated this
    /// often and held over the DEM steps in between (as a CFD-DEM coupling holds them over
    /// the DEM sub-steps of a CFD step), and the ship's body steps this often.
    pub fluid_interval_s: Positive,
    /// Let floes that cannot touch anything during a coupling interval skip its DEM steps
    /// (moved once at its end; see docs/dem.md).
    pub coasting: bool,
    /// Freeze the floes that can no longer reach the hull (the ship's region of influence;
    /// see docs/dem.md): they stop and leave the step until a moving floe touches them.
    pub region_of_influence: bool,
}

impl Default for Time {
    fn default() -> Self {
        Time {
            dt_s: None,
            dt_safety_factor: OpenFraction::new(0.2).expect("constant"),
            duration_s: None,
            fluid_interval_s: Positive::new(1e-3).expect("constant"),
            coasting: true,
            region_of_influence: true,
        }
    }
}

/// What is written besides the summary.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Simulated seconds between VTK frames and top views.
    pub frame_interval_s: Positive,
    /// Write VTK frames (`.vtp` + `.pvd`).
    pub vtk: bool,
    /// Write PNG pictures.
    pub png: bool,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            frame_interval_s: Positive::new(1.0).expect("constant"),
            vtk: true,
            png: true,
        }
    }
}
