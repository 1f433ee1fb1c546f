//! Fuzz target: any bytes as an uploaded bitmap — decoded within the limits,
//! read as a world under the thesis defaults and built into a simulation.
//! Nothing may panic. (Stepping is the link target's part.)
#![no_main]

use formica_core::config::Config;
use formica_core::scenario::{decode_bitmap, world_from_image};
use formica_core::sim::Simulation;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Ok((w, h, rgba)) = decode_bitmap(bytes) else { return };
    let config = Config::default();
    let Ok(world) = world_from_image(w, h, &rgba, &config) else { return };
    let _ = Simulation::new(&config, world);
});
