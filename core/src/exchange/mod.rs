//! The exchange layer: how a run comes in and goes out — share links,
//! recorded sessions, the benchmark swarm and (std) scenario files read
//! through capped readers. The top layer: it may import every other.

pub mod session;
pub mod share;
pub mod snapshot;

#[cfg(feature = "std")]
pub mod capped;
#[cfg(feature = "std")]
pub mod lesson;
#[cfg(feature = "std")]
pub mod scenario;
