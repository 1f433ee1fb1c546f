//! Robot–robot forces: the all-pairs pass over flat `f32` lanes, its
//! backends (AVX, SSE2, wasm SIMD128, portable scalars) chosen at run time,
//! and a straightforward scalar baseline to measure them against.
#![expect(
    clippy::inline_always,
    reason = "lane operations must inline into the function compiled with the lanes' target feature, or each would be a call through a frame without it"
)]

mod bands;
mod kernel;
mod lanes;
#[cfg(target_arch = "wasm32")]
mod wasm;
#[cfg(target_arch = "x86_64")]
mod x86;

use alloc::vec::Vec;

use crate::base::blocks::for_blocks;
use crate::base::config::PotentialKind;
use crate::model::formation::{Topology, GROUP_LEADERS_SET};
use crate::model::potential::Potential;
use crate::world::cells::CellList;

/// The lane value of [`GROUP_LEADERS_SET`] in [`PairLanes::set`].
const LEADERS_SET_LANE: f32 = GROUP_LEADERS_SET as f32;
/// The set value of padding lanes: equal to no robot's set.
const PAD_SET: f32 = -1.0;
/// Lanes the kernel takes at once; arrays are padded by this many entries.
pub const LANES: usize = 8;

/// Shape of the potential, as the kernel dispatches on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// V_I1.
    Spring,
    /// V_I2.
    Constant,
    /// V_I3.
    Log,
}

impl From<PotentialKind> for Shape {
    fn from(k: PotentialKind) -> Self {
        match k {
            PotentialKind::Spring => Self::Spring,
            PotentialKind::Constant => Self::Constant,
            PotentialKind::Log => Self::Log,
        }
    }
}

/// One pair class's potential in `f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowParams {
    /// ξ.
    pub xi: f32,
    /// d0.
    pub d0: f32,
    /// d1, the cutoff and the bump's end.
    pub d1: f32,
    /// The bump's start a (d1 without the bump).
    pub bump_a: f32,
    /// 1/(d1 − a) (0 without the bump).
    pub inv_bump_width: f32,
}

impl RowParams {
    #[expect(clippy::cast_possible_truncation, reason = "the kernel works in f32")]
    fn from_potential(p: &Potential) -> Self {
        let a = p.bump_a.unwrap_or(p.d1);
        Self {
            xi: p.xi as f32,
            d0: p.d0 as f32,
            d1: p.d1 as f32,
            bump_a: a as f32,
            inv_bump_width: if p.d1 > a {
                (1.0 / (p.d1 - a)) as f32
            } else {
                0.0
            },
        }
    }
}

/// How the pass finds the partners of a robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Neighbours {
    /// Every other robot: for small formations and a range d1 that covers the arena.
    AllPairs,
    /// The robots of the neighbouring cells of a uniform grid of cell d1, rebuilt each step.
    Grid,
}

impl Neighbours {
    /// A short name, for reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::AllPairs => "all_pairs",
            Self::Grid => "grid",
        }
    }
}

/// Below this many robots the all-pairs pass is used whatever the range:
/// sorting into cells would cost more than it saves.
pub const GRID_MIN_ROBOTS: usize = 128;

/// Everything the pass needs besides the lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairParams {
    /// How partners are found.
    pub neighbours: Neighbours,
    /// Potential shape of every link.
    pub shape: Shape,
    /// Whether the bump scales the force.
    pub bump: bool,
    /// The vehicle–vehicle class (index 0) and the group-leader class (index 1).
    pub rows: [RowParams; 2],
    /// The clearance threshold ξ_max1 a robot judges its links by.
    pub xi_max: f32,
    /// Whether robots drop links for lack of clearance (sec. 3.3.2).
    pub breaking: bool,
}

impl PairParams {
    /// The pair parameters of a formation in an arena of `arena` metres:
    /// the neighbour grid when the range d1 is shorter than the arena's
    /// diagonal and there are at least [`GRID_MIN_ROBOTS`] robots.
    #[must_use]
    pub fn new(topology: &Topology, xi_max: f64, breaking: bool, arena: glam::DVec2) -> Self {
        let vv = topology.potential(crate::model::formation::LinkClass::VehicleVehicle);
        let gv = topology.potential(crate::model::formation::LinkClass::GroupVehicle);
        #[expect(clippy::cast_possible_truncation, reason = "the kernel works in f32")]
        let xi_max = xi_max as f32;
        let d1 = vv.d1.max(gv.d1);
        let neighbours = if topology.len() >= GRID_MIN_ROBOTS && d1 * d1 < arena.length_squared() {
            Neighbours::Grid
        } else {
            Neighbours::AllPairs
        };
        Self {
            neighbours,
            shape: vv.kind.into(),
            bump: vv.bump_a.is_some(),
            rows: [
                RowParams::from_potential(&vv),
                RowParams::from_potential(&gv),
            ],
            xi_max,
            breaking,
        }
    }
}

/// The pass's input and output as flat `f32` arrays, padded by [`LANES`]
/// entries that take part in no pair.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairLanes {
    len: usize,
    /// Control point x.
    pub x: Vec<f32>,
    /// Control point y.
    pub y: Vec<f32>,
    /// Pair set, as a lane value.
    pub set: Vec<f32>,
    /// Unit direction of the obstacle repulsion, x (0 when there is none).
    pub rx: Vec<f32>,
    /// Unit direction of the obstacle repulsion, y.
    pub ry: Vec<f32>,
    /// 1 where the robot judges its links by clearance (breaking on and repulsion felt), else 0.
    pub judges: Vec<f32>,
    /// Output: pair force x.
    pub fx: Vec<f32>,
    /// Output: pair force y.
    pub fy: Vec<f32>,
    /// The neighbour grid (used by [`Neighbours::Grid`]).
    pub cells: CellList,
    /// The lanes in cell order (used by [`Neighbours::Grid`]).
    sorted: Option<alloc::boxed::Box<PairLanes>>,
    /// The grid pass's bands, when it runs in bands.
    bands: bands::Bands,
    /// Whether `cells` holds this step's robots already ([`Self::sort_ahead`]).
    sorted_ahead: bool,
}

/// How the neighbour grid's pass may split its rows: every split gives the
/// bits of the whole pass on one thread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    /// At most this many bands of cell rows (1: the pass whole).
    pub bands: usize,
    /// Whether the bands run on every core of rayon's pool (with the
    /// `parallel` feature; one after another without it).
    pub parallel: bool,
}

impl Split {
    /// The pass whole, on one thread.
    pub const WHOLE: Self = Self {
        bands: 1,
        parallel: false,
    };
}

impl PairLanes {
    /// Resizes to `n` robots with the pair sets of `topology`, padding included.
    pub fn reset(&mut self, topology: &Topology) {
        let n = topology.len();
        self.len = n;
        let padded = n + LANES;
        for v in [
            &mut self.x,
            &mut self.y,
            &mut self.rx,
            &mut self.ry,
            &mut self.judges,
            &mut self.fx,
            &mut self.fy,
        ] {
            v.clear();
            v.resize(padded, 0.0);
        }
        self.set.clear();
        self.set
            .extend(topology.pair_set.iter().map(|&s| f32::from(s)));
        self.set.resize(padded, PAD_SET);
    }

    /// Robots.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Sets the control points (`qx`, `qy`) in the kernel's `f32` and sorts
    /// them into the neighbour grid of cells of `cell` metres, ahead of the
    /// step: the census counts the grid's pairs, and the step's pass, whose
    /// lanes hold these same points, sorts by this grid rather than building
    /// it again.
    pub(crate) fn sort_ahead(
        &mut self,
        qx: &[f64],
        qy: &[f64],
        cell: f32,
        parallel: bool,
    ) -> &CellList {
        let n = self.len.min(qx.len()).min(qy.len());
        let view = (&mut self.x[..n], &mut self.y[..n]);
        for_blocks(parallel, view, |first, (x, y)| {
            #[expect(clippy::cast_possible_truncation, reason = "the kernel works in f32")]
            for k in 0..x.len() {
                (x[k], y[k]) = (qx[first + k] as f32, qy[first + k] as f32);
            }
            0
        });
        self.cells
            .rebuild_on(&self.x[..n], &self.y[..n], cell, parallel);
        self.sorted_ahead = true;
        &self.cells
    }

    /// Drops the grid sorted ahead: the next pass sorts its own.
    pub(crate) fn forget_sorted_ahead(&mut self) {
        self.sorted_ahead = false;
    }

    /// Whether there is no robot.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Borrowed input of a pass.
pub(crate) struct PairInput<'a> {
    len: usize,
    x: &'a [f32],
    y: &'a [f32],
    set: &'a [f32],
    rx: &'a [f32],
    ry: &'a [f32],
    judges: &'a [f32],
}

/// Borrowed output of a pass.
pub(crate) struct PairOutput<'a> {
    fx: &'a mut [f32],
    fy: &'a mut [f32],
}

/// Which code runs the pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The fastest this machine has.
    Auto,
    /// Eight plain scalars per step: the portable path.
    Portable,
    /// x86-64 SSE2 (every x86-64 machine), two vectors of four.
    Sse2,
    /// x86-64 AVX, one vector of eight (when the CPU has it).
    Avx,
    /// wasm SIMD128, two vectors of four (when the module is built with it).
    Simd128,
    /// The straightforward scalar baseline ([`accumulate_baseline`]), all
    /// pairs whatever the range: the same forces up to rounding but not the
    /// same bits. For measuring the kernel against, never for a real run.
    Baseline,
}

impl Backend {
    /// Whether this backend can run here.
    #[must_use]
    pub fn available(self) -> bool {
        match self {
            Self::Auto | Self::Portable | Self::Baseline => true,
            Self::Sse2 => cfg!(target_arch = "x86_64"),
            Self::Avx => avx_available(),
            Self::Simd128 => cfg!(all(target_arch = "wasm32", target_feature = "simd128")),
        }
    }

    /// The backend `Auto` stands for here.
    #[must_use]
    pub fn resolve(self) -> Self {
        match self {
            Self::Auto if avx_available() => Self::Avx,
            Self::Auto if Self::Sse2.available() => Self::Sse2,
            Self::Auto if Self::Simd128.available() => Self::Simd128,
            Self::Auto => Self::Portable,
            b => b,
        }
    }
}

fn avx_available() -> bool {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        std::is_x86_feature_detected!("avx")
    }
    #[cfg(all(target_arch = "x86_64", not(feature = "std")))]
    {
        cfg!(target_feature = "avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Computes every pair force of `lanes` into `lanes.fx`, `lanes.fy` on `backend`
/// (an unavailable backend falls back to the portable one).
pub fn accumulate(lanes: &mut PairLanes, params: &PairParams, backend: Backend) {
    accumulate_split(lanes, params, backend, Split::WHOLE);
}

/// [`accumulate`], with the neighbour grid's pass split as `split` says:
/// the same bits for every split.
pub fn accumulate_split(
    lanes: &mut PairLanes,
    params: &PairParams,
    backend: Backend,
    split: Split,
) {
    if backend == Backend::Baseline {
        return accumulate_baseline(lanes, params);
    }
    match params.neighbours {
        Neighbours::AllPairs => pass(lanes, params, backend, &kernel::AllAfter),
        Neighbours::Grid => grid_pass(lanes, params, backend, split),
    }
}

/// The partners of a sorted robot: its cell's later robots and the four forward cells.
struct CellPartners<'a>(&'a CellList);

impl kernel::Partners for CellPartners<'_> {
    #[inline(always)]
    fn spans(&self, i: usize, _n: usize, out: &mut [(usize, usize); 5]) -> usize {
        self.0.forward_spans(i, out)
    }
}

/// Sorts the lanes into cells of side d1, runs the pass over the sorted lanes
/// with [`CellPartners`] (whole, or in the bands `split` allows), and writes
/// the forces back in robot order.
fn grid_pass(lanes: &mut PairLanes, params: &PairParams, backend: Backend, split: Split) {
    let n = lanes.len;
    let d1 = params.rows[0].d1.max(params.rows[1].d1);
    if !core::mem::take(&mut lanes.sorted_ahead) {
        lanes
            .cells
            .rebuild_on(&lanes.x[..n], &lanes.y[..n], d1, split.parallel);
    }
    let sorted = lanes.sorted.get_or_insert_with(Default::default);
    sorted.len = n;
    for v in [
        &mut sorted.x,
        &mut sorted.y,
        &mut sorted.rx,
        &mut sorted.ry,
        &mut sorted.judges,
        &mut sorted.fx,
        &mut sorted.fy,
    ] {
        v.resize(n + LANES, 0.0);
    }
    sorted.set.resize(n + LANES, PAD_SET);
    let order = lanes.cells.order();
    let view = (
        &mut sorted.x[..n],
        &mut sorted.y[..n],
        &mut sorted.set[..n],
        &mut sorted.rx[..n],
        &mut sorted.ry[..n],
        &mut sorted.judges[..n],
    );
    for_blocks(
        split.parallel,
        view,
        |first, (x, y, set, rx, ry, judges)| {
            for k in 0..x.len() {
                let i = order[first + k] as usize;
                (x[k], y[k], set[k]) = (lanes.x[i], lanes.y[i], lanes.set[i]);
                (rx[k], ry[k], judges[k]) = (lanes.rx[i], lanes.ry[i], lanes.judges[i]);
            }
            0
        },
    );
    let partners = CellPartners(&lanes.cells);
    if split.bands <= 1 || lanes.cells.cell_rows() < bands::MIN_ROWS {
        pass(sorted, params, backend, &partners);
    } else {
        let (input, out) = sorted.io();
        let run = |rows: core::ops::Range<usize>, band: &mut bands::BandSink<'_>| {
            run(backend, &partners, &input, params, rows, band);
        };
        bands::pass(
            &mut lanes.bands,
            &lanes.cells,
            split.bands,
            split.parallel,
            (out.fx, out.fy),
            &run,
        );
    }
    let rank = lanes.cells.rank();
    let view = (&mut lanes.fx[..n], &mut lanes.fy[..n]);
    for_blocks(split.parallel, view, |first, (fx, fy)| {
        for k in 0..fx.len() {
            let s = rank[first + k] as usize;
            (fx[k], fy[k]) = (sorted.fx[s], sorted.fy[s]);
        }
        0
    });
}

fn pass<P: kernel::Partners>(
    lanes: &mut PairLanes,
    params: &PairParams,
    backend: Backend,
    partners: &P,
) {
    let (input, mut out) = lanes.io();
    out.fx.fill(0.0);
    out.fy.fill(0.0);
    let rows = 0..input.len;
    run(backend, partners, &input, params, rows, &mut out);
}

impl PairLanes {
    /// The pass's input and its output, borrowed apart.
    fn io(&mut self) -> (PairInput<'_>, PairOutput<'_>) {
        let input = PairInput {
            len: self.len,
            x: &self.x,
            y: &self.y,
            set: &self.set,
            rx: &self.rx,
            ry: &self.ry,
            judges: &self.judges,
        };
        (
            input,
            PairOutput {
                fx: &mut self.fx,
                fy: &mut self.fy,
            },
        )
    }
}

/// Rows `rows` of the pass on `backend`, their forces going to `sink`.
fn run<P: kernel::Partners, K: kernel::Sink>(
    backend: Backend,
    partners: &P,
    input: &PairInput<'_>,
    params: &PairParams,
    rows: core::ops::Range<usize>,
    sink: &mut K,
) {
    match backend.resolve() {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx if avx_available() => x86::accumulate_avx(partners, input, params, rows, sink),
        #[cfg(target_arch = "x86_64")]
        Backend::Sse2 => x86::accumulate_sse2(partners, input, params, rows, sink),
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        Backend::Simd128 => wasm::accumulate_simd128(partners, input, params, rows, sink),
        _ => kernel::accumulate::<lanes::Scalar8, _, _>((), partners, input, params, rows, sink),
    }
}

/// The straightforward scalar pass the kernel is measured against: every
/// ordered pair in turn, with branches, in `f32`, with the same result up to
/// rounding (it sums in another order and computes the bump with `sinf`).
pub fn accumulate_baseline(lanes: &mut PairLanes, params: &PairParams) {
    let n = lanes.len;
    for i in 0..n {
        let (mut sx, mut sy) = (0.0f32, 0.0f32);
        for j in 0..n {
            if let Some([fx, fy]) = pair_force(lanes, params, i, j) {
                sx += fx;
                sy += fy;
            }
        }
        lanes.fx[i] = sx;
        lanes.fy[i] = sy;
    }
}

/// The force on robot `i` from its link to robot `j`, computed plainly in
/// `f32` from the lanes of the last pass (the baseline's own arithmetic,
/// which agrees with the kernel up to rounding); `None` when the two are not
/// linked, `i` drops the link for lack of clearance, or they are beyond d1.
#[must_use]
pub fn pair_force(lanes: &PairLanes, params: &PairParams, i: usize, j: usize) -> Option<[f32; 2]> {
    if j == i || i >= lanes.len || j >= lanes.len || lanes.set[j] != lanes.set[i] {
        return None;
    }
    let p = &params.rows[usize::from(lanes.set[i] == LEADERS_SET_LANE)];
    let (mut dx, mut dy) = (lanes.x[i] - lanes.x[j], lanes.y[i] - lanes.y[j]);
    let mut q = crate::base::math::sqrtf(dx * dx + dy * dy);
    #[expect(clippy::cast_possible_truncation, reason = "the baseline works in f32")]
    let min = crate::model::potential::MIN_DISTANCE as f32;
    if q < min {
        (dx, dy, q) = (if i < j { min } else { -min }, 0.0, min);
    } else if lanes.judges[i] != 0.0 && -(lanes.rx[i] * dx + lanes.ry[i] * dy) / q <= params.xi_max
    {
        return None;
    }
    if q > p.d1 {
        return None;
    }
    let f = match params.shape {
        Shape::Spring => p.xi * (q - p.d0),
        Shape::Constant if q > p.d0 => p.xi,
        Shape::Constant if q < p.d0 => -p.xi,
        Shape::Constant => 0.0,
        Shape::Log => p.xi * (q * q - p.d0 * p.d0 * p.d0 / q),
    };
    let beta = if params.bump { bump(p, q) } else { 1.0 };
    Some([-f * beta * dx / q, -f * beta * dy / q])
}

/// Whether robots `i` and `j` were within their link's range d1 in the
/// lanes of the last pass.
#[must_use]
pub fn within_reach(lanes: &PairLanes, params: &PairParams, i: usize, j: usize) -> bool {
    let row = &params.rows[usize::from(lanes.set[i] == LEADERS_SET_LANE)];
    let (dx, dy) = (lanes.x[i] - lanes.x[j], lanes.y[i] - lanes.y[j]);
    dx * dx + dy * dy <= row.d1 * row.d1
}

/// β of eq. 2.15 at `q` in scalar `f32`, by the kernel's own polynomial in
/// the kernel's order of operations (`kernel::RowConsts::bump`), so the
/// baseline and Version III's unseen links take the bump the kernel took.
#[must_use]
pub fn bump(p: &RowParams, q: f32) -> f32 {
    if q <= p.bump_a {
        return 1.0;
    }
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the polynomial is evaluated in f32, as in the lanes"
    )]
    let c = crate::model::potential::SIN_TAYLOR.map(|c| c as f32);
    let t = ((p.d1 - q) * p.inv_bump_width).clamp(0.0, 1.0);
    let s = core::f32::consts::PI * (t - 0.5);
    let s2 = s * s;
    let acc = ((((c[5] * s2 + c[4]) * s2 + c[3]) * s2 + c[2]) * s2 + c[1]) * s2 + c[0];
    0.5 + 0.5 * (acc * s)
}

#[cfg(test)]
mod tests;
