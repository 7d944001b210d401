//! Trajectory export as JSON Lines (format version 1): a `header` per episode, a `step` for
//! the initial state and after every step, and an `end`. The figures and the replay read it.

use crate::dynamics::UavState;
use crate::env::{AgentId, Outcome, PursuitEnv};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{self, Write};

/// The trajectory format's version.
pub const FORMAT_VERSION: u32 = 1;

#[derive(Serialize)]
struct Header<'a> {
    kind: &'static str,
    version: u32,
    episode: u64,
    seed: u64,
    dt: f64,
    width: f64,
    height: f64,
    capture_radius: f64,
    detection_radius: f64,
    comm_range: f64,
    max_steps: u32,
    allocation_rule: &'static str,
    pursuers: Vec<PursuerHeader>,
    evaders: Vec<EvaderHeader>,
    advantage: Vec<&'a [f64]>,
}

#[derive(Serialize)]
struct PursuerHeader {
    id: String,
    speed_range: [f64; 2],
    a_v_range: [f64; 2],
    a_alpha_range: [f64; 2],
    target: String,
    team: bool,
}

#[derive(Serialize)]
struct EvaderHeader {
    id: String,
    speed_range: [f64; 2],
    a_v_range: [f64; 2],
    a_alpha_range: [f64; 2],
    strategy: &'static str,
}

#[derive(Serialize)]
struct AgentRecord {
    id: String,
    x: f64,
    y: f64,
    v: f64,
    heading: f64,
    active: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    a_v: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    a_alpha: Option<f64>,
}

#[derive(Serialize)]
struct StepRecord {
    kind: &'static str,
    t: u32,
    agents: Vec<AgentRecord>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rewards: Option<BTreeMap<String, f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    captured: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    out_of_bounds: Option<Vec<String>>,
    /// Present on a step after which the allocation was run again (SPEC 3).
    #[serde(skip_serializing_if = "Option::is_none")]
    allocation: Option<Vec<AllocationEntry>>,
}

#[derive(Serialize)]
struct AllocationEntry {
    id: String,
    target: String,
    team: bool,
}

#[derive(Serialize)]
struct EndRecord {
    kind: &'static str,
    episode: u64,
    outcome: &'static str,
    steps: u32,
}

/// Writes episodes of one environment in the trajectory format.
pub struct TrajectoryWriter<W: Write> {
    out: W,
}

impl<W: Write> TrajectoryWriter<W> {
    /// A writer over `out` (wrap files in a `BufWriter`).
    pub fn new(out: W) -> Self {
        TrajectoryWriter { out }
    }

    /// The header of `episode`; call right after `reset`.
    pub fn header(&mut self, env: &PursuitEnv, episode: u64) -> io::Result<()> {
        let cfg = env.config();
        let alloc = env.allocation();
        let (pl, el) = (env.pursuer_limits(), env.evader_limits());
        let header = Header {
            kind: "header",
            version: FORMAT_VERSION,
            episode,
            seed: env.seed(),
            dt: cfg.episode.dt,
            width: cfg.field.width,
            height: cfg.field.height,
            capture_radius: cfg.sensing.capture_radius,
            detection_radius: cfg.sensing.detection_radius,
            comm_range: cfg.sensing.comm_range,
            max_steps: cfg.episode.max_steps,
            allocation_rule: cfg.allocation.rule.name(),
            pursuers: (0..env.n())
                .map(|i| PursuerHeader {
                    id: AgentId::Pursuer(i).to_string(),
                    speed_range: pl.speed,
                    a_v_range: pl.a_v,
                    a_alpha_range: pl.a_alpha,
                    target: AgentId::Evader(alloc.target[i]).to_string(),
                    team: alloc.team[i],
                })
                .collect(),
            evaders: env
                .evader_strategies()
                .enumerate()
                .map(|(j, s)| EvaderHeader {
                    id: AgentId::Evader(j).to_string(),
                    speed_range: el.speed,
                    a_v_range: el.a_v,
                    a_alpha_range: el.a_alpha,
                    strategy: s.name(),
                })
                .collect(),
            advantage: alloc.advantage.chunks(alloc.m.max(1)).collect(),
        };
        self.line(&header)
    }

    /// The initial state (t = 0); call right after `header`.
    pub fn initial_step(&mut self, env: &PursuitEnv) -> io::Result<()> {
        let record = StepRecord {
            kind: "step",
            t: 0,
            agents: agent_records(env, false),
            rewards: None,
            captured: None,
            out_of_bounds: None,
            allocation: None,
        };
        self.line(&record)
    }

    /// The state after the step just taken, with applied accelerations, rewards and events.
    pub fn step(&mut self, env: &PursuitEnv) -> io::Result<()> {
        let rewards = env
            .reward_terms()
            .iter()
            .enumerate()
            .map(|(i, t)| (AgentId::Pursuer(i).to_string(), t.total()))
            .collect();
        let record = StepRecord {
            kind: "step",
            t: env.t(),
            agents: agent_records(env, true),
            rewards: Some(rewards),
            captured: Some(
                env.captured_now()
                    .iter()
                    .map(|&j| AgentId::Evader(j).to_string())
                    .collect(),
            ),
            out_of_bounds: Some(env.out_of_bounds_now().iter().map(AgentId::to_string).collect()),
            allocation: env.reallocated_now().then(|| {
                let alloc = env.allocation();
                (0..env.n())
                    .map(|i| AllocationEntry {
                        id: AgentId::Pursuer(i).to_string(),
                        target: AgentId::Evader(alloc.target[i]).to_string(),
                        team: alloc.team[i],
                    })
                    .collect()
            }),
        };
        self.line(&record)
    }

    /// The end of `episode`.
    pub fn end(&mut self, episode: u64, outcome: Outcome, steps: u32) -> io::Result<()> {
        self.line(&EndRecord {
            kind: "end",
            episode,
            outcome: outcome.name(),
            steps,
        })
    }

    /// Flushes and returns the inner writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }

    fn line<T: Serialize>(&mut self, value: &T) -> io::Result<()> {
        serde_json::to_writer(&mut self.out, value).map_err(io::Error::other)?;
        self.out.write_all(b"\n")
    }
}

fn agent_records(env: &PursuitEnv, with_accelerations: bool) -> Vec<AgentRecord> {
    let applied = env.applied_accelerations();
    let record = |id: AgentId, s: &UavState, active: bool, k: usize| AgentRecord {
        id: id.to_string(),
        x: s.x,
        y: s.y,
        v: s.v,
        heading: s.heading,
        active,
        a_v: with_accelerations.then(|| applied[k].0),
        a_alpha: with_accelerations.then(|| applied[k].1),
    };
    let n = env.n();
    let mut out: Vec<AgentRecord> = env
        .pursuers()
        .iter()
        .enumerate()
        .map(|(i, s)| record(AgentId::Pursuer(i), s, true, i))
        .collect();
    // An evader captured at this step is reported inactive at the state where it was caught.
    out.extend(
        env.evaders()
            .iter()
            .enumerate()
            .map(|(j, s)| record(AgentId::Evader(j), s, env.evader_active()[j], n + j)),
    );
    out
}
