//! `Frames`: a run's `frames.bin` read by the library's reader (`pdimpact::export::frames::Frames`),
//! on demand: opening reads and checks the header and the frame table; a frame's grids are inflated
//! when asked for.

use std::sync::{Arc, Mutex};

use numpy::PyArray1;
use pyo3::exceptions::{PyIndexError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pdimpact::export::frames::{self, KEY_EVERY};
use pdimpact::snapshot::Snapshot;

use crate::convert::{frame_dict, sample_columns};
use crate::errors::frames_error;

/// Something kept alive as long as the objects that read from it (the temporary folder of a run
/// made without `out=`).
pub type Keep = Option<Arc<tempfile::TempDir>>;

/// The damage maps of every sample step of a run (RUN_DIR/frames.bin, docs/FRAMES.md).
///
/// `len(frames)` frames; `frames.times_s` their simulated times (s); `frames[i]` (negative `i`
/// counts from the end) the grids of frame `i` as a dict of 2-D float32 arrays (`top`, `bottom`,
/// `edge`, `cross_section`, `delamination_0` … per interface, bottom first), row 0 at the bottom,
/// NaN where there is no node. Reading frame `i` inflates the records from its key frame on (at
/// most 16); `for grids in frames` reads every frame in one pass, each record inflated once.
#[pyclass(module = "pdimpact", frozen)]
pub struct Frames {
    inner: frames::Frames,
    _keep: Keep,
}

impl Frames {
    /// Open `run_dir/frames.bin`.
    pub fn open(run_dir: &std::path::Path, keep: Keep) -> PyResult<Frames> {
        let inner = frames::Frames::open(run_dir).map_err(frames_error)?;
        Ok(Frames { inner, _keep: keep })
    }

    /// `i` (negative from the end) as an index, or the IndexError that names the file.
    fn index(&self, i: isize) -> PyResult<usize> {
        let n = self.inner.len();
        let j = if i < 0 { i + n as isize } else { i };
        if (0..n as isize).contains(&j) {
            return Ok(j as usize);
        }
        let valid = if n == 0 {
            "none".to_string()
        } else {
            format!("0 to {}, or -1 to -{n}", n - 1)
        };
        Err(PyIndexError::new_err(format!(
            "{}: there is no frame {i}: the file holds {n} (indices {valid})",
            self.inner.path().display()
        )))
    }
}

#[pymethods]
impl Frames {
    /// Open a frames file: a run folder (its frames.bin) or the path of the file itself.
    /// FileNotFoundError if it is not there, FramesError if it is not a frames file this reads.
    #[new]
    fn py_new(path: std::path::PathBuf) -> PyResult<Frames> {
        let dir = match path.file_name() {
            Some(name) if name == frames::FRAMES_FILE && !path.is_dir() => {
                path.parent().map_or_else(
                    || std::path::PathBuf::from("."),
                    std::path::Path::to_path_buf,
                )
            }
            _ => path,
        };
        Frames::open(&dir, None)
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The grids of frame `i` (negative: from the end) as a dict of 2-D float32 arrays.
    fn __getitem__<'py>(
        &self,
        py: Python<'py>,
        i: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if i.is_instance_of::<pyo3::types::PyBool>() {
            return Err(PyTypeError::new_err(
                "a frame index is an integer, not bool",
            ));
        }
        let i: isize = i.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "a frame index is an integer, not {}",
                i.get_type()
                    .name()
                    .map_or_else(|_| "?".into(), |n| n.to_string())
            ))
        })?;
        let j = self.index(i)?;
        let snapshot = py.detach(|| self.inner.snapshot(j)).map_err(frames_error)?;
        frame_dict(py, &snapshot)
    }

    /// Every frame's grids in order, each record inflated once.
    fn __iter__(&self) -> FramesIter {
        FramesIter {
            it: Mutex::new(Box::new(self.inner.clone().into_iter_owned())),
            _keep: self._keep.clone(),
        }
    }

    /// The frames file (str).
    #[getter]
    fn path(&self) -> String {
        self.inner.path().display().to_string()
    }

    /// Simulated time of every frame (s), float64 array.
    #[getter]
    fn times_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.times_s())
    }

    /// Step count of every frame, uint64 array.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.inner.steps())
    }

    /// The time-series row of every frame: {column: float64 array}, the 26 columns of frames.bin
    /// (`t_s`, `projectile.z_m`, …, `damage.top_area_mm2`, …, `energy.balance_error`; booleans
    /// such as `projectile.perforated` as 0.0 / 1.0).
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        sample_columns(py, self.inner.samples())
    }

    /// Delaminated area per frame and interface (mm²), an (N, interfaces) float64 array (no
    /// columns for an isotropic plate).
    #[getter]
    fn delamination_mm2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        use numpy::PyArrayMethods;
        let rows = self.inner.delamination_mm2();
        let k = self.inner.layouts().len().saturating_sub(4);
        let flat: Vec<f64> = rows
            .iter()
            .flat_map(|r| (0..k).map(|j| r.get(j).copied().unwrap_or(f64::NAN)))
            .collect();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([rows.len(), k])?
            .into_any())
    }

    /// The grids' layouts, in storage order: dicts of name, width, height, cell_width_m,
    /// cell_height_m, origin_x, origin_y (the centre of cell (0, 0); rad along the edge slice).
    #[getter]
    fn layouts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .inner
            .layouts()
            .iter()
            .map(|l| {
                let d = PyDict::new(py);
                d.set_item("name", &l.name)?;
                d.set_item("width", l.width)?;
                d.set_item("height", l.height)?;
                d.set_item("cell_width_m", l.cell_width_m)?;
                d.set_item("cell_height_m", l.cell_height_m)?;
                d.set_item("origin_x", l.origin_x)?;
                d.set_item("origin_y", l.origin_y)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// Every this many frames is a key frame (reading frame i inflates at most this many records).
    #[getter]
    fn key_every(&self) -> usize {
        KEY_EVERY
    }

    /// Planned end time of the run (s).
    #[getter]
    fn end_time_s(&self) -> f64 {
        self.inner.end_time_s()
    }

    /// Time step of the run (s).
    #[getter]
    fn dt_s(&self) -> f64 {
        self.inner.dt_s()
    }

    fn __repr__(&self) -> String {
        let t = self.inner.times_s();
        format!(
            "<pdimpact.Frames {}: {} frames, t = {:.3} .. {:.3} µs>",
            self.inner.path().display(),
            t.len(),
            t.first().copied().unwrap_or(0.0) * 1e6,
            t.last().copied().unwrap_or(0.0) * 1e6
        )
    }
}

/// The iterator of `for grids in frames`.
#[pyclass(module = "pdimpact")]
pub struct FramesIter {
    #[allow(clippy::type_complexity)]
    it: Mutex<Box<dyn Iterator<Item = Result<Snapshot, frames::FramesError>> + Send>>,
    _keep: Keep,
}

#[pymethods]
impl FramesIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let next = py.detach(|| self.it.lock().unwrap_or_else(|e| e.into_inner()).next());
        match next {
            None => Ok(None),
            Some(Ok(s)) => Ok(Some(frame_dict(py, &s)?)),
            Some(Err(e)) => Err(frames_error(e)),
        }
    }
}
