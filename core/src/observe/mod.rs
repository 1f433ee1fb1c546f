//! The observing layer: what reads a run without changing it — the view for
//! renderers, the inspector, the sampled fields, the measures, the history and
//! the renderer behind the `Painter` trait. It imports every layer below it
//! and nothing above.

pub mod clearance;
pub mod field;
pub mod history;
pub mod inspect;
pub mod measure;
pub mod metrics;
pub mod render;
pub mod view;
