//! `_native.evaluate`: the toolkit's one evaluation (`pursuit_sim::evaluate`) from Python,
//! with a baseline by name or any Python callable flying the pursuers. The statistics come
//! back as the JSON line `pursuit eval` prints, so both read alike.

use crate::errors::{sim_error, ConfigError};
use crate::scenario;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pursuit_sim::{
    evaluate as evaluate_episodes, Baseline, EvalError, EvalPlan, Policy, StateView, StrategyChoice,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A Python callable as a policy: `act(observations)` with observations of shape (n, obs_dim)
/// float32, returning actions of shape (n, 2). Its first error is kept and the episode is
/// stopped by NaN actions, which the env refuses before anything moves.
struct CallablePolicy<'py> {
    act: Bound<'py, PyAny>,
    n: usize,
    obs_dim: usize,
    error: Option<PyErr>,
}

impl CallablePolicy<'_> {
    fn call(&self, obs: &[f32], actions: &mut [f32]) -> PyResult<()> {
        let py = self.act.py();
        let array = PyArray1::from_slice(py, obs).reshape([self.n, self.obs_dim])?;
        let out = self.act.call1((array,))?;
        let out: PyReadonlyArray2<'_, f32> = out.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "the policy must return a float32 array of shape ({}, 2), got {}",
                self.n,
                out.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into())
            ))
        })?;
        if out.shape() != [self.n, 2] {
            return Err(PyValueError::new_err(format!(
                "the policy returned actions of shape ({}), expected ({}, 2)",
                out.shape()
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                self.n
            )));
        }
        for (a, &x) in actions.iter_mut().zip(out.as_array().iter()) {
            *a = x;
        }
        Ok(())
    }
}

impl Policy for CallablePolicy<'_> {
    fn act(&mut self, _state: &StateView<'_>, obs: &[f32], actions: &mut [f32]) {
        if self.error.is_none() {
            if let Err(e) = self.call(obs, actions) {
                self.error = Some(e);
            }
        }
        if self.error.is_some() {
            actions.fill(f32::NAN);
        }
    }
}

/// Evaluates `policy` (a baseline's name, or a callable) on the scenario of `path` with
/// `overrides` against `strategy`; returns the statistics as JSON.
#[pyfunction]
#[pyo3(signature = (policy, strategy, episodes, seed, gamma, path=None, overrides=Vec::new()))]
pub fn evaluate(
    policy: Bound<'_, PyAny>,
    strategy: &str,
    episodes: u64,
    seed: u64,
    gamma: f64,
    path: Option<&str>,
    overrides: Vec<(String, Bound<'_, PyAny>)>,
) -> PyResult<String> {
    let config = scenario::load(path, &overrides)?;
    let strategy = StrategyChoice::parse(strategy).ok_or_else(|| {
        PyValueError::new_err(format!(
            "strategy='{strategy}': expected 'straight', 'curve', 'intelligent', 'mix' or 'all'"
        ))
    })?;
    let plan = EvalPlan::new(episodes, seed).with_gamma(gamma);
    let stats = if let Ok(name) = policy.extract::<String>() {
        let baseline = Baseline::parse(&name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "policy='{name}': expected one of {} or a callable",
                Baseline::ALL
                    .iter()
                    .map(|b| format!("'{}'", b.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        evaluate_episodes(&config, strategy, baseline.policy(seed).as_mut(), plan, &mut ())
            .map_err(eval_error)?
    } else if policy.is_callable() {
        let mut callable = CallablePolicy {
            act: policy,
            n: config.n_pursuers(),
            obs_dim: config.observation_dim(),
            error: None,
        };
        let result = evaluate_episodes(&config, strategy, &mut callable, plan, &mut ());
        if let Some(e) = callable.error.take() {
            return Err(e);
        }
        result.map_err(eval_error)?
    } else {
        let type_name = policy
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        return Err(PyValueError::new_err(format!(
            "policy must be a baseline's name or a callable, got {type_name}"
        )));
    };
    // Rounded as `pursuit eval` prints it, so that the two agree to the digit.
    Ok(pursuit_runs::printed::json_line(&stats.summary()))
}

fn eval_error(e: EvalError) -> PyErr {
    match e {
        EvalError::Config(e) => ConfigError::new_err(e.to_string()),
        EvalError::Sim(e) => sim_error(e),
        EvalError::Plan(_) | EvalError::Observer(_) => PyValueError::new_err(e.to_string()),
    }
}
