//! Trained teams read through `pursuit-runs`: a run's actor from its checkpoint
//! (`RunActor`, the formats' one reader, `pursuit_runs::actor_file`) and a league's state
//! (`league_state`, checked as `pursuit league` checks it). The Python half
//! (`python/pursuit/league.py`) makes team policies of them.

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pursuit_runs::actor_file::ActorWeights;
use pursuit_runs::checkpoint::Which;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// One trained actor: observations (k, d) -> actions (k, 2) in [-1, 1].
#[pyclass(module = "pursuit._native", frozen)]
pub struct RunActor {
    weights: ActorWeights,
}

#[pymethods]
impl RunActor {
    /// The actor of network set `net` of the run folder `run`, from its last checkpoint
    /// (`which="last"`) or its best periodic evaluation's (`"best"`).
    #[new]
    #[pyo3(signature = (run, net, which = "last"))]
    fn new(run: PathBuf, net: usize, which: &str) -> PyResult<Self> {
        let which: Which = which.parse().map_err(PyValueError::new_err)?;
        let weights =
            ActorWeights::read(&run, net, which).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(RunActor { weights })
    }

    /// Numbers per observation row the actor reads (shorter rows are zero-padded).
    #[getter]
    fn width(&self) -> usize {
        self.weights.input_width()
    }

    fn __call__<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let [rows, width] = [obs.shape()[0], obs.shape()[1]];
        let flat: Vec<f32> = match obs.as_slice() {
            Ok(slice) => slice.to_vec(),
            Err(_) => obs.as_array().iter().copied().collect(),
        };
        let actions = self
            .weights
            .act(&flat, rows, width)
            .map_err(|e| PyValueError::new_err(format!("observations of shape ({rows}, {width}): {e}")))?;
        let out = PyArray2::zeros(py, [rows, self.weights.output_width()], false);
        // A fresh C-contiguous array: its slice is the whole buffer.
        unsafe { out.as_slice_mut() }
            .expect("a fresh array is contiguous")
            .copy_from_slice(&actions);
        Ok(out)
    }
}

/// The league folder `dir`'s state (`league.json`, checked) as JSON text.
#[pyfunction]
pub fn league_state(dir: PathBuf) -> PyResult<String> {
    let state = pursuit_runs::league_file::LeagueState::read(&dir).map_err(|e| {
        PyValueError::new_err(format!(
            "{e} (not a league folder, or its first stage has not finished)"
        ))
    })?;
    Ok(serde_json::to_string(&state).expect("a league state serialises"))
}
