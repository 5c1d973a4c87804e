//! A closed triangle mesh of a hull, its checks (watertight, consistently oriented, no
//! degenerate triangles) and its conversion to parry's `TriMesh` for the contact code.

use std::collections::HashMap;

use crate::math::{Point3, Real, Vector3};

use super::HullError;

/// A triangle mesh: vertices and counter-clockwise (outward, right-hand rule) triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HullMesh {
    /// Vertex positions, m (body frame).
    pub vertices: Vec<Point3>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// Triangles whose area is below this fraction of the squared mesh size are degenerate.
pub const DEGENERATE_AREA_FRACTION: Real = 1e-14;

impl HullMesh {
    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Area vector (normal times area) of triangle `t`.
    pub fn area_vector(&self, t: usize) -> Vector3 {
        let [a, b, c] = self.corners(t);
        0.5 * (b - a).cross(&(c - a))
    }

    /// Enclosed volume, m^3 (positive when the triangles face outwards).
    pub fn signed_volume(&self) -> Real {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
            })
            .sum()
    }

    /// Total surface area, m^2.
    pub fn area(&self) -> Real {
        (0..self.triangles.len())
            .map(|t| self.area_vector(t).norm())
            .sum()
    }

    /// Smallest and largest coordinates.
    pub fn bounds(&self) -> (Point3, Point3) {
        let mut lo = Point3::from(Vector3::repeat(Real::INFINITY));
        let mut hi = Point3::from(Vector3::repeat(Real::NEG_INFINITY));
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }

    /// Reverses every triangle (turns inward normals outward).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Checks that the mesh is a closed, consistently oriented, outward-facing surface without
    /// degenerate triangles. `origin` names the mesh in the error (a file, or "parametric hull").
    pub fn check(&self, origin: &str) -> Result<(), HullError> {
        let defect = |what: String, example: String| HullError::Defect {
            origin: origin.to_owned(),
            what,
            example,
        };
        if self.triangles.is_empty() {
            return Err(defect("the mesh has no triangles".into(), String::new()));
        }
        let (lo, hi) = self.bounds();
        let size2 = (hi - lo).norm_squared();
        let mut degenerate = Vec::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            let repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
            if repeated || self.area_vector(t).norm() <= DEGENERATE_AREA_FRACTION * size2 {
                degenerate.push(t);
            }
        }
        if let Some(&t) = degenerate.first() {
            return Err(defect(
                format!("{} degenerate triangles (zero area)", degenerate.len()),
                self.describe_triangle(t),
            ));
        }
        // Directed edge -> triangles using it. In a closed, consistently oriented surface each
        // directed edge is used once and its reverse once.
        let mut directed: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                directed
                    .entry((tri[k], tri[(k + 1) % 3]))
                    .or_default()
                    .push(t);
            }
        }
        let mut open = Vec::new();
        let mut flipped = Vec::new();
        let mut non_manifold = Vec::new();
        for (&(a, b), users) in &directed {
            let reverse = directed.get(&(b, a)).map_or(0, Vec::len);
            let undirected = users.len() + reverse;
            if undirected == 1 {
                open.push((a, b, users[0]));
            } else if undirected > 2 {
                non_manifold.push((a.min(b), a.max(b), users[0]));
            } else if users.len() == 2 {
                flipped.push((a, b, users[1]));
            }
        }
        open.sort_unstable();
        flipped.sort_unstable();
        non_manifold.sort_unstable();
        non_manifold.dedup_by_key(|e| (e.0, e.1));
        if let Some(&(a, b, t)) = open.first() {
            return Err(defect(
                format!(
                    "the mesh is not watertight: {} open edges (edges used by one triangle only)",
                    open.len()
                ),
                format!(
                    "{}, {}",
                    self.describe_edge(a, b),
                    self.describe_triangle(t)
                ),
            ));
        }
        if let Some(&(a, b, t)) = non_manifold.first() {
            return Err(defect(
                format!(
                    "{} edges are shared by more than two triangles",
                    non_manifold.len()
                ),
                format!(
                    "{}, {}",
                    self.describe_edge(a, b),
                    self.describe_triangle(t)
                ),
            ));
        }
        if !flipped.is_empty() {
            // The flipped triangle is the one with the most wrongly shared edges.
            let mut wrong: HashMap<usize, usize> = HashMap::new();
            for &(a, b, _) in &flipped {
                for &t in &directed[&(a, b)] {
                    *wrong.entry(t).or_default() += 1;
                }
            }
            let t = wrong
                .iter()
                .max_by(|x, y| x.1.cmp(y.1).then(y.0.cmp(x.0)))
                .map(|(&t, _)| t)
                .expect("non-empty");
            let (a, b, _) = *flipped
                .iter()
                .find(|e| directed[&(e.0, e.1)].contains(&t))
                .expect("an edge of that triangle");
            return Err(defect(
                format!(
                    "the triangles are not consistently oriented: {} edges are traversed the same \
                     way by both their triangles (a flipped triangle)",
                    flipped.len()
                ),
                format!(
                    "{}, {}",
                    self.describe_edge(a, b),
                    self.describe_triangle(t)
                ),
            ));
        }
        let volume = self.signed_volume();
        if volume <= 0.0 {
            return Err(defect(
                format!("the triangles face inwards (enclosed volume {volume:.6e} m^3 < 0)"),
                String::new(),
            ));
        }
        Ok(())
    }

    fn describe_edge(&self, a: u32, b: u32) -> String {
        let (p, q) = (self.vertices[a as usize], self.vertices[b as usize]);
        format!(
            "e.g. the edge from ({:.6}, {:.6}, {:.6}) to ({:.6}, {:.6}, {:.6})",
            p.x, p.y, p.z, q.x, q.y, q.z
        )
    }

    fn describe_triangle(&self, t: usize) -> String {
        let [a, b, c] = self.corners(t);
        format!(
            "triangle {} (0-based) with corners ({:.6}, {:.6}, {:.6}), ({:.6}, {:.6}, {:.6}), \
             ({:.6}, {:.6}, {:.6})",
            t, a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z
        )
    }

    /// The mesh as parry's `TriMesh` (with its BVH), for contact queries.
    pub fn to_trimesh(&self) -> Result<parry3d_f64::shape::TriMesh, HullError> {
        let vertices = self
            .vertices
            .iter()
            .map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z))
            .collect();
        parry3d_f64::shape::TriMesh::new(vertices, self.triangles.clone())
            .map_err(|e| HullError::TriMesh(e.to_string()))
    }
}

/// Whether `b` has the vertices of `a` in the opposite cyclic order.
fn is_reverse(a: &[u32; 3], b: &[u32; 3]) -> bool {
    (0..3).any(|r| a[0] == b[r] && a[1] == b[(r + 2) % 3] && a[2] == b[(r + 1) % 3])
}

/// Builds a mesh from triangles given by corner positions, welding corners with bit-identical
/// coordinates into one vertex and dropping triangles that collapse to a line or point.
#[derive(Default)]
pub struct MeshBuilder {
    mesh: HullMesh,
    index: HashMap<[u64; 3], u32>,
}

impl MeshBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// The vertex index of `p`, adding it if new. `-0.0` and `0.0` are the same coordinate.
    pub fn vertex(&mut self, p: Point3) -> u32 {
        let key = [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ];
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.vertices.push(p);
            (self.mesh.vertices.len() - 1) as u32
        })
    }

    /// Adds triangle a-b-c (counter-clockwise seen from outside), unless two corners weld.
    pub fn triangle(&mut self, a: Point3, b: Point3, c: Point3) {
        let (ia, ib, ic) = (self.vertex(a), self.vertex(b), self.vertex(c));
        if ia != ib && ib != ic && ia != ic {
            self.mesh.triangles.push([ia, ib, ic]);
        }
    }

    /// Adds quad a-b-c-d (counter-clockwise seen from outside) as two triangles.
    pub fn quad(&mut self, a: Point3, b: Point3, c: Point3, d: Point3) {
        self.triangle(a, b, c);
        self.triangle(a, c, d);
    }

    /// The finished mesh. A triangle and its reverse over the same three vertices (where the
    /// two sides of a surface meet with zero thickness, such as a keel that rises to a stem)
    /// cancel and are both removed.
    pub fn finish(mut self) -> HullMesh {
        let mut by_vertices: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
        for (t, tri) in self.mesh.triangles.iter().enumerate() {
            let mut key = *tri;
            key.sort_unstable();
            by_vertices.entry(key).or_default().push(t);
        }
        let mut dropped = vec![false; self.mesh.triangles.len()];
        let mut groups: Vec<&Vec<usize>> = by_vertices.values().filter(|g| g.len() > 1).collect();
        groups.sort();
        for group in groups {
            for (n, &a) in group.iter().enumerate() {
                for &b in &group[n + 1..] {
                    if !dropped[a]
                        && !dropped[b]
                        && is_reverse(&self.mesh.triangles[a], &self.mesh.triangles[b])
                    {
                        dropped[a] = true;
                        dropped[b] = true;
                    }
                }
            }
        }
        let mut k = 0;
        self.mesh.triangles.retain(|_| {
            k += 1;
            !dropped[k - 1]
        });
        self.mesh
    }
}
