//! The folders pdimpact commands write, opened read-only with the library's own readers: `Run`
//! (`run --out`, a sweep point, a probe), `Sweep`, `Limit`, `Scorecard` and `Compare`. Which kind a
//! folder is, and where the runs its table names are, come from the code behind `pdimpact view`.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pdimpact::cli::view::{self, folder, Kind, Opened};
use pdimpact::cli::CliError;
use pdimpact::export::frames::FRAMES_FILE;
use pdimpact::export::tables::{SummaryRecord, SUMMARY};
use pdimpact::tui::browse::{Listing, Open};

use crate::convert::{csv_columns, json_file};
use crate::errors::{cli_error, io_error};
use crate::frames::{Frames, Keep};

/// One run folder: `summary` (summary.json as a dict), `timeseries` (timeseries.csv as
/// {column: float64 array}), `frames` (frames.bin), `manifest` (manifest.json as a dict: the
/// program, the case, the resolved preset, the constants and the time step).
#[pyclass(module = "pdimpact", frozen)]
pub struct Run {
    path: PathBuf,
    summary: Py<PyAny>,
    timeseries: Py<PyDict>,
    manifest: Py<PyAny>,
    frames: Option<Py<Frames>>,
    _keep: Keep,
}

impl Run {
    /// Read the run folder `dir` (`keep`: what must live as long as it, e.g. its temporary folder).
    pub fn read(py: Python<'_>, dir: &Path, keep: Keep) -> PyResult<Run> {
        // The summary is checked by the reader the sweep and compare tables use.
        SummaryRecord::read(dir).map_err(|e| io_error(&e, e.to_string()))?;
        let summary = json_file(py, &dir.join(SUMMARY))?.unbind();
        let manifest = json_file(py, &dir.join(pdimpact::export::manifest::MANIFEST))?.unbind();
        let timeseries = csv_columns(py, &dir.join("timeseries.csv"))?.unbind();
        let frames = if dir.join(FRAMES_FILE).exists() {
            Some(Py::new(py, Frames::open(dir, keep.clone())?)?)
        } else {
            None
        };
        Ok(Run {
            path: dir.to_path_buf(),
            summary,
            timeseries,
            manifest,
            frames,
            _keep: keep,
        })
    }
}

#[pymethods]
impl Run {
    /// The run folder (str).
    #[getter]
    fn path(&self) -> String {
        self.path.display().to_string()
    }

    /// summary.json as a dict: the outcome (`projectile`: v0_m_s, v_final_m_s, perforated, …),
    /// the damaged areas (`damage`, mm²), the energy budget (`energy_j`), counts and timings.
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }

    /// timeseries.csv as {column: float64 array} (t_s, z_m, vz_m_s, force_n, …).
    #[getter]
    fn timeseries(&self, py: Python<'_>) -> Py<PyDict> {
        self.timeseries.clone_ref(py)
    }

    /// manifest.json as a dict (program, case, resolved preset, constants, time step, files).
    #[getter]
    fn manifest(&self, py: Python<'_>) -> Py<PyAny> {
        self.manifest.clone_ref(py)
    }

    /// The damage maps of every sample step (frames.bin); FileNotFoundError if the run was written
    /// without them (`--no-frames`).
    #[getter]
    fn frames(&self, py: Python<'_>) -> PyResult<Py<Frames>> {
        self.frames.as_ref().map(|f| f.clone_ref(py)).ok_or_else(|| {
            PyFileNotFoundError::new_err(format!(
                "{}: no {FRAMES_FILE} (the run was written with --no-frames or by an older pdimpact): run it again to have its maps",
                self.path.display()
            ))
        })
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let s = self.summary.bind(py);
        let get = |k: &str| s.get_item(k).ok();
        let v0 = get("projectile")
            .and_then(|p| p.get_item("v0_m_s").ok())
            .map_or_else(|| "?".into(), |v| v.to_string());
        let preset = get("preset").map_or_else(|| "?".into(), |v| v.to_string());
        format!(
            "<pdimpact.Run {}: {preset} at {v0} m/s>",
            self.path.display()
        )
    }
}

/// The run folders a listing opens (its rows', and those of the tables its rows open), each once.
fn listing_runs(l: &Listing, out: &mut Vec<PathBuf>) {
    for e in &l.entries {
        match &e.open {
            Open::Run(d) if !out.contains(d) => out.push(d.clone()),
            Open::Listing(inner) => listing_runs(inner, out),
            _ => {}
        }
    }
}

/// The runs of a folder's table, opened.
fn open_runs<'py>(py: Python<'py>, runs: &[PathBuf]) -> PyResult<Bound<'py, PyList>> {
    let items = runs
        .iter()
        .map(|d| Py::new(py, Run::read(py, d, None)?))
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// A table file of the folder as columns, or an empty dict when the command has not written it yet
/// (a sweep with no finished point has no sweep.csv).
fn table_of<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyDict>> {
    if path.exists() {
        csv_columns(py, path)
    } else {
        Ok(PyDict::new(py))
    }
}

/// A sweep folder (`pdimpact sweep --out`): `info` (sweep.json: preset, overrides, varied keys,
/// points), `table` (sweep.csv as columns: velocity_m_s, top_area_mm2, …, perforated as bool;
/// the finished points, by velocity), `runs` (the finished points' runs, in point order).
#[pyclass(module = "pdimpact", frozen)]
pub struct Sweep {
    path: PathBuf,
    info: Py<PyAny>,
    table: Py<PyDict>,
    runs: Vec<PathBuf>,
}

/// A ballistic-limit folder (`pdimpact ballistic-limit --out`, or a plate of a scorecard's
/// `limits/`): `limit` (limit.json: bracket_m_s, v_bl_fit_m_s, lambert_jonas, probes, …), `table`
/// (limit.csv as columns), `runs` (the probes' runs that are there).
#[pyclass(module = "pdimpact", frozen)]
pub struct Limit {
    path: PathBuf,
    limit: Py<PyAny>,
    table: Py<PyDict>,
    runs: Vec<PathBuf>,
}

/// A paper scorecard folder (`pdimpact paper --out`): `card` (scorecard.json: hypothesis, depth,
/// score, statements, runs), `statements` (the card's statements), `runs` (the runs its statements
/// name that are there: in --runs, DIR/runs or runs/ of one of its two parents).
#[pyclass(module = "pdimpact", frozen)]
pub struct Scorecard {
    path: PathBuf,
    card: Py<PyAny>,
    runs: Vec<PathBuf>,
}

/// A compare folder (`pdimpact compare --out`): `table` (compare.csv as columns), `runs`.
#[pyclass(module = "pdimpact", frozen)]
pub struct Compare {
    path: PathBuf,
    table: Py<PyDict>,
    runs: Vec<PathBuf>,
}

/// The methods of a folder kind: `path`, `runs`, `__repr__`, and those given.
macro_rules! folder_methods {
    ($t:ty, $name:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $t {
            /// The folder (str).
            #[getter]
            fn path(&self) -> String {
                self.path.display().to_string()
            }

            /// The runs of the folder's table that are there, as `Run`s (read when asked for).
            #[getter]
            fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
                open_runs(py, &self.runs)
            }

            fn __repr__(&self) -> String {
                format!(
                    "<pdimpact.{} {}: {} runs>",
                    $name,
                    self.path.display(),
                    self.runs.len()
                )
            }

            $($extra)*
        }
    };
}

folder_methods!(Sweep, "Sweep", {
    /// sweep.json as a dict.
    #[getter]
    fn info(&self, py: Python<'_>) -> Py<PyAny> {
        self.info.clone_ref(py)
    }

    /// sweep.csv as {column: array}.
    #[getter]
    fn table(&self, py: Python<'_>) -> Py<PyDict> {
        self.table.clone_ref(py)
    }
});

folder_methods!(Limit, "Limit", {
    /// limit.json as a dict.
    #[getter]
    fn limit(&self, py: Python<'_>) -> Py<PyAny> {
        self.limit.clone_ref(py)
    }

    /// limit.csv as {column: array}.
    #[getter]
    fn table(&self, py: Python<'_>) -> Py<PyDict> {
        self.table.clone_ref(py)
    }
});

folder_methods!(Scorecard, "Scorecard", {
    /// scorecard.json as a dict.
    #[getter]
    fn card(&self, py: Python<'_>) -> Py<PyAny> {
        self.card.clone_ref(py)
    }

    /// The card's statements: dicts of id, text, reproduced, rule, numbers.
    #[getter]
    fn statements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.card.bind(py).get_item("statements")
    }
});

folder_methods!(Compare, "Compare", {
    /// compare.csv as {column: array}.
    #[getter]
    fn table(&self, py: Python<'_>) -> Py<PyDict> {
        self.table.clone_ref(py)
    }
});

/// Open what a pdimpact command wrote: the kind comes from the file each command writes last.
pub fn open_folder<'py>(py: Python<'py>, dir: &Path) -> PyResult<Bound<'py, PyAny>> {
    let input = |e: CliError| {
        if !dir.exists() {
            PyFileNotFoundError::new_err(e.to_string())
        } else {
            cli_error(e)
        }
    };
    let kind = folder::recognise(dir).map_err(input)?;
    if kind == Kind::Run {
        return Ok(Py::new(py, Run::read(py, dir, None)?)?
            .into_bound(py)
            .into_any());
    }
    // The same reading as `pdimpact view DIR`: the folder's JSON checked by its typed reader, the
    // runs its table names found where they are.
    let runs = match view::open(dir, None).map_err(input)? {
        Opened::Browse(listing) => {
            let mut runs = Vec::new();
            listing_runs(&listing, &mut runs);
            runs
        }
        Opened::Run(_) => {
            return Err(PyValueError::new_err(format!(
                "{}: a run folder where another kind was expected",
                dir.display()
            )))
        }
    };
    let path = dir.to_path_buf();
    let object = match kind {
        Kind::Sweep => Py::new(
            py,
            Sweep {
                info: json_file(py, &dir.join("sweep.json"))?.unbind(),
                table: table_of(py, &dir.join("sweep.csv"))?.unbind(),
                path,
                runs,
            },
        )?
        .into_any(),
        Kind::Limit => Py::new(
            py,
            Limit {
                limit: json_file(py, &dir.join("limit.json"))?.unbind(),
                table: table_of(py, &dir.join("limit.csv"))?.unbind(),
                path,
                runs,
            },
        )?
        .into_any(),
        Kind::Scorecard => Py::new(
            py,
            Scorecard {
                card: json_file(py, &dir.join("scorecard.json"))?.unbind(),
                path,
                runs,
            },
        )?
        .into_any(),
        Kind::Compare => Py::new(
            py,
            Compare {
                table: table_of(py, &dir.join("compare.csv"))?.unbind(),
                path,
                runs,
            },
        )?
        .into_any(),
        Kind::Run => unreachable!("returned above"),
    };
    Ok(object.into_bound(py))
}
