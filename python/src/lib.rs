//! The `pdimpact` Python module: pdimpact's library called from Python, its results as numpy
//! arrays. Everything is the Rust library's own code — the preset loader and validation, the run
//! that `pdimpact run` does, the readers of `frames.bin`, `summary.json` and the folders `pdimpact
//! view` opens — so Python sees exactly what the command line writes and reads.

mod convert;
mod errors;
mod folders;
mod frames;
mod simulation;
mod worker;

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;

use pdimpact::config::{self, presets as embedded};

use crate::convert::{overrides, toml_to_py};
use crate::errors::{cli_error, config_error};
use crate::folders::Run;

/// The names of the embedded presets (`pdimpact presets`).
#[pyfunction]
fn presets(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    PyList::new(py, embedded::PRESETS.iter().map(|(name, _)| *name))
}

/// The whole resolved case of `preset` with the overrides `set` applied, as a dict: every value a
/// run uses, material and run defaults included — what `pdimpact presets show --resolved` prints
/// (save it as TOML and `pdimpact run --preset FILE` runs the same case). A bad key or value is a
/// ValueError that names the field and the allowed values.
#[pyfunction]
#[pyo3(signature = (preset, set = None))]
fn resolve<'py>(
    py: Python<'py>,
    preset: &str,
    set: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let scenario = config::load_sets(preset, &overrides(set)?).map_err(config_error)?;
    let value = toml::Value::try_from(&scenario.spec).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("cannot write the resolved case: {e}"))
    })?;
    toml_to_py(py, &value)
}

/// Run `preset` (with the overrides `set`, on `threads` worker threads, default all cores) to its
/// end, as `pdimpact run --out OUT` does, and return the `Run` read back from its folder. Without
/// `out` the folder is a temporary one, removed when the `Run` (and its `Frames`) are no longer
/// used. The GIL is released while it runs; Ctrl-C stops it at the next step, writes the folder
/// marked interrupted (built beside it and swapped in whole, so `out` never holds half a run) and
/// raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (preset, set = None, threads = None, out = None))]
fn run(
    py: Python<'_>,
    preset: &str,
    set: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
    out: Option<PathBuf>,
) -> PyResult<Run> {
    let scenario = config::load_sets(preset, &overrides(set)?).map_err(config_error)?;
    if let Some(t) = threads {
        pdimpact::cli::check_threads(t)
            .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    }
    let (dir, keep) = match out {
        Some(d) => (d, None),
        None => {
            let tmp = tempfile::Builder::new()
                .prefix("pdimpact-run-")
                .tempdir()
                .map_err(|e| {
                    pyo3::exceptions::PyOSError::new_err(format!(
                        "cannot make a temporary folder for the run: {e}"
                    ))
                })?;
            (tmp.path().join("run"), Some(Arc::new(tmp)))
        }
    };
    let done = worker::interruptible(py, |stop| {
        pdimpact::cli::run_into(&scenario, threads, &dir, &|| stop.load(Ordering::SeqCst))
    })?;
    done.map_err(cli_error)?;
    Run::read(py, &dir, keep)
}

/// Open a folder a pdimpact command wrote — a run (`run --out`, a sweep point, a probe), a sweep,
/// a ballistic limit, a paper scorecard or a compare — as a `Run`, `Sweep`, `Limit`, `Scorecard`
/// or `Compare`. FileNotFoundError if it is not there; ValueError (naming what is missing) if
/// pdimpact did not write it.
#[pyfunction]
fn open(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    folders::open_folder(py, &path)
}

/// pdimpact: bond-based peridynamic simulation of a rigid ball impacting a clamped circular plate.
///
/// presets(), resolve(preset, set=...), run(preset, set=..., threads=..., out=...) -> Run,
/// open(path) -> Run | Sweep | Limit | Scorecard | Compare, Simulation(preset, set=...).
#[pymodule]
#[pyo3(name = "pdimpact")]
fn pdimpact_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(resolve, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(open, m)?)?;
    m.add_class::<Run>()?;
    m.add_class::<folders::Sweep>()?;
    m.add_class::<folders::Limit>()?;
    m.add_class::<folders::Scorecard>()?;
    m.add_class::<folders::Compare>()?;
    m.add_class::<frames::Frames>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add("FramesError", m.py().get_type::<errors::FramesError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // What `from pdimpact import *` (and the package's __init__.py, which does it) takes.
    let public = [
        "presets",
        "resolve",
        "run",
        "open",
        "Run",
        "Sweep",
        "Limit",
        "Scorecard",
        "Compare",
        "Frames",
        "Simulation",
        "FramesError",
        "__version__",
    ];
    m.add("__all__", public.to_vec())?;
    Ok(())
}
