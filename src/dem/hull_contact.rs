//! Narrow phase between spheres and a triangle mesh (the ship's hull): the closest point of the
//! mesh to each sphere centre, found through parry's BVH, gives the contact geometry for the
//! one contact law. A sphere centre inside the mesh (a deep penetration) is pushed out along
//! the direction to the closest surface point. One contact per sphere, with its own
//! tangential history.

use parry3d_f64::math::Vector as PVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use rayon::prelude::*;

use super::contact_law::{ContactEnergy, ContactGeometry, MaterialPair, contact_force, mass_share};
use super::spheres::SphereSet;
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

    /// The mesh's bounding box in its own frame: least and largest corners, m.
    pub fn local_bounds(&self) -> (Vector3, Vector3) {
        (self.local_min, self.local_max)
    }

    /// Whether `c` is within `reach` of the mesh's bounding box.
    pub fn near_box(&self, c: &Vector3, reach: Real) -> bool {
        let local = self.pose.inverse_transform_point(&Point3::from(*c)).coords;
        (0..3)
            .all(|k| local[k] >= self.local_min[k] - reach && local[k] <= self.local_max[k] + reach)
    }

    /// The fastest speed of any point of the mesh's bounding box, m/s.
    pub fn max_point_speed(&self) -> Real {
        let r = self.local_min.norm().max(self.local_max.norm());
        self.velocity.norm() + self.angular_velocity.norm() * r
    }

    /// Whether `c` is within `reach` of the mesh's surface (or in its bounding box and inside
    /// it): one query for a whole floe before its spheres are tested.
    pub fn within(&self, c: &Vector3, reach: Real) -> bool {
        if !self.near_box(c, reach) {
            return false;
        }
        let local = self.pose.inverse_transform_point(&Point3::from(*c)).coords;
        let p = PVector::new(local.x, local.y, local.z);
        self.mesh
            .project_local_point_with_max_dist(p, false, reach)
            .is_some()
    }

    /// Contact of a sphere (centre `c`, radius `r`) with the mesh: the unit normal from the
    /// mesh towards the sphere, the overlap and the contact point, all in the world frame.
    /// Only a sphere that was `touching` in the last step can be deeper inside than `r` (a
    /// sphere moves less than its radius in a step), so only then is the full projection
    /// made when the surface is not within `r`.
    fn contact(&self, c: &Vector3, r: Real, touching: bool) -> Option<(Vector3, Real, Vector3)> {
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
                if !touching {
                    return None;
                }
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

/// The mesh's contact forces on the `candidates` spheres (indices, ascending), updating
/// `history` (a candidate out of contact has its history cleared; a sphere that touched the
/// mesh, listed in `were_touching` (ascending), must stay a candidate until it leaves it): the
/// total force on the mesh, its moment
/// about the mesh frame's origin, the number of contacts and the largest overlap, and the
/// force and torque on each sphere in contact. With `clumps` (the owning body of each
/// sphere, and each body's first sphere), the effective mass of each contact is shared among
/// the body's spheres touching the mesh, as for contacts between clumps (see
/// [`super::contact_law::mass_share`]).
pub fn add_mesh_forces(
    s: &SphereSet,
    history: &mut [Vector3],
    collider: &MeshCollider,
    dt: Real,
    candidates: &[u32],
    were_touching: &[u32],
    clumps: Option<(&[u32], &[usize])>,
) -> (MeshForces, Vec<SphereLoad>) {
    let origin = collider.pose.translation.vector;
    let (x, radius) = (&s.x, &s.radius);
    // Narrow phase first, so that each body's contacts can be counted.
    let contacts: Vec<(u32, (Vector3, Real, Vector3))> = candidates
        .par_iter()
        .with_min_len(CHUNK)
        .filter_map(|&i| {
            let k = i as usize;
            let touching = were_touching.binary_search(&i).is_ok();
            collider.contact(&x[k], radius[k], touching).map(|c| (i, c))
        })
        .collect();
    // Candidates out of contact lose their tangential history (both lists ascend).
    let mut next = contacts.iter().map(|c| c.0).peekable();
    for &i in candidates {
        if next.peek() == Some(&i) {
            next.next();
        } else {
            history[i as usize] = Vector3::zeros();
        }
    }
    // Contacts per body: the contacts are in ascending sphere order, so a body's are
    // consecutive.
    let mut share = vec![1u16; contacts.len()];
    if let Some((sphere_body, _)) = clumps {
        let mut start = 0;
        while start < contacts.len() {
            let body = sphere_body[contacts[start].0 as usize];
            let mut end = start + 1;
            while end < contacts.len() && sphere_body[contacts[end].0 as usize] == body {
                end += 1;
            }
            share[start..end].fill((end - start) as u16);
            start = end;
        }
    }
    let mut sum = MeshForces::default();
    let mut touched = Vec::with_capacity(contacts.len());
    for (&(i, (normal, overlap, point)), &n) in contacts.iter().zip(&share) {
        let k = i as usize;
        let lever = radius[k] - overlap;
        let v_mesh = collider.velocity + collider.angular_velocity.cross(&(point - origin));
        let v_rel = s.v[k] - (s.w[k] * lever).cross(&normal) - v_mesh;
        let g = ContactGeometry {
            normal,
            overlap,
            r_star: radius[k],
            m_star: mass_share(s.mass[k], n.into()),
        };
        let cf = contact_force(&collider.pair, &g, v_rel, &mut history[k], dt);
        touched.push(SphereLoad {
            sphere: i,
            force: cf.force,
            torque: (-normal * lever).cross(&cf.force),
        });
        sum.force -= cf.force;
        sum.moment -= (point - origin).cross(&cf.force);
        sum.ship_power_w += cf.force.dot(&v_mesh);
        sum.energy.add(&cf.energy, 1.0);
        sum.contacts += 1;
        sum.max_overlap_m = sum.max_overlap_m.max(overlap);
    }
    (sum, touched)
}

/// The force and torque (about its centre) of a contact on one sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereLoad {
    /// The sphere.
    pub sphere: u32,
    /// Force, N.
    pub force: Vector3,
    /// Torque about the sphere's centre, N m.
    pub torque: Vector3,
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
    /// Power the mesh delivers to the spheres (their contact forces dotted with the mesh's
    /// velocity at the contact points), W.
    pub ship_power_w: Real,
    /// The contacts' energy split.
    pub energy: ContactEnergy,
}
