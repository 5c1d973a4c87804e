//! Materials and shapes shared by the physics tests.
#![allow(dead_code)]

use packice::dem::contact_law::{DampingRule, Elastic, MaterialPair, StiffnessModel};
use packice::hull::ParametricHull;
use packice::math::Real;

/// Model ice of the paper: E = 200 MPa, nu = 0.3.
pub const ICE: Elastic = Elastic {
    youngs_modulus_pa: 2e8,
    poisson_ratio: 0.3,
};

/// A rigid body (walls, hull).
pub const RIGID: Elastic = Elastic {
    youngs_modulus_pa: Real::INFINITY,
    poisson_ratio: 0.3,
};

/// Ice of modulus `e`, Poisson 0.3.
pub fn ice(e: Real) -> Elastic {
    Elastic {
        youngs_modulus_pa: e,
        poisson_ratio: 0.3,
    }
}

/// Hertz-Mindlin pair with friction `mu`, restitution 0.5 (calibrated).
pub fn pair(a: Elastic, b: Elastic, mu: Real) -> MaterialPair {
    MaterialPair::new(
        StiffnessModel::HertzMindlin,
        a,
        b,
        mu,
        0.5,
        0.5,
        DampingRule::Calibrated,
    )
}

/// The paper's bulker particulars (Tab. 1, model scale), Cb 0.85, Cm 0.99.
pub fn paper_hull(stations: usize) -> ParametricHull {
    ParametricHull {
        loa_m: 5.00,
        lpp_m: 4.82,
        beam_m: 0.72,
        depth_m: 0.45,
        draft_m: 0.28,
        block_coefficient: 0.85,
        midship_coefficient: 0.99,
        stations,
    }
}
