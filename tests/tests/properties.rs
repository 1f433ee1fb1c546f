//! Property tests over random input: random valid worlds and parameters —
//! robots on top of each other, touching obstacles, at the world's edge,
//! extreme ξ, κ = 0, tiny and large dt — keep every state finite, every speed
//! within v_max and every robot inside the world; a session's link decodes
//! to itself; random bytes never make the link decoder panic. Failing cases
//! proptest finds are kept in `properties.proptest-regressions` and rerun first.

use formica_core::bitmap::{ClassMap, PixelClass, Placement, World};
use formica_core::config::{Config, PotentialKind, RobotKind, TrackingMode};
use formica_core::grid::ObstacleGrid;
use formica_core::session::Session;
use formica_core::sim::Simulation;
use formica_core::DVec2;
use proptest::prelude::*;

/// A world of `w` × `h` pixels of 0.1 m with a few obstacle blocks, the
/// leader and `robots` placed anywhere — on each other, in contact with a
/// wall, on the world's edge (robots are placed directly, not painted, so
/// nothing keeps them apart).
fn world(
    w: u32,
    h: u32,
    blocks: &[(u32, u32, u32)],
    leader: (f64, f64),
    robots: &[(f64, f64, bool)],
) -> World {
    let mut grid = ObstacleGrid::new(w, h, 0.1);
    for &(c, r, size) in blocks {
        for dr in 0..size {
            for dc in 0..size {
                if c + dc < w && r + dr < h {
                    grid.set(c + dc, r + dr, true);
                }
            }
        }
    }
    let size = grid.size();
    let at = |(x, y): (f64, f64)| DVec2::new(x * size.x, y * size.y);
    World {
        grid,
        leader: at(leader),
        robots: robots
            .iter()
            .map(|&(x, y, differential)| Placement {
                position: at((x, y)),
                kind: if differential {
                    RobotKind::Differential
                } else {
                    RobotKind::Holonomic
                },
                group: None,
                pixel: (0, 0),
            })
            .collect(),
    }
}

/// A value spread over many orders of magnitude, 0 included.
fn magnitude(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), (lo.ln()..hi.ln()).prop_map(f64::exp)]
}

prop_compose! {
    fn config()(
        kind in prop_oneof![Just(PotentialKind::Spring), Just(PotentialKind::Constant), Just(PotentialKind::Log)],
        xi in magnitude(1e-6, 1e6),
        xi_leader in magnitude(1e-6, 1e6),
        d0 in 0.1f64..8.0,
        span in 0.01f64..200.0,
        kappa in magnitude(1e-3, 1e3),
        dt in (1e-4f64).ln()..0.0,
        eta in magnitude(1e-3, 1e5),
        noise in magnitude(1e-3, 1e4),
        f_max in 0.01f64..1e4,
        v_max in 0.01f64..50.0,
        radius in 0.05f64..1.0,
        tracking in prop_oneof![Just(TrackingMode::Off), Just(TrackingMode::V1), Just(TrackingMode::V2), Just(TrackingMode::V3), Just(TrackingMode::Navigation)],
        break_links in any::<bool>(),
        seed in any::<u64>(),
        speed in 0.1f64..20.0,
    ) -> Config {
        let mut c = Config::default();
        c.potential.kind = kind;
        c.potential.vehicle.xi = xi;
        c.potential.leader.xi = xi_leader;
        for link in [&mut c.potential.vehicle, &mut c.potential.leader] {
            link.d0 = d0;
            link.d1 = d0 + span;
        }
        c.robot.kappa = kappa;
        c.dt = dt.exp();
        c.obstacles.eta = eta;
        c.noise.force = [-noise, noise];
        c.robot.f_max = f_max;
        c.robot.v_max = v_max;
        c.robot.radius = radius;
        c.tracking.mode = tracking;
        c.tracking.break_links = break_links;
        c.seed = seed;
        c.leader.speed = speed;
        c.leader.path = vec![[1.0, 1.0], [3.0, 2.0]];
        c
    }
}

/// Unit-square coordinates, with the edges and corners over-represented.
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0f64..=1.0]
}

/// Every robot and the leader finite and inside the world, every control
/// speed within v_max (and every step's fault count is reported, not hidden).
fn check(sim: &Simulation) -> Result<(), TestCaseError> {
    let size = sim.grid().size();
    let v_max = sim.config().robot.v_max;
    let leader = sim.leader().position;
    prop_assert!(leader.is_finite(), "leader at {leader}");
    prop_assert!(
        (0.0..=size.x).contains(&leader.x) && (0.0..=size.y).contains(&leader.y),
        "the leader at {leader}, outside the world of {size}"
    );
    for (i, r) in sim.robots().enumerate() {
        let c = r.body.center();
        let v = r.body.control_velocity();
        prop_assert!(
            c.is_finite() && v.is_finite(),
            "robot {i}: at {c}, velocity {v}"
        );
        prop_assert!(
            v.length() <= v_max * (1.0 + 1e-9),
            "robot {i}: speed {} over v_max {v_max}",
            v.length()
        );
        prop_assert!(
            (0.0..=size.x).contains(&c.x) && (0.0..=size.y).contains(&c.y),
            "robot {i} at {c}, outside the world of {size}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_worlds_and_parameters_stay_finite_slow_and_inside(
        config in config(),
        w in 20u32..80,
        h in 20u32..80,
        blocks in prop::collection::vec((0u32..80, 0u32..80, 1u32..12), 0..6),
        leader in (unit(), unit()),
        robots in prop::collection::vec((unit(), unit(), any::<bool>()), 0..10),
        stacked in 0usize..4,
        steps in 1u64..150,
    ) {
        let mut robots = robots;
        // Some robots exactly on top of the first one (or of the leader).
        let first = robots.first().map_or((leader.0, leader.1, false), |r| *r);
        robots.extend(std::iter::repeat_n(first, stacked));
        let mut sim = Simulation::new(&config, world(w, h, &blocks, leader, &robots)).expect("a valid world builds");
        for _ in 0..steps {
            sim.step();
        }
        check(&sim)?;
    }

    #[test]
    fn a_session_link_decodes_to_the_session(
        w in 8u32..60,
        h in 8u32..60,
        painted in prop::collection::vec((0u32..60, 0u32..60, 1u8..5), 0..40),
        drives in prop::collection::vec((0u64..40, -8.0f64..8.0, -8.0f64..8.0), 0..12),
        paints in prop::collection::vec((0u64..40, 0.0f64..60.0, 0.0f64..60.0, 0.0f64..6.0, any::<bool>()), 0..6),
        xi in 0.0f64..10.0,
        name in "\\PC{0,40}",
    ) {
        let mut map = ClassMap::new(w, h).expect("size");
        for &(c, r, code) in &painted {
            if c < w && r < h {
                map.set(c, r, PixelClass::from_code(code).unwrap_or(PixelClass::Free));
            }
        }
        let mut config = Config::default();
        config.name = name;
        let Ok(mut session) = Session::new(config, map) else {
            // Not every random map is a world (no leader, two leaders, a robot in a wall).
            return Ok(());
        };
        for step in 0..40u64 {
            for &(_, vx, vy) in drives.iter().filter(|x| x.0 == step) {
                session.drive(DVec2::new(vx, vy));
            }
            for &(_, col, row, radius, obstacle) in paints.iter().filter(|x| x.0 == step) {
                session.paint(col, row, radius, obstacle);
            }
            if step == 20 {
                let mut c = session.config().clone();
                c.potential.vehicle.xi = xi;
                session.set_config(c).expect("a valid change");
            }
            session.step().expect("steps");
        }
        let shared = session.shared();
        let link = formica_core::share::encode(&shared);
        let back = formica_core::share::decode(&link).expect("its own link decodes");
        prop_assert_eq!(&back, &shared);
        // And it replays to the same trajectory.
        let mut replay = Session::from_shared(back).expect("its own link opens");
        replay.run_steps(40).expect("replays");
        prop_assert_eq!(replay.hash(), session.hash());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn random_link_text_never_panics(text in "\\PC{0,200}") {
        let _ = formica_core::share::decode(&text);
    }

    #[test]
    fn random_link_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        // As sent: base64url of a version byte and anything after it.
        use base64::Engine as _;
        let mut with_version = vec![1u8];
        with_version.extend_from_slice(&bytes);
        let text = base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(&with_version);
        if let Ok(shared) = formica_core::share::decode(&text) {
            let _ = Session::from_shared(shared);
        }
    }
}
