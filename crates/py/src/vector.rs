//! `_native.VectorEnv`: a `pursuit_sim::VecEnv` of N environments stepped in one call, with
//! automatic reset. Results are written by Rust into fresh numpy arrays; the GIL is released
//! while the batch steps, on a private `StepPool` of the requested size (its threads spin
//! between steps, so a tight Python loop does not wake them through the kernel every time).

use crate::errors::{sim_error, ActionError, ConfigError};
use crate::scenario;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pursuit_sim::{Autoreset, Outcome, ScenarioConfig, StepPool, VecEnv};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Most threads a VectorEnv may ask for.
const MAX_THREADS: usize = 256;

/// N environments of one scenario.
#[pyclass(module = "pursuit._native")]
pub struct VectorEnv {
    config: ScenarioConfig,
    envs: VecEnv,
    /// None for one thread: the batch then steps on the calling thread, with no hand-off.
    pool: Option<StepPool>,
}

/// Outcome codes of `step`'s `outcome` array.
fn outcome_code(outcome: Outcome) -> i8 {
    match outcome {
        Outcome::Running => 0,
        Outcome::Success => 1,
        Outcome::Failure => 2,
        Outcome::Truncated => 3,
    }
}

#[pymethods]
impl VectorEnv {
    /// `num_envs` environments of the scenario in `path` (None: the paper's 4-vs-2) with
    /// `overrides`; stepped on `threads` threads; an ended episode's env starts its next
    /// episode in the same step, or with `next_step_autoreset` at the next one.
    #[new]
    #[pyo3(signature = (path=None, overrides=Vec::new(), num_envs=1, threads=1, seed=0, next_step_autoreset=false))]
    fn new(
        path: Option<&str>,
        overrides: Vec<(String, Bound<'_, PyAny>)>,
        num_envs: usize,
        threads: usize,
        seed: u64,
        next_step_autoreset: bool,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(PyValueError::new_err(
                "num_envs = 0: a vector env needs at least one environment",
            ));
        }
        if threads == 0 || threads > MAX_THREADS {
            return Err(PyValueError::new_err(format!(
                "threads = {threads}: must be in 1..={MAX_THREADS}"
            )));
        }
        let config = scenario::load(path, &overrides)?;
        let pool = match threads {
            1 => None,
            _ => Some(StepPool::new(threads).map_err(PyValueError::new_err)?),
        };
        let autoreset = if next_step_autoreset {
            Autoreset::NextStep
        } else {
            Autoreset::SameStep
        };
        let envs = VecEnv::new(&config, num_envs, seed)
            .map_err(|e| ConfigError::new_err(e.to_string()))?
            .with_autoreset(autoreset);
        Ok(VectorEnv { config, envs, pool })
    }

    /// The whole batch as text: `VecEnv::snapshot` and the thread count.
    fn _state(&self) -> String {
        let threads = self.pool.as_ref().map_or(1, |p| p.threads());
        serde_json::json!({ "envs": self.envs.snapshot(), "threads": threads }).to_string()
    }

    /// The batch of a `_state` text; one that does not fit is a ConfigError naming why.
    #[staticmethod]
    fn _from_state(state: &str) -> PyResult<Self> {
        let bad = |why: String| ConfigError::new_err(format!("cannot restore the vector env: {why}"));
        let value: serde_json::Value = serde_json::from_str(state).map_err(|e| bad(e.to_string()))?;
        let text = value["envs"]
            .as_str()
            .ok_or_else(|| bad("no batch snapshot".into()))?;
        let envs = VecEnv::from_snapshot(text).map_err(|e| bad(e.to_string()))?;
        let threads = value["threads"]
            .as_u64()
            .ok_or_else(|| bad("no thread count".into()))? as usize;
        if threads == 0 || threads > MAX_THREADS {
            return Err(bad(format!("threads = {threads}: must be in 1..={MAX_THREADS}")));
        }
        let pool = match threads {
            1 => None,
            _ => Some(StepPool::new(threads).map_err(PyValueError::new_err)?),
        };
        let config = envs.env(0).config().clone();
        Ok(VectorEnv { config, envs, pool })
    }

    /// Pickling (and `copy.deepcopy`): rebuilt from `_state`, so a copy steps exactly like
    /// its original.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_state = slf.get_type().getattr("_from_state")?;
        Ok((from_state, (slf.borrow()._state(),)))
    }

    /// Number of environments N.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.batch()
    }

    /// Agents per environment: the pursuers, then (two-sided) the learned evaders.
    #[getter]
    fn n(&self) -> usize {
        self.envs.n()
    }

    /// Observation length per pursuer (two-sided: per row of the joint layout, the longer
    /// side's).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.envs.observation_dim()
    }

    /// Pursuers per environment (the first rows; `n` counts the learned evaders too).
    #[getter]
    fn pursuers(&self) -> usize {
        self.envs.pursuers()
    }

    /// The evaders are agents: rows n_pursuers.. of every array are theirs.
    #[getter]
    fn learned_evaders(&self) -> bool {
        self.envs.learned_evaders()
    }

    /// Evaders the wall caught at the last step (N,) uint32 (the two-sided game).
    fn exits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, self.envs.exits())
    }

    /// The seed of the episode each slot is playing now, (N,) uint64: `parallel_env().reset(seed)`
    /// with it replays that slot.
    fn episode_seeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        let seeds: Vec<u64> = (0..self.envs.batch()).map(|b| self.envs.env(b).seed()).collect();
        PyArray1::from_vec(py, seeds)
    }

    /// Restarts every environment; slot b's episode seeds come from (`seed`, b), exactly as in
    /// `pursuit_sim::VecEnv::new`. Returns observations (N, n, obs_dim).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let (config, batch, autoreset) = (&self.config, self.envs.batch(), self.envs.autoreset());
        self.envs = py
            .detach(|| VecEnv::new(config, batch, seed))
            .map_err(|e| ConfigError::new_err(e.to_string()))?
            .with_autoreset(autoreset);
        Ok(self.observations(py))
    }

    /// Steps every environment with actions (N, n, 2); an environment whose episode ends is
    /// reset at once. Returns (observations, rewards (N, n), terminated (N,), truncated (N,),
    /// final_observations (N, n, obs_dim, zeros where no episode ended), outcome (N,) int8
    /// (0 running, 1 success, 2 failure, 3 truncated), captures (N,) uint32 at this step).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray3<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray3<f32>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray3<f32>>,
        Bound<'py, PyArray1<i8>>,
        Bound<'py, PyArray1<u32>>,
    )> {
        let (batch, n) = (self.envs.batch(), self.envs.n());
        if actions.shape() != [batch, n, 2] {
            return Err(ActionError::new_err(format!(
                "actions have shape {:?}, expected ({batch}, {n}, 2): one (a_v, a_alpha) pair per pursuer per env",
                actions.shape()
            )));
        }
        let flat: Vec<f32> = match actions.as_slice() {
            Ok(slice) => slice.to_vec(),
            Err(_) => actions.as_array().iter().copied().collect(),
        };
        let (envs, pool) = (&mut self.envs, &self.pool);
        py.detach(|| match pool {
            Some(pool) => envs.step_on(&flat, pool),
            None => envs.step_on_this_thread(&flat),
        })
        .map_err(sim_error)?;
        let rewards = PyArray1::from_slice(py, self.envs.rewards()).reshape([batch, n])?;
        let outcome: Vec<i8> = self.envs.outcomes().iter().map(|&o| outcome_code(o)).collect();
        Ok((
            self.observations(py),
            rewards,
            PyArray1::from_slice(py, self.envs.terminated()),
            PyArray1::from_slice(py, self.envs.truncated()),
            self.final_observations(py),
            PyArray1::from_vec(py, outcome),
            PyArray1::from_slice(py, self.envs.captures()),
        ))
    }
}

impl VectorEnv {
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        PyArray1::from_slice(py, self.envs.observations())
            .reshape(self.shape())
            .expect("the buffer has N x n x obs_dim numbers")
    }

    /// Zeros but for the slots whose episode ended at this step: few slots end per step, so
    /// only their rows are copied.
    fn final_observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        let out = PyArray3::<f32>::zeros(py, self.shape(), false);
        let per_env = self.envs.n() * self.envs.observation_dim();
        // SAFETY: `out` was created just above and no Python code has seen it yet.
        let target = unsafe { out.as_slice_mut() }.expect("a new array is contiguous");
        let ended = self.envs.terminated().iter().zip(self.envs.truncated());
        for (b, _) in ended.enumerate().filter(|(_, (te, tr))| **te || **tr) {
            let rows = b * per_env..(b + 1) * per_env;
            target[rows.clone()].copy_from_slice(&self.envs.final_observations()[rows]);
        }
        out
    }

    fn shape(&self) -> [usize; 3] {
        [self.envs.batch(), self.envs.n(), self.envs.observation_dim()]
    }
}
