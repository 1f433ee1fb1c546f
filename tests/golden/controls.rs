// The golden trajectory hashes of the controllers, safety filters and the
// communication model: `include!`d by the native determinism test
// (`tests/tests/determinism.rs`) and the browser's (`wasm/tests/web.rs`), so
// both check one table. Each row: a scenario of `worlds/`, the TOML tables
// appended to it, the steps run, and the hash of every position at every step.
&[
    ("test5.toml", "[safety]\nfilter = \"cbf\"\n", 1500, "783e803bd5236daf"),
    ("test5.toml", "[safety]\nfilter = \"orca\"\n", 1500, "d8e4c4ab9b5c2ebe"),
    (
        "test11.toml",
        "[comms]\nrange_m = 8.0\nloss = 0.2\nburst = 3.0\nlatency_steps = 4\n",
        1500,
        "8f21d4360c014874",
    ),
    ("test5.toml", "[controller]\nkind = \"flocking\"\n", 1500, "6a9c6a2e8a125549"),
    (
        "test5.toml",
        "[controller]\nkind = \"rigidity\"\nshape = \"circle\"\n",
        1500,
        "a5132ff708f702e9",
    ),
    (
        "test6.toml",
        "[controller]\nkind = \"rigidity\"\nshape = \"wedge\"\n[safety]\nfilter = \"orca\"\n",
        1500,
        "80730ad3a5c18ded",
    ),
    (
        "test5.toml",
        concat!(
            "[controller]\nkind = \"script\"\nsource = \"\"\"\n",
            include_str!("controls-law.rhai"),
            "\"\"\"\n[safety]\nfilter = \"cbf\"\n"
        ),
        1500,
        "2c26bf76206d00b5",
    ),
]
