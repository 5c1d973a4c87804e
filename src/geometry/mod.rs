//! Shapes only: no physics. Each shape knows its own extent and its pairwise overlap tests.

pub mod rectangle;

pub use rectangle::{Aabb2, OrientedRect, Penetration};
