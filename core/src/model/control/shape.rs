//! The rigidity law's desired shapes and the graph it runs on: the named
//! shapes of [`NamedShape`] and the user's slots, in the leader's frame, and
//! a sparse rigid graph over the leader and the robots, each edge a desired
//! distance.
//!
//! The graph is built vertex by vertex — the leader first, then the robots
//! by their slot's distance from the leader — each new vertex linked to
//! earlier ones near it:
//!
//! - two earlier vertices it is not collinear with: a Henneberg type-I
//!   extension, which keeps a graph infinitesimally rigid (Tay & Whiteley
//!   1985; the survey of Oh, Park & Ahn 2015, sec. 4). The new vertex's two
//!   rows of the rigidity matrix are nonzero only in its own two columns,
//!   where they are the two non-parallel vectors p_v − p_u and p_v − p_w, so
//!   each extension raises the rank by exactly 2, from 1 for the first edge
//!   to 2V − 3 for V vertices: the rank of an infinitesimally rigid framework;
//! - and, from the fourth vertex on, a third earlier vertex not collinear
//!   with the other two: a trilateration step. Three distances to three
//!   non-collinear points fix a point, so, from the first triangle on,
//!   every realisation of the edge lengths is congruent to the shape
//!   (global rigidity; Eren et al. 2004). The distance-only law then
//!   cannot settle in a folded copy that meets every edge length — a
//!   minimally rigid graph would allow one — and losing one edge (a
//!   message not heard) leaves the rest rigid.
//!
//! That is 3V − 6 edges for V vertices: O(n) for n robots. Edges are as
//! short as the shape allows — a grid's span a cell or two — but a shape
//! with long straight runs needs long ones: a wedge's robot has no partner
//! off its own arm nearer than the other arm, about its row's distance
//! from the leader away, so a radio range shorter than that drops edges.
//! The earlier
//! vertices near a new one are found with a bucket grid, so the build is
//! about linear in n too (10 000 robots build in a fraction of a second).
//!
//! A shape whose slots lie on one line with the leader (the line and the
//! column, any shape of one robot, a circle of two) cannot be
//! infinitesimally rigid in the plane: every motion normal to the line is a
//! first-order flex. Its vertices are instead chained in their order along
//! the line, each linked to the two before it. Each consecutive three then
//! has all three distances, a degenerate triangle (|ac| = |ab| + |bc|) that
//! only a collinear realisation meets, so the shape is still unique up to
//! congruence (globally rigid as distances) — but the law's restoring force
//! against a robot's sideways displacement δ is second order in δ, so
//! bends out of the line straighten slowly. [`Formation::is_collinear`]
//! says which case a formation is.

use alloc::format;
use alloc::vec;
use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::{self, ConfigError};
use crate::base::controls::slot_not_finite;
use crate::base::controls::{NamedShape, Shape};
use crate::base::lang::Lang;
use crate::base::math;

/// A triangle whose sine of the angle at the new vertex is below this is
/// taken as collinear: its rows of the rigidity matrix would be parallel to
/// rounding, so it certifies nothing.
const COLLINEAR_SINE: f64 = 1e-9;

/// A Henneberg partner whose angle at the new vertex has at least this
/// sine (30°) is taken at once; a narrower one only when no candidate is wider.
const GOOD_SINE: f64 = 0.5;

/// How many earlier vertices near a new one are weighed as its partners.
const CANDIDATES: usize = 8;

/// One end of a desired distance: the leader or a robot (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Peer {
    /// The leader (the law's goal).
    Leader,
    /// A follower, by index.
    Robot(usize),
}

impl Peer {
    /// The graph's vertex number: 0 the leader, robot i is i + 1.
    #[cfg(test)]
    fn vertex(self) -> usize {
        match self {
            Self::Leader => 0,
            Self::Robot(i) => i + 1,
        }
    }

    fn of_vertex(v: usize) -> Self {
        if v == 0 {
            Self::Leader
        } else {
            Self::Robot(v - 1)
        }
    }
}

/// One of a robot's desired distances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// To whom.
    pub peer: Peer,
    /// The desired distance in metres.
    pub distance: f64,
}

/// One edge of the graph.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// One end.
    pub a: Peer,
    /// The other end.
    pub b: Peer,
    /// The desired distance in metres.
    pub distance: f64,
}

/// A desired shape and its rigid graph: one slot per robot in the leader's
/// frame (x ahead, y to the left, the leader at the origin), and per robot
/// the desired distances to its neighbours.
#[derive(Clone, Debug, PartialEq)]
pub struct Formation {
    slots: Vec<DVec2>,
    edges: Vec<Edge>,
    /// Robot i's links are `links[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<usize>,
    links: Vec<Link>,
    /// Robot i's robot neighbours, ascending, are
    /// `neighbours[neighbour_offsets[i]..neighbour_offsets[i + 1]]`.
    neighbour_offsets: Vec<usize>,
    neighbours: Vec<usize>,
    collinear: bool,
    globally_rigid: bool,
}

/// The named shape `shape` for `n` robots spaced `spacing` metres, in the
/// leader's frame; robot k takes slot k.
///
/// - Wedge: a V opening behind the leader, 60° across, robots alternately
///   on its left and right arm, `spacing` apart along each arm (so the
///   leader and the first two make an equilateral triangle).
/// - Line: abreast, the leader in the middle, alternately left and right.
/// - Column: in file behind the leader.
/// - Circle: evenly round the leader, the first behind it, on a radius of
///   `spacing` or, when that would bring neighbours closer than `spacing`,
///   as large as keeps them `spacing` apart.
/// - Grid: rows of ⌈√n⌉ behind the leader, `spacing` square, each row
///   centred behind it.
#[must_use]
pub fn named_slots(shape: NamedShape, n: usize, spacing: f64) -> Vec<DVec2> {
    let s = spacing;
    let count = |k: usize| f64::from(u32::try_from(k).unwrap_or(u32::MAX));
    (0..n)
        .map(|k| {
            // Alternating sides: robot 0 left, 1 right, 2 left, …, row k/2 + 1.
            let side = if k % 2 == 0 { 1.0 } else { -1.0 };
            let row = count(k / 2 + 1);
            match shape {
                NamedShape::Wedge => row * s * DVec2::new(-math::sqrt(3.0) / 2.0, side * 0.5),
                NamedShape::Line => DVec2::new(0.0, side * row * s),
                NamedShape::Column => DVec2::new(-count(k + 1) * s, 0.0),
                NamedShape::Circle => {
                    let pi = core::f64::consts::PI;
                    let half = pi / count(n);
                    let radius = if n > 6 {
                        s / (2.0 * math::sin(half))
                    } else {
                        s
                    };
                    radius * math::unit(pi + 2.0 * half * count(k))
                }
                NamedShape::Grid => {
                    let width = n.isqrt() + usize::from(n.isqrt() * n.isqrt() < n);
                    let (r, j) = (k / width, k % width);
                    let in_row = width.min(n - r * width);
                    let y = (count(in_row) - 1.0) / 2.0 - count(j);
                    DVec2::new(-count(r + 1) * s, y * s)
                }
            }
        })
        .collect()
}

impl Formation {
    /// The formation of `shape` for `robots` robots, a named shape spaced
    /// `spacing` metres (`controller.spacing_m`, or the vehicle potential's
    /// d0 when that is absent).
    ///
    /// # Errors
    /// On `controller.shape` when the slots are not one per robot, or one
    /// is not finite, sits on the leader or on another slot; on
    /// `controller.spacing_m` when a named shape's spacing is not a finite
    /// number above 0.
    pub fn new(shape: &Shape, robots: usize, spacing: f64) -> Result<Self, ConfigError> {
        match shape {
            Shape::Named(name) => {
                config::positive("controller.spacing_m", spacing)?;
                Self::from_slots(named_slots(*name, robots, spacing))
            }
            Shape::Slots(slots) => {
                if slots.len() != robots {
                    let n = slots.len();
                    return Err(ConfigError::new(
                        "controller.shape",
                        format!("has {n} slots for {robots} robots: it needs one slot per robot"),
                        format!(
                            "tem {n} posições para {robots} robôs: precisa de uma posição por robô"
                        ),
                    ));
                }
                Self::from_slots(slots.iter().map(|&[x, y]| DVec2::new(x, y)).collect())
            }
        }
    }

    /// The formation of these slots, one per robot.
    ///
    /// # Errors
    /// On `controller.shape` when a slot is not finite, sits on the leader
    /// (the origin) or on another slot: distinct points are what a rigid
    /// graph is made of.
    pub fn from_slots(slots: Vec<DVec2>) -> Result<Self, ConfigError> {
        let mut points = Vec::with_capacity(slots.len() + 1);
        points.push(DVec2::ZERO);
        points.extend_from_slice(&slots);
        check_points(&points)?;
        let mut order: Vec<usize> = (0..points.len()).collect();
        // The leader first, then by distance from it (ties by index): each
        // robot's partners are then found among the robots nearer the leader.
        order.sort_by(|&i, &j| {
            points[i]
                .length_squared()
                .total_cmp(&points[j].length_squared())
                .then(i.cmp(&j))
        });
        let third = (2..order.len())
            .find(|&m| !collinear(points[order[m]], points[order[0]], points[order[1]]));
        let (edges, collinear, globally_rigid) = match third {
            Some(m) => {
                // The first vertex off the line of the first two comes third.
                order[2..=m].rotate_right(1);
                let (edges, global) = henneberg(&points, &order);
                (edges, false, global)
            }
            None => (chain(&points), points.len() >= 3, true),
        };
        let robots = slots.len();
        let mut degree = vec![0usize; robots + 1];
        for e in &edges {
            for p in [e.a, e.b] {
                if let Peer::Robot(i) = p {
                    degree[i + 1] += 1;
                }
            }
        }
        for i in 0..robots {
            degree[i + 1] += degree[i];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut links = vec![
            Link {
                peer: Peer::Leader,
                distance: 0.0
            };
            offsets[robots]
        ];
        for e in &edges {
            for (me, peer) in [(e.a, e.b), (e.b, e.a)] {
                if let Peer::Robot(i) = me {
                    links[fill[i]] = Link {
                        peer,
                        distance: e.distance,
                    };
                    fill[i] += 1;
                }
            }
        }
        let mut neighbour_offsets = Vec::with_capacity(robots + 1);
        let mut neighbours = Vec::with_capacity(links.len());
        neighbour_offsets.push(0);
        for i in 0..robots {
            let from = neighbours.len();
            neighbours.extend(links[offsets[i]..offsets[i + 1]].iter().filter_map(
                |l| match l.peer {
                    Peer::Robot(j) => Some(j),
                    Peer::Leader => None,
                },
            ));
            neighbours[from..].sort_unstable();
            neighbour_offsets.push(neighbours.len());
        }
        Ok(Self {
            slots,
            edges,
            offsets,
            links,
            neighbour_offsets,
            neighbours,
            collinear,
            globally_rigid,
        })
    }

    /// The number of robots.
    #[must_use]
    pub fn robots(&self) -> usize {
        self.slots.len()
    }

    /// The slots, one per robot, in the leader's frame in metres.
    #[must_use]
    pub fn slots(&self) -> &[DVec2] {
        &self.slots
    }

    /// Where `peer` sits in the leader's frame (the leader at the origin;
    /// a robot beyond the count there too).
    #[must_use]
    pub fn position(&self, peer: Peer) -> DVec2 {
        match peer {
            Peer::Leader => DVec2::ZERO,
            Peer::Robot(i) => self.slots.get(i).copied().unwrap_or(DVec2::ZERO),
        }
    }

    /// Every edge of the graph once.
    #[must_use]
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The robots robot `robot` has an edge to, ascending (the graph the
    /// communication model listens for; none for a robot beyond the count).
    #[must_use]
    pub fn robot_neighbours(&self, robot: usize) -> &[usize] {
        let end = robot
            .checked_add(1)
            .and_then(|k| self.neighbour_offsets.get(k));
        match (self.neighbour_offsets.get(robot), end) {
            (Some(&from), Some(&to)) => &self.neighbours[from..to],
            _ => &[],
        }
    }

    /// Robot `robot`'s desired distances, to the leader or robots (none
    /// for a robot beyond the count).
    #[must_use]
    pub fn links(&self, robot: usize) -> &[Link] {
        let end = robot.checked_add(1).and_then(|k| self.offsets.get(k));
        match (self.offsets.get(robot), end) {
            (Some(&from), Some(&to)) => &self.links[from..to],
            _ => &[],
        }
    }

    /// Whether the leader and the slots lie on one line (three or more of
    /// them): the graph is then a chain along it, globally rigid as
    /// distances but not infinitesimally rigid (see the module's notes).
    #[must_use]
    pub fn is_collinear(&self) -> bool {
        self.collinear
    }

    /// Whether every vertex from the fourth on was linked to three earlier
    /// vertices that are not collinear (or the shape is collinear and
    /// chained): then every realisation of the edge lengths is congruent to
    /// the shape. False only when some robot's near earlier vertices all
    /// lay on one line with each other.
    #[must_use]
    pub fn is_globally_rigid(&self) -> bool {
        self.globally_rigid
    }
}

/// Every point finite and no two the same.
fn check_points(points: &[DVec2]) -> Result<(), ConfigError> {
    let name = |v: usize, lang: Lang| match (v, lang) {
        (0, Lang::En) => alloc::string::String::from("the leader"),
        (0, Lang::Pt) => alloc::string::String::from("o líder"),
        (_, Lang::En) => format!("slot {v}"),
        (_, Lang::Pt) => format!("a posição {v}"),
    };
    for (v, p) in points.iter().enumerate().skip(1) {
        if !p.is_finite() {
            return Err(slot_not_finite(v, p.x, p.y));
        }
    }
    let mut sorted: Vec<usize> = (0..points.len()).collect();
    sorted.sort_by(|&i, &j| {
        points[i]
            .x
            .total_cmp(&points[j].x)
            .then(points[i].y.total_cmp(&points[j].y))
            .then(i.cmp(&j))
    });
    for w in sorted.windows(2) {
        let (i, j) = (w[0].min(w[1]), w[0].max(w[1]));
        if points[i] == points[j] {
            let (x, y) = (points[j].x, points[j].y);
            return Err(ConfigError::new(
                "controller.shape",
                format!(
                    "slot {j} is at [{x}, {y}], where {} is: each robot needs a place of its own",
                    name(i, Lang::En)
                ),
                format!(
                    "a posição {j} está em [{}; {}], onde está {}: cada robô precisa do seu lugar",
                    Lang::Pt.number(x),
                    Lang::Pt.number(y),
                    name(i, Lang::Pt)
                ),
            ));
        }
    }
    Ok(())
}

/// Whether `v`, `a` and `b` lie on one line, to rounding.
fn collinear(v: DVec2, a: DVec2, b: DVec2) -> bool {
    sine(v, a, b) <= COLLINEAR_SINE
}

/// |sin| of the angle at `v` between the directions to `a` and `b` (0 when
/// either is `v` itself).
fn sine(v: DVec2, a: DVec2, b: DVec2) -> f64 {
    let (x, y) = (a - v, b - v);
    let scale = math::length(x) * math::length(y);
    if scale > 0.0 && scale.is_finite() {
        math::abs(x.perp_dot(y)) / scale
    } else {
        0.0
    }
}

fn edge(points: &[DVec2], a: usize, b: usize) -> Edge {
    Edge {
        a: Peer::of_vertex(a),
        b: Peer::of_vertex(b),
        distance: math::length(points[a] - points[b]),
    }
}

/// The collinear case: every vertex linked to the two before it along the line.
fn chain(points: &[DVec2]) -> Vec<Edge> {
    let far = points
        .iter()
        .copied()
        .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
        .unwrap_or(DVec2::X);
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| {
        far.dot(points[i])
            .total_cmp(&far.dot(points[j]))
            .then(i.cmp(&j))
    });
    let mut edges = Vec::with_capacity(2 * points.len());
    for m in 1..order.len() {
        edges.push(edge(points, order[m], order[m - 1]));
        if m >= 2 {
            edges.push(edge(points, order[m], order[m - 2]));
        }
    }
    edges
}

/// The general case: Henneberg type-I extensions with a trilateration
/// edge, in `order` (the first three not collinear). Also whether every
/// vertex from the fourth on got its trilateration edge.
fn henneberg(points: &[DVec2], order: &[usize]) -> (Vec<Edge>, bool) {
    let grid = Buckets::new(points);
    let mut rank = vec![0usize; points.len()];
    for (m, &v) in order.iter().enumerate() {
        rank[v] = m;
    }
    let mut edges = Vec::with_capacity(3 * points.len());
    let mut global = true;
    let mut near = Vec::with_capacity(CANDIDATES);
    for (m, &v) in order.iter().enumerate().skip(1) {
        let p = points[v];
        if m <= 2 {
            // The first edge, then the first triangle.
            for &u in &order[..m] {
                edges.push(edge(points, v, u));
            }
            continue;
        }
        grid.nearest(points, p, |j| rank[j] < m, &mut near);
        let Some(&u) = near.first() else {
            // Unreachable: m ≥ 3 earlier vertices are all in the grid.
            global = false;
            continue;
        };
        let pick = |near: &[usize]| -> Option<usize> {
            let wide = near[1..]
                .iter()
                .copied()
                .find(|&w| sine(p, points[u], points[w]) >= GOOD_SINE);
            wide.or_else(|| {
                near[1..]
                    .iter()
                    .copied()
                    .filter(|&w| !collinear(p, points[u], points[w]))
                    .max_by(|&a, &b| {
                        sine(p, points[u], points[a]).total_cmp(&sine(p, points[u], points[b]))
                    })
            })
        };
        // Some earlier vertex is off the line through p and u (the first
        // three are not collinear); when none of the near ones is, look at all.
        let w = pick(&near).or_else(|| {
            order[..m]
                .iter()
                .copied()
                .filter(|&w| w != u && !collinear(p, points[u], points[w]))
                .min_by(|&a, &b| {
                    (points[a] - p)
                        .length_squared()
                        .total_cmp(&(points[b] - p).length_squared())
                })
        });
        let Some(w) = w else {
            // Unreachable for distinct points with a non-collinear start;
            // a vertex left with one edge is what it would cost.
            edges.push(edge(points, v, u));
            global = false;
            continue;
        };
        edges.push(edge(points, v, u));
        edges.push(edge(points, v, w));
        let x = near
            .iter()
            .copied()
            .find(|&x| x != u && x != w && !collinear(points[x], points[u], points[w]));
        match x {
            Some(x) => edges.push(edge(points, v, x)),
            None => global = false,
        }
    }
    (edges, global)
}

/// A bucket grid over the points, for the earlier vertices near a new one.
struct Buckets {
    origin: DVec2,
    cell: f64,
    cols: usize,
    rows: usize,
    /// Cell c's points are `items[starts[c]..starts[c + 1]]`.
    starts: Vec<usize>,
    items: Vec<usize>,
}

impl Buckets {
    fn new(points: &[DVec2]) -> Self {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &p in points {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let extent = hi - lo;
        let n = points.len().max(1);
        let count = f64::from(u32::try_from(n).unwrap_or(u32::MAX));
        // About one point per cell, and never more cells than 4n + 16.
        let mut cell =
            math::sqrt(extent.x * extent.y / count).max(extent.x.max(extent.y) / (2.0 * count));
        if cell.is_nan() || cell <= 0.0 {
            cell = 1.0;
        }
        let span = |e: f64, cell: f64| {
            let k = math::floor(e / cell);
            if k < 4.0 * count {
                cast(k) + 1
            } else {
                4 * n
            }
        };
        let (mut cols, mut rows) = (1, 1);
        if extent.is_finite() && cell.is_finite() {
            (cols, rows) = (span(extent.x, cell), span(extent.y, cell));
            // A few doublings at most: the cell was chosen to fit.
            for _ in 0..8 {
                if cols.saturating_mul(rows) <= 4 * n + 16 {
                    break;
                }
                cell *= 2.0;
                (cols, rows) = (span(extent.x, cell), span(extent.y, cell));
            }
        }
        if cols.saturating_mul(rows) > 4 * n + 16 {
            // Slots spread past what f64 spans: one cell, every query a full scan.
            (cols, rows) = (1, 1);
        }
        let mut grid = Self {
            origin: lo,
            cell,
            cols,
            rows,
            starts: vec![0; cols * rows + 1],
            items: vec![0; points.len()],
        };
        for &p in points {
            let (c, r) = grid.cell_of(p);
            grid.starts[r * cols + c + 1] += 1;
        }
        for c in 0..cols * rows {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        for (i, &p) in points.iter().enumerate() {
            let (c, r) = grid.cell_of(p);
            grid.items[fill[r * cols + c]] = i;
            fill[r * cols + c] += 1;
        }
        grid
    }

    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let at = |x: f64, n: usize| {
            let k = math::floor(x / self.cell);
            if k <= 0.0 {
                0
            } else {
                cast(k).min(n - 1)
            }
        };
        (
            at(p.x - self.origin.x, self.cols),
            at(p.y - self.origin.y, self.rows),
        )
    }

    /// The up to [`CANDIDATES`] points nearest `p` that `eligible` admits,
    /// nearest first (ties by index), into `out`.
    fn nearest(
        &self,
        points: &[DVec2],
        p: DVec2,
        eligible: impl Fn(usize) -> bool,
        out: &mut Vec<usize>,
    ) {
        out.clear();
        let (c0, r0) = self.cell_of(p);
        let key = |j: usize| ((points[j] - p).length_squared(), j);
        let worse = |a: (f64, usize), b: (f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        let reach = self.cols.max(self.rows);
        for ring in 0..=reach {
            // The cells at Chebyshev distance `ring` from p's.
            let (c_lo, c_hi) = (c0.saturating_sub(ring), (c0 + ring).min(self.cols - 1));
            let (r_lo, r_hi) = (r0.saturating_sub(ring), (r0 + ring).min(self.rows - 1));
            for r in r_lo..=r_hi {
                // Only the ring's own cells: whole rows at its top and
                // bottom, its two sides in between.
                let edge_row = r.abs_diff(r0) == ring;
                let sides = if edge_row {
                    [None, None]
                } else {
                    [c0.checked_sub(ring), Some(c0 + ring)]
                };
                let cells = (c_lo..=c_hi)
                    .filter(|_| edge_row)
                    .chain(sides.into_iter().flatten().filter(|&c| c < self.cols));
                for c in cells {
                    let cell = r * self.cols + c;
                    for &j in &self.items[self.starts[cell]..self.starts[cell + 1]] {
                        if !eligible(j) {
                            continue;
                        }
                        let at = out.partition_point(|&o| worse(key(o), key(j)).is_lt());
                        if at < CANDIDATES {
                            out.insert(at, j);
                            out.truncate(CANDIDATES);
                        }
                    }
                }
            }
            // Everything beyond this ring is at least `ring` cells away.
            let bound = f64::from(u32::try_from(ring).unwrap_or(u32::MAX)) * self.cell;
            if out.len() == CANDIDATES && out.last().is_some_and(|&j| key(j).0 <= bound * bound) {
                break;
            }
        }
    }
}

/// A non-negative whole number as an index (saturating).
fn cast(k: f64) -> usize {
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "k is a non-negative whole number below 4n, checked by the callers"
    )]
    let i = k as usize;
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::Rng;

    const SHAPES: [NamedShape; 5] = [
        NamedShape::Wedge,
        NamedShape::Line,
        NamedShape::Column,
        NamedShape::Circle,
        NamedShape::Grid,
    ];

    /// The rank of a dense matrix (rows of equal length), by Gaussian
    /// elimination with partial pivoting; pivots below `tol` are zero.
    fn rank(mut m: Vec<Vec<f64>>, tol: f64) -> usize {
        let cols = m.first().map_or(0, Vec::len);
        let mut r = 0;
        for c in 0..cols {
            let Some(p) = (r..m.len()).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            else {
                break;
            };
            if m[p][c].abs() <= tol {
                continue;
            }
            m.swap(r, p);
            let (top, rest) = m.split_at_mut(r + 1);
            let pivot = &top[r];
            for row in rest {
                let f = row[c] / pivot[c];
                for (x, y) in row[c..].iter_mut().zip(&pivot[c..]) {
                    *x -= f * y;
                }
            }
            r += 1;
        }
        r
    }

    /// The rigidity matrix R(p): a row per edge, with p_a − p_b in a's
    /// columns and p_b − p_a in b's.
    fn rigidity_matrix(f: &Formation) -> Vec<Vec<f64>> {
        let v = f.robots() + 1;
        f.edges()
            .iter()
            .map(|e| {
                let mut row = vec![0.0; 2 * v];
                let d = f.position(e.a) - f.position(e.b);
                let (a, b) = (e.a.vertex(), e.b.vertex());
                row[2 * a] = d.x;
                row[2 * a + 1] = d.y;
                row[2 * b] = -d.x;
                row[2 * b + 1] = -d.y;
                row
            })
            .collect()
    }

    fn rigidity_rank(f: &Formation) -> usize {
        let scale = f.edges().iter().map(|e| e.distance).fold(0.0, f64::max);
        rank(rigidity_matrix(f), 1e-9 * scale.max(1.0))
    }

    fn random_slots(rng: &mut Rng, n: usize, side: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|_| [rng.uniform(-side, side), rng.uniform(-side, side)])
            .collect()
    }

    #[test]
    fn every_non_collinear_shape_is_infinitesimally_rigid_up_to_50_robots() {
        for name in SHAPES {
            for n in 1..=50 {
                let f =
                    Formation::new(&Shape::Named(name), n, 6.0).unwrap_or_else(|e| panic!("{e}"));
                let v = n + 1;
                let r = rigidity_rank(&f);
                assert!(f.edges().len() <= 3 * v, "{name:?} {n}: sparse");
                if f.is_collinear() {
                    // A line's rows all lie along it: rank V − 1, short of 2V − 3.
                    assert_eq!(r, v - 1, "{name:?} {n}");
                    assert!(
                        matches!(name, NamedShape::Line | NamedShape::Column)
                            || (name == NamedShape::Circle && n == 2)
                            || n == 1,
                        "{name:?} {n} is not meant to be collinear"
                    );
                } else {
                    assert_eq!(
                        r,
                        2 * v - 3,
                        "{name:?} {n}: rank {r} of {} edges",
                        f.edges().len()
                    );
                    assert!(f.is_globally_rigid(), "{name:?} {n}");
                }
            }
        }
    }

    #[test]
    fn random_slots_are_infinitesimally_rigid() {
        let mut rng = Rng::new(5);
        for trial in 0..60 {
            let n = 2 + trial % 49;
            let slots = random_slots(&mut rng, n, 20.0);
            let f = Formation::new(&Shape::Slots(slots), n, 1.0).unwrap_or_else(|e| panic!("{e}"));
            assert!(!f.is_collinear());
            assert_eq!(
                rigidity_rank(&f),
                2 * (n + 1) - 3,
                "trial {trial}, {n} robots"
            );
            assert!(f.is_globally_rigid() && f.edges().len() <= 3 * (n + 1));
        }
        // Clustered and lined-up slots, where near partners are collinear.
        let mut slots: Vec<[f64; 2]> = (1..30).map(|k| [-f64::from(k), 0.0]).collect();
        slots.push([0.0, 3.0]);
        let f = Formation::new(&Shape::Slots(slots), 30, 1.0).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            rigidity_rank(&f),
            2 * 31 - 3,
            "a column and one robot beside the leader"
        );
    }

    #[test]
    fn ten_thousand_robots_get_a_sparse_graph_with_its_certificate() {
        let mut rng = Rng::new(9);
        for shape in [
            Shape::Named(NamedShape::Grid),
            Shape::Named(NamedShape::Wedge),
            Shape::Slots(random_slots(&mut rng, 10_000, 300.0)),
        ] {
            let f = Formation::new(&shape, 10_000, 2.0).unwrap_or_else(|e| panic!("{e}"));
            assert!(f.edges().len() <= 3 * 10_001, "{}", f.edges().len());
            assert!(f.is_globally_rigid());
            // The certificate itself: in build order (the leader, then by
            // distance), each vertex from the third on has two edges to
            // earlier vertices it is not collinear with.
            let p = |peer: Peer| f.position(peer);
            let mut order: Vec<Peer> = (0..10_000).map(Peer::Robot).collect();
            order.sort_by(|&a, &b| p(a).length_squared().total_cmp(&p(b).length_squared()));
            let mut earlier = vec![false; 10_001];
            earlier[0] = true;
            let mut short = 0;
            for (m, &v) in order.iter().enumerate() {
                let back: Vec<DVec2> = f
                    .links(v.vertex() - 1)
                    .iter()
                    .filter(|l| earlier[l.peer.vertex()])
                    .map(|l| p(l.peer))
                    .collect();
                let ok = back
                    .iter()
                    .any(|&a| back.iter().any(|&b| !collinear(p(v), a, b)));
                if !ok {
                    short += 1;
                    assert!(m <= 1, "{m}: {back:?}");
                }
                earlier[v.vertex()] = true;
            }
            assert!(short <= 2, "only the first robots may lack two partners");
            for e in f.edges() {
                assert!((e.distance - math::length(p(e.a) - p(e.b))).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn the_named_shapes_sit_behind_or_beside_the_leader_spaced_as_asked() {
        let s = 6.0;
        for name in SHAPES {
            for n in [1, 2, 3, 4, 7, 12, 30] {
                let slots = named_slots(name, n, s);
                assert_eq!(slots.len(), n);
                let mut least = f64::INFINITY;
                for (i, a) in slots.iter().enumerate() {
                    assert!(
                        math::length(*a) >= s - 1e-9,
                        "{name:?} {n}: {a} is off the leader"
                    );
                    if name != NamedShape::Circle {
                        assert!(a.x <= 1e-9, "{name:?} {n}: {a} ahead of the leader");
                    }
                    for b in &slots[i + 1..] {
                        least = least.min(math::length(*a - *b));
                    }
                }
                if n > 1 {
                    assert!(
                        least >= s - 1e-9,
                        "{name:?} {n}: two robots {least} m apart"
                    );
                }
            }
        }
        let w = named_slots(NamedShape::Wedge, 4, 2.0);
        assert!(
            math::length(w[0] - w[1]) - 2.0 < 1e-12,
            "the first triangle is equilateral"
        );
        assert!(
            w[0].y > 0.0 && w[1].y < 0.0 && w[2].y > w[0].y,
            "left, right, left"
        );
        assert_eq!(
            named_slots(NamedShape::Column, 2, 2.0),
            [DVec2::new(-2.0, 0.0), DVec2::new(-4.0, 0.0)]
        );
        assert_eq!(
            named_slots(NamedShape::Line, 2, 2.0),
            [DVec2::new(0.0, 2.0), DVec2::new(0.0, -2.0)]
        );
        let g = named_slots(NamedShape::Grid, 5, 1.0);
        assert_eq!(
            g[..3],
            [
                DVec2::new(-1.0, 1.0),
                DVec2::new(-1.0, 0.0),
                DVec2::new(-1.0, -1.0)
            ]
        );
        assert_eq!(g[3..], [DVec2::new(-2.0, 0.5), DVec2::new(-2.0, -0.5)]);
        let c = named_slots(NamedShape::Circle, 12, 1.0);
        assert!(
            (math::length(c[0] - c[1]) - 1.0).abs() < 1e-12,
            "neighbours on the circle 1 m apart"
        );
        assert!(
            (c[0] - DVec2::new(-1.0 / (2.0 * math::sin(core::f64::consts::PI / 12.0)), 0.0))
                .length()
                < 1e-12
        );
    }

    #[test]
    fn a_collinear_shape_is_chained_two_back_along_its_line() {
        let f = Formation::new(&Shape::Named(NamedShape::Line), 6, 2.0)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(f.is_collinear() && f.is_globally_rigid());
        assert_eq!(f.edges().len(), 2 * 7 - 3);
        // Along the line: robots 4, 2, 0, the leader, 1, 3, 5 (y = 6 … −6).
        let leader = [
            Peer::Robot(0),
            Peer::Robot(2),
            Peer::Robot(1),
            Peer::Robot(3),
        ];
        let mut got: Vec<Peer> = f
            .edges()
            .iter()
            .filter(|e| e.a == Peer::Leader || e.b == Peer::Leader)
            .map(|e| if e.a == Peer::Leader { e.b } else { e.a })
            .collect();
        got.sort();
        let mut want = leader.to_vec();
        want.sort();
        assert_eq!(got, want, "the leader's two neighbours on each side");
        let ends: Vec<f64> = f.links(5).iter().map(|l| l.distance).collect();
        assert_eq!(
            ends,
            [2.0, 4.0],
            "the last robot: to the next and the one after"
        );
    }

    #[test]
    fn each_robot_lists_its_edges_with_their_distances() {
        let f = Formation::new(&Shape::Named(NamedShape::Wedge), 7, 3.0)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut count = 0;
        for i in 0..7 {
            for l in f.links(i) {
                count += 1;
                let want = math::length(f.position(Peer::Robot(i)) - f.position(l.peer));
                assert!((l.distance - want).abs() < 1e-12);
                assert!(f
                    .edges()
                    .iter()
                    .any(|e| (e.a, e.b) == (Peer::Robot(i), l.peer)
                        || (e.b, e.a) == (Peer::Robot(i), l.peer)));
            }
        }
        let to_leader = f
            .edges()
            .iter()
            .filter(|e| e.a == Peer::Leader || e.b == Peer::Leader)
            .count();
        assert_eq!(
            count,
            2 * f.edges().len() - to_leader,
            "every robot end of every edge"
        );
        assert!(f.links(7).is_empty() && f.links(usize::MAX).is_empty());
        for i in 0..7 {
            let mut want: Vec<usize> = f
                .links(i)
                .iter()
                .filter_map(|l| match l.peer {
                    Peer::Robot(j) => Some(j),
                    Peer::Leader => None,
                })
                .collect();
            want.sort_unstable();
            assert_eq!(f.robot_neighbours(i), want, "robot {i}, ascending");
        }
        assert!(f.robot_neighbours(7).is_empty() && f.robot_neighbours(usize::MAX).is_empty());
    }

    #[test]
    fn wrong_slots_are_refused_naming_the_shape_and_the_counts() {
        let slots = Shape::Slots(vec![[-1.0, 0.0], [-2.0, 0.0]]);
        let e = Formation::new(&slots, 3, 1.0)
            .err()
            .unwrap_or_else(|| panic!("accepted"));
        assert_eq!(e.key, "controller.shape");
        assert!(
            e.message.contains("2 slots") && e.message.contains("3 robots"),
            "{}",
            e.message
        );
        let e = Formation::new(&slots, 1, 1.0)
            .err()
            .unwrap_or_else(|| panic!("accepted"));
        assert!(
            e.message.contains("2 slots") && e.message.contains("1 robots"),
            "{}",
            e.message
        );
        assert!(Formation::new(&slots, 2, 1.0).is_ok());
        for (bad, says) in [
            (vec![[-1.0, 0.0], [-1.0, 0.0]], "where slot 1 is"),
            (vec![[-1.0, 0.0], [0.0, 0.0]], "where the leader is"),
            (vec![[f64::NAN, 0.0], [1.0, 0.0]], "not finite"),
            (vec![[1.0, f64::INFINITY], [1.0, 0.0]], "not finite"),
        ] {
            let e = Formation::new(&Shape::Slots(bad), 2, 1.0)
                .err()
                .unwrap_or_else(|| panic!("accepted"));
            assert_eq!(e.key, "controller.shape");
            assert!(e.message.contains(says), "{}", e.message);
        }
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = Formation::new(&Shape::Named(NamedShape::Grid), 3, s)
                .err()
                .unwrap_or_else(|| panic!("accepted"));
            assert_eq!(e.key, "controller.spacing_m");
        }
        assert!(Formation::new(&Shape::Named(NamedShape::Grid), 0, 1.0)
            .is_ok_and(|f| f.edges().is_empty()));
        // Finite but huge, or tiny: no panic, a graph all the same.
        for scale in [1e300, 1e-300] {
            let f = Formation::new(
                &Shape::Slots(vec![[scale, 0.0], [0.0, scale], [-scale, scale]]),
                3,
                1.0,
            );
            assert!(f.is_ok());
        }
    }
}
