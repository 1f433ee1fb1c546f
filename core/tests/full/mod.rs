//! A scenario that sets every optional table, shared by the tests that walk
//! every key of the schema.

/// A scenario that sets every optional table and value, so their keys
/// appear in the JSON (an absent option serialises as one `null` leaf).
pub const EVERYTHING: &str = r##"
world = "w.png"
[potential]
bump_a_fraction = 0.8
[goal]
center = [10.0, 5.0]
radius = 2.0
[trap]
min = [1.0, 1.0]
max = [2.0, 2.0]
[hierarchy]
groups = ["#ff00ff"]
[controller]
spacing_m = 3.0
script = "law.rhai"
source = "fn control(me, neighbours, leader) { [0.0, 0.0] }"
[controller.flocking]
d = 5.0
[comms]
range_m = 10.0
burst = 2.0
"##;
