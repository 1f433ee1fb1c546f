//! The trajectory as CSV: `step,robot,x,y,heading`, robot 0 being the leader.

use std::fmt::Write as _;

use crate::runner::Trajectory;

/// The CSV text of `trajectory`.
#[must_use]
pub fn trajectory_csv(trajectory: &Trajectory) -> String {
    let mut out = String::from("step,robot,x,y,heading\n");
    for (step, frame) in trajectory.frames.iter().enumerate() {
        for (robot, [x, y, h]) in frame.iter().enumerate() {
            // Writing to a String cannot fail.
            let _ = writeln!(out, "{step},{robot},{x},{y},{h}");
        }
    }
    out
}
