//! `Simulation`: a case stepped from Python, with the state read out as numpy arrays.

use std::ops::ControlFlow;
use std::sync::atomic::Ordering;
use std::sync::Mutex;

use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pdimpact::batch;
use pdimpact::config::{self, Scenario};
use pdimpact::export::fields::NodeFields;
use pdimpact::sim::{observe, SimError, Simulation as Sim};
use pdimpact::snapshot::Sample;

use crate::convert::{frame_dict, overrides, rows3, sample_columns};
use crate::errors::config_error;
use crate::worker::interruptible;

/// The simulation and the samples taken so far (at t = 0 and every `run.sample_every_steps`
/// steps, as a run records them).
struct Inner {
    sim: Sim,
    history: Vec<Sample>,
}

/// A case being stepped: `Simulation("small-plate", set={"run.end_time_s": 4e-6})`.
///
/// `step(n)` advances n velocity-Verlet steps (fewer at the end of the run) with the GIL released
/// (Ctrl-C stops between steps and raises KeyboardInterrupt); `time_s`, `step_count`, `dt_s`,
/// `end_time_s`, `is_finished` tell where it is; `damage()` (N,), `positions()` and
/// `displacements()` (N, 3) are the per-node state, `snapshot()` the maps as a frame, `history()`
/// the samples so far. The same case gives the same bits with any thread count.
#[pyclass(module = "pdimpact")]
pub struct Simulation {
    inner: Mutex<Inner>,
    nodes: usize,
    /// The case, as messages name it (`preset small-plate`).
    label: String,
}

/// A stop asked for during the setup, or a setup error, as a Python error.
fn setup_error(scenario: &Scenario, e: SimError) -> PyErr {
    match e {
        SimError::Cancelled => {
            pyo3::exceptions::PyKeyboardInterrupt::new_err("stopped during the setup")
        }
        SimError::UnstableStep { .. } => {
            PyValueError::new_err(scenario.source.error("run.dt_s", e.to_string()).to_string())
        }
        SimError::Model(m) => PyValueError::new_err(format!("{}: {m}", scenario.source.label)),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

impl Simulation {
    /// The simulation, unless another Python thread is stepping it (waiting for it while holding
    /// the GIL would deadlock: that step needs the GIL back to return).
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Inner>> {
        match self.inner.try_lock() {
            Ok(g) => Ok(g),
            Err(std::sync::TryLockError::Poisoned(e)) => Ok(e.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => Err(PyRuntimeError::new_err(
                "the simulation is busy: another thread is running its step()",
            )),
        }
    }
}

#[pymethods]
impl Simulation {
    /// Build the case (lattice, bonds, stable time step): `preset` is an embedded preset's name
    /// or a TOML file, `set` overrides values (`{"projectile.velocity_m_s": 60}`), `threads` the
    /// worker threads (default: all cores).
    #[new]
    #[pyo3(signature = (preset, set = None, threads = None))]
    fn new(
        py: Python<'_>,
        preset: &str,
        set: Option<&Bound<'_, PyAny>>,
        threads: Option<usize>,
    ) -> PyResult<Simulation> {
        let scenario = config::load_sets(preset, &overrides(set)?).map_err(config_error)?;
        if let Some(t) = threads {
            pdimpact::cli::check_threads(t)
                .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
        }
        let built = interruptible(py, |stop| {
            let mut setup = |_, _| {
                if stop.load(Ordering::SeqCst) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            };
            Sim::new_with(&scenario, threads, &mut setup)
        })?;
        let sim = built.map_err(|e| setup_error(&scenario, e))?;
        let history = vec![observe::sample(&sim)];
        let nodes = observe::damage(&sim).len();
        Ok(Simulation {
            inner: Mutex::new(Inner { sim, history }),
            nodes,
            label: scenario.source.label.clone(),
        })
    }

    /// Advance `n` steps (fewer if the run ends first), sampling as a run does. Returns the steps
    /// taken. RuntimeError if the state becomes non-finite.
    #[pyo3(signature = (n = 1))]
    fn step(&self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let mut guard = self.lock()?;
        let inner = &mut *guard;
        let (taken, result) = interruptible(py, |stop| {
            let mut taken = 0;
            while taken < n && !inner.sim.is_finished() && !stop.load(Ordering::SeqCst) {
                if let Err(e) = inner.sim.step() {
                    return (taken, Err(e));
                }
                taken += 1;
                if batch::sample_due(&inner.sim) {
                    inner.history.push(observe::sample(&inner.sim));
                }
            }
            (taken, Ok(()))
        })?;
        result.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(taken)
    }

    /// Simulated time (s).
    #[getter]
    fn time_s(&self) -> PyResult<f64> {
        Ok(self.lock()?.sim.time_s())
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> PyResult<u64> {
        Ok(self.lock()?.sim.step_count())
    }

    /// Time step Δt (s).
    #[getter]
    fn dt_s(&self) -> PyResult<f64> {
        Ok(self.lock()?.sim.dt_s())
    }

    /// Planned end of the run (s).
    #[getter]
    fn end_time_s(&self) -> PyResult<f64> {
        Ok(self.lock()?.sim.end_time_s())
    }

    /// Whether the run reached its end (or stopped early, e.g. the ball left the plate).
    #[getter]
    fn is_finished(&self) -> PyResult<bool> {
        Ok(self.lock()?.sim.is_finished())
    }

    /// Number of nodes N.
    #[getter]
    fn nodes(&self) -> usize {
        self.nodes
    }

    /// Damage φ of every node (Eq. 8), an (N,) float64 array, 0..1, in lattice order.
    fn damage<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let phi = observe::damage(&self.lock()?.sim);
        Ok(PyArray1::from_vec(py, phi))
    }

    /// Current positions x = X + u (m), an (N, 3) float64 array.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows3(py, &NodeFields::of(&self.lock()?.sim).position_m)
    }

    /// Displacements u = x − X (m), an (N, 3) float64 array.
    fn displacements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows3(py, &NodeFields::of(&self.lock()?.sim).displacement_m)
    }

    /// Velocities (m/s), an (N, 3) float64 array.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows3(py, &NodeFields::of(&self.lock()?.sim).velocity_m_s)
    }

    /// The damage maps now, as a frame of frames.bin: a dict of 2-D float32 arrays (`top`,
    /// `bottom`, `edge`, `cross_section`, `delamination_K`).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let inner = self.lock()?;
        let s = observe::snapshot(&inner.sim, 0, &inner.history);
        frame_dict(py, &s)
    }

    /// The samples so far as {column: float64 array}, the columns of `Frames.samples`.
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        sample_columns(py, &self.lock()?.history)
    }

    fn __repr__(&self) -> String {
        let Ok(inner) = self.lock() else {
            return format!("<pdimpact.Simulation {}: stepping>", self.label);
        };
        format!(
            "<pdimpact.Simulation {}: {} nodes, step {}, t = {:.3} of {:.3} µs>",
            self.label,
            self.nodes,
            inner.sim.step_count(),
            inner.sim.time_s() * 1e6,
            inner.sim.end_time_s() * 1e6
        )
    }
}
