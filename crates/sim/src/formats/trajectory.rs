//! Trajectory export as JSON Lines (format version 1): a `header` per episode, a `step` for
//! the initial state and after every step, and an `end`. The figures and the replay read it.

use crate::dynamics::UavState;
use crate::env::{AgentId, Outcome, PursuitEnv};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{self, Write};

/// The trajectory format's version.
pub const FORMAT_VERSION: u32 = 1;

/// One line of a trajectory file. The writer below and every reader (the figures, the
/// report's replay) share these types; `kind` names the variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Record {
    /// The start of an episode: the scenario's numbers, both sides and the allocation.
    Header(Header),
    /// A state: the initial one (t = 0) or the one after a step.
    Step(StepRecord),
    /// The end of an episode.
    End(EndRecord),
}

/// An episode's header line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The format's version (`FORMAT_VERSION`).
    pub version: u32,
    /// Episode index within the file.
    pub episode: u64,
    /// The episode's seed (`PursuitEnv::reset(seed)` replays it).
    pub seed: u64,
    /// Time step (s).
    pub dt: f64,
    /// Field width W (m).
    pub width: f64,
    /// Field height H (m).
    pub height: f64,
    /// Capture radius (m).
    pub capture_radius: f64,
    /// Evaders' detection radius (m).
    pub detection_radius: f64,
    /// Pursuers' communication range (m).
    pub comm_range: f64,
    /// Step limit.
    pub max_steps: u32,
    /// `rotation-invariant` or `paper-eq4`.
    pub allocation_rule: String,
    /// Every pursuer, with its evader at reset.
    pub pursuers: Vec<PursuerHeader>,
    /// Every evader, with its manoeuvre.
    pub evaders: Vec<EvaderHeader>,
    /// The advantage matrix X_ij at reset, one row per pursuer.
    pub advantage: Vec<Vec<f64>>,
}

/// A pursuer in a header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PursuerHeader {
    /// `p0`, `p1`, ...
    pub id: String,
    /// Speed range (m/s).
    pub speed_range: [f64; 2],
    /// Acceleration range (m/s^2).
    pub a_v_range: [f64; 2],
    /// Turn-rate range (rad/s).
    pub a_alpha_range: [f64; 2],
    /// Its evader, e.g. `e0`.
    pub target: String,
    /// Whether it is in a sub-team.
    pub team: bool,
}

/// An evader in a header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaderHeader {
    /// `e0`, `e1`, ...
    pub id: String,
    /// Speed range (m/s).
    pub speed_range: [f64; 2],
    /// Acceleration range (m/s^2).
    pub a_v_range: [f64; 2],
    /// Turn-rate range (rad/s).
    pub a_alpha_range: [f64; 2],
    /// `straight`, `curve` or `intelligent`.
    pub strategy: String,
}

/// One UAV in a step line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentRecord {
    /// `p0` or `e0` and so on.
    pub id: String,
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Speed (m/s).
    pub v: f64,
    /// Heading (rad).
    pub heading: f64,
    /// Still in the game (an evader caught at this step is already inactive).
    pub active: bool,
    /// The acceleration applied at this step (absent at t = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_v: Option<f64>,
    /// The turn rate applied at this step (absent at t = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_alpha: Option<f64>,
}

/// A step line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Steps taken (0 for the initial state).
    pub t: u32,
    /// Pursuers, then evaders, in header order.
    pub agents: Vec<AgentRecord>,
    /// Each pursuer's reward at this step (absent at t = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rewards: Option<BTreeMap<String, f64>>,
    /// Evaders captured at this step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub captured: Option<Vec<String>>,
    /// UAVs that left the field at this step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub out_of_bounds: Option<Vec<String>>,
    /// Present on a step after which the allocation was run again (docs/model.md §3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allocation: Option<Vec<AllocationEntry>>,
}

/// A pursuer's allocation after a re-allocation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AllocationEntry {
    /// The pursuer.
    pub id: String,
    /// Its evader now.
    pub target: String,
    /// Whether it is in a sub-team now.
    pub team: bool,
}

/// An end line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndRecord {
    /// Episode index within the file.
    pub episode: u64,
    /// `success`, `failure` or `truncated`.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u32,
}

/// Writes episodes of one environment in the trajectory format.
pub struct TrajectoryWriter<W: Write> {
    out: W,
    /// What the headers name learned evaders' manoeuvre (`learned`, or a scripted
    /// two-sided side's name).
    evader_label: String,
}

impl<W: Write> TrajectoryWriter<W> {
    /// A writer over `out` (wrap files in a `BufWriter`).
    pub fn new(out: W) -> Self {
        TrajectoryWriter {
            out,
            evader_label: "learned".to_string(),
        }
    }

    /// Names the evaders of a two-sided scenario `label` in the headers (default `learned`).
    pub fn with_evader_label(mut self, label: &str) -> Self {
        self.evader_label = label.to_string();
        self
    }

    /// The header of `episode`; call right after `reset`.
    pub fn header(&mut self, env: &PursuitEnv, episode: u64) -> io::Result<()> {
        let cfg = env.config();
        let alloc = env.allocation();
        let (pl, el) = (env.pursuer_limits(), env.evader_limits());
        let header = Record::Header(Header {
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
            allocation_rule: cfg.allocation.rule.name().to_string(),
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
                    // Learned evaders fly no manoeuvre: the header says who flew them.
                    strategy: if cfg.learned_evaders() {
                        self.evader_label.clone()
                    } else {
                        s.name().to_string()
                    },
                })
                .collect(),
            advantage: alloc
                .advantage
                .chunks(alloc.m.max(1))
                .map(<[f64]>::to_vec)
                .collect(),
        });
        self.line(&header)
    }

    /// The initial state (t = 0); call right after `header`.
    pub fn initial_step(&mut self, env: &PursuitEnv) -> io::Result<()> {
        let record = Record::Step(StepRecord {
            t: 0,
            agents: agent_records(env, false),
            rewards: None,
            captured: None,
            out_of_bounds: None,
            allocation: None,
        });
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
        let record = Record::Step(StepRecord {
            t: env.t(),
            agents: agent_records(env, true),
            rewards: Some(rewards),
            captured: Some(
                env.captured_now()
                    .iter()
                    .map(|&j| AgentId::Evader(j).to_string())
                    .collect(),
            ),
            // Two-sided, an evader's exit is a catch, listed apart from the UAVs whose exit
            // ended the episode; the pictures mark both the same way.
            out_of_bounds: Some(
                env.out_of_bounds_now()
                    .iter()
                    .map(AgentId::to_string)
                    .chain(env.exited_now().iter().map(|&j| AgentId::Evader(j).to_string()))
                    .collect(),
            ),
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
        });
        self.line(&record)
    }

    /// The end of `episode`.
    pub fn end(&mut self, episode: u64, outcome: Outcome, steps: u32) -> io::Result<()> {
        self.line(&Record::End(EndRecord {
            episode,
            outcome,
            steps,
        }))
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
        .map(|(i, s)| record(AgentId::Pursuer(i), s, env.pursuer_active()[i], i))
        .collect();
    // A UAV out of the game (an evader caught, a pursuer that left the field under the swarm
    // rules) is reported inactive from the state where it left on.
    out.extend(
        env.evaders()
            .iter()
            .enumerate()
            .map(|(j, s)| record(AgentId::Evader(j), s, env.evader_active()[j], n + j)),
    );
    out
}
