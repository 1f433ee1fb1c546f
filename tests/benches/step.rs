//! Benchmark, not a test: wall time of one simulation step for thesis
//! scenarios of different sizes (`cargo bench -p formica-headless`). Each case
//! runs in repeated batches; the median batch is reported, per step.

use std::time::Instant;

use formica_core::scenario::Scenario;

fn main() {
    let worlds = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds");
    for (name, warm) in [
        ("test1-45.toml", 500),
        ("test6.toml", 500),
        ("test11.toml", 500),
        ("test12.toml", 500),
    ] {
        let scenario = match Scenario::load(&worlds.join(name)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        };
        let Ok(mut sim) = scenario.simulation() else {
            eprintln!("error: {name} does not build");
            std::process::exit(2);
        };
        sim.run(warm);
        let batch = 200;
        let mut times: Vec<f64> = (0..15)
            .map(|_| {
                let t0 = Instant::now();
                sim.run(batch);
                t0.elapsed().as_secs_f64() / f64::from(u32::try_from(batch).unwrap_or(1))
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        println!(
            "{name:<14} {:>3} robots  {:>8.1} µs/step  ({:.0}× real time at dt = {} s)",
            sim.robots().len(),
            median * 1e6,
            sim.config().dt / median,
            sim.config().dt
        );
    }
}
