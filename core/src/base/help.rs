//! A unit and one plain sentence for every dotted key of the scenario
//! (`robot.radius`, `tracking.xi_max1`, …), so editors can say what a bare
//! key means. The table lives beside the schema, in the core, so the page,
//! the command line and the docs read the same words; `core/tests/help.rs`
//! fails when a key has none or an entry names a key that no longer exists.
//! Each sentence is in English here and in European Portuguese in `help/pt.rs`
//! (the page speaks either); the units are symbols, the same in both but for
//! the two words among them.

mod pt;

/// What a key means: its unit and a sentence about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Help {
    /// The value's unit, e.g. `"m"`, `"N"`, `"s"`; `""` for a pure number,
    /// a name or a switch.
    pub unit: &'static str,
    /// One plain sentence a teacher can read without the thesis at hand.
    pub text: &'static str,
}

/// One key's help: `(key, unit, sentence)`.
type Entry = (&'static str, &'static str, &'static str);

/// `(key, unit, sentence)`, in the schema's order. A slice rather than a map:
/// it is a constant, and a hundred string comparisons cost nothing next to
/// building an editor.
const TABLE: &[Entry] = &[
    ("name", "", "The scenario's name, shown in summaries and metrics."),
    ("world", "", "The bitmap file of the world, relative to the scenario file."),
    ("meters_per_pixel", "m", "Width of one bitmap pixel in the world; it sets the arena's size."),
    ("dt", "s", "Fixed time step of the simulation; smaller is more accurate but slower."),
    ("steps", "", "How many time steps a batch run takes."),
    ("seed", "", "Seed of the random forces: the same seed repeats the same run."),
    // [robot]
    ("robot.kind", "", "Locomotion of green robots: holonomic moves any way, differential drives like a wheelchair (eq. 2.21)."),
    ("robot.radius", "m", "Radius R of each robot's round body."),
    ("robot.mass", "kg", "Mass of each robot; a heavier robot accelerates less under the same force."),
    ("robot.inertia", "kg·m²", "Moment of inertia J of a differential robot: how hard it is to turn (eq. 2.21)."),
    ("robot.hp_alpha", "", "Where a differential robot is steered from: L = α·R ahead of its axle, α in (0, 1] (eq. 2.23)."),
    ("robot.f_max", "N", "Largest control force a robot's motors can give."),
    ("robot.v_max", "m/s", "Largest speed a robot may reach."),
    ("robot.kappa", "", "Damping κ of eq. 2.11: the control force includes −κ·v, which calms oscillations."),
    ("robot.heading_deg", "deg", "Starting heading of differential robots, measured from the x axis."),
    // [potential]
    ("potential.kind", "", "Shape of the pull between robots: spring (eq. 2.12), constant (eq. 2.17) or logarithmic (eq. 2.19)."),
    ("potential.bump_a_fraction", "", "Where the bump of eq. 2.15 starts fading the force, as a fraction of d1; empty: no bump."),
    ("potential.normalize", "", "Divide ξ by N(N−1), N counting the leader, so big formations are not stiffer."),
    ("potential.leader.xi", "", "Strength ξ of the robot–leader link (N/m spring, N constant, N/m² log)."),
    ("potential.leader.d0", "m", "Distance d0 a robot tries to keep from the leader."),
    ("potential.leader.d1", "m", "Range d1 of the robot–leader link: farther apart, no pull at all."),
    ("potential.vehicle.xi", "", "Strength ξ of each robot–robot link (N/m spring, N constant, N/m² log)."),
    ("potential.vehicle.d0", "m", "Distance d0 two robots try to keep between them."),
    ("potential.vehicle.d1", "m", "Range d1 of a robot–robot link: farther apart, two robots ignore each other."),
    // [obstacles]
    ("obstacles.eta", "N·m³", "Strength η of the robots' push away from walls they sense (eq. 3.3)."),
    ("obstacles.d_l", "m", "Walls closer than d_l push a robot away (eq. 3.3); farther ones are ignored."),
    ("obstacles.sensor_angles_deg", "deg", "Directions of the range sensors, relative to the robot's heading."),
    ("obstacles.sensor_range", "m", "How far the range sensors can see."),
    // [leader]
    ("leader.eta", "N·m³", "Strength η of the leader's own push away from walls (eq. 3.3)."),
    ("leader.d_l", "m", "Walls closer than this push the leader away."),
    ("leader.speed", "m/s", "The leader's cruise speed along its path, and its fastest command."),
    ("leader.virtual", "", "A virtual leader has no body: it passes through walls."),
    ("leader.path", "m", "Waypoints [[x, y], …] the leader visits in turn; empty: it waits to be driven."),
    ("leader.response", "1/s", "How quickly the leader's velocity follows its command."),
    ("leader.start_s", "s", "Time the leader waits before setting off along its path."),
    // [tracking]
    ("tracking.mode", "", "How robots get round walls: off, the track log's Versions I–III (sec. 3.3), or a navigation field."),
    ("tracking.log_len", "", "How many samples of the leader's track the log keeps."),
    ("tracking.log_spacing", "m", "Distance the leader travels between two samples of its track log."),
    ("tracking.xi_max1", "", "Clearance threshold ξ_max of eq. 3.5, from −1 to 1 (Version I; Version II rolling up)."),
    ("tracking.xi_max2", "", "Clearance threshold ξ_max of eq. 3.5, from −1 to 1, used by Version II rolling back."),
    ("tracking.break_links", "", "Drop the link to a teammate without clearance, so robots stuck behind a wall do not hold the others back (sec. 3.3.2)."),
    ("tracking.track_xi_scale", "", "While following the track, the leader link's ξ is multiplied by this (and its d0 set to 0)."),
    ("tracking.v3_margin", "m", "Version III: extra width the sight line back to the leader needs before a robot returns to it."),
    ("tracking.v3_min_repulsion", "N", "Version III: wall pushes weaker than this are ignored when judging clearance."),
    ("tracking.nav_replan_m", "m", "Navigation: how far the leader moves before the path field is recomputed."),
    ("tracking.nav_cells_per_step", "", "Navigation: grid cells the path field settles each step; more is faster to update but slower to step."),
    // [noise]
    ("noise.force", "N", "Range [min, max] of the random push on each axis; [0, 0] is none, [c, c] a steady wind."),
    // [goal], [trap], [hierarchy]: absent by default, when a scenario's
    // editor shows each as one value to fill in, so the table has help too.
    ("goal", "m", "Target circle { center, radius } for the reached_goal metric; empty: none."),
    ("goal.center", "m", "Centre [x, y] of the target circle the reached_goal metric checks."),
    ("goal.radius", "m", "Radius of the target circle the reached_goal metric checks."),
    ("trap", "m", "Trap rectangle { min, max } whose entries are counted; empty: none."),
    ("trap.min", "m", "Lower-left corner [x, y] of the trap rectangle whose entries are counted."),
    ("trap.max", "m", "Upper-right corner [x, y] of the trap rectangle whose entries are counted."),
    ("hierarchy", "", "Groups of robots in extra colours, each with a leader of its own (Test 6); empty: one formation."),
    ("hierarchy.groups", "", "One #rrggbb colour per group of robots; each group's first robot leads it (Test 6)."),
    ("hierarchy.leader.xi", "", "Strength ξ of the link from a group's leader to the main leader."),
    ("hierarchy.leader.d0", "m", "Distance a group's leader tries to keep from the main leader."),
    ("hierarchy.leader.d1", "m", "Range of the link from a group's leader to the main leader."),
    ("hierarchy.vehicle.xi", "", "Strength ξ of the link between two groups' leaders."),
    ("hierarchy.vehicle.d0", "m", "Distance two groups' leaders try to keep between them."),
    ("hierarchy.vehicle.d1", "m", "Range of the link between two groups' leaders."),
    // [controller]
    ("controller.kind", "", "The robots' control law: the thesis' potentials, flocking, a rigid shape, or your own script."),
    ("controller.shape", "", "Rigidity: a named shape (wedge, line, …) or one [x, y] slot per robot, in metres, in the leader's frame."),
    ("controller.spacing_m", "m", "Rigidity: spacing of a named shape; empty: the robot–robot d0."),
    ("controller.script", "", "Script: the Rhai file holding the control law."),
    ("controller.source", "", "Script: the text of the control law, written in Rhai."),
    ("controller.flocking.d", "m", "Flocking: distance d between neighbours in the lattice; empty: the robot–robot d0."),
    ("controller.flocking.r_ratio", "", "Flocking: interaction range as a multiple of d (the paper's κ = r/d)."),
    ("controller.flocking.epsilon", "", "Flocking: ε of the σ-norm, which smooths distances near zero."),
    ("controller.flocking.h_alpha", "", "Flocking: where the neighbours' bump function starts fading, as a fraction of the range."),
    ("controller.flocking.h_beta", "", "Flocking: where the obstacles' bump function starts fading, as a fraction of the range."),
    ("controller.flocking.a", "", "Flocking: a of the action function φ; with a = b merged robots stay merged."),
    ("controller.flocking.b", "", "Flocking: b of the action function φ (a ≤ b)."),
    ("controller.flocking.d_beta_ratio", "", "Flocking: distance kept from obstacles, as a multiple of d."),
    ("controller.flocking.c1_alpha", "", "Flocking: gain pulling neighbours to the lattice distance."),
    ("controller.flocking.c2_alpha", "", "Flocking: gain matching each robot's velocity to its neighbours'."),
    ("controller.flocking.c1_beta", "", "Flocking: gain pushing robots away from obstacles."),
    ("controller.flocking.c2_beta", "", "Flocking: gain damping the velocity towards obstacles."),
    ("controller.flocking.c1_gamma", "", "Flocking: gain pulling the flock towards the leader's position."),
    ("controller.flocking.c2_gamma", "", "Flocking: gain matching the flock's velocity to the leader's."),
    ("controller.rigidity.gain", "N/(kg·m³)", "Rigidity: how strongly each robot corrects errors in its distances to others."),
    ("controller.rigidity.damping", "1/s", "Rigidity: damping of each robot's velocity relative to the leader's."),
    // [safety]
    ("safety.filter", "", "Safety filter between the law and the motors: none, barrier certificates (cbf) or ORCA."),
    ("safety.margin_m", "m", "Gap the safety filter keeps between bodies, and from walls, beyond touching."),
    ("safety.tau_s", "s", "ORCA: how far ahead in time collisions are avoided."),
    ("safety.neighbor_dist_m", "m", "ORCA: neighbours farther than this are not considered."),
    ("safety.max_neighbors", "", "ORCA: at most this many of the nearest neighbours are considered."),
    ("safety.gamma", "", "Barrier certificate gain γ: larger lets robots approach the margin faster."),
    // [comms]
    ("comms.range_m", "m", "Radio range: a robot hears only neighbours this close; empty: unlimited."),
    ("comms.loss", "", "Long-run share of messages lost, from 0 (none) to 1 (all)."),
    ("comms.burst", "steps", "Mean length of a run of lost messages; empty: each loss is independent."),
    ("comms.latency_steps", "steps", "Steps between a message being sent and being heard."),
];

/// The help of dotted `key`, or `None` for a key the schema does not have
/// (or a table that is always there, such as `robot`, which is not a value
/// of its own; an optional table, absent by default, has help).
#[must_use]
pub fn help(key: &str) -> Option<Help> {
    TABLE
        .iter()
        .find(|(k, _, _)| *k == key)
        .map(|&(_, unit, text)| Help { unit, text })
}

pub use super::lang::Lang;

/// A unit as `lang` writes it: the symbols are the same, the words are not.
fn unit_in(unit: &'static str, lang: Lang) -> &'static str {
    match (lang, unit) {
        (Lang::Pt, "steps") => "passos",
        (Lang::Pt, "deg") => "graus",
        _ => unit,
    }
}

/// The help of dotted `key` in `lang`, or `None` as [`help`] (or for a key
/// whose sentence that language lacks, which `core/tests/help.rs` forbids).
#[must_use]
pub fn help_in(key: &str, lang: Lang) -> Option<Help> {
    let english = help(key)?;
    match lang {
        Lang::En => Some(english),
        Lang::Pt => pt::TABLE
            .iter()
            .find(|(k, _)| *k == key)
            .map(|&(_, text)| Help {
                unit: unit_in(english.unit, lang),
                text,
            }),
    }
}

/// Every key with a sentence in `lang`, in the schema's order.
pub fn keys_in(lang: Lang) -> impl Iterator<Item = &'static str> {
    // One of the two tables, the other empty: one iterator type for both.
    let (en, pt): (&[Entry], &[(&str, &str)]) = match lang {
        Lang::En => (TABLE, &[]),
        Lang::Pt => (&[], pt::TABLE),
    };
    en.iter()
        .map(|(k, _, _)| *k)
        .chain(pt.iter().map(|(k, _)| *k))
}

/// Every key with help, in the schema's order: what editors list, and what
/// the tests compare with the schema's keys.
pub fn keys() -> impl Iterator<Item = &'static str> {
    TABLE.iter().map(|(k, _, _)| *k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_twice_and_every_sentence_is_short_and_ends() {
        for (i, (key, _, text)) in TABLE.iter().enumerate() {
            assert!(
                TABLE[..i].iter().all(|(k, _, _)| k != key),
                "{key} has two entries"
            );
            assert!(
                text.ends_with('.'),
                "{key}: a sentence ends with a full stop"
            );
            // Under ~25 words, so a field's help fits a line or two.
            assert!(text.split_whitespace().count() <= 25, "{key}: {text}");
        }
    }

    #[test]
    fn the_portuguese_has_no_key_twice_and_every_sentence_ends() {
        for (i, (key, text)) in pt::TABLE.iter().enumerate() {
            assert!(
                pt::TABLE[..i].iter().all(|(k, _)| k != key),
                "{key} has two Portuguese entries"
            );
            assert!(text.ends_with('.'), "{key}: {text}");
            // Portuguese runs a few words longer than English.
            assert!(text.split_whitespace().count() <= 30, "{key}: {text}");
        }
        assert_eq!(
            help_in("comms.burst", Lang::Pt).map(|h| h.unit),
            Some("passos")
        );
        assert_eq!(Lang::from_code("pt-PT"), Lang::Pt);
        assert_eq!(Lang::from_code("fr"), Lang::En);
    }

    #[test]
    fn a_key_reads_its_unit() {
        assert_eq!(help("robot.radius").map(|h| h.unit), Some("m"));
        assert!(help("robot").is_none());
    }
}
