//! Fuzz target: any text as a share link — decoded within the limits, opened
//! as a session (its recorded inputs checked) and replayed for 100 steps.
//! Nothing may panic.
#![no_main]

use formica_core::session::Session;
use libfuzzer_sys::fuzz_target;

/// Sessions with more robots are opened but not stepped.
const MAX_STEPPED_ROBOTS: usize = 500;

fuzz_target!(|bytes: &[u8]| {
    let text = String::from_utf8_lossy(bytes);
    let Ok(shared) = formica_core::share::decode(&text) else { return };
    let Ok(mut session) = Session::from_shared(shared) else { return };
    // A valid world of thousands of robots is slow to step, not wrong: its
    // bounds are the limits tests' concern; here the inputs are.
    if session.sim().robot_count() > MAX_STEPPED_ROBOTS {
        return;
    }
    for _ in 0..100 {
        if session.step().is_err() {
            return;
        }
    }
});
