//! The benchmark swarm of `formica bench`, in the browser: the page's bench
//! builds it and times [`SwarmBench::step`] with `performance.now()`, so wasm
//! and native numbers come from the same scenario.

use formica_core::sim::Simulation;
use formica_core::swarm;
use wasm_bindgen::prelude::*;

/// A swarm of the native bench, stepped with the leader on its circle.
#[wasm_bindgen]
pub struct SwarmBench {
    sim: Simulation,
    radius: f64,
}

#[wasm_bindgen]
impl SwarmBench {
    /// `robots` on the bench lattice, links of range `d1` metres, sensors and obstacles on or off.
    ///
    /// # Errors
    /// A robot count over the limit, or a non-positive range.
    #[wasm_bindgen(constructor)]
    pub fn new(robots: u32, d1: f64, sensors: bool, seed: u32) -> Result<SwarmBench, JsError> {
        if !(d1.is_finite() && d1 > 0.0) {
            return Err(JsError::new(&format!(
                "d1 must be a positive number of metres, got {d1}"
            )));
        }
        let n = usize::try_from(robots).map_err(|e| JsError::new(&e.to_string()))?;
        swarm::check_count(n).map_err(|e| JsError::new(&e.to_string()))?;
        let (world, extent) = swarm::world(n, sensors, u64::from(seed));
        let sim = Simulation::new(&swarm::config(d1, sensors), world)
            .map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Self {
            sim,
            radius: extent / 4.0,
        })
    }

    /// Advances `n` steps.
    pub fn step(&mut self, n: u32) {
        for _ in 0..n {
            let v =
                swarm::circle_command(self.sim.config().leader.speed, self.radius, self.sim.time());
            self.sim.set_leader_velocity(v);
            self.sim.step();
        }
    }

    /// Robots in the swarm.
    #[must_use]
    pub fn robots(&self) -> u32 {
        u32::try_from(self.sim.robot_count()).unwrap_or(u32::MAX)
    }

    /// `all_pairs` or `grid`.
    #[must_use]
    pub fn neighbours(&self) -> String {
        self.sim.params().pair.neighbours.name().into()
    }

    /// The pair kernel's backend, e.g. `Simd128`.
    #[must_use]
    pub fn backend(&self) -> String {
        format!("{:?}", self.sim.runtime().backend.resolve())
    }

    /// Hex trajectory-independent digest of the current positions, to compare with native.
    #[must_use]
    pub fn digest(&self) -> String {
        let mut h = formica_core::hash::Fnv1a64::new();
        self.sim.hash_positions(&mut h);
        format!("{:016x}", h.finish())
    }
}

/// Bytes of wasm linear memory: it never shrinks, so this is the module's peak.
#[wasm_bindgen(js_name = memoryBytes)]
#[must_use]
pub fn memory_bytes() -> f64 {
    #[cfg(target_arch = "wasm32")]
    {
        // 64 KiB pages; f64 holds any 32-bit memory size exactly.
        #[expect(clippy::cast_precision_loss, reason = "at most 2^32 bytes")]
        let bytes = (core::arch::wasm32::memory_size(0) * 65_536) as f64;
        bytes
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        0.0
    }
}
