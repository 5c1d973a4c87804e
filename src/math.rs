//! Numeric type and linear-algebra aliases used everywhere in packice.
//!
//! No other module names `f32` or `f64` for physical quantities: they use [`Real`], so that the
//! precision is fixed in one place (double precision: DEM contact overlaps are ~1e-6 of a floe
//! size, and time integration over 1e6 steps needs the extra digits).

/// Floating-point type of every physical quantity (SI units).
pub type Real = f64;

/// 2-D vector (horizontal plane, metres unless stated).
pub type Vector2 = nalgebra::Vector2<Real>;
/// 2-D point (horizontal plane).
pub type Point2 = nalgebra::Point2<Real>;
/// 3-D vector.
pub type Vector3 = nalgebra::Vector3<Real>;
/// 3-D point.
pub type Point3 = nalgebra::Point3<Real>;
/// 3x3 matrix (inertia tensors, rotations).
pub type Matrix3 = nalgebra::Matrix3<Real>;
/// Unit quaternion (body orientation).
pub type Rotation = nalgebra::UnitQuaternion<Real>;
/// Rigid pose: rotation then translation.
pub type Pose = nalgebra::Isometry3<Real>;

/// Standard gravity, m/s^2 (ITTC and ISO 80000-3 value).
pub const GRAVITY_MPS2: Real = 9.80665;
