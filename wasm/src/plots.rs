//! Live plots of the run beside the world, drawn by `plotters` on a canvas:
//! energy (total, kinetic, potential — the Lyapunov function of sec. 2.3),
//! minimum separation, each robot's distance to the leader, and robots
//! tracking the log, over simulated time. The same history exports as CSV.
//! The titles and legends are in the page's language: it hands them over
//! from its catalogue (web/i18n), English when it does not.

use formica_core::history::{History, Sample};
use formica_core::render::style::{self, Rgba};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use crate::Formica;

/// A canvas narrower than this stacks the four plots in one column.
const TWO_COLUMNS_FROM_PX: u32 = 560;
/// Font of titles and tick labels.
/// The plots' font. plotters measures text with a `<span>` whose style
/// attribute names the family and the size; the page's CSP admits exactly
/// those attributes by hash (sans-serif at 10 and 13 px: tests/src/serve.rs),
/// so a new font or size needs its hash there and in web/index.html.
const FONT: &str = "sans-serif";

type Area = DrawingArea<CanvasBackend, Shift>;

/// What plotters' drawing on a canvas fails with.
type DrawError = DrawingAreaErrorKind<<CanvasBackend as DrawingBackend>::ErrorType>;

/// Why the plots cannot be drawn.
#[derive(Debug, thiserror::Error)]
enum PlotError {
    /// One plot failed, named by its title.
    #[error("cannot draw the {title} plot: {source}")]
    Panel {
        /// The plot's title.
        title: String,
        /// plotters' words.
        source: DrawError,
    },
    /// Clearing or presenting the whole canvas failed.
    #[error("{0}")]
    Canvas(#[source] DrawError),
}

/// A colour of the core's palette, as plotters takes it (opaque).
fn rgb(c: Rgba) -> RGBColor {
    let [r, g, b, _] = c.0;
    RGBColor(r, g, b)
}

/// One line of a plot.
struct Series {
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
    width: u32,
    /// Whether the panel's legend names it.
    labelled: bool,
}

impl Series {
    fn of(label: &str, colour: RGBColor, width: u32, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            colour,
            points: points.into_iter().filter(|p| p.1.is_finite()).collect(),
            width,
            labelled: true,
        }
    }
}

fn over_time(h: &History, value: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    h.samples().iter().map(|s| (s.time, value(s))).collect()
}

/// The y range of `series`, padded a little, never empty.
fn y_range(series: &[Series], floor_at_zero: bool) -> core::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(_, y) in &s.points {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    if floor_at_zero && lo >= 0.0 {
        lo = 0.0;
    }
    // A flat line (no robot tracking, a formation at rest) gets a span its
    // tick labels can tell apart — not "0.0 0.0 0.0" over a billionth.
    let flat = hi - lo <= 1e-6 * hi.abs().max(lo.abs()).max(1.0);
    let pad = if flat {
        (0.1 * hi.abs()).max(0.5)
    } else {
        (hi - lo) * 0.08
    };
    (lo - if floor_at_zero && lo == 0.0 { 0.0 } else { pad })..(hi + pad)
}

/// The plots' words: titles, legends, and `robot {n}` for a robot's line.
#[derive(serde::Deserialize)]
#[serde(default)]
struct Words {
    energy: String,
    total: String,
    kinetic: String,
    potential: String,
    robot: String,
    inspected: String,
    largest: String,
    mean: String,
    smallest: String,
    distance: String,
    distance_per_robot: String,
    separation: String,
    tracking: String,
    time: String,
    waiting: String,
    /// The decimal mark of the axes' numbers (`.` or `,`).
    decimal: String,
}

impl Default for Words {
    fn default() -> Self {
        let w = |s: &str| s.to_owned();
        Self {
            energy: w("energy (Lyapunov function)"),
            total: w("total"),
            kinetic: w("kinetic"),
            potential: w("potential"),
            robot: w("robot {n}"),
            inspected: w("robot {n} (inspected)"),
            largest: w("largest"),
            mean: w("mean"),
            smallest: w("smallest"),
            distance: w("distance to the leader, m"),
            distance_per_robot: w("distance to the leader, m (a line per robot)"),
            separation: w("minimum separation, m"),
            tracking: w("robots tracking the log"),
            time: w("time, s"),
            waiting: w("no data yet: press ▶ Play or Step"),
            decimal: w("."),
        }
    }
}

/// One plot: its title, lines, whether its y axis starts at zero, whether it
/// has a legend (of its labelled lines).
struct Panel {
    title: String,
    series: Vec<Series>,
    from_zero: bool,
    legend: bool,
}

/// An axis' number as plotters writes it, with `decimal` for its point.
fn tick_text(v: f64, decimal: &str) -> String {
    let text = <RangedCoordf64 as ValueFormatter<f64>>::format(&v);
    if decimal == "." {
        text
    } else {
        text.replace('.', decimal)
    }
}

fn plot(
    area: &Area,
    panel: &Panel,
    x: core::ops::Range<f64>,
    words: &Words,
) -> Result<(), PlotError> {
    let err = |source| PlotError::Panel {
        title: panel.title.clone(),
        source,
    };
    let mut chart = ChartBuilder::on(area)
        .margin(6)
        .caption(&panel.title, (FONT, 13))
        .x_label_area_size(32)
        .y_label_area_size(46)
        .build_cartesian_2d(x, y_range(&panel.series, panel.from_zero))
        .map_err(err)?;
    let tick = |v: &f64| tick_text(*v, &words.decimal);
    chart
        .configure_mesh()
        .x_labels(5)
        .y_labels(4)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_desc(&words.time)
        .axis_desc_style((FONT, 10))
        .label_style((FONT, 10))
        .light_line_style(rgb(style::plot::GRID))
        .draw()
        .map_err(err)?;
    for s in &panel.series {
        let style = ShapeStyle::from(&s.colour).stroke_width(s.width);
        let drawn = chart
            .draw_series(LineSeries::new(s.points.iter().copied(), style))
            .map_err(err)?;
        if panel.legend && s.labelled {
            let c = s.colour;
            drawn.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2))
            });
        }
    }
    if panel.legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 10))
            .background_style(rgb(style::PAPER).mix(0.85))
            .border_style(rgb(style::plot::LEGEND_BORDER))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// The total energy and its kinetic and potential parts.
fn energy_panel(h: &History, words: &Words) -> Panel {
    Panel {
        title: words.energy.clone(),
        series: vec![
            Series::of(
                &words.total,
                rgb(style::plot::MAIN),
                2,
                over_time(h, Sample::energy),
            ),
            Series::of(
                &words.kinetic,
                rgb(style::plot::HIGH),
                1,
                over_time(h, |s| s.kinetic),
            ),
            Series::of(
                &words.potential,
                rgb(style::plot::LOW),
                1,
                over_time(h, |s| s.potential),
            ),
        ],
        from_zero: false,
        legend: true,
    }
}

/// A legend names every robot's line up to this many robots; beyond, only
/// the inspected robot's (drawn bold).
const NAMED_ROBOTS: usize = 8;

/// Each robot's distance to the leader, or the smallest, mean and largest
/// beyond the history's per-robot limit. `inspected`: the robot the
/// inspector shows, whose line is bold and always named.
fn distance_panel(h: &History, words: &Words, inspected: Option<usize>) -> Panel {
    let n = h.robots();
    let per_robot = h.robot_distances(0).next().is_some();
    let series = if per_robot {
        (0..n)
            .map(|i| {
                #[expect(clippy::cast_precision_loss, reason = "at most 64 robots")]
                let hue = i as f64 / n.max(1) as f64;
                let rgb = HSLColor(hue, 0.7, 0.42).to_backend_color().rgb;
                let points = h
                    .samples()
                    .iter()
                    .zip(h.robot_distances(i))
                    .map(|(s, d)| (s.time, f64::from(d)))
                    .collect();
                let chosen = inspected == Some(i);
                let name = if chosen {
                    &words.inspected
                } else {
                    &words.robot
                };
                let mut line = Series::of(
                    &name.replace("{n}", &(i + 1).to_string()),
                    RGBColor(rgb.0, rgb.1, rgb.2),
                    if chosen { 3 } else { 1 },
                    points,
                );
                line.labelled = chosen || n <= NAMED_ROBOTS;
                line
            })
            .collect()
    } else {
        vec![
            Series::of(
                &words.largest,
                rgb(style::plot::HIGH),
                1,
                over_time(h, |s| s.leader_distance[2]),
            ),
            Series::of(
                &words.mean,
                rgb(style::plot::MAIN),
                2,
                over_time(h, |s| s.leader_distance[1]),
            ),
            Series::of(
                &words.smallest,
                rgb(style::plot::LOW),
                1,
                over_time(h, |s| s.leader_distance[0]),
            ),
        ]
    };
    let legend = series.iter().any(|s| s.labelled);
    Panel {
        title: if per_robot && n > NAMED_ROBOTS {
            words.distance_per_robot.clone()
        } else {
            words.distance.clone()
        },
        series,
        from_zero: true,
        legend,
    }
}

/// A panel of one series from zero, without a legend.
fn single(title: &str, colour: RGBColor, points: Vec<(f64, f64)>) -> Panel {
    Panel {
        title: title.to_owned(),
        series: vec![Series::of(title, colour, 2, points)],
        from_zero: true,
        legend: false,
    }
}

/// A panel's title over the words saying its data is still to come: a run
/// of under two samples has no time axis to draw.
fn waiting(area: &Area, title: &str, words: &Words) -> Result<(), PlotError> {
    let err = |source| PlotError::Panel {
        title: title.to_owned(),
        source,
    };
    let inner = area.titled(title, (FONT, 13)).map_err(err)?;
    let (w, h) = inner.dim_in_pixel();
    let ink = rgb(style::INK);
    let style = TextStyle::from((FONT, 13).into_font()).color(&ink).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    #[expect(
        clippy::cast_possible_wrap,
        reason = "a canvas is far under 2^31 pixels"
    )]
    let centre = ((w / 2) as i32, (h / 2) as i32);
    inner
        .draw(&Text::new(words.waiting.as_str(), centre, style))
        .map_err(err)
}

fn draw_all(
    root: &Area,
    h: &History,
    words: &Words,
    inspected: Option<usize>,
) -> Result<(), PlotError> {
    root.fill(&rgb(style::PAPER)).map_err(PlotError::Canvas)?;
    let samples = h.samples();
    let t0 = samples.first().map_or(0.0, |s| s.time);
    let t1 = samples.last().map_or(1.0, |s| s.time).max(t0 + 1e-6);
    let (w, _) = root.dim_in_pixel();
    let areas = if w >= TWO_COLUMNS_FROM_PX {
        root.split_evenly((2, 2))
    } else {
        root.split_evenly((4, 1))
    };
    let panels = [
        energy_panel(h, words),
        single(
            &words.separation,
            rgb(style::plot::SEPARATION),
            over_time(h, |s| s.min_separation),
        ),
        distance_panel(h, words, inspected),
        single(
            &words.tracking,
            rgb(style::plot::TRACKING),
            over_time(h, |s| f64::from(s.tracking)),
        ),
    ];
    for (area, panel) in areas.iter().zip(&panels) {
        if samples.len() < 2 {
            waiting(area, &panel.title, words)?;
        } else {
            plot(area, panel, t0..t1, words)?;
        }
    }
    root.present().map_err(PlotError::Canvas)
}

#[wasm_bindgen]
impl Formica {
    /// Draws the live plots on `canvas`, at its pixel size, with `words`
    /// (`{ energy, total, kinetic, potential, robot: "robot {n}",
    /// inspected: "robot {n} (inspected)", largest, mean, smallest,
    /// distance, distance_per_robot, separation, tracking, time, waiting }`,
    /// each optional; none: English) for their titles, axes and legends.
    ///
    /// # Errors
    /// When the canvas has no 2D context, `words` is no such object, or
    /// plotters fails, in words.
    #[wasm_bindgen(js_name = drawPlots)]
    pub fn draw_plots(&self, canvas: HtmlCanvasElement, words: JsValue) -> Result<(), JsError> {
        let words: Words = if words.is_undefined() || words.is_null() {
            Words::default()
        } else {
            serde_wasm_bindgen::from_value(words).map_err(crate::js_err)?
        };
        let backend = CanvasBackend::with_canvas_object(canvas)
            .ok_or_else(|| JsError::new("the plot canvas has no 2D context"))?;
        draw_all(
            &backend.into_drawing_area(),
            &self.history,
            &words,
            self.look.inspected(),
        )
        .map_err(crate::js_err)
    }

    /// The plotted history as CSV (see `formica_core::history::History::csv`).
    #[wasm_bindgen(js_name = historyCsv)]
    #[must_use]
    pub fn history_csv(&self) -> String {
        self.history.csv()
    }

    /// Samples in the history.
    #[wasm_bindgen(js_name = historyLength)]
    #[must_use]
    pub fn history_length(&self) -> usize {
        self.history.samples().len()
    }
}

#[cfg(test)]
mod tests {
    use super::tick_text;

    #[test]
    fn an_axis_number_takes_the_page_s_decimal_mark() {
        assert_eq!(tick_text(2.5, "."), "2.5");
        assert_eq!(tick_text(2.5, ","), "2,5");
        assert_eq!(tick_text(-0.25, ","), "-0,25");
        // Whole numbers keep plotters' one decimal.
        assert_eq!(tick_text(10.0, ","), "10,0");
    }
}
