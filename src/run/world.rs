//! A scene made into its parts for one run: materials, the floe field as a [`FloeSim`] with
//! the floes at their floating equilibrium, the hull collider and the ship's body. The same
//! construction serves `packice run` and `packice bench --floes`. Every mapping from the
//! scene's description to the engine's types is here: the engine's modules (`dem`, `fluid`,
//! `hull`) do not import `scene`.

use crate::dem::contact_law::{DampingRule, Elastic, MaterialPair, StiffnessModel};
use crate::dem::floes::{FloeModel, FloeSim, FloeSimBuilder};
use crate::dem::hull_contact::MeshCollider;
use crate::dem::spheres::SphereInteractions;
use crate::dem::walls::Wall;
use crate::fluid::floe_forces::HydroCoefficients;
use crate::hull::{HullError, ParametricHull, ShipHull};
use crate::ice_field::IceField;
use crate::math::{GRAVITY_MPS2, Point3, Pose, Real, Rotation, Vector3};
use crate::scene::{self, ContactModel, LoadedScene, PairMaterial, Scene};
use crate::{Error, Result};

/// Builds (parametric) or reads and checks (STL, relative to the scene's folder) the hull a
/// scene names; `None` for a scene without a ship.
pub fn ship_hull(loaded: &LoadedScene) -> std::result::Result<Option<ShipHull>, HullError> {
    let Some(ship) = &loaded.scene.ship else {
        return Ok(None);
    };
    let hull = match &ship.hull {
        scene::Hull::Parametric { .. } => {
            ShipHull::parametric(parametric_hull(&ship.hull).expect("a parametric hull"))?
        }
        scene::Hull::Stl { path, draft_m } => {
            ShipHull::from_stl(&loaded.base_dir().join(path), draft_m.get())?
        }
    };
    Ok(Some(hull))
}

/// The parametric hull a scene's `[ship.hull]` describes (`None` for an STL hull).
pub fn parametric_hull(hull: &scene::Hull) -> Option<ParametricHull> {
    match hull {
        scene::Hull::Parametric {
            loa_m,
            lpp_m,
            beam_m,
            depth_m,
            draft_m,
            block_coefficient,
            midship_coefficient,
            stations,
        } => Some(ParametricHull {
            loa_m: loa_m.get(),
            lpp_m: lpp_m.get(),
            beam_m: beam_m.get(),
            depth_m: depth_m.get(),
            draft_m: draft_m.get(),
            block_coefficient: block_coefficient.get(),
            midship_coefficient: midship_coefficient.get(),
            stations: *stations,
        }),
        scene::Hull::Stl { .. } => None,
    }
}

/// The ice's elastic constants.
pub fn ice_elastic(s: &Scene) -> Elastic {
    Elastic {
        youngs_modulus_pa: s.ice.youngs_modulus_pa.get(),
        poisson_ratio: s.ice.poisson_ratio.get(),
    }
}

/// The hull's (rigid unless the scene gives a modulus) and the tank walls' (rigid).
pub fn hull_elastic(s: &Scene) -> Elastic {
    Elastic {
        youngs_modulus_pa: s
            .contact
            .hull_youngs_modulus_pa
            .map_or(Real::INFINITY, |e| e.get()),
        poisson_ratio: s.contact.hull_poisson_ratio.get(),
    }
}

/// The scene's stiffness model.
pub fn stiffness_model(s: &Scene) -> StiffnessModel {
    match &s.contact.model {
        ContactModel::HertzMindlin => StiffnessModel::HertzMindlin,
        ContactModel::Linear {
            normal_stiffness_n_per_m,
            tangential_stiffness_n_per_m,
        } => StiffnessModel::Linear {
            normal_n_per_m: normal_stiffness_n_per_m.get(),
            tangential_n_per_m: tangential_stiffness_n_per_m.get(),
        },
    }
}

/// The contact law of a pair type of the scene.
pub fn material_pair(s: &Scene, a: Elastic, b: Elastic, m: &PairMaterial) -> MaterialPair {
    MaterialPair::new(
        stiffness_model(s),
        a,
        b,
        m.friction.get(),
        m.normal_restitution.get(),
        m.tangential_restitution.get(),
        DampingRule::Calibrated,
    )
}

/// The scene's floe model.
pub fn floe_model(s: &Scene) -> FloeModel {
    match s.ice.floe_model {
        scene::FloeModel::Composite => FloeModel::Composite,
        scene::FloeModel::RoundedPlate => FloeModel::RoundedPlate,
    }
}

/// The water's drag and damping coefficients on the floes.
pub fn hydro_coefficients(s: &Scene) -> HydroCoefficients {
    let h = &s.ice.hydrodynamics;
    HydroCoefficients {
        form_drag: h.form_drag_coefficient.get(),
        skin_friction: h.skin_friction_coefficient.get(),
        vertical_drag: h.vertical_drag_coefficient.get(),
        heave_damping_ratio: h.heave_damping_ratio.get(),
        pressure_gradient: h.pressure_gradient,
        added_mass: h.added_mass,
    }
}

/// The floes of `field` at rest, with velocities from `velocity(k)`, between `walls`, with
/// the hull `hull` if any; time step 1 s until the caller sets it.
pub fn floe_sim(
    s: &Scene,
    field: &IceField,
    walls: Vec<Wall>,
    hull: Option<MeshCollider>,
    velocity: impl Fn(usize) -> Vector3,
) -> FloeSim {
    let h = field.spec.thickness_m;
    let z = field.spec.floating_centre_z_m();
    let mut b = FloeSimBuilder::new()
        .model(floe_model(s))
        .sphere_spacing(s.ice.composite_sphere_spacing.get());
    for (k, f) in field.floes.iter().enumerate() {
        let x = Vector3::new(f.rect.centre.x, f.rect.centre.y, z);
        let q = Rotation::from_axis_angle(&Vector3::z_axis(), f.rect.yaw);
        let size = Vector3::new(2.0 * f.rect.half_extents.x, 2.0 * f.rect.half_extents.y, h);
        b.floe(
            x,
            q,
            velocity(k),
            Vector3::zeros(),
            size,
            field.spec.ice_density_kg_m3,
        );
    }
    let ice = ice_elastic(s);
    let wall = s.contact.wall_ice.as_ref().unwrap_or(&s.contact.ice_ice);
    let interactions = SphereInteractions {
        sphere_sphere: material_pair(s, ice, ice, &s.contact.ice_ice),
        sphere_wall: material_pair(
            s,
            ice,
            Elastic {
                youngs_modulus_pa: Real::INFINITY,
                poisson_ratio: 0.3,
            },
            wall,
        ),
        walls,
        gravity: Vector3::zeros(),
    };
    b.build(
        interactions,
        Vector3::new(0.0, 0.0, -GRAVITY_MPS2),
        hull,
        0.1 * h,
        1.0,
    )
}

/// The tank's side and end walls (the water is deep: no floor for floating floes).
pub fn tank_walls(s: &Scene) -> Vec<Wall> {
    let (l, w) = (s.tank.length_m.get(), s.tank.width_m.get());
    let lo = Point3::new(0.0, -0.5 * w, -s.tank.water_depth_m.get());
    let hi = Point3::new(l, 0.5 * w, s.tank.air_height_m.get());
    let mut walls = Wall::open_box(lo, hi);
    walls.retain(|wall| wall.normal != Vector3::z());
    walls
}

/// The hull as a collider against the ice, at the identity pose until the run poses it.
pub fn hull_collider(s: &Scene, hull: &ShipHull) -> Result<MeshCollider> {
    let pair = material_pair(s, ice_elastic(s), hull_elastic(s), &s.contact.ship_ice);
    MeshCollider::new(&hull.mesh, Pose::identity(), pair).map_err(|e| Error::Setup(e.to_string()))
}

/// Stations of the parametric hull used for the potential flow's panels: about 1500 wetted
/// panels, which a dense solve handles in seconds (the contact mesh is finer).
pub const PANEL_STATIONS: usize = 30;

/// The hull mesh for the panel method: the parametric hull rebuilt with
/// [`PANEL_STATIONS`] stations, or the STL as it is.
pub fn panel_mesh(hull: &ShipHull) -> Result<crate::hull::HullMesh> {
    match &hull.parametric {
        Some(spec) => {
            let coarse = crate::hull::ParametricHull {
                stations: PANEL_STATIONS,
                ..spec.clone()
            };
            Ok(crate::hull::BulkerHull::build(&coarse)
                .map_err(|e| Error::Setup(e.to_string()))?
                .mesh)
        }
        None => Ok(hull.mesh.clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_default_water_coefficients_are_the_engine_defaults() {
        let mut s = crate::scene::load("quick").expect("the quick scene").scene;
        s.ice.hydrodynamics = Default::default();
        assert_eq!(hydro_coefficients(&s), HydroCoefficients::default());
    }
}
