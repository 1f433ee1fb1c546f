//! Fuzz target: any text as a share link — decoded within the limits, opened
//! as a session (its recorded inputs checked) and replayed for 100 steps.
//! Nothing may panic.
#![no_main]

use formica_core::session::Session;
use libfuzzer_sys::fuzz_target;

/// Sessions with more robots are opened but not stepped.
const MAX_STEPPED_ROBOTS: usize = 500;
/// Nor are sessions whose Version III link sight casts through more cells a
/// step (the core bounds it at `MAX_SIGHT_CELLS`, tenths of a second natively
/// and many times that under the sanitizer; bounded, so slow and not wrong).
const MAX_STEPPED_SIGHT_CELLS: u64 = 1_000_000;

/// The cells Version III's link sight may cast through in one step of `sim`.
fn sight_cells(sim: &formica_core::sim::Simulation) -> u64 {
    let c = sim.config();
    if !(c.tracking.mode == formica_core::config::TrackingMode::V3 && c.tracking.break_links) {
        return 0;
    }
    let p = &sim.params().pair;
    let reach = f64::from(p.rows[0].d1.max(p.rows[1].d1));
    let n = sim.robot_count() as u64;
    let cells = formica_core::params::sight_cells_per_cast(reach, c.meters_per_pixel, sim.params().world_size);
    (n * n.saturating_sub(1) / 2).saturating_mul(cells)
}

fuzz_target!(|bytes: &[u8]| {
    let text = String::from_utf8_lossy(bytes);
    let Ok(shared) = formica_core::share::decode(&text) else { return };
    let Ok(mut session) = Session::from_shared(shared) else { return };
    // A valid world of thousands of robots is slow to step, not wrong: its
    // bounds are the limits tests' concern; here the inputs are.
    let sim = session.sim();
    if sim.robot_count() > MAX_STEPPED_ROBOTS || sight_cells(sim) > MAX_STEPPED_SIGHT_CELLS {
        return;
    }
    for _ in 0..100 {
        if session.step().is_err() {
            return;
        }
    }
});
