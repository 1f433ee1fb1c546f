//! The bounds the core puts on what it is given, in one place, so that a world
//! too large for memory is refused with a clear error instead of aborting.

/// The most robots (followers, the leader not counted) a world may hold.
///
/// Memory grows linearly with the robot count — about 0.5 kB per robot with
/// the thesis' eight sensors — so this bound keeps a world well inside a
/// browser's 32-bit address space while leaving room for swarm studies.
pub const MAX_ROBOTS: usize = 250_000;
