//! Contact-model properties of the sander and the BTU on nominal and true bowls
//! (issue 4's cell tests).

use std::f64::consts::PI;

use arm::Pose;
use cell::btu::{BtuContact, BtuModel};
use cell::removal::{RemovalAccumulator, RemovalMap};
use cell::sander::{
    FrontRefinement, OrbitalMotion, PadModel, SanderContact, SanderModel, ToolState,
};
use cell::{BowlDimensions, BowlSurface, NominalBowl, TrueBowl, TrueBowlVariation, WoodProperties};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

/// Pad frame at `centre` with its z axis (towards the work) along `dir`.
fn pose(centre: Point3<f64>, dir: Vector3<f64>) -> Pose {
    let q = UnitQuaternion::rotation_between(&Vector3::z(), &dir)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
    Pose::from_parts(Translation3::from(centre.coords), q)
}

/// A bowl-frame surface sample's point and normal in the world.
fn to_world(bowl: &TrueBowl, s: &cell::SurfaceSample) -> (Point3<f64>, Vector3<f64>) {
    let t = bowl.world_from_bowl();
    (t.transform_point(&s.closest), t.transform_vector(&s.normal))
}

/// The nominal bowl made true by seed `seed` (default variation), its frame at `pose`.
fn true_bowl(seed: u64, pose: Pose) -> TrueBowl {
    TrueBowl::generate(
        BowlDimensions::NOMINAL,
        pose,
        &TrueBowlVariation::default(),
        seed,
    )
    .unwrap()
}

/// A pad of `rings` rings with 6 cells in the first (fronts split `refine`), the
/// reference, and the default pad, both with foam `foam` (N/mm³).
fn reference_and_default(
    foam: f64,
    rings: usize,
    refine: FrontRefinement,
) -> (SanderContact, SanderContact) {
    let pad = PadModel {
        foam_modulus: foam,
        ..PadModel::default()
    };
    let with = |pad| {
        SanderContact::new(SanderModel {
            pad,
            ..SanderModel::default()
        })
    };
    let fine = PadModel {
        rings,
        points_in_first_ring: 6,
        refine_fronts: refine,
        ..pad
    };
    (with(fine).unwrap(), with(pad).unwrap())
}

/// The world point of `bowl`'s surface nearest the bowl-frame point `at`, and the pad's
/// axis pressing into it, its normal tilted `tilt_deg` about world y.
fn pressing(bowl: &TrueBowl, at: Point3<f64>, tilt_deg: f64) -> (Point3<f64>, Vector3<f64>) {
    let (closest, normal) = to_world(bowl, &bowl.closest_point(&at));
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt_deg.to_radians());
    (closest, tilt * -normal)
}

fn flat_bowl(wood: WoodProperties) -> NominalBowl {
    // A wide flat so the whole pad rests on it.
    let d = BowlDimensions::new(370.0, 60.0, 340.0).unwrap();
    NominalBowl::new(d, Pose::identity())
        .unwrap()
        .with_wood(wood)
}

fn still() -> SanderModel {
    SanderModel {
        orbit: OrbitalMotion {
            speed_rpm: 0.0,
            orbit_diameter: 0.0,
            ..OrbitalMotion::default()
        },
        ..SanderModel::default()
    }
}

fn series(wood: &WoodProperties, pad: &PadModel) -> f64 {
    1.0 / (1.0 / pad.foam_modulus + 1.0 / wood.stiffness)
}

/// Penetration at which `f(δ)` reaches `target`, by bisection on [0, hi].
fn press_to(target: f64, hi: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    for _ in 0..80 {
        let m = 0.5 * (lo + hi);
        if f(m) < target { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

/// How far (mm) the pad of `c` must press along `dir` past `closest` (world) for a
/// normal force of 10 N at rest, searched from 20 mm clear to 10 mm in.
fn depth_for_10_n(
    c: &mut SanderContact,
    bowl: &TrueBowl,
    closest: Point3<f64>,
    dir: Vector3<f64>,
) -> f64 {
    press_to(10.0, 30.0, |d| {
        c.evaluate(
            bowl,
            &ToolState::at_rest(pose(closest + dir * (d - 20.0), dir), 0.0),
        )
        .normal_force
    }) - 20.0
}

/// Static contact equilibrium: pressing the flat pad with 10 N on flat wood gives the
/// penetration the series stiffness predicts, δ = F/(k_s·πR²), with no tangential force
/// or moment.
#[test]
fn static_contact_equilibrium() {
    let wood = WoodProperties::MEAN;
    let bowl = flat_bowl(wood);
    let mut c = SanderContact::new(still()).unwrap();
    let pad = c.model().pad;
    let area = PI * pad.radius * pad.radius;
    let down = -Vector3::z();
    let delta = press_to(10.0, 5.0, |d| {
        c.evaluate(
            &bowl,
            &ToolState::at_rest(pose(Point3::new(0.0, 0.0, -d), down), 0.0),
        )
        .force
        .z
    });
    let predicted = 10.0 / (series(&wood, &pad) * area);
    assert!(
        (delta - predicted).abs() < 1e-9 * predicted.max(1.0),
        "δ {delta} vs {predicted}"
    );
    let w = *c.wrench();
    assert!((w.force - Vector3::new(0.0, 0.0, 10.0)).norm() < 1e-6);
    assert!(
        w.tangential_force < 1e-12 && w.moment.norm() < 1e-6,
        "{w:?}"
    );
    assert!((w.contact_fraction - 1.0).abs() < 1e-12 && (w.contact_area - area).abs() < 1e-9);
    // Past the foam's thickness the backing plate stiffens the pad.
    let soft = c
        .evaluate(
            &bowl,
            &ToolState::at_rest(pose(Point3::new(0.0, 0.0, -9.0), down), 0.0),
        )
        .force
        .z;
    let hard = c
        .evaluate(
            &bowl,
            &ToolState::at_rest(pose(Point3::new(0.0, 0.0, -11.0), down), 0.0),
        )
        .force
        .z;
    assert!(hard - soft > 3.0 * (soft / 9.0) * 2.0);
}

/// Friction opposes sliding: a pressed pad dragged in any horizontal direction feels a
/// tangential force against its velocity, of magnitude (μ + β·v)·N.
#[test]
fn friction_opposes_sliding() {
    let wood = WoodProperties::MEAN;
    let bowl = flat_bowl(wood);
    let mut c = SanderContact::new(still()).unwrap();
    let pad = c.model().pad;
    for k in 0..12 {
        let a = k as f64 * 0.5;
        let v = Vector3::new(a.cos(), a.sin(), 0.0) * 50.0;
        let tool = ToolState {
            linear_velocity: v,
            ..ToolState::at_rest(pose(Point3::new(0.0, 0.0, -0.3), -Vector3::z()), 0.0)
        };
        let w = *c.evaluate(&bowl, &tool);
        let ft = Vector3::new(w.force.x, w.force.y, 0.0);
        assert!(ft.dot(&v) < 0.0);
        assert!((ft.normalize() + v.normalize()).norm() < 1e-9);
        let mu = wood.friction * 50.0 / (50.0f64.powi(2) + pad.stiction_velocity.powi(2)).sqrt()
            + pad.viscous_friction * 50.0;
        assert!((ft.norm() - mu * w.force.z).abs() < 1e-9 * w.force.z);
    }
}

/// The orbit's sliding makes the sander's tangential force ≈ μ·N, rotating at the orbit
/// rate, while the BTU rolls with ≈ 1 % of the load: at equal 10 N normal load the
/// sander's tangential disturbance is at least 5× the BTU's.
#[test]
fn sander_disturbance_exceeds_btu_fivefold() {
    let bowl = NominalBowl::new(BowlDimensions::NOMINAL, Pose::identity()).unwrap();
    let mut sander = SanderContact::new(SanderModel::default()).unwrap();
    let mut btu = BtuContact::new(BtuModel::default()).unwrap();
    let v = Vector3::new(20.0, 0.0, 0.0);
    let down = -Vector3::z();
    let at = |z: f64, t: f64| ToolState {
        linear_velocity: v,
        ..ToolState::at_rest(pose(Point3::new(0.0, 0.0, z), down), t)
    };
    let d_s = press_to(10.0, 5.0, |d| {
        sander.evaluate(&bowl, &at(-d, 0.0)).normal_force
    });
    let r = btu.model().ball_radius;
    let d_b = press_to(10.0, 20.0, |d| {
        btu.evaluate(&bowl, &at(r - d, 0.0)).normal_force
    });
    // Over one orbit period, 64 samples.
    let period = 60.0 / sander.model().orbit.speed_rpm;
    let (mut s_rms, mut b_rms, mut fx_sum) = (0.0, 0.0, 0.0);
    let mut directions = Vec::new();
    for i in 0..64 {
        let t = period * i as f64 / 64.0;
        let ws = *sander.evaluate(&bowl, &at(-d_s, t));
        let wb = *btu.evaluate(&bowl, &at(r - d_b, t));
        s_rms += ws.tangential_force.powi(2) / 64.0;
        b_rms += wb.tangential_force.powi(2) / 64.0;
        fx_sum += ws.force.x / 64.0;
        directions.push(ws.force.y.atan2(ws.force.x));
        assert!((ws.normal_force - 10.0).abs() < 0.5);
    }
    let (s_rms, b_rms) = (s_rms.sqrt(), b_rms.sqrt());
    assert!(s_rms > 0.5 * 10.0, "sander tangential {s_rms} N");
    assert!((b_rms - 0.1).abs() < 0.01, "BTU tangential {b_rms} N");
    assert!(s_rms >= 5.0 * b_rms, "sander {s_rms} vs BTU {b_rms}");
    // The friction force turns with the orbit (one full turn per period) and its mean
    // opposes the feed direction.
    let turns: f64 = directions
        .windows(2)
        .map(|w| (w[1] - w[0] + PI).rem_euclid(2.0 * PI) - PI)
        .sum::<f64>()
        / (2.0 * PI);
    assert!((turns.abs() - 63.0 / 64.0).abs() < 0.05, "turns {turns}");
    assert!(fx_sum < 0.0);
}

/// A tilted pad touching the curved wall is only partly in contact, and the default
/// sampling (4 rings, 32 cells, each taken over its area) gives the contact force within
/// 2.5 % of a 3456-cell reference at the thesis's 10 N, over a whole orbit, at seven
/// places from the flat's edge to high on the wall (edge contacts of 5–20° tilt), and
/// within 1.5 % on average over them; with the fitted 0.05 N/mm³ foam (a stiffer pad,
/// a narrower contact) within 4.5 % and 3 %.
#[test]
fn partial_contact_and_sampling_convergence() {
    let bowl = true_bowl(4, Pose::identity());
    for (foam, worst_bound, mean_bound) in [(0.01, 0.025, 0.015), (0.05, 0.045, 0.03)] {
        let (mut reference, mut coarse) =
            reference_and_default(foam, 24, FrontRefinement::Everywhere);
        assert_eq!(reference.sample_count(), 3456);
        assert_eq!(coarse.sample_count(), 32);
        let mut errors = Vec::new();
        for (x, z, tilt_deg) in [
            (120.0, 40.0, 10.0f64),
            (160.0, 100.0, 20.0),
            (60.0, 5.0, 5.0),
            (100.0, 20.0, 15.0),
            (140.0, 60.0, 5.0),
            (150.0, 80.0, 15.0),
            (80.0, 10.0, 10.0),
        ] {
            let (closest, dir) = pressing(&bowl, Point3::new(x, 0.0, z), tilt_deg);
            let depth = depth_for_10_n(&mut reference, &bowl, closest, dir);
            let mut worst: f64 = 0.0;
            for k in 0..16 {
                let t = k as f64 * 7.5e-3 / 16.0;
                let tool = ToolState::at_rest(pose(closest + dir * depth, dir), t);
                let c = *coarse.evaluate(&bowl, &tool);
                let r = *reference.evaluate(&bowl, &tool);
                assert!(
                    r.contact_fraction > 0.03 && r.contact_fraction < 0.5,
                    "fraction {}",
                    r.contact_fraction
                );
                worst = worst.max((c.force - r.force).norm() / r.force.norm());
            }
            eprintln!(
                "foam {foam}: at ({x}, {z}), tilt {tilt_deg}°: {:.2} %",
                100.0 * worst
            );
            assert!(
                worst < worst_bound,
                "foam {foam}: at ({x}, {z}), tilt {tilt_deg}°: default sampling off by {:.2} %",
                100.0 * worst
            );
            errors.push(worst);
        }
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        assert!(
            mean < mean_bound,
            "foam {foam}: mean error {:.2} %",
            100.0 * mean
        );
    }
}

/// A pad pressed on the rim's square corner (flat on the rim top across its inner edge,
/// and tilted 10° over it) gets the normal force within 8 % of a 13 824-cell reference
/// at every phase of an orbit (within 3 % on the orbit's mean), with both foams: the
/// cells by the corner are split where it crosses them. (Unsplit, or split once only
/// where partly pressed, the 32-cell pad was 10–32 % off here on the mean.)
#[test]
fn rim_corner_contact_is_resolved() {
    let bowl = true_bowl(4, Pose::identity());
    let rim = 0.5 * bowl.parts().dimensions.rim_diameter;
    let depth = bowl.parts().dimensions.depth;
    for foam in [0.01, 0.05] {
        let (mut reference, mut coarse) =
            reference_and_default(foam, 48, FrontRefinement::AtJunctions);
        for (over, tilt_deg) in [(8.0, 0.0f64), (4.0, 10.0)] {
            let (closest, dir) = pressing(&bowl, Point3::new(rim + over, 0.0, depth), tilt_deg);
            // The depth for 10 N from the coarse pad (cheap; the two are compared at
            // the same poses).
            let press = depth_for_10_n(&mut coarse, &bowl, closest, dir);
            let (mut worst, mut sums): (f64, (f64, f64)) = (0.0, (0.0, 0.0));
            for k in 0..16 {
                let t = k as f64 * 7.5e-3 / 16.0;
                let tool = ToolState::at_rest(pose(closest + dir * press, dir), t);
                let c = coarse.evaluate(&bowl, &tool).normal_force;
                let r = reference.evaluate(&bowl, &tool).normal_force;
                worst = worst.max((c - r).abs() / r);
                sums = (sums.0 + c, sums.1 + r);
            }
            let mean = (sums.0 - sums.1).abs() / sums.1;
            eprintln!(
                "foam {foam}: rim + {over} mm, tilt {tilt_deg}°: {:.2} % worst, {:.2} % on the mean",
                100.0 * worst,
                100.0 * mean
            );
            assert!(
                worst < 0.08 && mean < 0.03,
                "foam {foam}: rim + {over} mm, tilt {tilt_deg}°: normal force off by {:.2} % \
                 ({:.2} % on the orbit's mean)",
                100.0 * worst,
                100.0 * mean
            );
        }
    }
}

/// A closed Preston integral: constant pressure p and sliding speed v (fixed orbit,
/// tool at rest) over the pad area A for time T removes k·p·v·A·T, and the mean depth
/// under the pad is k·p·v·T — deposited step by step, and summed per pad sample by a
/// `RemovalAccumulator` flushed every 50 steps (as the simulator does), whose map
/// matches the step-by-step one within 4 % of the depth on average (each flush puts
/// two thirds of an orbit turn at the samples' centroids, against a kernel of about
/// the sample spacing, 13 mm for the 32-cell pad).
#[test]
fn preston_integral_is_reproduced() {
    let wood = WoodProperties::MEAN;
    let bowl = flat_bowl(wood);
    let mut c = SanderContact::new(SanderModel::default()).unwrap();
    let mut stepwise = RemovalMap::new(&bowl, 1.0).unwrap();
    let mut batched = stepwise.clone();
    let mut pending = RemovalAccumulator::new(&c);
    let pad = c.model().pad;
    let delta = 0.4;
    let p = series(&wood, &pad) * delta;
    let v = c.model().orbit.orbit_speed();
    let area = PI * pad.radius * pad.radius;
    let dt = 1e-4;
    let steps = 2000;
    for i in 0..steps {
        let tool = ToolState::at_rest(
            pose(Point3::new(0.0, 0.0, -delta), -Vector3::z()),
            i as f64 * dt,
        );
        c.evaluate(&bowl, &tool);
        for s in c.points() {
            assert!((s.pressure - p).abs() < 1e-12 && (s.slide_speed - v).abs() < 1e-9);
        }
        stepwise.deposit(&c, dt);
        pending.add(&c, dt);
        if i % 50 == 49 {
            pending.flush_into(&mut batched);
            assert!(pending.is_empty());
        }
    }
    let t = steps as f64 * dt;
    let volume = wood.preston * p * v * area * t;
    let depth = wood.preston * p * v * t;
    // Area-uniform probes under the pad's core (r < 25 mm).
    let probes = |map: &RemovalMap| -> Vec<f64> {
        let n = 4000;
        (0..n)
            .map(|i| {
                let r = 25.0 * ((i as f64 + 0.5) / n as f64).sqrt();
                let th = i as f64 * 2.399_963; // golden angle
                map.depth_at(r, th)
            })
            .collect()
    };
    for map in [&stepwise, &batched] {
        let stats = map.stats(0.0).unwrap();
        assert!(
            (stats.volume - volume).abs() < 1e-9 * volume,
            "{} vs {volume}",
            stats.volume
        );
        // Mean depth under the core: k·p·v·T. (Single cells ripple by ≈ ±10 % with the
        // pad's 32-cell sampling; the kernel conserves volume.)
        let d = probes(map);
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        assert!(
            (mean - depth).abs() < 0.05 * depth,
            "mean {mean} vs {depth}"
        );
        // Coverage, counting what is sanded deeper than a tenth of the mean depth (as a
        // run counts 1 µm): the pad's footprint widened by the orbit (1.14 times the
        // pad's area) and by the kernel's reach beyond the outer cells (1.30 in all
        // for the 32-cell pad).
        let covered = map.stats(0.1 * depth).unwrap().coverage * stats.surface_area / area;
        assert!(
            covered > 1.0 && covered < 1.4,
            "coverage {covered} pad areas"
        );
    }
    let (a, b) = (probes(&stepwise), probes(&batched));
    let diff = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64;
    assert!(diff < 0.04 * depth, "maps differ by {diff} against {depth}");
}

/// Determinism: equal seeds give bit-identical contact wrenches on the true bowl.
#[test]
fn contact_is_deterministic_for_equal_seeds() {
    let run = |seed| {
        let bowl = true_bowl(seed, Pose::translation(600.0, 0.0, 0.0));
        let mut c = SanderContact::new(SanderModel::default()).unwrap();
        let s = bowl.closest_point(&Point3::new(90.0, 20.0, 15.0));
        let dir = -bowl.world_from_bowl().transform_vector(&s.normal);
        let centre = bowl.world_from_bowl().transform_point(&s.closest) + dir * 1.0;
        (0..50)
            .map(|i| {
                c.evaluate(
                    &bowl,
                    &ToolState::at_rest(pose(centre, dir), i as f64 * 1e-4),
                )
                .force
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(9), run(9));
    assert_ne!(run(9), run(10));
}

/// The grain matters: sampled finer than the growth rings (1.6 mm cells on 2–5 mm
/// rings), the Preston coefficient under the pad spans the earlywood/latewood bands.
/// (The default pad's cells are wider than a ring and carry its average instead.)
#[test]
fn wood_bands_modulate_contact() {
    let bowl = true_bowl(21, Pose::identity());
    let fine = SanderModel {
        pad: PadModel {
            rings: 24,
            points_in_first_ring: 6,
            ..PadModel::default()
        },
        ..SanderModel::default()
    };
    let mut c = SanderContact::new(fine).unwrap();
    let (closest, normal) = to_world(&bowl, &bowl.closest_point(&Point3::new(100.0, 0.0, 30.0)));
    let dir = -normal;
    c.evaluate(
        &bowl,
        &ToolState::at_rest(pose(closest + dir * 1.0, dir), 0.0),
    );
    let ks: Vec<f64> = c
        .points()
        .iter()
        .filter(|p| p.pressure > 0.0)
        .map(|p| p.preston)
        .collect();
    let (lo, hi) = ks
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &k| (a.min(k), b.max(k)));
    assert!(
        hi / lo > 3.0,
        "Preston coefficient under the pad {lo}..{hi}"
    );
}

/// The true bowl answered by its refined (Newton-projected) closest point instead of the
/// one-evaluation query the contact model uses: the independent truth for the test below.
struct RefinedQuery<'a>(&'a TrueBowl);

impl BowlSurface for RefinedQuery<'_> {
    fn query(&self, p: &Point3<f64>) -> cell::SurfaceSample {
        self.0.closest_point(p)
    }
    fn wood_at(&self, p: &Point3<f64>) -> WoodProperties {
        self.0.wood_at(p)
    }
    fn wood_over(&self, p: &Point3<f64>, footprint: &cell::wood::Footprint) -> WoodProperties {
        self.0.wood_over(p, footprint)
    }
    fn world_from_bowl(&self) -> &Pose {
        self.0.world_from_bowl()
    }
    fn profile(&self) -> &cell::BowlProfile {
        self.0.profile()
    }
}

/// The contact wrench the simulator uses (the fast one-evaluation query, with its
/// shortcuts on the flat and for points surely out of reach) matches the wrench from the
/// refined closest-point query within 1 % of the normal force or 0.05 N, over the flat
/// bottom, the wall, tilted partial contacts and a pad straddling the rim, over an
/// orbit and several bowls; out of contact both are exactly zero. Straddling the rim
/// only the normal force is held to that, the force vector to 2 %: a pad cell on the
/// rim's square corner takes one face's normal or the other's, and the two queries may
/// choose differently for a sub-cell.
#[test]
fn fast_contact_matches_refined_query() {
    let mut fast = SanderContact::new(SanderModel::default()).unwrap();
    let mut exact = SanderContact::new(SanderModel::default()).unwrap();
    let mut worst: f64 = 0.0;
    for seed in [1, 4, 9] {
        let bowl = true_bowl(seed, Pose::translation(600.0, 0.0, 0.0));
        let refined = RefinedQuery(&bowl);
        let depth = bowl.parts().dimensions.depth;
        let rim = 0.5 * bowl.parts().dimensions.rim_diameter;
        // (bowl-frame surface point near, tilt about world y (deg), press (mm)).
        let cases = [
            (Point3::new(20.0, 0.0, 0.0), 0.0f64, 0.5),  // flat bottom
            (Point3::new(30.0, 10.0, 0.0), 3.0, 1.0),    // flat, pad over the wall's foot
            (Point3::new(120.0, 0.0, 40.0), 0.0, 0.6),   // wall, full face
            (Point3::new(-90.0, 60.0, 70.0), 0.0, 0.4),  // wall, elsewhere
            (Point3::new(120.0, 0.0, 40.0), 10.0, -4.0), // wall, tilted edge contact
            (Point3::new(60.0, 0.0, 5.0), 5.0, -1.0),    // lower wall, tilted
            (Point3::new(rim + 8.0, 0.0, depth), 0.0, 0.5), // straddling the rim
        ];
        for (i, (at, tilt_deg, press)) in cases.into_iter().enumerate() {
            let on_the_corner = i + 1 == cases.len();
            let (closest, dir) = pressing(&bowl, at, tilt_deg);
            for k in 0..8 {
                let t = k as f64 * 7.5e-3 / 8.0;
                let tool = ToolState {
                    linear_velocity: Vector3::new(3.0, -2.0, 1.0),
                    angular_velocity: Vector3::new(0.01, 0.02, -0.01),
                    ..ToolState::at_rest(pose(closest + dir * press, dir), t)
                };
                let f = *fast.evaluate(&bowl, &tool);
                let e = *exact.evaluate(&refined, &tool);
                assert!(
                    e.normal_force > 0.5,
                    "case {at:?} tilt {tilt_deg}: no contact"
                );
                let tol = 0.01 * e.normal_force + 0.05;
                let direction_tol = if on_the_corner {
                    0.02 * e.normal_force + 0.05
                } else {
                    tol
                };
                assert!(
                    (f.normal_force - e.normal_force).abs() <= tol
                        && (f.force - e.force).norm() <= direction_tol,
                    "case {at:?} tilt {tilt_deg} press {press}: fast {:?} vs refined {:?}",
                    f.force,
                    e.force
                );
                worst = worst.max((f.normal_force - e.normal_force).abs() / e.normal_force);
            }
            // Lifted clear of the surface: exactly no contact, on both.
            let off = ToolState::at_rest(pose(closest - dir * 20.0, dir), 0.0);
            assert_eq!(
                *fast.evaluate(&bowl, &off),
                cell::sander::ContactWrench::NONE,
                "case {at:?} lifted"
            );
            assert_eq!(
                *exact.evaluate(&refined, &off),
                cell::sander::ContactWrench::NONE
            );
            assert!(fast.points().iter().all(|p| p.pressure == 0.0));
        }
    }
    eprintln!(
        "worst relative normal-force difference {:.4} %",
        100.0 * worst
    );
}

/// Down the wall from z = 90 to 30 mm at 30 mm/s, the pad approaching from 40 mm off
/// the surface to 0.6 mm into it over the first 0.9 s, its tilt rocking between 15°
/// and 45° so the far side's samples come and go: the tool at time `t` (s).
fn down_the_wall(bowl: &TrueBowl, t: f64) -> ToolState {
    let z = 90.0 - 30.0 * t;
    let tilt_deg = 30.0 + 15.0 * (std::f64::consts::TAU * 0.7 * t).sin();
    let (closest, dir) = pressing(bowl, Point3::new(140.0, 0.0, z), tilt_deg);
    let press = (40.0 - 45.0 * t).max(-0.6);
    ToolState {
        linear_velocity: Vector3::new(0.0, 0.0, -30.0),
        ..ToolState::at_rest(pose(closest - dir * press, dir), t)
    }
}

/// An evaluation of a sander contact kept from step to step.
type Evaluation = fn(&mut SanderContact, &TrueBowl, &ToolState) -> cell::sander::ContactWrench;

/// Steps `evaluate` on one contact of `model` and the stand-alone `evaluate` on
/// another side by side, 0.5 ms apart, with the tool at `tool_at(bowl, t)` on the
/// seeded true bowl, asserting the same wrench and pad states bit for bit at every
/// step; returns the steps in contact.
fn matches_stand_alone(
    model: SanderModel,
    evaluate: Evaluation,
    seed: u64,
    steps: usize,
    tool_at: impl Fn(&TrueBowl, f64) -> ToolState,
) -> usize {
    let bowl = true_bowl(seed, Pose::translation(500.0, 0.0, 0.0));
    let mut kept = SanderContact::new(model).unwrap();
    let mut fresh = SanderContact::new(model).unwrap();
    let mut touching = 0;
    for k in 0..steps {
        let tool = tool_at(&bowl, k as f64 * 5e-4);
        let c = evaluate(&mut kept, &bowl, &tool);
        let f = *fresh.evaluate(&bowl, &tool);
        assert_eq!(c, f, "step {k}");
        assert_eq!(kept.points(), fresh.points(), "step {k}");
        touching += usize::from(f.normal_force > 0.0);
    }
    touching
}

/// [`matches_stand_alone`] for `evaluate_coherent` on the default sander.
fn coherent_matches_stand_alone(
    seed: u64,
    steps: usize,
    tool_at: impl Fn(&TrueBowl, f64) -> ToolState,
) -> usize {
    let coherent: Evaluation = |c, bowl, tool| *c.evaluate_coherent(bowl, tool);
    matches_stand_alone(SanderModel::default(), coherent, seed, steps, tool_at)
}

/// `evaluate_coherent` (which skips pad samples whose proven clearance still holds)
/// gives bit-for-bit the wrench and pad states of the stand-alone `evaluate`, step by
/// step along a pass that approaches the wall at the thesis's 30° and slides down it
/// with the orbit running ([`down_the_wall`]): skipping never drops a sample that
/// would touch.
#[test]
fn coherent_evaluation_equals_the_stand_alone_one() {
    let touching = coherent_matches_stand_alone(3, 4000, down_the_wall);
    assert!(
        touching > 2000,
        "the pass must be in contact most of the time"
    );
}

/// `evaluate_coherent` equals `evaluate` bit for bit also when the whole pad leaves and
/// re-enters reach: a pad bobbing 0.5–90 mm off the wall (its centre's quick-reject
/// clearance kept, and the samples' clearances) and back into contact, with the orbit
/// running. Checks that a kept clearance never skips an evaluation that touches.
#[test]
fn coherent_evaluation_equals_the_stand_alone_one_when_the_pad_leaves() {
    use std::f64::consts::TAU;
    // Off the wall by 45·(1 − cos) − 0.5 mm: from 0.5 mm pressed out to ≈ 90 mm, 1 Hz.
    let off = |t: f64| 45.0 * (1.0 - (TAU * t).cos()) - 0.5;
    let touching = coherent_matches_stand_alone(8, 6000, |bowl, t| {
        let (closest, dir) = pressing(bowl, Point3::new(140.0, 0.0, 60.0), 20.0);
        ToolState {
            linear_velocity: -dir * (45.0 * TAU * (TAU * t).sin()),
            ..ToolState::at_rest(pose(closest - dir * off(t), dir), t)
        }
    });
    let far = (0..6000).filter(|&k| off(k as f64 * 5e-4) > 45.0).count();
    assert!(
        touching > 300 && far > 2000,
        "touching {touching}, far {far}"
    );
}

/// Property: `evaluate_tracking` (pad samples queried through their surface patches)
/// agrees with the stand-alone `evaluate` along the pass [`down_the_wall`], rocking
/// tilt and orbit running:
/// at every step pressed by more than 1 N the normal force within 0.5 % and the
/// force vector within 0.5 % of its size (0.09 % and 0.14 % seen), and over the pass
/// the mean normal force within 0.01 % (0.002 % seen); both touch on the same steps.
#[test]
fn tracking_evaluation_agrees_with_the_stand_alone_one() {
    let bowl = true_bowl(3, Pose::translation(500.0, 0.0, 0.0));
    let mut tracking = SanderContact::new(SanderModel::default()).unwrap();
    let mut fresh = SanderContact::new(SanderModel::default()).unwrap();
    let (mut worst_normal, mut worst_force) = (0.0f64, 0.0f64);
    let (mut sum_tracking, mut sum_fresh, mut pressed) = (0.0, 0.0, 0);
    for k in 0..4000 {
        let tool = down_the_wall(&bowl, k as f64 * 5e-4);
        let a = *tracking.evaluate_tracking(&bowl, &tool);
        let b = *fresh.evaluate(&bowl, &tool);
        assert_eq!(a.normal_force > 0.0, b.normal_force > 0.0, "step {k}");
        if b.normal_force > 1.0 {
            pressed += 1;
            worst_normal = worst_normal.max((a.normal_force / b.normal_force - 1.0).abs());
            worst_force = worst_force.max((a.force - b.force).norm() / b.force.norm());
            sum_tracking += a.normal_force;
            sum_fresh += b.normal_force;
        }
    }
    let mean = (sum_tracking / sum_fresh - 1.0).abs();
    eprintln!(
        "{pressed} pressed steps: worst normal force {:.4} %, force {:.4} %, mean {:.5} %",
        100.0 * worst_normal,
        100.0 * worst_force,
        100.0 * mean
    );
    assert!(pressed > 2000, "{pressed}");
    assert!(
        worst_normal < 5e-3 && worst_force < 5e-3 && mean < 1e-4,
        "{worst_normal} {worst_force} {mean}"
    );
}

/// A spinning pad (`pad_spin_ratio ≠ 0`), whose samples would leave their patches
/// within a few steps, is evaluated by `evaluate_tracking` exactly as by the
/// stand-alone `evaluate`, bit for bit, along a pass pressed into the wall.
#[test]
fn tracking_a_spinning_pad_is_the_stand_alone_evaluation() {
    let mut model = SanderModel::default();
    model.orbit.pad_spin_ratio = 0.03;
    let tracking: Evaluation = |c, bowl, tool| *c.evaluate_tracking(bowl, tool);
    let touching = matches_stand_alone(model, tracking, 5, 1000, |bowl, t| {
        let (closest, normal) = to_world(
            bowl,
            &bowl.closest_point(&Point3::new(140.0, 0.0, 70.0 - 20.0 * t)),
        );
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 25f64.to_radians());
        let dir = tilt * -normal;
        ToolState {
            linear_velocity: Vector3::new(0.0, 0.0, -20.0),
            ..ToolState::at_rest(pose(closest + dir * 0.5, dir), t)
        }
    });
    assert!(touching > 900, "{touching}");
}

/// A pad that only spins (no orbit), pressed flat on a flat bottom and at rest: every
/// pressed point slides at `ω_s·r` (r its distance from the spindle axis, ω_s the spin
/// rate), the friction forces cancel by symmetry, and their moment about the axis
/// opposes the spin, for either sense of spin.
#[test]
fn a_spinning_pad_slides_at_its_spin_rate_times_radius() {
    let bowl = flat_bowl(WoodProperties::MEAN);
    for ratio in [0.5, -0.3] {
        let model = SanderModel {
            orbit: OrbitalMotion {
                orbit_diameter: 0.0,
                pad_spin_ratio: ratio,
                ..OrbitalMotion::default()
            },
            ..SanderModel::default()
        };
        let spin_rate = ratio * model.orbit.angular_rate();
        let mut c = SanderContact::new(model).unwrap();
        let w = *c.evaluate(
            &bowl,
            &ToolState::at_rest(pose(Point3::new(0.0, 0.0, -0.3), -Vector3::z()), 0.01),
        );
        let mut pressed = 0;
        for p in c.points().iter().filter(|p| p.pressure > 0.0) {
            let r = p.surface_point.coords.xy().norm();
            assert!(
                (p.slide_speed - spin_rate.abs() * r).abs() < 1e-9 * (1.0 + p.slide_speed),
                "r {r}: {} vs {}",
                p.slide_speed,
                spin_rate.abs() * r
            );
            pressed += 1;
        }
        assert_eq!(pressed, c.sample_count());
        assert!(w.force.xy().norm() < 1e-9 * w.tangential_force.max(1.0));
        // The pad's axis points down (−z); the spin's angular velocity is ω_s along it.
        let spin_axis_moment = w.moment.dot(&-Vector3::z()) * spin_rate.signum();
        assert!(spin_axis_moment < 0.0, "moment {:?}", w.moment);
    }
}
