//! What the generator is given and what it returns: the field's specification, in SI units,
//! and the generated floes.

use super::counts::FloeClass;
use super::report::GenerationReport;
use crate::geometry::{Aabb2, OrientedRect};
use crate::math::{Point2, Real};
use crate::scene::Scene;

/// What the generator needs, in SI units.
#[derive(Clone, Debug)]
pub struct FieldSpec {
    /// The generation area in the tank frame.
    pub area: Aabb2,
    /// Target concentration C.
    pub concentration: Real,
    /// Size classes.
    pub classes: Vec<FloeClass>,
    /// Spacing of the lattice of generation points, m.
    pub lattice_spacing_m: Real,
    /// Least clearance between floes, m.
    pub min_gap_m: Real,
    /// Floe thickness h, m.
    pub thickness_m: Real,
    /// Ice density, kg/m^3.
    pub ice_density_kg_m3: Real,
    /// Water density, kg/m^3.
    pub water_density_kg_m3: Real,
}

impl FieldSpec {
    /// The field a scene describes.
    pub fn from_scene(scene: &Scene) -> Self {
        let f = &scene.ice.field;
        let x0 = f.x_start_m.get();
        let half_w = 0.5 * f.width_m.get();
        FieldSpec {
            area: Aabb2::new(
                Point2::new(x0, -half_w),
                Point2::new(x0 + f.length_m.get(), half_w),
            ),
            concentration: f.concentration.get(),
            classes: scene
                .ice
                .classes
                .iter()
                .map(|c| FloeClass {
                    length_m: c.length_m.get(),
                    width_m: c.width_m.get(),
                    probability: c.probability.get(),
                })
                .collect(),
            lattice_spacing_m: f.lattice_spacing_m.get(),
            min_gap_m: f.min_gap_m.get(),
            thickness_m: scene.ice.thickness_m.get(),
            ice_density_kg_m3: scene.ice.density_kg_m3.get(),
            water_density_kg_m3: scene.water.density_kg_m3.get(),
        }
    }

    /// z of a floe's centre when it floats freely in calm water: h/2 - (rho_ice/rho_water) h.
    pub fn floating_centre_z_m(&self) -> Real {
        let draft = self.ice_density_kg_m3 / self.water_density_kg_m3 * self.thickness_m;
        0.5 * self.thickness_m - draft
    }

    /// The depth below the local free surface at which every flow model gives the water the
    /// floes feel: their floating centre's (a floe floats with the surface), m.
    pub fn water_sampling_depth_m(&self) -> Real {
        -self.floating_centre_z_m()
    }
}

/// One generated floe.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedFloe {
    /// Index in generation order (0-based).
    pub id: usize,
    /// Index of its size class in the scene's class list (0-based).
    pub class: usize,
    /// Its top view: centre (tank frame), half extents and yaw in [0, pi).
    pub rect: OrientedRect,
}

/// A generated field.
#[derive(Clone, Debug)]
pub struct IceField {
    /// The floes, by id.
    pub floes: Vec<GeneratedFloe>,
    /// What it was generated from.
    pub spec: FieldSpec,
    /// Counts, concentration and cost.
    pub report: GenerationReport,
}
