//! The contact law of the paper's Eq. 5-7, one implementation for every pair type
//! (sphere-sphere, sphere-wall, sphere-hull):
//!
//! F_n = K_n d_n - N_n v_n (repulsive only, no attraction),
//! F_t = -K_t d_t - N_t v_t, capped by Coulomb friction at C_fs |F_n|,
//!
//! with d_t the tangential spring's history (the tangential displacement accumulated over the
//! contact, kept in the contact plane). Stiffness and damping come from one of two models:
//!
//! - **Hertz-Mindlin** (default): K_n = 4/3 Y* sqrt(R* d_n), K_t = 8 G* sqrt(R* d_n), damping
//!   N = -2 sqrt(5/6) beta sqrt(S m*) with S_n = 2 Y* sqrt(R* d_n), S_t = K_t (the form of
//!   Tsuji et al. 1992 and LIGGGHTS' `hertz` model); 1/Y* = (1-nu1^2)/E1 + (1-nu2^2)/E2,
//!   1/G* = 2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2.
//! - **Linear spring-dashpot**: constant K_n, K_t; N = -2 beta sqrt(K m*).
//!
//! How beta follows from the restitution coefficient e ([`DampingRule`]): the textbook
//! beta = ln e / sqrt(ln^2 e + pi^2) is exact only for a linear oscillator whose force may turn
//! attractive. With the force kept repulsive, and for Hertz springs, the rebound is livelier
//! than e (e = 0.5 asked gives 0.55 with Hertz). packice's default therefore calibrates the
//! normal beta: it integrates the law's own normal impact once per material pair and solves for
//! the beta whose restitution is e (the restitution of both models is independent of speed,
//! mass and size, so one impact settles it). The LIGGGHTS-compatible rule (`Tsuji`) keeps the
//! textbook beta, for comparisons with LIGGGHTS. The tangential beta always uses the textbook
//! form with the tangential restitution.
//!
//! The law reads only a [`ContactGeometry`] and the relative velocity at the contact, and
//! writes a [`ContactForce`]; shapes never enter it.

use super::timestep::{hertz_contact_time, linear_contact_time};
use crate::math::{Real, Vector3};

/// Elastic constants of one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    /// Young's modulus, Pa (`Real::INFINITY` for a rigid body).
    pub youngs_modulus_pa: Real,
    /// Poisson's ratio.
    pub poisson_ratio: Real,
}

/// Stiffness model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StiffnessModel {
    /// Hertz normal, Mindlin tangential stiffness from the materials.
    HertzMindlin,
    /// Constant stiffnesses.
    Linear {
        /// K_n, N/m.
        normal_n_per_m: Real,
        /// K_t, N/m.
        tangential_n_per_m: Real,
    },
}

/// Everything the law needs to know about a pair type, precomputed (read through its
/// methods: the law's constant factors are derived from the others once, in
/// [`MaterialPair::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPair {
    /// Stiffness model.
    model: StiffnessModel,
    /// Effective Young's modulus Y*, Pa.
    y_star: Real,
    /// Effective shear modulus G*, Pa.
    g_star: Real,
    /// Coulomb friction coefficient C_fs.
    friction: Real,
    /// ln e / sqrt(ln^2 e + pi^2), normal (<= 0; 0 for e = 1).
    beta_n: Real,
    /// The same for the tangential restitution.
    beta_t: Real,
    /// Hertz-Mindlin's factors of a = sqrt(R* d_n) and sqrt(a m*) in K_n, N_n, K_t and N_t:
    /// 4/3 Y*, -2 sqrt(5/6) beta_n sqrt(2 Y*), 8 G*, -2 sqrt(5/6) beta_t sqrt(8 G*) (each
    /// taken in the order the expression is written, so the law is the same to the bit as
    /// when they are multiplied out at each contact).
    hertz_factors: [Real; 4],
}

/// How the normal damping follows from the normal restitution coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DampingRule {
    /// beta solved so that a normal impact rebounds with exactly e (the default).
    #[default]
    Calibrated,
    /// beta = ln e / sqrt(ln^2 e + pi^2), as LIGGGHTS' hertz model.
    Tsuji,
}

fn textbook_beta(restitution: Real) -> Real {
    let l = restitution.ln();
    l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

/// Restitution of a head-on normal impact under `pair`'s law with normal damping `beta`,
/// integrated with classical Runge-Kutta over about 4000 steps of the contact.
fn impact_restitution(pair: &MaterialPair, beta: Real) -> Real {
    let p = pair.with_beta_n(beta);
    let (r_star, m_star, v0) = (0.01, 1e-3, 1.0);
    let h = p.contact_time(m_star, r_star, v0) / 4000.0;
    // State: overlap d and its rate u (> 0 approaching).
    let force = |d: Real, u: Real| -> Real {
        if d <= 0.0 {
            return 0.0;
        }
        let [kn, gn, _, _] = p.coefficients(d, r_star, m_star);
        (kn * d + gn * u).max(0.0)
    };
    let (mut d, mut u) = (0.0, v0);
    for _ in 0..1_000_000 {
        let a = |d: Real, u: Real| -force(d, u) / m_star;
        let (k1d, k1u) = (u, a(d, u));
        let (k2d, k2u) = (u + 0.5 * h * k1u, a(d + 0.5 * h * k1d, u + 0.5 * h * k1u));
        let (k3d, k3u) = (u + 0.5 * h * k2u, a(d + 0.5 * h * k2d, u + 0.5 * h * k2u));
        let (k4d, k4u) = (u + h * k3u, a(d + h * k3d, u + h * k3u));
        d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        // Separated, or separating with no force left (the force cannot return: the elastic
        // part falls faster than the damping part as the overlap shrinks).
        if d <= 0.0 || (u < 0.0 && force(d, u) == 0.0) {
            break;
        }
    }
    -u / v0
}

/// The normal beta whose impact restitution is `e` (bisection; e(beta) falls with |beta|).
fn calibrated_beta(pair: &MaterialPair, e: Real) -> Real {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (-50.0, 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if impact_restitution(pair, mid) > e {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The effective mass m* = m_i m_j / (m_i + m_j) of two bodies of masses `mi` and `mj`, kg.
#[inline]
pub fn pair_mass(mi: Real, mj: Real) -> Real {
    mi * mj / (mi + mj)
}

/// The share of the effective mass `m_star` each of `contacts` contacts between the same two
/// bodies (or a body and a wall or the hull) damps with: m*/N. N contacts of one pair act in
/// parallel; with m*/N each, together they have the damping ratio, hence the restitution, of
/// one contact (a floe meeting another face-on with 5 sphere pairs would otherwise rebound
/// with 0.26 instead of 0.5).
#[inline]
pub fn mass_share(m_star: Real, contacts: usize) -> Real {
    m_star / contacts as Real
}

/// sqrt(5/6): the Hertz damping factor of Tsuji et al. (1992).
const SQRT_5_6: Real = 0.912_870_929_175_276_9;

impl MaterialPair {
    /// The pair of materials `a` and `b` with friction and restitution coefficients, the
    /// normal damping following `rule`.
    pub fn new(
        model: StiffnessModel,
        a: Elastic,
        b: Elastic,
        friction: Real,
        normal_restitution: Real,
        tangential_restitution: Real,
        rule: DampingRule,
    ) -> Self {
        let compliance = |m: &Elastic| (1.0 - m.poisson_ratio.powi(2)) / m.youngs_modulus_pa;
        let shear_compliance = |m: &Elastic| {
            2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus_pa
        };
        let pair = MaterialPair {
            model,
            y_star: 1.0 / (compliance(&a) + compliance(&b)),
            g_star: 1.0 / (shear_compliance(&a) + shear_compliance(&b)),
            friction,
            beta_n: 0.0,
            beta_t: textbook_beta(tangential_restitution),
            hertz_factors: [0.0; 4],
        }
        .with_beta_n(textbook_beta(normal_restitution));
        match rule {
            DampingRule::Calibrated => pair.with_beta_n(calibrated_beta(&pair, normal_restitution)),
            DampingRule::Tsuji => pair,
        }
    }

    /// This pair with normal damping `beta_n`, its factors derived again.
    fn with_beta_n(mut self, beta_n: Real) -> Self {
        self.beta_n = beta_n;
        self.hertz_factors = [
            4.0 / 3.0 * self.y_star,
            -2.0 * SQRT_5_6 * self.beta_n * (2.0 * self.y_star).sqrt(),
            8.0 * self.g_star,
            -2.0 * SQRT_5_6 * self.beta_t * (8.0 * self.g_star).sqrt(),
        ];
        self
    }

    /// The stiffness model.
    pub fn model(&self) -> StiffnessModel {
        self.model
    }

    /// Effective Young's modulus Y*, Pa.
    pub fn y_star(&self) -> Real {
        self.y_star
    }

    /// Effective shear modulus G*, Pa.
    pub fn g_star(&self) -> Real {
        self.g_star
    }

    /// Coulomb friction coefficient C_fs.
    pub fn friction(&self) -> Real {
        self.friction
    }

    /// The normal damping's beta (<= 0; 0 for e = 1): calibrated or textbook, as built.
    pub fn beta_n(&self) -> Real {
        self.beta_n
    }

    /// The tangential damping's beta, ln e_t / sqrt(ln^2 e_t + pi^2).
    pub fn beta_t(&self) -> Real {
        self.beta_t
    }

    /// Duration of a head-on impact at `speed_mps` of effective mass `m_star` (kg) and radius
    /// `r_star` (m) under this law's stiffness model, s (see [`hertz_contact_time`] and
    /// [`linear_contact_time`]).
    pub fn contact_time(&self, m_star: Real, r_star: Real, speed_mps: Real) -> Real {
        match self.model {
            StiffnessModel::HertzMindlin => {
                hertz_contact_time(m_star, r_star, self.y_star, speed_mps)
            }
            StiffnessModel::Linear { normal_n_per_m, .. } => {
                linear_contact_time(m_star, normal_n_per_m)
            }
        }
    }

    /// Restitution of a head-on impact under this law (computed, for reports and tests).
    pub fn normal_restitution(&self) -> Real {
        impact_restitution(self, self.beta_n)
    }

    /// Normal and tangential stiffness and damping at overlap `overlap` (m) for effective
    /// radius `r_star` (m) and mass `m_star` (kg): (K_n, N_n, K_t, N_t).
    pub fn coefficients(&self, overlap: Real, r_star: Real, m_star: Real) -> [Real; 4] {
        match self.model {
            StiffnessModel::HertzMindlin => {
                // S_n = 2 Y* a, K_t = 8 G* a with a = sqrt(R* d_n); sqrt(S m*) shares sqrt(a m*).
                let a = (r_star * overlap).sqrt();
                let root = (a * m_star).sqrt();
                let [kn, gn, kt, gt] = self.hertz_factors;
                [kn * a, gn * root, kt * a, gt * root]
            }
            StiffnessModel::Linear {
                normal_n_per_m,
                tangential_n_per_m,
            } => [
                normal_n_per_m,
                -2.0 * self.beta_n * (normal_n_per_m * m_star).sqrt(),
                tangential_n_per_m,
                -2.0 * self.beta_t * (tangential_n_per_m * m_star).sqrt(),
            ],
        }
    }
}

/// Where and how deeply two bodies touch, independently of their shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactGeometry {
    /// Unit normal pointing from the other body towards this one.
    pub normal: Vector3,
    /// Overlap d_n > 0, m.
    pub overlap: Real,
    /// Effective radius R*, m.
    pub r_star: Real,
    /// Effective mass m*, kg.
    pub m_star: Real,
}

/// The force of a contact on the first body and the updated tangential history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Total contact force on the body, N.
    pub force: Vector3,
    /// Magnitude of the normal force, N.
    pub normal_n: Real,
    /// Whether the contact slides (Coulomb cap active).
    pub sliding: bool,
    /// Where the power of the contact goes (for the energy audit).
    pub energy: ContactEnergy,
}

/// The energy split of one contact at one evaluation, from the law's own terms. With F the
/// force on this body and v the relative velocity the law sees, F . v = -dE/dt - damping -
/// friction + stiffening, E the stored elastic energy:
///
/// - normal: E_n = 8/15 Y* sqrt(R*) d^(5/2) (Hertz; 1/2 K_n d^2 linear), whose rate is
///   -K_n d v_n; the damping takes (K_n d - F_n) v_n, which is N_n v_n^2 while the force is
///   repulsive and the released elastic power K_n d v_n while it is cut at zero;
/// - tangential, sticking: E_t = 1/2 K_t |d_t|^2; the dashpot takes N_t |v_t|^2; as K_t grows
///   with the overlap (Hertz-Mindlin), the spring's energy changes at 1/2 dK_t/dt |d_t|^2
///   without work: the `stiffening` power, -K_t |d_t|^2 v_n / (4 d_n), a source (negative
///   while unloading);
/// - tangential, sliding: friction takes -F_t . v_slip, v_slip = v_t - (the spring's own
///   change in the step) / dt.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactEnergy {
    /// Power taken by the normal and tangential dashpots, W.
    pub damping_w: Real,
    /// Power taken by Coulomb sliding, W.
    pub friction_w: Real,
    /// Power put into the tangential spring by its stiffness' change, W.
    pub stiffening_w: Real,
    /// Elastic energy stored in the contact after the evaluation, J.
    pub stored_j: Real,
}

impl ContactEnergy {
    /// Adds `other` scaled by `weight`.
    #[inline]
    pub fn add(&mut self, other: &ContactEnergy, weight: Real) {
        self.damping_w += weight * other.damping_w;
        self.friction_w += weight * other.friction_w;
        self.stiffening_w += weight * other.stiffening_w;
        self.stored_j += weight * other.stored_j;
    }
}

/// Evaluates the law. `v_rel` is the velocity of this body relative to the other at the
/// contact point; `history` is the tangential spring displacement, updated in place by
/// `v_t dt` and kept in the contact plane (its length preserved when the plane turns).
#[inline]
pub fn contact_force(
    pair: &MaterialPair,
    g: &ContactGeometry,
    v_rel: Vector3,
    history: &mut Vector3,
    dt: Real,
) -> ContactForce {
    contact_force_with::<true>(pair, g, v_rel, history, dt)
}

/// [`contact_force`], with its energy split only when `ENERGY` (else
/// [`ContactEnergy::default`]): the force and the history are the same either way, to the
/// bit, since nothing of the split feeds back into them. Inlined into every caller's contact
/// loop: called, it passed and returned its operands through memory.
#[inline(always)]
pub fn contact_force_with<const ENERGY: bool>(
    pair: &MaterialPair,
    g: &ContactGeometry,
    v_rel: Vector3,
    history: &mut Vector3,
    dt: Real,
) -> ContactForce {
    let n = g.normal;
    let vn = v_rel.dot(&n);
    let vt = v_rel - n * vn;
    let [kn, gn, kt, gt] = pair.coefficients(g.overlap, g.r_star, g.m_star);
    let normal_n = (kn * g.overlap - gn * vn).max(0.0);

    // Rotate the history into the current contact plane, keeping its length (nothing to do
    // when it lies in the plane already, as against a flat wall).
    let mut h = *history;
    let off_plane = h.dot(&n);
    if off_plane != 0.0 {
        let old2 = h.norm_squared();
        h -= n * off_plane;
        let projected2 = h.norm_squared();
        if projected2 > 0.0 {
            h *= (old2 / projected2).sqrt();
        }
    }
    let h_before = h;
    h += vt * dt;
    let spring = -kt * h;
    let cap = pair.friction * normal_n;
    let (tangential, sliding) = if spring.norm_squared() > cap * cap {
        // Sliding: the spring is cut to the Coulomb limit (its damping does no work).
        let s = spring.norm();
        let f = spring * (cap / s);
        h = -f / kt;
        (f, true)
    } else {
        (spring - gt * vt, false)
    };
    *history = h;
    ContactForce {
        force: n * normal_n + tangential,
        normal_n,
        sliding,
        energy: if ENERGY {
            contact_energy(
                pair, g, kn, gt, kt, vn, normal_n, vt, h_before, h, tangential, sliding, dt,
            )
        } else {
            ContactEnergy::default()
        },
    }
}

/// The energy split of [`ContactEnergy`] for an evaluation of [`contact_force`]: `h_before`
/// and `h` the tangential spring before and after the step's update, `tangential` the
/// tangential force.
#[allow(clippy::too_many_arguments)]
#[inline]
fn contact_energy(
    pair: &MaterialPair,
    g: &ContactGeometry,
    kn: Real,
    gt: Real,
    kt: Real,
    vn: Real,
    normal_n: Real,
    vt: Vector3,
    h_before: Vector3,
    h: Vector3,
    tangential: Vector3,
    sliding: bool,
    dt: Real,
) -> ContactEnergy {
    let d = g.overlap;
    let (normal_stored, stiffening) = match pair.model {
        // K_n = 4/3 Y* sqrt(R* d): E_n = 2/5 K_n d^2; K_t ~ sqrt(d): dK_t/dd = K_t / (2 d).
        StiffnessModel::HertzMindlin => (0.4 * kn * d * d, -0.25 * kt * h.norm_squared() * vn / d),
        StiffnessModel::Linear { .. } => (0.5 * kn * d * d, 0.0),
    };
    let damping_n = (kn * d - normal_n) * vn;
    let (damping_t, friction) = if sliding {
        let slip = if dt > 0.0 {
            vt - (h - h_before) / dt
        } else {
            vt
        };
        (0.0, -tangential.dot(&slip))
    } else {
        (gt * vt.norm_squared(), 0.0)
    };
    ContactEnergy {
        damping_w: damping_n + damping_t,
        friction_w: friction,
        stiffening_w: stiffening,
        stored_j: normal_stored + 0.5 * kt * h.norm_squared(),
    }
}
