//! Narrow phase between spheres and a triangle mesh (the ship's hull): the closest point of the
//! mesh to each sphere centre, found through parry's BVH, gives the contact geometry for the
//! one contact law. A sphere centre inside the mesh (a deep penetration) is pushed out along
//! the direction to the closest surface point. One contact per sphere, with its own
//! tangential history.

use std::sync::atomic::Ordering;

use parry3d_f64::math::Vector as PVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use rayon::prelude::*;

use super::contact_law::{ContactGeometry, MaterialPair, contact_force};
use super::spheres::{SleepMask, SphereSet};
use crate::hull::{HullError, HullMesh};
use crate::math::{Point3, Pose, Real, Vector3};

/// Spheres handled per parallel task (a fixed size, so that sums do not depend on threads).
const CHUNK: usize = 512;

/// A rigid triangle mesh in motion.
pub struct MeshCollider {
    /// The mesh with its BVH, in its own frame.
    pub mesh: TriMesh,
    /// Its pose in the world.
    pub pose: Pose,
    /// Velocity of the frame origin, m/s.
    pub velocity: Vector3,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3,
    /// Contact material against the spheres.
    pub pair: MaterialPair,
    /// Bounds of the mesh in its own frame.
    local_min: Vector3,
    local_max: Vector3,
}

impl MeshCollider {
    /// A collider from a closed, outward-oriented mesh.
    pub fn new(mesh: &HullMesh, pose: Pose, pair: MaterialPair) -> Result<Self, HullError> {
        let vertices = mesh
            .vertices
            .iter()
            .map(|p| PVector::new(p.x, p.y, p.z))
            .collect();
        let trimesh = TriMesh::with_flags(vertices, mesh.triangles.clone(), TriMeshFlags::ORIENTED)
            .map_err(|e| HullError::TriMesh(e.to_string()))?;
        let (lo, hi) = mesh.bounds();
        Ok(MeshCollider {
            mesh: trimesh,
            pose,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            pair,
            local_min: lo.coords,
            local_max: hi.coords,
        })
    }

    /// Whether `c` is within `reach` of the mesh's bounding box.
    pub fn near_box(&self, c: &Vector3, reach: Real) -> bool {
        let local = self.pose.inverse_transform_point(&Point3::from(*c)).coords;
        (0..3)
            .all(|k| local[k] >= self.local_min[k] - reach && local[k] <= self.local_max[k] + reach)
    }

    /// Contact of a sphere (centre `c`, radius `r`) with the mesh: the unit normal from the
    /// mesh towards the sphere, the overlap and the contact point, all in the world frame.
    fn contact(&self, c: &Vector3, r: Real) -> Option<(Vector3, Real, Vector3)> {
        let local = self.pose.inverse_transform_point(&Point3::from(*c)).coords;
        let outside_box =
            (0..3).any(|k| local[k] < self.local_min[k] - r || local[k] > self.local_max[k] + r);
        if outside_box {
            return None;
        }
        let p = PVector::new(local.x, local.y, local.z);
        let proj = self
            .mesh
            .project_local_point_with_max_dist(p, false, r)
            .or_else(|| {
                // Deep inside: the closest surface point may be farther than r.
                let proj = self.mesh.project_local_point(p, false);
                proj.is_inside.then_some(proj)
            })?;
        let q = Vector3::new(proj.point.x, proj.point.y, proj.point.z);
        let d = local - q;
        let dist = d.norm();
        let (normal_local, overlap) = if proj.is_inside {
            (-d / dist.max(Real::MIN_POSITIVE), r + dist)
        } else {
            if dist >= r || dist == 0.0 {
                return None;
            }
            (d / dist, r - dist)
        };
        let normal = self.pose.rotation * normal_local;
        let point = self.pose * Point3::from(q);
        Some((normal, overlap, point.coords))
    }
}

/// Adds the mesh's contact forces to every sphere's force and torque (updating `history`),
/// and returns the total force on the mesh, its moment about the mesh frame's origin, the
/// number of contacts and the largest overlap. With `sleeping`, inactive spheres get no force
/// but are marked woken when they come within `margin` (m) of the mesh's bounding box. With
/// `clumps` (the owning body of each sphere, and each body's first sphere), the effective
/// mass of each contact is shared among the body's spheres touching the mesh, as for contacts
/// between clumps (see [`super::spheres::ContactShares`]).
pub fn add_mesh_forces(
    s: &mut SphereSet,
    history: &mut [Vector3],
    collider: &MeshCollider,
    dt: Real,
    sleeping: Option<(&SleepMask, Real)>,
    clumps: Option<(&[u32], &[usize])>,
) -> MeshForces {
    let origin = collider.pose.translation.vector;
    let (x, radius) = (&s.x, &s.radius);
    // Narrow phase first, so that each body's contacts can be counted.
    let contacts: Vec<Option<(Vector3, Real, Vector3)>> = (0..s.len())
        .into_par_iter()
        .map(|i| {
            if let Some((mask, margin)) = sleeping
                && !mask.active[i]
            {
                if collider.near_box(&x[i], radius[i] + margin) {
                    mask.woken[i].store(true, Ordering::Relaxed);
                }
                return None;
            }
            collider.contact(&x[i], radius[i])
        })
        .collect();
    let share: Vec<u16> = match clumps {
        Some((sphere_body, body_spheres)) => {
            let per_body: Vec<u16> = (0..body_spheres.len() - 1)
                .into_par_iter()
                .map(|b| {
                    contacts[body_spheres[b]..body_spheres[b + 1]]
                        .iter()
                        .filter(|c| c.is_some())
                        .count()
                        .max(1) as u16
                })
                .collect();
            sphere_body.iter().map(|&b| per_body[b as usize]).collect()
        }
        None => vec![1; s.len()],
    };
    let (v, w, mass) = (&s.v, &s.w, &s.mass);
    let partial: Vec<MeshForces> = s
        .f
        .par_chunks_mut(CHUNK)
        .zip(s.t.par_chunks_mut(CHUNK))
        .zip(history.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((f, t), h))| {
            let mut sum = MeshForces::default();
            for k in 0..f.len() {
                let i = c * CHUNK + k;
                let Some((normal, overlap, point)) = contacts[i] else {
                    if h[k] != Vector3::zeros() {
                        h[k] = Vector3::zeros();
                    }
                    continue;
                };
                let lever = radius[i] - overlap;
                let v_mesh = collider.velocity + collider.angular_velocity.cross(&(point - origin));
                let v_rel = v[i] - (w[i] * lever).cross(&normal) - v_mesh;
                let g = ContactGeometry {
                    normal,
                    overlap,
                    r_star: radius[i],
                    m_star: mass[i] / share[i] as Real,
                };
                let cf = contact_force(&collider.pair, &g, v_rel, &mut h[k], dt);
                f[k] += cf.force;
                t[k] += (-normal * lever).cross(&cf.force);
                sum.force -= cf.force;
                sum.moment -= (point - origin).cross(&cf.force);
                sum.contacts += 1;
                sum.max_overlap_m = sum.max_overlap_m.max(overlap);
            }
            sum
        })
        .collect();
    partial
        .into_iter()
        .fold(MeshForces::default(), |a, b| MeshForces {
            force: a.force + b.force,
            moment: a.moment + b.moment,
            contacts: a.contacts + b.contacts,
            max_overlap_m: a.max_overlap_m.max(b.max_overlap_m),
        })
}

/// What the spheres do to a mesh in one force stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshForces {
    /// Total force on the mesh, N.
    pub force: Vector3,
    /// Its moment about the mesh frame's origin, N m.
    pub moment: Vector3,
    /// Sphere-mesh contacts.
    pub contacts: usize,
    /// Largest overlap, m.
    pub max_overlap_m: Real,
}
