//! Training settings: the `[train]` section of a preset (Table 1 values where the paper gives
//! them, documented defaults elsewhere, docs/training.md) and the `[pso]` section of
//! PSO-M3DDPG's swarm (`pso_config.rs`, docs/pso.md) and `[mappo]` (`mappo_config.rs`),
//! validated with errors that name the key and the value.

use crate::error::{Result, RunError};
use crate::limits::in_range;
use serde::{Deserialize, Serialize};

pub use crate::mappo_config::{MappoConfig, ValueInput};
pub use crate::pso_config::PsoConfig;

pub use crate::limits::{
    MAX_BATCH_SIZE, MAX_BUFFER_CAPACITY, MAX_ENVS, MAX_EPISODES, MAX_HIDDEN_LAYERS, MAX_HIDDEN_WIDTH,
};

/// Which learner to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Algorithm {
    /// MADDPG (eqs. 20-24).
    #[serde(rename = "maddpg")]
    Maddpg,
    /// M3DDPG with MAAL (eqs. 25-28).
    #[serde(rename = "m3ddpg")]
    M3ddpg,
    /// PSO-M3DDPG: a particle swarm of policies feeding an M3DDPG learner (docs/model.md §7).
    #[serde(rename = "pso-m3ddpg")]
    PsoM3ddpg,
    /// MAPPO (Yu et al. 2022): a shared stochastic actor and a centralised value function,
    /// trained on-policy by PPO's clipped objective over many environments (docs/training.md).
    #[serde(rename = "mappo")]
    Mappo,
}

impl Algorithm {
    /// Every learner, in the order the command line lists them.
    pub const ALL: [Algorithm; 4] = [
        Algorithm::Maddpg,
        Algorithm::M3ddpg,
        Algorithm::PsoM3ddpg,
        Algorithm::Mappo,
    ];

    /// Parses `maddpg`, `m3ddpg`, `pso-m3ddpg` or `mappo`.
    pub fn parse(name: &str) -> Option<Self> {
        Algorithm::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The name used on the command line and in run folders.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Maddpg => "maddpg",
            Algorithm::M3ddpg => "m3ddpg",
            Algorithm::PsoM3ddpg => "pso-m3ddpg",
            Algorithm::Mappo => "mappo",
        }
    }
}

impl std::str::FromStr for Algorithm {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Algorithm::parse(s)
            .ok_or_else(|| format!("unknown algorithm `{s}`: expected maddpg, m3ddpg, pso-m3ddpg or mappo"))
    }
}

/// What a critic sees of the state besides the joint action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CriticInput {
    /// Every pursuer's observation, the critic's own agent first (MADDPG's centralised critic).
    #[serde(rename = "global")]
    Global,
    /// Only its own agent's observation (plus every action).
    #[serde(rename = "own")]
    Own,
}

impl CriticInput {
    /// The name used in config files and output.
    pub fn name(self) -> &'static str {
        match self {
            CriticInput::Global => "global",
            CriticInput::Own => "own",
        }
    }
}

/// Which code computes the learner's update on the CPU (the numbers agree to float rounding).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum UpdateBackend {
    /// Hand-written f32 networks with reused buffers (`native_update.rs`): the fast path.
    #[serde(rename = "native")]
    Native,
    /// candle's autograd graph, the reference (and the only path on a CUDA device).
    #[serde(rename = "candle")]
    Candle,
}

impl UpdateBackend {
    /// Both update codes.
    pub const ALL: [UpdateBackend; 2] = [UpdateBackend::Native, UpdateBackend::Candle];

    /// The name used in config files and output.
    pub fn name(self) -> &'static str {
        match self {
            UpdateBackend::Native => "native",
            UpdateBackend::Candle => "candle",
        }
    }
}

/// How the actors start before the first update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActorInit {
    /// Random weights (the paper's learners).
    #[serde(rename = "random")]
    Random,
    /// The scripted interceptor behaviour-cloned into the actor (DAgger, the budget of
    /// `pursuit clone`'s defaults) before training; critics and the swarm still start random.
    #[serde(rename = "clone-interceptor")]
    CloneInterceptor,
    /// The same with the exit-aware interceptor (`--policy scripted-exit-aware`) as teacher.
    #[serde(rename = "clone-exit-aware")]
    CloneExitAware,
    /// The same with the planning baseline (`--policy planner`) as teacher.
    #[serde(rename = "clone-planner")]
    ClonePlanner,
    /// The same with the belief planner (`--policy belief-planner`) as teacher.
    #[serde(rename = "clone-belief-planner")]
    CloneBeliefPlanner,
    /// The same with the searching planner (`--policy search`) as teacher.
    #[serde(rename = "clone-search")]
    CloneSearch,
}

impl ActorInit {
    /// The name used in config files and output.
    pub fn name(self) -> &'static str {
        match self {
            ActorInit::Random => "random",
            ActorInit::CloneInterceptor => "clone-interceptor",
            ActorInit::CloneExitAware => "clone-exit-aware",
            ActorInit::ClonePlanner => "clone-planner",
            ActorInit::CloneBeliefPlanner => "clone-belief-planner",
            ActorInit::CloneSearch => "clone-search",
        }
    }
}

/// The `[train]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// The learner a fresh `pursuit train` uses when `--algo` is not given (absent: `--algo`
    /// is required).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub algorithm: Option<Algorithm>,
    /// Training rounds: episodes of environment interaction (Table 1: 3000).
    pub episodes: u64,
    /// Actor learning rate (Table 1: 0.005).
    pub actor_lr: f64,
    /// Critic learning rate (Table 1: 0.005).
    pub critic_lr: f64,
    /// Discount gamma (Table 1: 0.98).
    pub gamma: f64,
    /// Minibatch size (Table 1: 128).
    pub batch_size: usize,
    /// Hidden layer widths of actor and critic (paper: four layers, widths not given).
    pub hidden: Vec<usize>,
    /// Hidden layer widths of the actor alone; empty: the same as `hidden`.
    pub actor_hidden: Vec<usize>,
    /// Soft target update rate tau (eq. 24).
    pub tau: f64,
    /// Replay buffer capacity in transitions.
    pub buffer_capacity: usize,
    /// Environments stepped together while collecting.
    pub envs: usize,
    /// Env steps with uniformly random actions before the actors take over.
    pub warmup_steps: u64,
    /// Env steps (summed over the parallel envs) between update rounds.
    pub update_every: u64,
    /// Gradient steps (every agent's critic and actor) per update round.
    pub gradient_steps: u64,
    /// Exploration noise standard deviation at the start (normalised action units).
    pub noise_std_start: f64,
    /// Exploration noise standard deviation after the decay.
    pub noise_std_end: f64,
    /// Episodes over which the noise decays linearly from start to end.
    pub noise_decay_episodes: u64,
    /// Global gradient-norm clip per network (0 disables).
    pub max_grad_norm: f64,
    /// Weight of the actor's penalty on its pre-tanh output, mean(u^2) (keeps tanh out of
    /// saturation, where the actor's gradient vanishes).
    pub action_l2: f64,
    /// Experimental (docs/defaults.md, "Experimental options"): the weight of a temporal
    /// smoothness penalty on the actor, mean (mu(o) - mu(o'))^2 over
    /// the minibatch's observation pairs (CAPS, Mysore et al., ICRA 2021), against a
    /// steering command that flips between full left and full right; 0 disables it.
    pub action_smoothness: f64,
    /// MAAL step size alpha for other agents of the same side (M3DDPG only).
    pub maal_alpha_teammate: f64,
    /// MAAL step size alpha for agents of the other side (M3DDPG only).
    pub maal_alpha_opponent: f64,
    /// Write a checkpoint every this many episodes (0: only at the end).
    pub checkpoint_every: u64,
    /// Checkpoints kept: `checkpoint/` and the K - 1 before it, in
    /// `checkpoint.history/episode-N/`, for rolling a diverged run back.
    pub checkpoint_keep: u64,
    /// One actor and one critic shared by all pursuers (they are identical), else one each.
    pub share_networks: bool,
    /// The critic's state input: `global` (all observations) or `own`.
    pub critic_input: CriticInput,
    /// A second critic; the critic target takes the smaller of the two (TD3).
    pub twin_critic: bool,
    /// Actors (and their targets) move every this many critic updates.
    pub policy_delay: u64,
    /// Experimental (docs/defaults.md): updates in which only the critics learn, before the
    /// actors first move; 0 (the default) moves them from the first update.
    pub actor_warmup_updates: u64,
    /// Standard deviation of the noise on target actions (0: none).
    pub target_noise_std: f64,
    /// Clip of that noise.
    pub target_noise_clip: f64,
    /// Steps in each stored return (1: the one-step target of eq. 22).
    pub n_step: usize,
    /// Rewards are multiplied by this before they enter the replay buffer (logs keep them raw).
    pub reward_scale: f64,
    /// Evaluate the deterministic actors every this many episodes and keep the best as
    /// `checkpoint/best` (0: never).
    pub eval_every: u64,
    /// Episodes per periodic evaluation (their seeds are the same every time, and apart from
    /// training and final-evaluation seeds).
    pub eval_episodes: u64,
    /// Which code computes the update on the CPU: `native` or `candle`.
    pub update_backend: UpdateBackend,
    /// How the actors start: `random` or `clone-interceptor`.
    pub actor_init: ActorInit,
    /// DAgger rounds of the clone `actor_init` asks for (the first flies the teacher).
    pub clone_rounds: usize,
    /// Episodes flown per DAgger round of that clone.
    pub clone_episodes_per_round: u64,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            algorithm: None,
            episodes: 3000,
            actor_lr: 0.005,
            critic_lr: 0.005,
            gamma: 0.98,
            batch_size: 128,
            hidden: vec![64, 64],
            actor_hidden: Vec::new(),
            tau: 0.01,
            buffer_capacity: 100_000,
            envs: 8,
            warmup_steps: 2_000,
            update_every: 4,
            gradient_steps: 1,
            noise_std_start: 0.4,
            noise_std_end: 0.05,
            noise_decay_episodes: 2000,
            max_grad_norm: 0.5,
            action_l2: 1e-3,
            action_smoothness: 0.0,
            maal_alpha_teammate: 0.01,
            maal_alpha_opponent: 0.1,
            checkpoint_every: 500,
            checkpoint_keep: 3,
            share_networks: true,
            critic_input: CriticInput::Own,
            twin_critic: true,
            policy_delay: 2,
            actor_warmup_updates: 0,
            target_noise_std: 0.2,
            target_noise_clip: 0.5,
            n_step: 3,
            reward_scale: 0.1,
            eval_every: 250,
            eval_episodes: 100,
            update_backend: UpdateBackend::Native,
            actor_init: ActorInit::Random,
            clone_rounds: 6,
            clone_episodes_per_round: 200,
        }
    }
}

impl TrainConfig {
    /// The actor's hidden widths: `actor_hidden`, or `hidden` when that is empty.
    pub fn actor_hidden_widths(&self) -> &[usize] {
        if self.actor_hidden.is_empty() {
            &self.hidden
        } else {
            &self.actor_hidden
        }
    }

    /// Parses a `[train]` table and validates it.
    pub fn from_table(table: toml::Table) -> Result<Self> {
        let cfg: TrainConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| RunError::Parse(format!("[train]: {e}")))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The noise standard deviation after `episode` finished episodes.
    pub fn noise_std(&self, episode: u64) -> f64 {
        if self.noise_decay_episodes == 0 {
            return self.noise_std_end;
        }
        let t = (episode as f64 / self.noise_decay_episodes as f64).min(1.0);
        self.noise_std_start + t * (self.noise_std_end - self.noise_std_start)
    }

    /// Checks every value; the first problem is returned with its key and value.
    pub fn validate(&self) -> Result<()> {
        let positive_int = |key: &str, v: u64| {
            if v == 0 {
                Err(RunError::config(key, v, "must be at least 1"))
            } else {
                Ok(())
            }
        };
        positive_int("train.episodes", self.episodes)?;
        positive_int("train.batch_size", self.batch_size as u64)?;
        positive_int("train.buffer_capacity", self.buffer_capacity as u64)?;
        positive_int("train.envs", self.envs as u64)?;
        positive_int("train.update_every", self.update_every)?;
        positive_int("train.checkpoint_keep", self.checkpoint_keep)?;
        positive_int("train.gradient_steps", self.gradient_steps)?;
        positive_int("train.policy_delay", self.policy_delay)?;
        positive_int("train.n_step", self.n_step as u64)?;
        positive_int("train.clone_rounds", self.clone_rounds as u64)?;
        positive_int("train.clone_episodes_per_round", self.clone_episodes_per_round)?;
        if self.n_step > 100 {
            return Err(RunError::config(
                "train.n_step",
                self.n_step,
                "must be at most 100",
            ));
        }
        if self.eval_every > 0 {
            positive_int("train.eval_episodes", self.eval_episodes)?;
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(RunError::config(
                "train.hidden",
                format!("{:?}", self.hidden),
                "needs at least one hidden layer, each of positive width",
            ));
        }
        // Limits that keep a run's memory within a few GB (docs/training.md).
        let at_most = |key: &str, v: u64, limit: u64| {
            if v > limit {
                Err(RunError::config(
                    key,
                    v,
                    &format!("must be at most {limit} (the documented limit)"),
                ))
            } else {
                Ok(())
            }
        };
        for (key, widths) in [
            ("train.hidden", &self.hidden),
            ("train.actor_hidden", &self.actor_hidden),
        ] {
            if widths.len() > MAX_HIDDEN_LAYERS || widths.iter().any(|&w| w > MAX_HIDDEN_WIDTH) {
                return Err(RunError::config(
                    key,
                    format!("{widths:?}"),
                    &format!("at most {MAX_HIDDEN_LAYERS} hidden layers of at most {MAX_HIDDEN_WIDTH} units (the documented limit)"),
                ));
            }
        }
        if self.actor_hidden.contains(&0) {
            return Err(RunError::config(
                "train.actor_hidden",
                format!("{:?}", self.actor_hidden),
                "each hidden layer needs a positive width (an empty list means train.hidden)",
            ));
        }
        at_most(
            "train.buffer_capacity",
            self.buffer_capacity as u64,
            MAX_BUFFER_CAPACITY,
        )?;
        at_most("train.batch_size", self.batch_size as u64, MAX_BATCH_SIZE)?;
        if self.batch_size > self.buffer_capacity {
            return Err(RunError::config(
                "train.batch_size",
                self.batch_size,
                &format!(
                    "must not exceed train.buffer_capacity = {} (no batch could ever be drawn)",
                    self.buffer_capacity
                ),
            ));
        }
        at_most("train.envs", self.envs as u64, MAX_ENVS)?;
        at_most("train.episodes", self.episodes, MAX_EPISODES)?;
        at_most("train.gradient_steps", self.gradient_steps, 1000)?;
        at_most("train.clone_rounds", self.clone_rounds as u64, 100)?;
        at_most(
            "train.clone_episodes_per_round",
            self.clone_episodes_per_round,
            100_000,
        )?;
        at_most("train.checkpoint_keep", self.checkpoint_keep, 1000)?;
        at_most("train.eval_episodes", self.eval_episodes, 1_000_000)?;
        in_range("train.actor_lr", self.actor_lr, 0.0, 1.0, true)?;
        in_range("train.critic_lr", self.critic_lr, 0.0, 1.0, true)?;
        in_range("train.gamma", self.gamma, 0.0, 1.0, false)?;
        in_range("train.tau", self.tau, 0.0, 1.0, true)?;
        in_range("train.noise_std_start", self.noise_std_start, 0.0, 10.0, false)?;
        in_range("train.noise_std_end", self.noise_std_end, 0.0, 10.0, false)?;
        in_range("train.max_grad_norm", self.max_grad_norm, 0.0, f64::MAX, false)?;
        in_range("train.action_l2", self.action_l2, 0.0, f64::MAX, false)?;
        in_range(
            "train.action_smoothness",
            self.action_smoothness,
            0.0,
            f64::MAX,
            false,
        )?;
        in_range("train.target_noise_std", self.target_noise_std, 0.0, 10.0, false)?;
        in_range(
            "train.target_noise_clip",
            self.target_noise_clip,
            0.0,
            10.0,
            false,
        )?;
        in_range("train.reward_scale", self.reward_scale, 0.0, 1e6, true)?;
        in_range(
            "train.maal_alpha_teammate",
            self.maal_alpha_teammate,
            0.0,
            2.0,
            false,
        )?;
        in_range(
            "train.maal_alpha_opponent",
            self.maal_alpha_opponent,
            0.0,
            2.0,
            false,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<TrainConfig> {
        TrainConfig::from_table(text.parse().unwrap())
    }

    #[test]
    fn algorithm_names_parse_back_and_unknown_ones_are_named() {
        for algo in Algorithm::ALL {
            assert_eq!(algo.name().parse::<Algorithm>(), Ok(algo));
            assert_eq!(serde_json::to_value(algo).unwrap(), algo.name());
        }
        let err = "ddpg".parse::<Algorithm>().unwrap_err();
        assert!(err.contains("`ddpg`") && err.contains("pso-m3ddpg"), "{err}");
    }

    #[test]
    fn enum_names_are_the_config_spellings() {
        for input in [CriticInput::Own, CriticInput::Global] {
            assert_eq!(serde_json::to_value(input).unwrap(), input.name());
        }
        for backend in [UpdateBackend::Native, UpdateBackend::Candle] {
            assert_eq!(serde_json::to_value(backend).unwrap(), backend.name());
        }
        for init in [
            ActorInit::Random,
            ActorInit::CloneInterceptor,
            ActorInit::CloneExitAware,
            ActorInit::ClonePlanner,
            ActorInit::CloneSearch,
        ] {
            assert_eq!(serde_json::to_value(init).unwrap(), init.name());
        }
    }

    #[test]
    fn the_actor_has_the_shared_widths_unless_it_has_its_own() {
        let cfg = parse("hidden = [32, 32]").unwrap();
        assert_eq!(cfg.actor_hidden_widths(), &[32, 32]);
        let cfg = parse("hidden = [32, 32]\nactor_hidden = [128, 128]").unwrap();
        assert_eq!(
            (cfg.actor_hidden_widths(), &cfg.hidden[..]),
            (&[128, 128][..], &[32, 32][..])
        );
    }

    #[test]
    fn defaults_are_table_1() {
        let cfg = TrainConfig::default();
        assert_eq!((cfg.episodes, cfg.batch_size), (3000, 128));
        assert_eq!((cfg.actor_lr, cfg.critic_lr, cfg.gamma), (0.005, 0.005, 0.98));
        assert_eq!(parse("").unwrap(), cfg);
    }

    #[test]
    fn bad_values_and_keys_are_named() {
        for (text, needle) in [
            ("gamma = 1.5", "`train.gamma` = 1.5"),
            ("batch_size = 0", "`train.batch_size` = 0"),
            ("tau = nan", "`train.tau` = NaN"),
            ("hidden = []", "`train.hidden` = []"),
            ("actor_hidden = [64, 0]", "`train.actor_hidden` = [64, 0]"),
            ("actor_init = \"clone\"", "actor_init"),
            ("learning_rate = 0.1", "learning_rate"),
        ] {
            let msg = parse(text).unwrap_err().to_string();
            assert!(msg.contains(needle), "{text}: {msg}");
        }
    }

    #[test]
    fn noise_decays_linearly_then_holds() {
        let cfg = TrainConfig {
            noise_std_start: 0.4,
            noise_std_end: 0.1,
            noise_decay_episodes: 100,
            ..TrainConfig::default()
        };
        assert!((cfg.noise_std(0) - 0.4).abs() < 1e-12);
        assert!((cfg.noise_std(50) - 0.25).abs() < 1e-12);
        assert!((cfg.noise_std(100) - 0.1).abs() < 1e-12);
        assert!((cfg.noise_std(1000) - 0.1).abs() < 1e-12);
    }
}
