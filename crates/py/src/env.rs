//! `_native.Env`: one `pursuit_sim::PursuitEnv` for the PettingZoo wrapper. Arrays cross
//! as numpy; per-step info is built here so that the Python layer only renames.

use crate::errors::{sim_error, ActionError, ConfigError};
use crate::frame::{frame_size, Canvas, Kind, Mark, TRAIL_POINTS};
use crate::scenario;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pursuit_sim::{AgentId, PursuitEnv};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::VecDeque;

/// What `Env.step` returns: observations, rewards, terminated, truncated.
type StepResult<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<f32>>, bool, bool);

/// One battlefield; `reset(seed)` then `step(actions)` until the episode ends.
#[pyclass(module = "pursuit._native")]
pub struct Env {
    env: PursuitEnv,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    /// Positions since reset, pursuers then evaders, for `render`.
    trails: Vec<VecDeque<(f64, f64)>>,
    /// Evaders captured since reset.
    captured_total: u32,
    /// Evaders that left the field since reset (the two-sided game).
    exited_total: u32,
}

#[pymethods]
impl Env {
    /// `path`: a preset TOML file, or None for the paper's 4-vs-2 scenario; `overrides`:
    /// (dotted key, value) pairs applied in order and validated like the file.
    #[new]
    #[pyo3(signature = (path=None, overrides=Vec::new()))]
    fn new(path: Option<&str>, overrides: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        let config = scenario::load(path, &overrides)?;
        let env = PursuitEnv::new(config).map_err(|e| ConfigError::new_err(e.to_string()))?;
        let (n, m, d) = (env.n(), env.m(), env.observation_dim());
        let mut me = Env {
            env,
            obs: vec![0.0; n * d],
            rewards: vec![0.0; n],
            trails: vec![VecDeque::with_capacity(TRAIL_POINTS); n + m],
            captured_total: 0,
            exited_total: 0,
        };
        me.reset_trails();
        Ok(me)
    }

    /// Number of pursuers n.
    #[getter]
    fn n(&self) -> usize {
        self.env.n()
    }

    /// Number of evaders m.
    #[getter]
    fn m(&self) -> usize {
        self.env.m()
    }

    /// Observation length per pursuer.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.observation_dim()
    }

    /// Global state length (all pursuers' observations concatenated).
    #[getter]
    fn state_dim(&self) -> usize {
        self.env.n() * self.env.observation_dim()
    }

    /// The evaders are learned (`evaders.policy = "learned"`): `step` takes their actions.
    #[getter]
    fn learned_evaders(&self) -> bool {
        self.env.config().learned_evaders()
    }

    /// Observation length per learned evader (docs/model.md §9).
    #[getter]
    fn evader_obs_dim(&self) -> usize {
        self.env.evader_observation_dim()
    }

    /// Step limit of an episode.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.env.config().episode.max_steps
    }

    /// Steps taken in this episode.
    #[getter]
    fn t(&self) -> u32 {
        self.env.t()
    }

    /// `running`, `success`, `failure` or `truncated`.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.env.outcome().name()
    }

    /// The resolved scenario as TOML (every value spelled out).
    #[getter]
    fn config_toml(&self) -> String {
        self.env.config().to_toml_string()
    }

    /// Frame size of `render()`: (height, width).
    #[getter]
    fn frame_shape(&self) -> (usize, usize) {
        let (w, h) = self.field();
        let (pw, ph) = frame_size(w, h);
        (ph, pw)
    }

    /// The whole env as text: the battlefield's snapshot (`PursuitEnv::snapshot`), the last
    /// observations and rewards, the capture count and the render trails.
    fn _state(&self) -> String {
        let trails: Vec<Vec<(f64, f64)>> = self.trails.iter().map(|t| t.iter().copied().collect()).collect();
        serde_json::json!({
            "env": self.env.snapshot(),
            "obs": self.obs,
            "rewards": self.rewards,
            "captured_total": self.captured_total,
            "exited_total": self.exited_total,
            "trails": trails,
        })
        .to_string()
    }

    /// The env of a `_state` text; one that does not fit is a ConfigError naming why.
    #[staticmethod]
    fn _from_state(state: &str) -> PyResult<Self> {
        let bad = |why: String| ConfigError::new_err(format!("cannot restore the env: {why}"));
        let value: serde_json::Value = serde_json::from_str(state).map_err(|e| bad(e.to_string()))?;
        let text = value["env"]
            .as_str()
            .ok_or_else(|| bad("no env snapshot".into()))?;
        let env = PursuitEnv::from_snapshot(text).map_err(|e| bad(e.to_string()))?;
        let field = |key: &str| value.get(key).cloned().ok_or_else(|| bad(format!("no `{key}`")));
        let obs: Vec<f32> = serde_json::from_value(field("obs")?).map_err(|e| bad(e.to_string()))?;
        let rewards: Vec<f32> = serde_json::from_value(field("rewards")?).map_err(|e| bad(e.to_string()))?;
        let captured_total: u32 =
            serde_json::from_value(field("captured_total")?).map_err(|e| bad(e.to_string()))?;
        let trails: Vec<Vec<(f64, f64)>> =
            serde_json::from_value(field("trails")?).map_err(|e| bad(e.to_string()))?;
        let exited_total: u32 =
            serde_json::from_value(field("exited_total")?).map_err(|e| bad(e.to_string()))?;
        let (n, m, d) = (env.n(), env.m(), env.observation_dim());
        if obs.len() != n * d || rewards.len() != n || trails.len() != n + m {
            return Err(bad("buffers that do not fit the battlefield".into()));
        }
        Ok(Env {
            env,
            obs,
            rewards,
            trails: trails.into_iter().map(VecDeque::from).collect(),
            captured_total,
            exited_total,
        })
    }

    /// Pickling (and `copy.deepcopy`): rebuilt from `_state`, so a copy steps exactly like
    /// its original.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_state = slf.get_type().getattr("_from_state")?;
        Ok((from_state, (slf.borrow()._state(),)))
    }

    /// Starts episode `seed`; returns the observations, shape (n, obs_dim), float32.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f32>>> {
        self.env.reset_into(seed, &mut self.obs).map_err(sim_error)?;
        self.captured_total = 0;
        self.exited_total = 0;
        self.reset_trails();
        Ok(self.observations(py))
    }

    /// Steps with `actions` of shape (n, 2) in [-1, 1] (larger values are clipped) and, when
    /// the evaders are learned, `evader_actions` of shape (m, 2); returns the pursuers'
    /// (observations, rewards, terminated, truncated). A bad action raises ActionError and
    /// leaves the env as it was.
    #[pyo3(signature = (actions, evader_actions=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
        evader_actions: Option<PyReadonlyArray2<'py, f32>>,
    ) -> PyResult<StepResult<'py>> {
        let n = self.env.n();
        if actions.shape() != [n, 2] {
            return Err(ActionError::new_err(format!(
                "actions have shape {:?}, expected ({n}, 2): one (a_v, a_alpha) pair per pursuer",
                actions.shape()
            )));
        }
        let flat: Vec<f32> = actions.as_array().iter().copied().collect();
        let outcome = match evader_actions {
            None => self.env.step_into(&flat, &mut self.obs, &mut self.rewards),
            Some(evader_actions) => {
                let m = self.env.m();
                if evader_actions.shape() != [m, 2] {
                    return Err(ActionError::new_err(format!(
                        "evader_actions have shape {:?}, expected ({m}, 2): one (a_v, a_alpha) pair per evader",
                        evader_actions.shape()
                    )));
                }
                let evader_flat: Vec<f32> = evader_actions.as_array().iter().copied().collect();
                self.env
                    .step_duel_into(&flat, &evader_flat, &mut self.obs, &mut self.rewards)
            }
        }
        .map_err(sim_error)?;
        self.captured_total += self.env.captured_now().len() as u32;
        self.exited_total += self.env.exited_now().len() as u32;
        self.record_trails();
        Ok((
            self.observations(py),
            PyArray1::from_slice(py, &self.rewards),
            outcome.terminated(),
            outcome.truncated(),
        ))
    }

    /// The global state: every pursuer's observation in pursuer order, float32.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let mut state = vec![0.0; self.obs.len()];
        self.env.observations_into(&mut state).map_err(sim_error)?;
        Ok(PyArray1::from_vec(py, state))
    }

    /// One info dict per pursuer for the last step: its reward terms, its evader, whether it
    /// is in a sub-team, the evaders captured at this step and in the episode, the outcome.
    fn infos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let env = &self.env;
        let allocation = env.allocation();
        let captured_now: Vec<usize> = env.captured_now().to_vec();
        let left: Vec<String> = env.out_of_bounds_now().iter().map(AgentId::to_string).collect();
        let list = PyList::empty(py);
        for i in 0..env.n() {
            let terms = &env.reward_terms()[i];
            let reward_terms = PyDict::new(py);
            reward_terms.set_item("distance", terms.distance)?;
            reward_terms.set_item("alignment", terms.alignment)?;
            reward_terms.set_item("capture", terms.capture)?;
            reward_terms.set_item("boundary", terms.boundary)?;
            reward_terms.set_item("team", terms.team)?;
            reward_terms.set_item("danger", terms.danger)?;
            let info = PyDict::new(py);
            info.set_item("reward_terms", reward_terms)?;
            // Swarm rules (episode.exit_rule = "swarm"): a pursuer that left the field is out.
            info.set_item("active", env.pursuer_active()[i])?;
            let target = allocation.target.get(i).copied();
            let target_active = target.is_some_and(|j| env.evader_active()[j]);
            info.set_item("target", if target_active { target } else { None })?;
            info.set_item(
                "team",
                allocation.team.get(i).copied().unwrap_or(false) && target_active,
            )?;
            info.set_item("captured", captured_now.clone())?;
            info.set_item("captures", self.captured_total)?;
            info.set_item("out_of_bounds", left.clone())?;
            info.set_item("collisions", env.collisions_now())?;
            info.set_item("outcome", env.outcome().name())?;
            info.set_item("t", env.t())?;
            list.append(info)?;
        }
        Ok(list)
    }

    /// Every evader's observation (m, evader_obs_dim), float32 (docs/model.md §9).
    fn evader_observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (m, dim) = (self.env.m(), self.env.evader_observation_dim());
        let mut obs = vec![0.0; m * dim];
        self.env.evader_observations_into(&mut obs).map_err(sim_error)?;
        PyArray1::from_vec(py, obs).reshape([m, dim])
    }

    /// Every evader's reward of the last step (m,), float32: the sum of its terms.
    fn evader_rewards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let rewards: Vec<f32> = self
            .env
            .evader_reward_terms()
            .iter()
            .map(|t| t.total() as f32)
            .collect();
        PyArray1::from_vec(py, rewards)
    }

    /// One info dict per evader for the last step: its reward terms, whether it is still in
    /// the game, the evaders captured and exited at this step and in the episode, the outcome.
    fn evader_infos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let env = &self.env;
        let list = PyList::empty(py);
        for (j, terms) in env.evader_reward_terms().iter().enumerate() {
            let reward_terms = PyDict::new(py);
            reward_terms.set_item("survive", terms.survive)?;
            reward_terms.set_item("capture", terms.capture)?;
            reward_terms.set_item("exit", terms.exit)?;
            reward_terms.set_item("distance", terms.distance)?;
            let info = PyDict::new(py);
            info.set_item("reward_terms", reward_terms)?;
            info.set_item("active", env.evader_active()[j])?;
            info.set_item("captured", env.captured_now().to_vec())?;
            info.set_item("exited", env.exited_now().to_vec())?;
            info.set_item("captures", self.captured_total)?;
            info.set_item("exits", self.exited_total)?;
            info.set_item("outcome", env.outcome().name())?;
            info.set_item("t", env.t())?;
            list.append(info)?;
        }
        Ok(list)
    }

    /// Pursuer states (n, 4): x (m), y (m), v (m/s), heading (rad).
    fn pursuer_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        states(py, self.env.pursuers())
    }

    /// Evader states (m, 4): x, y, v, heading.
    fn evader_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        states(py, self.env.evaders())
    }

    /// Which evaders are still in the game.
    fn evader_active(&self) -> Vec<bool> {
        self.env.evader_active().to_vec()
    }

    /// The field drawn from above: (H, W, 3) uint8.
    fn render<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let (w, h) = self.field();
        let (pw, ph) = frame_size(w, h);
        let mut pixels = vec![0u8; pw * ph * 3];
        let env = &self.env;
        let n = env.n();
        let mut marks = Vec::with_capacity(n + env.m());
        for (i, p) in env.pursuers().iter().enumerate() {
            marks.push(Mark {
                x: p.x,
                y: p.y,
                heading: p.heading,
                colour_kind: Kind::Pursuer,
                trail: &self.trails[i],
            });
        }
        for (j, e) in env.evaders().iter().enumerate() {
            marks.push(Mark {
                x: e.x,
                y: e.y,
                heading: e.heading,
                colour_kind: if env.evader_active()[j] {
                    Kind::Evader
                } else {
                    Kind::Captured
                },
                trail: &self.trails[n + j],
            });
        }
        let targets: Vec<(usize, usize)> = env
            .allocation()
            .target
            .iter()
            .enumerate()
            .filter(|&(_, &j)| env.evader_active().get(j).copied().unwrap_or(false))
            .map(|(i, &j)| (i, n + j))
            .collect();
        Canvas::new(&mut pixels, w, h).draw(&marks, &targets, env.config().sensing.capture_radius);
        PyArray1::from_vec(py, pixels)
            .reshape([ph, pw, 3])
            .expect("the frame buffer has H x W x 3 bytes")
    }
}

impl Env {
    fn field(&self) -> (f64, f64) {
        let field = &self.env.config().field;
        (field.width, field.height)
    }

    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        PyArray1::from_slice(py, &self.obs)
            .reshape([self.env.n(), self.env.observation_dim()])
            .expect("the observation buffer has n x obs_dim numbers")
    }

    fn reset_trails(&mut self) {
        for trail in &mut self.trails {
            trail.clear();
        }
        self.record_trails();
    }

    fn record_trails(&mut self) {
        let positions = self
            .env
            .pursuers()
            .iter()
            .chain(self.env.evaders())
            .map(|u| (u.x, u.y));
        for (trail, point) in self.trails.iter_mut().zip(positions) {
            if trail.len() == TRAIL_POINTS {
                trail.pop_front();
            }
            trail.push_back(point);
        }
    }
}

fn states<'py>(py: Python<'py>, uavs: &[pursuit_sim::UavState]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = uavs.iter().flat_map(|u| [u.x, u.y, u.v, u.heading]).collect();
    PyArray1::from_vec(py, flat).reshape([uavs.len(), 4])
}
