//! The pair pass against the model: every backend gives the same bits, and
//! those bits are the f64 model's forces up to f32 rounding.

use alloc::vec::Vec;
use glam::DVec2;

use super::{accumulate, accumulate_baseline, Backend, PairLanes, PairParams};
use crate::base::config::{Config, HierarchyConfig, PotentialKind, RobotKind};
use crate::base::rng::Rng;
use crate::model::formation::{self, Topology};
use crate::model::tracklog::has_clearance;
use crate::world::bitmap::Placement;

struct Case {
    topology: Topology,
    params: PairParams,
    lanes: PairLanes,
    q: Vec<DVec2>,
    rep: Vec<DVec2>,
    breaking: bool,
}

/// `n` robots in a 30 m square, some coinciding, some in hierarchy groups, some feeling repulsion.
fn case(
    n: usize,
    kind: PotentialKind,
    bump: bool,
    hierarchy: bool,
    breaking: bool,
    seed: u64,
) -> Case {
    let mut rng = Rng::new(seed);
    let mut c = Config::default();
    c.potential.kind = kind;
    c.potential.bump_a_fraction = bump.then_some(0.6);
    c.potential.vehicle.d1 = 12.0;
    c.potential.vehicle.d0 = 3.0;
    c.potential.vehicle.xi = 0.7;
    if hierarchy {
        c.hierarchy = Some(HierarchyConfig {
            groups: alloc::vec!["#ff8000".into(), "#00ffff".into()],
            ..HierarchyConfig::default()
        });
    }
    let mut q: Vec<DVec2> = (0..n)
        .map(|_| DVec2::new(rng.uniform(0.0, 30.0), rng.uniform(0.0, 30.0)))
        .collect();
    q[n - 1] = q[0]; // two robots on top of each other
    let placements: Vec<Placement> = (0..n)
        .map(|i| Placement {
            position: q[i],
            kind: RobotKind::Holonomic,
            group: if hierarchy && i % 3 != 2 {
                Some(u8::from(i % 3 == 1))
            } else {
                None
            },
            pixel: (0, 0),
        })
        .collect();
    let topology = formation::build(&c, &placements).expect("groups painted");
    let rep: Vec<DVec2> = (0..n)
        .map(|i| {
            if i % 2 == 0 {
                DVec2::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0))
            } else {
                DVec2::ZERO
            }
        })
        .collect();
    let mut lanes = PairLanes::default();
    lanes.reset(&topology);
    #[expect(clippy::cast_possible_truncation, reason = "lanes are f32")]
    for i in 0..n {
        lanes.x[i] = q[i].x as f32;
        lanes.y[i] = q[i].y as f32;
        let len = rep[i].length();
        if breaking && len > 0.0 {
            lanes.rx[i] = (rep[i].x / len) as f32;
            lanes.ry[i] = (rep[i].y / len) as f32;
            lanes.judges[i] = 1.0;
        }
    }
    let params = PairParams::new(&topology, -0.3, breaking, DVec2::splat(1.0));
    Case {
        topology,
        params,
        lanes,
        q,
        rep,
        breaking,
    }
}

fn run(c: &Case, backend: Backend) -> (Vec<f32>, Vec<f32>) {
    let mut lanes = c.lanes.clone();
    accumulate(&mut lanes, &c.params, backend);
    let n = lanes.len();
    (lanes.fx[..n].to_vec(), lanes.fy[..n].to_vec())
}

/// The model's pair force on each robot, in f64, straight from `Potential::force`.
fn oracle(c: &Case) -> Vec<DVec2> {
    let n = c.q.len();
    (0..n)
        .map(|i| {
            let mut f = DVec2::ZERO;
            for j in 0..n {
                let Some(class) = c.topology.pair(i, j) else {
                    continue;
                };
                let d = c.q[i] - c.q[j];
                let len = d.length();
                let (q, dir) = if len < 1e-6 {
                    (1e-6, if i < j { DVec2::X } else { -DVec2::X })
                } else {
                    (len, d / len)
                };
                if len >= 1e-6 && c.breaking && !has_clearance(c.q[i], c.rep[i], c.q[j], -0.3) {
                    continue;
                }
                f -= c.topology.potential(class).force(q) * dir;
            }
            f
        })
        .collect()
}

fn all_cases() -> Vec<Case> {
    let mut out = Vec::new();
    let mut seed = 1;
    for kind in [
        PotentialKind::Spring,
        PotentialKind::Constant,
        PotentialKind::Log,
    ] {
        for bump in [false, true] {
            for (hierarchy, breaking) in [(false, false), (true, true), (false, true)] {
                // 37 robots: four full chunks and a ragged tail for most rows.
                out.push(case(37, kind, bump, hierarchy, breaking, seed));
                seed += 1;
            }
        }
    }
    out
}

#[test]
fn every_backend_gives_the_same_bits() {
    let backends = [
        Backend::Portable,
        Backend::Sse2,
        Backend::Avx,
        Backend::Simd128,
        Backend::Auto,
    ];
    for c in all_cases() {
        let reference = run(&c, Backend::Portable);
        for b in backends.into_iter().filter(|b| b.available()) {
            let (fx, fy) = run(&c, b);
            let same = fx
                .iter()
                .zip(&reference.0)
                .chain(fy.iter().zip(&reference.1))
                .all(|(a, r)| a.to_bits() == r.to_bits());
            assert!(same, "{b:?} differs from the portable lanes");
        }
    }
}

#[test]
fn the_kernel_computes_the_models_pair_forces() {
    for c in all_cases() {
        let (fx, fy) = run(&c, Backend::Auto);
        let mut base = c.lanes.clone();
        accumulate_baseline(&mut base, &c.params);
        for (i, want) in oracle(&c).iter().enumerate() {
            let got = DVec2::new(f64::from(fx[i]), f64::from(fy[i]));
            // f32 positions and sums: a relative error of a few 1e-6 of the largest term.
            let tol = 1e-4 * (1.0 + want.length());
            assert!(
                (got - *want).length() < tol,
                "robot {i}: kernel {got}, model {want}"
            );
            let b = DVec2::new(f64::from(base.fx[i]), f64::from(base.fy[i]));
            assert!(
                (b - *want).length() < tol,
                "robot {i}: baseline {b}, model {want}"
            );
        }
    }
}

#[test]
fn robots_in_different_pair_sets_do_not_interact() {
    let c = case(30, PotentialKind::Spring, false, true, false, 99);
    let (fx, _) = run(&c, Backend::Auto);
    let lone: Vec<usize> = (0..30)
        .filter(|&i| (0..30).all(|j| c.topology.pair(i, j).is_none()))
        .collect();
    for i in lone {
        assert_eq!(fx[i], 0.0, "robot {i} has no partner");
    }
    assert!(fx.iter().any(|f| *f != 0.0));
}

/// The grid pass finds the same pairs as the all-pairs pass (forces equal up
/// to the summation order), and its bits too agree across backends.
#[test]
fn the_grid_pass_matches_all_pairs() {
    for (kind, bump, hierarchy, breaking) in [
        (PotentialKind::Log, false, false, false),
        (PotentialKind::Spring, true, true, true),
        (PotentialKind::Constant, false, false, true),
    ] {
        let mut c = case(300, kind, bump, hierarchy, breaking, 5);
        let all = run(&c, Backend::Auto);
        c.params.neighbours = super::Neighbours::Grid;
        let grid = run(&c, Backend::Portable);
        for i in 0..300 {
            let (a, g) = (
                DVec2::new(f64::from(all.0[i]), f64::from(all.1[i])),
                DVec2::new(f64::from(grid.0[i]), f64::from(grid.1[i])),
            );
            assert!(
                (a - g).length() < 1e-4 * (1.0 + a.length()),
                "robot {i}: all pairs {a}, grid {g}"
            );
        }
        for b in [Backend::Sse2, Backend::Avx, Backend::Simd128]
            .into_iter()
            .filter(|b| b.available())
        {
            assert_eq!(run(&c, b), grid, "{b:?} on the grid");
        }
    }
}

#[test]
fn the_constant_shape_pulls_with_xi_right_past_d0_on_every_backend() {
    // Two robots just beyond and just inside d0: V_I2 has no dead band there.
    let mut c = case(2, PotentialKind::Constant, false, false, false, 5);
    let d0 = c.params.rows[0].d0;
    let xi = c.params.rows[0].xi;
    for (gap, sign) in [(d0 + 1e-3, 1.0f32), (d0 - 1e-3, -1.0)] {
        c.lanes.x[0] = 10.0;
        c.lanes.y[0] = 10.0;
        c.lanes.x[1] = 10.0 + gap;
        c.lanes.y[1] = 10.0;
        for backend in [Backend::Portable, Backend::Auto, Backend::Baseline] {
            let (fx, _) = run(&c, backend);
            // Robot 0 is pulled towards robot 1 (+x) beyond d0, pushed away inside.
            assert!(
                (fx[0] - sign * xi).abs() <= 1e-6 * xi,
                "{backend:?} at {gap}: {}",
                fx[0]
            );
        }
    }
}

#[test]
fn the_neighbour_searches_have_their_report_names() {
    // The bench reports and BENCHMARKS.md name the search by these.
    assert_eq!(super::Neighbours::AllPairs.name(), "all_pairs");
    assert_eq!(super::Neighbours::Grid.name(), "grid");
}

/// `Auto` stands for the fastest backend the machine has, and only the
/// backends built for it are available.
#[test]
fn auto_is_the_fastest_backend_available_here() {
    use super::Backend;
    for b in [Backend::Auto, Backend::Portable, Backend::Baseline] {
        assert!(b.available(), "{b:?} runs anywhere");
    }
    for b in [
        Backend::Portable,
        Backend::Sse2,
        Backend::Avx,
        Backend::Simd128,
        Backend::Baseline,
    ] {
        assert_eq!(b.resolve(), b, "only Auto resolves");
    }
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        let avx = std::is_x86_feature_detected!("avx");
        assert!(Backend::Sse2.available() && !Backend::Simd128.available());
        assert_eq!(Backend::Avx.available(), avx);
        let fastest = if avx { Backend::Avx } else { Backend::Sse2 };
        assert_eq!(Backend::Auto.resolve(), fastest);
    }
}

#[test]
fn lanes_count_their_robots_not_their_padding() {
    let empty = PairLanes::default();
    assert!(empty.is_empty());
    assert_eq!(empty.len(), 0);
    let c = case(3, PotentialKind::Spring, false, false, false, 7);
    assert!(!c.lanes.is_empty());
    assert_eq!(c.lanes.len(), 3);
    assert_eq!(c.lanes.x.len(), 3 + super::LANES, "padded");
}

/// The baseline is its own code, all pairs whatever the neighbour search:
/// it never sorts the lanes into cells, where the grid pass does.
#[test]
fn the_baseline_runs_apart_from_the_kernel() {
    let mut c = case(300, PotentialKind::Spring, false, false, false, 11);
    c.params.neighbours = super::Neighbours::Grid;
    for (backend, sorts) in [(Backend::Baseline, false), (Backend::Portable, true)] {
        let mut lanes = c.lanes.clone();
        accumulate(&mut lanes, &c.params, backend);
        assert_eq!(lanes.sorted.is_some(), sorts, "{backend:?}");
    }
}

/// The inspector's `pair_force` agrees with the pass at the edge of the
/// range: exactly d1 apart the link still holds (the kernel's `q ≤ d1`), and
/// a partner past the lanes is no partner.
#[test]
fn pair_force_holds_at_exactly_d1_and_refuses_robots_past_the_lanes() {
    let mut c = case(2, PotentialKind::Spring, false, false, false, 3);
    let d1 = c.params.rows[0].d1;
    assert_eq!(d1, 12.0);
    (c.lanes.x[0], c.lanes.y[0], c.lanes.x[1], c.lanes.y[1]) = (1.0, 2.0, 1.0 + d1, 2.0);
    let (fx, fy) = run(&c, Backend::Portable);
    assert!(fx[0] != 0.0, "the pass links them");
    let f = super::pair_force(&c.lanes, &c.params, 0, 1).expect("linked at d1");
    assert!(
        (f[0] - fx[0]).abs() < 1e-5 && (f[1] - fy[0]).abs() < 1e-5,
        "{f:?}"
    );
    c.lanes.x[1] = 1.0 + d1 * 1.001;
    assert_eq!(
        super::pair_force(&c.lanes, &c.params, 0, 1),
        None,
        "beyond d1"
    );
    for (i, j) in [(0, 2 + super::LANES), (2 + super::LANES, 0), (0, 2), (1, 1)] {
        assert_eq!(
            super::pair_force(&c.lanes, &c.params, i, j),
            None,
            "({i}, {j})"
        );
    }
}

/// Two robots exactly `MIN_DISTANCE` apart (in `f32`) are not coincident:
/// the push runs along the line between them, not along x. Robot 0 stands at
/// (dx, dy) = (0x1.0b122cp-20, 0x1.b07fbcp-24) m ≈ (9.949 × 10⁻⁷,
/// 1.007 × 10⁻⁷) from robot 1, whose distance `sqrtf(dx² + dy²)` rounds to
/// 10⁻⁶ exactly; under d0 the constant shape pushes it away by ξ = 0.7 N,
/// 0.7 · (dx, dy) / 10⁻⁶ ≈ (0.6964, 0.0705) N.
#[test]
fn pair_force_at_exactly_the_minimum_distance_pushes_along_the_pair() {
    let mut c = case(2, PotentialKind::Constant, false, false, false, 4);
    assert_eq!(c.params.rows[0].xi, 0.7);
    let (dx, dy) = (f32::from_bits(0x3585_8916), f32::from_bits(0x33d8_3fde));
    #[expect(clippy::cast_possible_truncation, reason = "the kernel's f32")]
    let min = crate::model::potential::MIN_DISTANCE as f32;
    assert_eq!(libm::sqrtf(dx * dx + dy * dy), min);
    (c.lanes.x[0], c.lanes.y[0], c.lanes.x[1], c.lanes.y[1]) = (dx, dy, 0.0, 0.0);
    let f = super::pair_force(&c.lanes, &c.params, 0, 1).expect("linked");
    assert!(
        (f[0] - 0.696_44).abs() < 1e-5 && (f[1] - 0.070_49).abs() < 1e-5,
        "{f:?}"
    );
}

/// V_I2 in `pair_force` as in the kernel: ±ξ either side of d0 and nothing
/// exactly at d0 (no dead band, no push at equilibrium).
#[test]
fn pair_force_of_the_constant_shape_is_zero_exactly_at_d0() {
    let mut c = case(2, PotentialKind::Constant, false, false, false, 4);
    let (d0, xi) = (c.params.rows[0].d0, c.params.rows[0].xi);
    assert_eq!((d0, xi), (3.0, 0.7));
    // Robot 1 lies along +x from robot 0: beyond d0 it pulls robot 0 that way.
    for (gap, want) in [(d0, 0.0), (d0 + 0.25, xi), (d0 - 0.25, -xi)] {
        (c.lanes.x[0], c.lanes.y[0], c.lanes.x[1], c.lanes.y[1]) = (1.0, 2.0, 1.0 + gap, 2.0);
        let f = super::pair_force(&c.lanes, &c.params, 0, 1).expect("linked");
        assert!(
            (f[0] - want).abs() < 1e-6 && f[1] == 0.0,
            "{gap} m apart: {f:?}"
        );
        let (fx, _) = run(&c, Backend::Portable);
        assert!(
            (fx[0] - want).abs() < 1e-6,
            "the kernel, {gap} m apart: {}",
            fx[0]
        );
    }
}

/// The scalar β is the kernel's polynomial: 1 up to a, ½ halfway to d1,
/// about 0 at d1, and within f32 rounding of the f64 bump between.
#[test]
fn the_scalar_bump_is_the_polynomial_bump() {
    let p = super::RowParams {
        xi: 1.0,
        d0: 1.0,
        d1: 6.0,
        bump_a: 4.0,
        inv_bump_width: 0.5,
    };
    assert_eq!(super::bump(&p, 3.0), 1.0);
    assert_eq!(super::bump(&p, 4.0), 1.0, "a itself is inside");
    assert_eq!(super::bump(&p, 5.0), 0.5, "t = ½: the sine's argument is 0");
    assert!(
        super::bump(&p, 6.0).abs() < 1e-6,
        "{}",
        super::bump(&p, 6.0)
    );
    for k in 0..=40 {
        let q = 4.0 + 2.0 * f64::from(k) / 40.0;
        let want = crate::model::potential::bump_of_t((6.0 - q) / 2.0);
        #[expect(clippy::cast_possible_truncation, reason = "test distances")]
        let got = f64::from(super::bump(&p, q as f32));
        assert!((got - want).abs() < 1e-6, "q {q}: {got} against {want}");
    }
}

/// `c`'s robots moved to a 200 m × 150 m field, so the 12 m grid has 13
/// cell rows: most spread out, a quarter in three tight clusters, none in
/// a gap of 30 m (empty rows), and a thin row of five by itself.
fn spread(c: &mut Case, seed: u64) {
    let mut rng = Rng::new(seed);
    let n = c.lanes.len();
    let clusters = [(20.0, 10.0), (150.0, 40.0), (90.0, 130.0)];
    for i in 0..n {
        let (x, y) = match i % 8 {
            0 | 1 => {
                let (cx, cy) = clusters[i % 3];
                (cx + rng.uniform(-2.0, 2.0), cy + rng.uniform(-2.0, 2.0))
            }
            _ if i < 5 => (rng.uniform(0.0, 200.0), 100.0),
            _ => {
                let y = rng.uniform(0.0, 120.0);
                (rng.uniform(0.0, 200.0), if y > 60.0 { y + 30.0 } else { y })
            }
        };
        #[expect(clippy::cast_possible_truncation, reason = "lanes are f32")]
        {
            c.lanes.x[i] = x as f32;
            c.lanes.y[i] = y as f32;
        }
    }
    c.params.neighbours = super::Neighbours::Grid;
    // The group-leader class reaches as far as the vehicles' (its own range
    // would make the cells as tall as the field).
    let vv = c.params.rows[0];
    c.params.rows[1] = super::RowParams {
        xi: 2.0 * vv.xi,
        ..vv
    };
}

/// Every split of the grid pass into bands — two bands to more bands than
/// rows allow, one after another or on every core — gives the whole pass's
/// bits, on every backend.
#[test]
fn splitting_the_grid_pass_into_bands_keeps_its_bits() {
    let mut seed = 40;
    for kind in [
        PotentialKind::Spring,
        PotentialKind::Constant,
        PotentialKind::Log,
    ] {
        for (bump, hierarchy, breaking) in [(false, false, false), (true, true, true)] {
            let mut c = case(700, kind, bump, hierarchy, breaking, seed);
            spread(&mut c, seed);
            seed += 1;
            for backend in [Backend::Portable, Backend::Auto] {
                let mut whole = c.lanes.clone();
                accumulate(&mut whole, &c.params, backend);
                assert!(
                    whole.cells.cell_rows() >= 12,
                    "the test's premise: {} rows",
                    whole.cells.cell_rows()
                );
                assert!(whole.fx.iter().filter(|f| **f != 0.0).count() > 600);
                for bands in [2, 3, 4, 5, 7, 12, 100] {
                    for parallel in [false, true] {
                        let mut split = c.lanes.clone();
                        let how = super::Split { bands, parallel };
                        super::accumulate_split(&mut split, &c.params, backend, how);
                        let planned = split.bands.len();
                        assert!(
                            planned >= 2 && planned <= bands.min(6),
                            "{bands} bands wanted, {planned} planned"
                        );
                        let n = whole.len();
                        let same = whole.fx[..n]
                            .iter()
                            .zip(&split.fx[..n])
                            .chain(whole.fy[..n].iter().zip(&split.fy[..n]))
                            .all(|(a, b)| a.to_bits() == b.to_bits());
                        assert!(
                            same,
                            "{kind:?} {backend:?}: {bands} bands, parallel {parallel}"
                        );
                    }
                }
            }
        }
    }
}
