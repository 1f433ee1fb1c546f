//! The one palette of Formica's drawings — the thesis' colours (black
//! obstacles, red leader, green robots, blue and red links, yellow links to
//! an attraction point) and the inspector's and fields' colours — with the
//! line styles built from it. The page and the harness's figures both draw
//! with these, so a figure looks like the page.

/// A colour, straight (not premultiplied) RGBA.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgba(pub [u8; 4]);

impl Rgba {
    /// An opaque colour.
    #[must_use]
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self([r, g, b, 255])
    }

    /// The same colour with opacity `alpha` in [0, 1].
    #[must_use]
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "clamped to [0, 255] first"
    )]
    pub fn with_alpha(self, alpha: f64) -> Self {
        let [r, g, b, _] = self.0;
        Self([
            r,
            g,
            b,
            crate::base::math::round(alpha.clamp(0.0, 1.0) * 255.0) as u8,
        ])
    }

    /// The same colour, fully opaque.
    #[must_use]
    pub const fn opaque(self) -> Self {
        let [r, g, b, _] = self.0;
        Self([r, g, b, 255])
    }

    /// Opacity in [0, 1].
    #[must_use]
    pub fn alpha(self) -> f64 {
        f64::from(self.0[3]) / 255.0
    }
}

/// How a path is stroked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// Colour.
    pub colour: Rgba,
    /// Width in pixels.
    pub width: f64,
    /// Dash and gap lengths in pixels, or a solid line.
    pub dash: Option<[f64; 2]>,
}

impl Stroke {
    /// A solid line.
    #[must_use]
    pub const fn solid(colour: Rgba, width: f64) -> Self {
        Self {
            colour,
            width,
            dash: None,
        }
    }

    /// A dashed line: dashes four widths long, gaps three.
    #[must_use]
    pub fn dashed(colour: Rgba, width: f64) -> Self {
        Self {
            colour,
            width,
            dash: Some([4.0 * width, 3.0 * width]),
        }
    }
}

/// Background.
pub const PAPER: Rgba = Rgba::rgb(255, 255, 255);
/// Obstacles, and body outlines.
pub const INK: Rgba = Rgba::rgb(0, 0, 0);
/// The operator's leader.
pub const LEADER: Rgba = Rgba::rgb(220, 20, 20);
/// A holonomic robot.
pub const ROBOT: Rgba = Rgba::rgb(20, 170, 40);
/// A differential-drive robot.
pub const DIFFERENTIAL: Rgba = Rgba::rgb(30, 60, 220);
/// A differential robot's holonomic point, and the link to an attraction point.
pub const ATTRACTION: Rgba = Rgba::rgb(235, 190, 0);
/// Vehicle–vehicle links.
pub const LINK_VEHICLE: Rgba = Rgba::rgb(30, 60, 220);
/// Vehicle–leader links.
pub const LINK_LEADER: Rgba = Rgba::rgb(220, 20, 20);
/// Level-2 links of a hierarchy.
pub const LINK_LEVEL2: Rgba = Rgba::rgb(160, 0, 120);
/// Who hears whom: a robot to each neighbour it heard in the last step (the
/// page's comms overlay).
pub const COMMS: Rgba = Rgba::rgb(235, 110, 0);
/// A robot's trail.
pub const TRAIL: Rgba = Rgba([60, 60, 60, 115]);
/// The leader's trail.
pub const LEADER_TRAIL: Rgba = Rgba([220, 20, 20, 153]);
/// The leader's track log.
pub const TRACK_LOG: Rgba = Rgba([220, 20, 20, 230]);
/// A ray that saw nothing.
pub const RAY: Rgba = Rgba([150, 150, 150, 128]);
/// A ray that saw an obstacle.
pub const RAY_HIT: Rgba = Rgba([255, 120, 0, 230]);
/// Obstacle repulsion arrows.
pub const REPULSION: Rgba = Rgba([200, 0, 200, 230]);
/// The goal circle.
pub const GOAL: Rgba = Rgba([20, 170, 40, 204]);
/// The selected robot's ring, and the drag target.
pub const SELECTION: Rgba = Rgba::rgb(255, 140, 0);
/// The scale bar and its label.
pub const SCALE: Rgba = Rgba::rgb(30, 30, 30);

/// The field's contour lines, over its colour map.
pub const CONTOUR: Rgba = Rgba([255, 255, 255, 170]);
/// The force field's arrows.
pub const FIELD_ARROW: Rgba = Rgba([20, 20, 20, 200]);
/// The inspector's clearance cone: its fill and its edge.
pub const CONE: Rgba = Rgba([20, 170, 40, 40]);
/// The edge of the clearance cone.
pub const CONE_EDGE: Rgba = Rgba([20, 140, 40, 160]);
/// A direction the clearance test passed.
pub const CLEAR: Rgba = Rgba::rgb(20, 150, 40);
/// A direction the clearance test failed.
pub const BLOCKED: Rgba = Rgba::rgb(200, 30, 30);
/// The backdrop of a label drawn over the world (the scale bar's).
pub const LABEL_BACKDROP: Rgba = Rgba([255, 255, 255, 200]);

/// The palette entries the page's stylesheet uses, by their CSS names: the
/// legend's swatches take these, through [`css_variables`].
pub const CSS_NAMED: [(&str, Rgba); 17] = [
    ("paper", PAPER),
    ("ink", INK),
    ("leader", LEADER),
    ("robot", ROBOT),
    ("differential", DIFFERENTIAL),
    ("attraction", ATTRACTION),
    ("link-vehicle", LINK_VEHICLE),
    ("link-leader", LINK_LEADER),
    ("link-level2", LINK_LEVEL2),
    ("comms", COMMS),
    ("goal", GOAL),
    ("track-log", TRACK_LOG),
    ("field-0", FIELD_STOPS[0]),
    ("field-1", FIELD_STOPS[1]),
    ("field-2", FIELD_STOPS[2]),
    ("field-3", FIELD_STOPS[3]),
    ("field-4", FIELD_STOPS[4]),
];

/// The CSS custom properties of [`CSS_NAMED`], one per line in a `:root`
/// rule, as `web/style.css` holds them between its palette markers (a test
/// checks the two are equal, so the page's legend cannot drift from the
/// drawing): `--leader: #dc1414;`, with the alpha appended when not opaque.
#[must_use]
pub fn css_variables() -> alloc::string::String {
    use core::fmt::Write;
    let mut out = alloc::string::String::from(":root {\n");
    for (name, Rgba([r, g, b, a])) in CSS_NAMED {
        let _ = write!(out, "  --{name}: #{r:02x}{g:02x}{b:02x}");
        if a != 255 {
            let _ = write!(out, "{a:02x}");
        }
        out.push_str(";\n");
    }
    out.push('}');
    out
}

/// Colours of the inspector's force terms (see [`crate::observe::inspect::Inspection`]).
pub mod force {
    use super::Rgba;
    /// Attraction to the leader or to the attraction point.
    pub const ATTRACTION: Rgba = Rgba::rgb(220, 20, 20);
    /// The sum of the vehicle links.
    pub const LINKS: Rgba = Rgba::rgb(30, 60, 220);
    /// Obstacle repulsion.
    pub const REPULSION: Rgba = Rgba::rgb(200, 0, 200);
    /// Dissipation −κ q̇.
    pub const DISSIPATION: Rgba = Rgba::rgb(0, 150, 160);
    /// Random force.
    pub const NOISE: Rgba = Rgba::rgb(130, 130, 130);
    /// The total before the clamp.
    pub const TOTAL: Rgba = Rgba::rgb(0, 0, 0);
    /// The control force u after the clamp to f_max.
    pub const CLAMPED: Rgba = Rgba::rgb(255, 140, 0);
}

/// Colours of the run's plots (energy, separation, distances, tracking).
pub mod plot {
    use super::Rgba;
    /// The grid lines behind a plot.
    pub const GRID: Rgba = Rgba::rgb(235, 235, 235);
    /// The frame of a plot's legend.
    pub const LEGEND_BORDER: Rgba = Rgba::rgb(200, 200, 200);
    /// A panel's main series: total energy, the mean distance.
    pub const MAIN: Rgba = super::INK;
    /// Kinetic energy, the largest distance.
    pub const HIGH: Rgba = super::LEADER;
    /// Potential energy, the smallest distance.
    pub const LOW: Rgba = super::LINK_VEHICLE;
    /// Minimum separation: the colour of what keeps robots apart.
    pub const SEPARATION: Rgba = super::REPULSION.opaque();
    /// Robots tracking the log: the colour of the track.
    pub const TRACKING: Rgba = Rgba::rgb(200, 150, 0);
}

/// The colour of a link of `class`: yellow when it pulls to an attraction point.
#[must_use]
pub fn link_colour(class: crate::model::formation::LinkClass, to_attraction_point: bool) -> Rgba {
    use crate::model::formation::LinkClass;
    match class {
        LinkClass::VehicleLeader if to_attraction_point => ATTRACTION,
        LinkClass::VehicleLeader => LINK_LEADER,
        LinkClass::VehicleVehicle => LINK_VEHICLE,
        LinkClass::GroupLeader | LinkClass::GroupVehicle => LINK_LEVEL2,
    }
}

/// The opacity of `n` links: hundreds of full-strength lines would paint the
/// formation solid, so they fade as they multiply.
#[must_use]
#[expect(
    clippy::cast_precision_loss,
    reason = "link counts stay far below 2^52"
)]
pub fn link_alpha(n: usize) -> f64 {
    (0.8 * crate::base::math::sqrt(60.0 / n.max(1) as f64)).clamp(0.2, 0.8)
}

/// The field colour map's five stops, low to high, close to the viridis map
/// (the page's legend draws its scale from them).
pub const FIELD_STOPS: [Rgba; 5] = [
    Rgba::rgb(68, 1, 84),
    Rgba::rgb(59, 82, 139),
    Rgba::rgb(33, 145, 140),
    Rgba::rgb(94, 201, 98),
    Rgba::rgb(253, 231, 37),
];

/// The field colour map at `t` in [0, 1]: dark blue (low potential) through
/// teal and green to yellow (high), perceptually ordered and readable in grey.
#[must_use]
pub fn field_colour(t: f64) -> Rgba {
    let stop = |k: usize, ch: usize| f64::from(FIELD_STOPS[k].0[ch]);
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 4.0;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "x is in [0, 4]"
    )]
    let k = (crate::base::math::floor(x) as usize).min(3);
    #[expect(clippy::cast_precision_loss, reason = "k is at most 3")]
    let f = x - k as f64;
    let mut c = [0u8; 4];
    for (ch, out) in c.iter_mut().take(3).enumerate() {
        let v = stop(k, ch) + (stop(k + 1, ch) - stop(k, ch)) * f;
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "v is in [0, 255]"
        )]
        {
            *out = crate::base::math::round(v) as u8;
        }
    }
    c[3] = 255;
    Rgba(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_colours_run_from_dark_to_light() {
        let luma = |c: Rgba| {
            0.299 * f64::from(c.0[0]) + 0.587 * f64::from(c.0[1]) + 0.114 * f64::from(c.0[2])
        };
        let mut last = -1.0;
        for k in 0..=20 {
            let l = luma(field_colour(f64::from(k) / 20.0));
            assert!(l > last, "luma must rise along the map");
            last = l;
        }
        assert_eq!(field_colour(f64::NAN), field_colour(0.0));
        assert_eq!(field_colour(2.0), field_colour(1.0));
    }

    #[test]
    fn links_fade_as_they_multiply() {
        assert!(link_alpha(10) > link_alpha(1000));
        assert!((link_alpha(1) - 0.8).abs() < 1e-12);
        assert!((link_alpha(1_000_000) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn opacity_and_strokes_are_as_documented() {
        assert_eq!(INK.with_alpha(0.5), Rgba([0, 0, 0, 128]), "half, rounded");
        assert_eq!(INK.with_alpha(2.0).0[3], 255);
        assert_eq!(INK.with_alpha(-1.0).0[3], 0);
        assert_eq!(Rgba([1, 2, 3, 51]).alpha(), 0.2);
        assert_eq!(
            Stroke::dashed(INK, 2.0).dash,
            Some([8.0, 6.0]),
            "dashes of four widths, gaps of three"
        );
        assert_eq!(
            Stroke::solid(INK, 2.0),
            Stroke {
                colour: INK,
                width: 2.0,
                dash: None
            }
        );
        assert!((link_alpha(240) - 0.4).abs() < 1e-12, "0.8 √(60 / 240)");
        assert_eq!(link_alpha(0), link_alpha(1));
    }

    #[test]
    fn each_link_class_has_its_colour() {
        use crate::model::formation::LinkClass;
        assert_eq!(link_colour(LinkClass::VehicleLeader, false), LINK_LEADER);
        assert_eq!(link_colour(LinkClass::VehicleLeader, true), ATTRACTION);
        assert_eq!(link_colour(LinkClass::VehicleVehicle, true), LINK_VEHICLE);
        assert_eq!(link_colour(LinkClass::GroupLeader, false), LINK_LEVEL2);
        assert_eq!(link_colour(LinkClass::GroupVehicle, true), LINK_LEVEL2);
    }

    #[test]
    fn the_field_map_passes_through_its_stops_and_between_them_linearly() {
        assert_eq!(field_colour(0.0), Rgba::rgb(68, 1, 84));
        assert_eq!(field_colour(0.25), Rgba::rgb(59, 82, 139));
        assert_eq!(field_colour(0.5), Rgba::rgb(33, 145, 140));
        assert_eq!(field_colour(0.75), Rgba::rgb(94, 201, 98));
        assert_eq!(field_colour(1.0), Rgba::rgb(253, 231, 37));
        // Halfway between the second and third stops, rounded.
        assert_eq!(field_colour(0.375), Rgba::rgb(46, 114, 140));
    }

    #[test]
    fn css_variables_write_each_named_colour_in_hex() {
        let css = css_variables();
        assert!(
            css.starts_with(
                ":root {\n  --paper: #ffffff;\n  --ink: #000000;\n  --leader: #dc1414;\n"
            ),
            "{css}"
        );
        // Translucent colours carry their alpha; the field's scale ends in yellow.
        assert!(css.contains("  --goal: #14aa28cc;\n"), "{css}");
        assert!(css.ends_with("  --field-4: #fde725;\n}"), "{css}");
        assert_eq!(css.lines().count(), CSS_NAMED.len() + 2);
    }
}
