//! The ship's region of influence (`time.region_of_influence`, `dem::influence`): floes
//! that can no longer reach the hull are frozen.
//! - driving a box through a field of resting floes: no frozen floe ever comes within the
//!   margin of the box's bounding box, floes are frozen behind it, and the force on the box
//!   and the floes' final positions are those of the run without freezing;
//! - a frozen floe struck by a moving one wakes, and the impact is the one of a floe asleep
//!   (the struck floe's state bit for bit as without freezing); the striker, slowed below
//!   half the ship's speed, is frozen in its turn.

mod common;
use common::*;

use packice::dem::bodies::BodySet;
use packice::dem::floes::{ExternalForces, FloeSim, FloeSimBuilder, SleepRule};
use packice::dem::hull_contact::MeshCollider;
use packice::dem::spheres::SphereInteractions;
use packice::dem::walls::Wall;
use packice::math::{Point3, Pose, Real, Rotation, Vector3};

const H: Real = 0.02;
const DT: Real = 2e-5;
/// The region's margin about the box, m.
const MARGIN: Real = 0.05;
/// The water's drag on the floes, per second.
const DRAG_PER_S: Real = 5.0;

/// A 0.3 m wide, 0.3 m long box hull at x0 moving along +x at `speed`.
fn box_hull(x0: Real, speed: Real) -> MeshCollider {
    let mesh = box_mesh(0.15, 0.15, &[0.0, 0.05, 0.1]);
    let start = Pose::from_parts(Vector3::new(x0, 0.0, 0.002).into(), Rotation::identity());
    let mut collider = MeshCollider::new(&mesh, start, pair(ICE, RIGID, 0.4)).unwrap();
    collider.velocity = Vector3::new(speed, 0.0, 0.0);
    collider
}

/// Floes of 0.1 x 0.1 x h at `centres` with velocities `v`, weightless in a tank's side and
/// end walls (no floor: a floe in a contact is left moving, and floating floes touch none;
/// the water is a linear drag), with the hull, sleeping on and the region if asked.
fn field(centres: &[(Real, Real)], v: &[Vector3], hull: MeshCollider, region: bool) -> FloeSim {
    let mut b = FloeSimBuilder::new();
    for (k, &(x, y)) in centres.iter().enumerate() {
        b.floe(
            Vector3::new(x, y, 0.5 * H),
            Rotation::identity(),
            v[k],
            Vector3::zeros(),
            Vector3::new(0.1, 0.1, H),
            917.0,
        );
    }
    let mut walls = Wall::open_box(Point3::new(-1.5, -1.0, -1.0), Point3::new(1.5, 1.0, 1.0));
    walls.retain(|w| w.normal.z == 0.0);
    let inter = SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.1),
        sphere_wall: pair(ICE, RIGID, 0.4),
        walls,
        gravity: Vector3::zeros(),
    };
    let mut sim = b.build(inter, Vector3::zeros(), Some(hull), 0.002, DT);
    sim.enable_sleeping(SleepRule {
        hull_margin_m: MARGIN,
        ..SleepRule::default()
    });
    if region {
        sim.enable_region(MARGIN);
    }
    sim
}

/// Water as a linear drag on each floe's velocity and spin, `rate` per second.
struct Drag(Real);

impl ExternalForces for Drag {
    fn add(&self, b: &BodySet, i: usize, _: Real, force: &mut Vector3, torque: &mut Vector3) {
        *force -= b.v[i] * (self.0 * b.mass[i]);
        *torque -= b.l[i] * self.0;
    }
}

/// Steps the sim with the hull moving on at its velocity in water of drag `drag` (per
/// second); `each` sees every step.
fn sail(sim: &mut FloeSim, steps: usize, drag: Real, mut each: impl FnMut(&FloeSim)) -> Vector3 {
    let mut mean_force = Vector3::zeros();
    for _ in 0..steps {
        let hull = sim.hull.as_mut().unwrap();
        hull.pose.translation.vector += hull.velocity * DT;
        sim.step_with(&Drag(drag)).unwrap();
        mean_force += sim.hull_forces.force / steps as Real;
        each(sim);
    }
    mean_force
}

/// An 8 x 6 field of floes at rest and a box driven through its middle at 1 m/s for 1.6 s,
/// from 0.3 m before the field to 1.3 m past its start; returns the final positions, the mean
/// force on the box, the floes ever frozen and the floe-steps integrated.
fn plough(region: bool) -> (Vec<Vector3>, Vector3, Vec<bool>, u64) {
    let mut centres = Vec::new();
    for i in 0..8 {
        for j in 0..6 {
            centres.push((-1.0 + 0.105 * i as Real, -0.2625 + 0.105 * j as Real));
        }
    }
    let v = vec![Vector3::zeros(); centres.len()];
    let mut sim = field(&centres, &v, box_hull(-1.35, 1.0), region);
    sim.sleep_all();
    let mut ever_frozen = vec![false; centres.len()];
    let force = sail(&mut sim, (1.6 / DT) as usize, DRAG_PER_S, |sim| {
        let hull = sim.hull.as_ref().unwrap();
        for (k, ever) in ever_frozen.iter_mut().enumerate() {
            if sim.is_frozen(k) {
                let reach = 0.5 * sim.size[k].norm();
                assert!(
                    !hull.near_box(&sim.bodies.x[k], reach + MARGIN),
                    "frozen floe {k} at {:?} came within the margin of the box at t = {}",
                    sim.bodies.x[k],
                    sim.time
                );
                assert!(!sim.is_awake(k), "frozen floe {k} is awake");
                *ever = true;
            }
        }
    });
    assert_eq!(
        sim.activity.frozen_near_hull, 0,
        "the hull's searches found frozen floes within its reach"
    );
    (
        sim.bodies.x.clone(),
        force,
        ever_frozen,
        sim.activity.awake_body_steps,
    )
}

#[test]
fn a_region_that_freezes_floes_the_hull_reaches_is_counted() {
    // A margin of -1 m freezes floes that the box is about to reach: its searches find them.
    let mut centres = Vec::new();
    for i in 0..4 {
        centres.push((-1.0 + 0.105 * i as Real, 0.0));
    }
    let v = vec![Vector3::zeros(); centres.len()];
    let mut sim = field(&centres, &v, box_hull(-1.35, 1.0), false);
    sim.enable_region(-1.0);
    sim.sleep_all();
    sail(&mut sim, (0.5 / DT) as usize, DRAG_PER_S, |_| {});
    assert!(sim.frozen_count() > 0, "no floe was frozen");
    let counted = sim.activity.frozen_near_hull;
    assert!(
        counted > 0,
        "frozen floes within the hull's reach were not counted"
    );
    // A restart keeps the count: it is the run's whole record, not the last stretch's.
    let mut resumed = field(&centres, &v, box_hull(-1.35, 1.0), false);
    resumed.restore_state(sim.save_state()).unwrap();
    assert_eq!(resumed.activity.frozen_near_hull, counted);
}

#[test]
fn frozen_floes_never_come_near_the_hull_and_change_nothing_it_feels() {
    let (x_all, f_all, none, work_all) = plough(false);
    let (x_region, f_region, frozen, work_region) = plough(true);
    let count = |f: &[bool]| f.iter().filter(|&&f| f).count();
    println!(
        "mean force on the box {:.5} N without the region, {:.5} N with it; \
         floe-steps {work_all} vs {work_region}; {} floes frozen",
        f_all.x,
        f_region.x,
        count(&frozen)
    );
    assert_eq!(count(&none), 0);
    assert!(
        count(&frozen) >= 10,
        "only {} floes were frozen",
        count(&frozen)
    );
    assert!(f_all.x < -0.1, "the box pushes floes: mean force {f_all:?}");
    assert!(
        ((f_region.x - f_all.x) / f_all.x).abs() < 0.02,
        "mean force on the box: {} without the region, {} with it",
        f_all.x,
        f_region.x
    );
    // The floes never frozen end where they would have.
    let max_dx = (0..x_all.len())
        .filter(|&k| !frozen[k])
        .map(|k| (x_all[k] - x_region[k]).norm())
        .fold(0.0, Real::max);
    println!("largest difference of a floe's final position, never frozen: {max_dx:.3e} m");
    assert!(max_dx < 5e-3, "floe positions differ by up to {max_dx} m");
    assert!(work_region < work_all);
}

/// Floe 0 rests 0.5 m behind a box sailing away at 0.3 m/s (asleep after 0.2 s); floe 1
/// drifts at it from the side at 0.4 m/s in still water without drag, reaching it at 0.3 s
/// (too fast to be frozen: the bound is twice its speed, above the ship's). Returns the
/// states at the end, whether floe 0 was frozen before the impact, whether it is awake after,
/// and whether floe 1 is frozen at the end.
fn strike(region: bool) -> (Vec<Vector3>, Vec<Vector3>, bool, bool, bool) {
    let centres = [(-0.6, 0.0), (-0.6, 0.22)];
    let v = [Vector3::zeros(), Vector3::new(0.0, -0.4, 0.0)];
    let mut sim = field(&centres, &v, box_hull(0.5, 0.3), region);
    let mut frozen_before = false;
    let mut awake_after = false;
    sail(&mut sim, (0.5 / DT) as usize, 0.0, |sim| {
        let touching = (sim.bodies.x[1].y - sim.bodies.x[0].y) < 0.1 + 1e-3;
        if !touching && sim.time < 0.29 {
            frozen_before |= sim.is_frozen(0);
        }
        if sim.time > 0.45 {
            awake_after = sim.is_awake(0) && !sim.is_frozen(0);
        }
    });
    let striker_frozen = sim.is_frozen(1);
    (
        sim.bodies.x.clone(),
        sim.bodies.v.clone(),
        frozen_before,
        awake_after,
        striker_frozen,
    )
}

#[test]
fn a_frozen_floe_wakes_when_struck_and_the_impact_is_unchanged() {
    let (x_off, v_off, frozen_off, _, _) = strike(false);
    let (x_on, v_on, frozen_on, awake_on, striker_frozen) = strike(true);
    assert!(!frozen_off);
    assert!(
        striker_frozen,
        "the striker, slowed to {:?} m/s, was not frozen",
        v_off[1]
    );
    assert_eq!(v_on[1], Vector3::zeros(), "a frozen floe is stopped");
    assert!(frozen_on, "the floe at rest behind the box was not frozen");
    assert!(awake_on, "the struck floe did not wake");
    println!("struck floe: {:?} m/s; striker {:?} m/s", v_on[0], v_on[1]);
    assert!(
        v_on[0].y < -0.1,
        "the struck floe moves away from the striker: {:?}",
        v_on[0]
    );
    assert_eq!(
        x_on[0], x_off[0],
        "struck floe's position with and without the region"
    );
    assert_eq!(
        v_on[0], v_off[0],
        "struck floe's velocity with and without the region"
    );
}

/// `ShipPath::of` on a box yawed by 30 degrees, sailing along +x: the stern plane is the
/// least x of its posed corners, and a turning box's slowest point sets the speed.
#[test]
fn the_path_is_the_posed_box_and_its_slowest_point() {
    use packice::dem::influence::ShipPath;
    let mut hull = box_hull(0.0, 1.0);
    let yaw = Rotation::from_axis_angle(&Vector3::z_axis(), 30f64.to_radians());
    hull.pose = Pose::from_parts(Vector3::new(2.0, 0.5, 0.002).into(), yaw);
    // The box's corners (x and y in +-0.15, z 0 to 0.1) posed: the least x.
    let stern = [-0.15, 0.15]
        .iter()
        .flat_map(|&x| [-0.15, 0.15].map(|y| (yaw * Vector3::new(x, y, 0.0)).x + 2.0))
        .fold(Real::INFINITY, Real::min);
    let path = ShipPath::of(&hull).expect("a moving hull");
    let (reach, margin) = (0.1, 0.05);
    let at = |x: Real| Vector3::new(x, 3.0, 0.0);
    assert!(path.out_of_reach(&at(stern - reach - margin - 1e-9), reach, 0.0, margin));
    assert!(!path.out_of_reach(&at(stern - reach - margin + 1e-9), reach, 0.0, margin));
    // Turning at 1 rad/s: the farthest corner (0.15, 0.15, 0.1) from the origin, 0.235 m
    // away, may move aft relative to it at 0.235 m/s, so a floe at 0.8 m/s may catch up.
    assert!(path.out_of_reach(&at(0.0), reach, 0.8, margin));
    hull.angular_velocity = Vector3::new(0.0, 0.0, 1.0);
    let turning = ShipPath::of(&hull).expect("still moving forward");
    assert!(!turning.out_of_reach(&at(0.0), reach, 0.8, margin));
    assert!(turning.out_of_reach(&at(0.0), reach, 0.7, margin));
    // Standing still or backing: no floe is out of reach.
    hull.velocity = Vector3::zeros();
    assert!(ShipPath::of(&hull).is_none());
}
