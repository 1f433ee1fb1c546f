//! Criterion benches of the step's hot passes, each beside a straightforward
//! baseline measured in the same run (`cargo bench -p formica-core`):
//! the pair kernel against the scalar ordered-pair loop, the neighbour grid
//! against all pairs, the sensor pass with its precomputed tiles against
//! casting every ray, and one whole step with the kernel against the baseline.
#![allow(missing_docs, clippy::expect_used, clippy::unwrap_used)] // a bench binary

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use formica_core::pairs::{self, Backend, Neighbours};
use formica_core::sim::Simulation;
use formica_core::step::StepContext;
use formica_core::swarm;
use formica_core::tiles::ObstacleTiles;
use formica_core::world::arena::Arena;

/// A swarm of `n` after one step, so every buffer holds real values.
fn swarm_sim(n: usize, d1: f64, sensors: bool) -> Simulation {
    let (world, _) = swarm::world(n, sensors, 1);
    let mut sim = Simulation::new(&swarm::config(d1, sensors), world).expect("valid");
    sim.step();
    sim
}

fn pair_kernel(c: &mut Criterion) {
    let mut g = c.benchmark_group("pair_kernel_4096_all_pairs");
    g.sample_size(20);
    let sim = swarm_sim(4096, 10_000.0, false);
    let params = sim.params().pair;
    assert_eq!(params.neighbours, Neighbours::AllPairs);
    for backend in [Backend::Auto, Backend::Portable, Backend::Baseline] {
        let mut lanes = sim.scratch().lanes().clone();
        g.bench_function(
            BenchmarkId::from_parameter(format!("{:?}", backend.resolve())),
            |b| {
                b.iter(|| pairs::accumulate(&mut lanes, &params, backend));
            },
        );
    }
    g.finish();
}

fn neighbour_search(c: &mut Criterion) {
    let mut g = c.benchmark_group("pair_pass_10000_d1_5m");
    g.sample_size(20);
    let sim = swarm_sim(10_000, 5.0, false);
    let grid = sim.params().pair;
    assert_eq!(grid.neighbours, Neighbours::Grid);
    let all = pairs::PairParams {
        neighbours: Neighbours::AllPairs,
        ..grid
    };
    for (name, params) in [("grid", grid), ("all_pairs", all)] {
        let mut lanes = sim.scratch().lanes().clone();
        g.bench_function(name, |b| {
            b.iter(|| pairs::accumulate(&mut lanes, &params, Backend::Auto));
        });
    }
    g.finish();
}

fn sensor_pass(c: &mut Criterion) {
    let mut g = c.benchmark_group("sensor_pass_10000");
    g.sample_size(20);
    let sim = swarm_sim(10_000, 5.0, true);
    let reach = sim.params().sensor_reach();
    let tiles = ObstacleTiles::new(sim.grid(), reach);
    // Empty tiles know nothing, so every ray is cast: the plain DDA pass.
    for (name, tiles) in [
        ("tiles", tiles),
        ("every_ray_cast", ObstacleTiles::default()),
    ] {
        let arena = Arena::from_parts(sim.grid().clone(), tiles, reach, None);
        let ctx = StepContext {
            arena: &arena,
            ..sim.context()
        };
        let mut scratch = sim.scratch().clone();
        g.bench_function(name, |b| {
            b.iter(|| formica_core::step::stages::sense(&ctx, sim.state(), &mut scratch));
        });
    }
    g.finish();
}

fn full_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step_10000_d1_5m_sensors");
    g.sample_size(10);
    for backend in [Backend::Auto, Backend::Baseline] {
        let mut sim = swarm_sim(10_000, 5.0, true);
        sim.set_backend(backend);
        g.bench_function(
            BenchmarkId::from_parameter(format!("{:?}", backend.resolve())),
            |b| b.iter(|| sim.step()),
        );
    }
    g.finish();
}

/// The page's readouts on its Swarm preset (`worlds/swarm.toml`: 10 000
/// robots, V_I3 with the bump, d1 = 2 m) after 100 steps: the energy, whose
/// pairs come from the cell list, and the minimum separation.
fn readouts(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/swarm.toml");
    let scenario = formica_core::scenario::Scenario::load(&path).expect("the swarm preset");
    let mut sim = scenario.simulation().expect("builds");
    sim.run(100);
    let mut g = c.benchmark_group("readouts_swarm_preset");
    g.sample_size(10);
    g.bench_function("energy", |b| b.iter(|| sim.energy()));
    let mut cells = formica_core::cells::CellList::default();
    g.bench_function("min_separation", |b| {
        b.iter(|| formica_core::measure::min_separation(&sim, &mut cells, &mut |_, _| {}));
    });
    g.finish();
}

criterion_group!(
    benches,
    pair_kernel,
    neighbour_search,
    sensor_pass,
    full_step,
    readouts
);
criterion_main!(benches);
