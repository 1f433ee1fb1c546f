//! What the page's step worker and the page exchange: the run handed to a
//! worker as a seed, and the worker's steps handed back as progress the
//! page's own run takes on (docs in ARCHITECTURE.md, "The step in a worker").
//!
//! The page's handle stays the run: it records every input and answers
//! every panel. The worker holds a copy built from the seed, is given the
//! same inputs at the same steps, and does the steps; the page adopts its
//! state after each batch, so its hash and its link are those of a page
//! that stepped itself.

use formica_core::snapshot;
use wasm_bindgen::prelude::*;

use crate::words::{lang, said};
use crate::Formica;

#[wasm_bindgen]
impl Formica {
    /// The run now, for a step worker to open with [`Formica::from_link`]:
    /// the world and parameters in force, its state at this step and the
    /// inputs still to replay. It is a link of version 5, made at deflate's
    /// fastest level and without the length bound a shared link keeps
    /// (it never leaves the page).
    #[wasm_bindgen(js_name = workerSeed)]
    #[must_use]
    pub fn worker_seed(&self) -> String {
        formica_core::share::encode_quick(&self.session.snapshot())
    }

    /// Advances `n` steps and hands back the run's progress
    /// ([`Formica::progress_bytes`]): the step worker's batch. Nothing is
    /// drawn or sampled on the worker's copy, so the view, trails and plots
    /// are left as they were.
    ///
    /// # Errors
    /// A replayed input that does not apply (checked when the seed was
    /// opened, so not met in practice).
    #[wasm_bindgen(js_name = workerStep)]
    pub fn worker_step(&mut self, n: u32) -> Result<Vec<u8>, JsError> {
        self.session.run_steps(u64::from(n)).map_err(said)?;
        Ok(self.progress_bytes())
    }

    /// This run's state and trajectory digest at its step, as bytes: what a
    /// step worker hands back after each batch of steps.
    #[wasm_bindgen(js_name = progressBytes)]
    #[must_use]
    pub fn progress_bytes(&self) -> Vec<u8> {
        snapshot::to_bytes(&self.session.progress())
    }

    /// Takes on the steps a worker took from this run ([`Formica::progress_bytes`]
    /// of its copy): the replayed inputs due apply, then the bodies, the
    /// digest and the step count are the worker's, and the view, the
    /// trails and the plots' samples follow.
    ///
    /// # Errors
    /// Bytes that are not a whole snapshot, or a run at an earlier step or
    /// of another world than this one, in words.
    #[wasm_bindgen(js_name = adoptProgress)]
    pub fn adopt_progress(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        let progress = snapshot::from_bytes(bytes).map_err(|e| {
            JsError::new(&match lang() {
                formica_core::lang::Lang::Pt => format!("os passos do worker não se leem: {e}"),
                formica_core::lang::Lang::En => format!("the worker's steps do not read back: {e}"),
            })
        })?;
        let revision = self.session.world_revision();
        let adopted = self.session.adopt(progress).map_err(said);
        // Once a batch: trails and plots sample the steps the page sees.
        self.trails.record(self.session.sim());
        self.history.observe(self.session.sim());
        self.after_steps(revision);
        adopted
    }

    /// Counts every change of the run but a step ([`formica_core::session::Session::edits`]):
    /// a worker's steps are taken on only while it is the same.
    #[must_use]
    pub fn edits(&self) -> f64 {
        // Far below 2^53: one per input.
        #[expect(clippy::cast_precision_loss, reason = "a count far below 2^53")]
        let edits = self.session.edits() as f64;
        edits
    }
}
