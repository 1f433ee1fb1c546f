//! Fuzz target: any text as a scenario file — parsed and validated, then run
//! for 20 steps on a small fixed world. Nothing may panic.
#![no_main]

use formica_core::bitmap::{ClassMap, PixelClass};
use formica_core::scenario::parse_config;
use formica_core::session::Session;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    let Ok(config) = parse_config(text, std::path::Path::new("fuzz.toml")) else { return };
    let Ok(mut map) = ClassMap::new(60, 40) else { return };
    map.set(10, 20, PixelClass::Leader);
    for (c, r) in [(30, 10), (30, 30), (45, 20)] {
        map.set(c, r, PixelClass::Robot);
    }
    map.paint_disc(20.0, 8.0, 3.0, PixelClass::Obstacle);
    if let Ok(mut session) = Session::new(config, map) {
        for _ in 0..20 {
            if session.step().is_err() {
                return;
            }
        }
    }
});
