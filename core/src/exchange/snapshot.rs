//! Snapshots: a run's whole evolving state at one step — the bodies, the
//! track log, the random stream, the navigation wavefront, the radio's
//! memory, what the safety filter did — and its trajectory digest so far,
//! so a run goes on from that step without replaying its past (a class's
//! late joiner, the link of a long run). The world and parameters it goes
//! on in travel beside it (a share link of version 5 carries both).
//!
//! Bytes: serde's postcard form of [`Snapshot`] — floats as their exact
//! little-endian bits, lengths as varints — so a state read back is the
//! same bits on every target. Whether it fits the world it is opened in is
//! checked by [`crate::step::state::State::fits`] when it is resumed.

use alloc::vec::Vec;

use crate::step::state::State;

/// A run at one step.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    /// Everything that evolves, at the snapshot's step (`state.step`).
    pub state: State,
    /// The trajectory digest over the steps up to it.
    pub digest: u64,
}

/// `snapshot` as bytes.
#[must_use]
pub fn to_bytes(snapshot: &Snapshot) -> Vec<u8> {
    // Serialising into a Vec cannot fail for these types: every field is
    // a number, a vector or an enum serde knows.
    postcard::to_allocvec(snapshot).unwrap_or_default()
}

/// A snapshot from its bytes.
///
/// # Errors
/// Bytes that are not a whole snapshot (cut short, a tag no variant has, a
/// length past the end, bytes left over), as postcard words it.
pub fn from_bytes(bytes: &[u8]) -> Result<Snapshot, postcard::Error> {
    let (snapshot, rest) = postcard::take_from_bytes::<Snapshot>(bytes)?;
    if rest.is_empty() {
        Ok(snapshot)
    } else {
        Err(postcard::Error::DeserializeBadEncoding)
    }
}
