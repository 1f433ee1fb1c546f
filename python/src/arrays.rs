//! numpy arrays out of the core's numbers: one copy into a fresh array
//! Python owns. The core keeps its robots as separate x and y arrays and
//! the leader apart from them, so a (bodies, 2) array of points is always
//! assembled — for 10 000 robots, 160 kB and microseconds.

use formica_core::sim::Simulation;
use formica_headless::figure::{self, FigureOptions};
use formica_headless::runner::Trajectory;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `values`, `rows` × `cols` in row order, as a 2-D array.
///
/// # Errors
/// A length that is not `rows × cols` (a bug here, said rather than panicked).
pub fn matrix<T: numpy::Element>(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    values: Vec<T>,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    Array2::from_shape_vec((rows, cols), values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(format!("an array of {rows}×{cols}: {e}")))
}

/// `values` as a 3-D array of the given shape, in row order.
///
/// # Errors
/// A length that does not match the shape.
pub fn cube<T: numpy::Element>(
    py: Python<'_>,
    shape: (usize, usize, usize),
    values: Vec<T>,
) -> PyResult<Bound<'_, PyArray3<T>>> {
    Array3::from_shape_vec(shape, values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(format!("an array of {shape:?}: {e}")))
}

/// x and y side by side: `[x0, y0, x1, y1, …]`.
#[must_use]
pub fn interleave(x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).flat_map(|(&a, &b)| [a, b]).collect()
}

/// The figure of `formica run --png` of `sim` over `trajectory`'s paths, as
/// a height × width × 3 array, drawn with the GIL released.
///
/// # Errors
/// Never in practice (the image's own size).
pub fn figure<'py>(
    py: Python<'py>,
    sim: &Simulation,
    trajectory: &Trajectory,
    rays: bool,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let img = py.detach(|| figure::render(sim, trajectory, FigureOptions { rays }));
    let (w, h) = (img.width() as usize, img.height() as usize);
    let rgb: Vec<u8> = img
        .into_raw()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    cube(py, (h, w, 3), rgb)
}
