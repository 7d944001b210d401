//! The `pursuit` command line: every subcommand and flag, as clap parses them into the
//! library's own types (their names and `FromStr`, no second copy here). `main.rs` dispatches them.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{ArgGroup, Parser, Subcommand};
use pursuit_learn::apps::reproduce::PRESETS;
use pursuit_learn::parts::behaviour_clone::CloneConfig;
use pursuit_learn::run::checkpoint::Which;
use pursuit_learn::{Member, Side};
use pursuit_runs::config::{Algorithm, UpdateBackend};
use pursuit_sim::bench::Stepper;
use pursuit_sim::{Baseline, StrategyChoice, DEFAULT_EVAL_EPISODES, DEFAULT_EVAL_SEED};
use std::path::PathBuf;
use std::str::FromStr;

#[derive(Parser)]
#[command(
    name = "pursuit",
    version,
    about = "Multi-UAV pursuit-evasion: simulate, evaluate, benchmark"
)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// A clap parser for a library type: `values` are its names (listed in `--help` and in the
/// error for any other value) and the type's own `FromStr` turns the name into the value.
fn one_of<T>(values: impl IntoIterator<Item = &'static str>) -> impl TypedValueParser<Value = T>
where
    T: FromStr<Err = String> + Clone + Send + Sync + 'static,
{
    PossibleValuesParser::new(values.into_iter().collect::<Vec<_>>()).try_map(|name| name.parse::<T>())
}

fn algorithms() -> impl TypedValueParser<Value = Algorithm> {
    one_of(Algorithm::ALL.map(Algorithm::name))
}

fn baselines(among: &[Baseline]) -> impl TypedValueParser<Value = Baseline> {
    one_of(among.iter().map(|b| b.name()).collect::<Vec<_>>())
}

fn strategies(among: &[StrategyChoice]) -> impl TypedValueParser<Value = StrategyChoice> {
    one_of(among.iter().map(|s| s.name()).collect::<Vec<_>>())
}

fn checkpoints() -> impl TypedValueParser<Value = Which> {
    one_of(Which::ALL.map(Which::name))
}

/// `eval --strategy`: one strategy's name, or `all` (the four, one line each).
pub fn strategy_set(name: &str) -> Vec<StrategyChoice> {
    StrategyChoice::parse(name).map_or(StrategyChoice::ALL.to_vec(), |s| vec![s])
}

/// `bench train --backend`: `native`, `candle`, or `both` (one after the other per shape).
pub fn backend_set(name: &str) -> Vec<UpdateBackend> {
    UpdateBackend::ALL
        .into_iter()
        .filter(|b| name == "both" || b.name() == name)
        .collect()
}

#[derive(Subcommand)]
pub enum Command {
    /// Play episodes with a baseline policy and write them as JSON Lines trajectories.
    Rollout {
        /// Scenario TOML file (e.g. configs/paper-4v2.toml).
        #[arg(long)]
        config: PathBuf,
        /// Baseline policy.
        #[arg(long, value_parser = baselines(&Baseline::ALL), default_value = "scripted")]
        policy: Baseline,
        /// Seed of the whole rollout; episode k uses a seed derived from it, as episode k of an
        /// `eval` with that seed (default: the evaluating commands' seed).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        seed: u64,
        /// Number of episodes.
        #[arg(long, default_value_t = 1)]
        episodes: u64,
        /// Output .jsonl file.
        #[arg(long)]
        out: PathBuf,
        /// Override one value of --config (repeatable), as `train --set`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Train pursuers (MADDPG, M3DDPG, PSO-M3DDPG or MAPPO) into a run folder, or resume a stopped run.
    #[command(group(ArgGroup::new("start").required(true).args(["config", "resume"])))]
    Train {
        /// Preset TOML file (scenario plus [train]).
        #[arg(long, requires = "out", conflicts_with = "resume")]
        config: Option<PathBuf>,
        /// The learner (default: the preset's train.algorithm; one of the two is required).
        #[arg(long, value_parser = algorithms())]
        algo: Option<Algorithm>,
        /// Run seed: networks, exploration and episodes all derive from it (default 0). With
        /// --resume it must match the run's own, if given.
        #[arg(long)]
        seed: Option<u64>,
        /// Total training episodes (default: the preset's train.episodes). A new run records it
        /// as its train.episodes, so that `--resume` continues to it; with --resume, a new
        /// total for this call only.
        #[arg(long)]
        episodes: Option<u64>,
        /// Run folder to create.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the run in this folder from its last checkpoint.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// With --resume: start a folder that has no checkpoint yet (a run killed before its
        /// first) again from episode 0, with its own config, algorithm and seed.
        #[arg(long, requires = "resume")]
        restart: bool,
        /// Override one preset value, e.g. `--set train.actor_lr=0.001 --set pursuers.count=6`
        /// (repeatable; validated like the file; recorded in the run's config.toml).
        #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "resume")]
        set: Vec<String>,
        /// Where the learner's networks live: `cpu`, or `cuda` / `cuda:N` in a build with
        /// `--features cuda` (then the update runs on candle's CUDA backend).
        #[arg(long, default_value = "cpu")]
        device: String,
    },
    /// Evaluate a policy against one evader strategy and print one JSON line of rates.
    #[command(group(ArgGroup::new("who").required(true).args(["policy", "run"])))]
    Eval {
        /// Scenario TOML file (required with --policy; with --run it replaces the run's own, and
        /// its train.gamma discounts the returns, as for a baseline on it).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Baseline policy.
        #[arg(long, value_parser = baselines(&Baseline::ALL), requires = "config")]
        policy: Option<Baseline>,
        /// A run folder: evaluate its trained actors (no exploration noise); `--pursuers` is
        /// the same (a two-sided run's pursuers).
        #[arg(long, visible_alias = "pursuers")]
        run: Option<PathBuf>,
        /// A two-sided run folder (evaders.policy = "learned") or a league folder, or `flee`
        /// (the scripted two-sided evader): it plays the pursuers of --run/--pursuers (a run
        /// or a league) or --policy in the two-sided game (cross-play).
        #[arg(long)]
        evaders: Option<PathBuf>,
        /// With a PSO-M3DDPG run, `best` evaluates the swarm's best member instead of the learner.
        #[arg(long, value_parser = one_of::<Member>([Member::SwarmBest.name()]), requires = "run")]
        member: Option<Member>,
        /// With --run: `best` (the best periodic evaluation, `checkpoint/best`) or `last`;
        /// default: best when the run has one, else last.
        #[arg(long, value_parser = checkpoints(), requires = "run")]
        checkpoint: Option<Which>,
        /// Evader strategy; `all` evaluates straight, curve, intelligent and mix, one line each.
        #[arg(long, default_value = "mix",
              value_parser = PossibleValuesParser::new(StrategyChoice::ALL.map(StrategyChoice::name).into_iter().chain(["all"])))]
        strategy: String,
        /// Number of episodes (per strategy).
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        episodes: u64,
        /// Seed of the evaluation. Every evaluating command (and Python's `pursuit.evaluate`)
        /// defaults to the report seed of experiments/seeds.toml, the results tables' episodes;
        /// make choices on its development seed (1000000) instead.
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        seed: u64,
        /// Also write the episodes as trajectories to this file (one strategy only; with
        /// --evaders, the two-sided game's episodes).
        #[arg(long)]
        trajectories: Option<PathBuf>,
        /// Also write the lines to this file, replacing it whole (e.g. `RUN/eval.jsonl`, the
        /// file the results tables read).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Discount of the line's `mean_discounted_return` (default: the run's or the
        /// config's `train.gamma`).
        #[arg(long)]
        gamma: Option<f64>,
        /// Add each episode's captures to the lines (`episode_captures`, in episode order),
        /// for intervals that resample whole episodes (experiments/stats.py).
        #[arg(long)]
        per_episode: bool,
        /// With --policy: override one value of --config (repeatable), as `train --set`.
        #[arg(long = "set", value_name = "KEY=VALUE", requires = "policy")]
        set: Vec<String>,
    },
    /// The worst case of a side of a two-sided run or league: freeze it, train a fresh
    /// opponent against it (DDPG with a centralised critic) until its periodic score stops
    /// improving or the round cap, then score the frozen side against it on fresh episodes.
    /// The same command resumes a killed exploit.
    Exploit {
        /// The two-sided run folder, or a league folder (its meta-strategy is frozen).
        #[arg(long)]
        run: PathBuf,
        /// The side to freeze.
        #[arg(long, value_parser = one_of::<Side>(Side::ALL.map(Side::name)))]
        side: Side,
        /// The round cap of the new opponent's training.
        #[arg(long, default_value_t = 3000)]
        episodes: u64,
        /// Seed of the opponent's training.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The exploit run folder (created, or resumed).
        #[arg(long)]
        out: PathBuf,
        /// Episodes of the before and after evaluations.
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        eval_episodes: u64,
        /// Seed of the before and after evaluations (the evaluating commands' default: the
        /// report seed of experiments/seeds.toml).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        eval_seed: u64,
        /// Rounds between the opponent's periodic evaluations (100 episodes each), which the
        /// plateau rule reads.
        #[arg(long, default_value_t = 100)]
        eval_every: u64,
        /// The plateau rule: stop after this many periodic evaluations without a gain (0:
        /// train to the cap).
        #[arg(long, default_value_t = pursuit_learn::apps::exploit::PATIENCE)]
        patience: usize,
        /// The plateau rule: the smallest gain of the opponent's best periodic score that
        /// counts.
        #[arg(long, default_value_t = pursuit_learn::apps::exploit::MIN_DELTA)]
        min_delta: f64,
    },
    /// A league for the two-sided game (docs/design.md, "The league"): a self-play start,
    /// then each iteration trains a best response of each side to the other's meta-strategy,
    /// plays the new pairings and solves the meta-game. The same command resumes a killed
    /// league, or extends a finished one to more iterations.
    League {
        /// A two-sided preset (evaders.policy = "learned").
        #[arg(long)]
        config: PathBuf,
        /// The league folder (created, or resumed).
        #[arg(long)]
        out: PathBuf,
        /// Iterations after the self-play start.
        #[arg(long)]
        iterations: u64,
        /// Training rounds of each best response.
        #[arg(long)]
        episodes: u64,
        /// Rounds of the self-play start (default: --episodes).
        #[arg(long)]
        init_episodes: Option<u64>,
        /// The learner of the start and of every best response.
        #[arg(long, default_value = "maddpg", value_parser = one_of::<Algorithm>([Algorithm::Maddpg.name(), Algorithm::M3ddpg.name()]))]
        algo: Algorithm,
        /// The league's seed (every member's run seed derives from it).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Episodes per payoff cell.
        #[arg(long, default_value_t = 200)]
        payoff_episodes: u64,
        /// Seed of the payoff cells (keep it apart from the evaluation seeds).
        #[arg(long, default_value_t = 3_000_000)]
        payoff_seed: u64,
        /// Override one value of --config (repeatable), as `train --set`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// The two-sided game's cross-play matrix: every run's or league's trained pursuers (and
    /// the scripted interceptor, and random) against every run's or league's trained evaders
    /// (and the scripted flee evader), all under the two-sided rules; writes OUT.json and
    /// OUT.csv and prints the table as JSON.
    Crossplay {
        /// A two-sided run or league folder (repeatable): its pursuers are a row, its evaders
        /// a column.
        #[arg(long = "run", required = true)]
        runs: Vec<PathBuf>,
        /// Episodes per cell.
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        episodes: u64,
        /// Seed of the evaluation (the same episodes in every cell; the evaluating commands'
        /// default: the report seed of experiments/seeds.toml).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        seed: u64,
        /// Output path without extension: OUT.json and OUT.csv are written.
        #[arg(long)]
        out: PathBuf,
    },
    /// An optimistic reachability bound on the capture rate against straight or curving
    /// evaders, and a turn-aware estimate beside it (docs/results.md, "The reachable bound").
    Bound {
        /// Scenario TOML file.
        #[arg(long)]
        config: PathBuf,
        /// Evader strategy: one whose paths ignore the pursuers.
        #[arg(long, value_parser = strategies(&[StrategyChoice::Straight, StrategyChoice::Curve]))]
        strategy: StrategyChoice,
        /// Number of episodes.
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        episodes: u64,
        /// Seed: episode k is the evaluation's episode k with this seed (the evaluating
        /// commands' default).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        seed: u64,
        /// Override one value of --config (repeatable), as `train --set`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Clone the scripted interceptor into an actor network (DAgger) and evaluate the clone
    /// beside its teacher: does the observation let an actor of the preset's size fly as well?
    Clone {
        /// Preset TOML file (scenario, and `[train] actor_hidden` or `hidden` for the actor's widths).
        #[arg(long)]
        config: PathBuf,
        /// Override one value of --config (repeatable), as `train --set`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Seed of the network, the shuffling and the fitting episodes.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The policy cloned, and evaluated beside its clone.
        #[arg(long, value_parser = baselines(&Baseline::TEACHERS), default_value = "scripted")]
        teacher: Baseline,
        /// DAgger rounds; the first flies the teacher, the later ones the clone.
        #[arg(long, default_value_t = CloneConfig::standard(0).rounds)]
        rounds: usize,
        /// Episodes flown per round.
        #[arg(long, default_value_t = CloneConfig::standard(0).episodes_per_round)]
        episodes_per_round: u64,
        /// Passes over all data so far after each round.
        #[arg(long, default_value_t = CloneConfig::standard(0).epochs)]
        epochs: usize,
        /// Rows per gradient step.
        #[arg(long, default_value_t = CloneConfig::standard(0).batch_size)]
        batch_size: usize,
        /// Adam's learning rate.
        #[arg(long, default_value_t = CloneConfig::standard(0).lr)]
        lr: f64,
        /// Evaluation episodes per strategy, for the clone and for the interceptor.
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        eval_episodes: u64,
        /// Seed of the evaluation episodes (the evaluating commands' default).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        eval_seed: u64,
    },
    /// Compare a run's critics with the returns its actors measure on fresh episodes: mean
    /// Q against mean return, RMSE, correlation, and both per 10 steps of an episode.
    ValueCheck {
        /// The run folder.
        #[arg(long)]
        run: PathBuf,
        /// `best` or `last`; default: best when the run has one, else last.
        #[arg(long, value_parser = checkpoints())]
        checkpoint: Option<Which>,
        /// Evader strategy.
        #[arg(long, value_parser = strategies(&StrategyChoice::ALL), default_value = "mix")]
        strategy: StrategyChoice,
        /// Number of episodes.
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        episodes: u64,
        /// Seed of the episodes (the evaluating commands' default).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        seed: u64,
    },
    /// Training curves (Figs. 15-16, capture rate) of one or more run folders, PNG and SVG.
    Plot {
        /// A run folder; repeat for several seeds or algorithms.
        #[arg(long, required = true)]
        run: Vec<PathBuf>,
        /// Folder for the figures.
        #[arg(long)]
        out: PathBuf,
        /// A labelled capture rate drawn across the capture figures, e.g.
        /// `--reference interceptor=0.385` (repeatable).
        #[arg(long = "reference", value_name = "LABEL=RATE")]
        reference: Vec<String>,
    },
    /// Trajectory pictures (Figs. 17-22) of a rollout or eval trajectory file, PNG and SVG.
    Render {
        /// A JSON Lines trajectory file (`rollout --out`, `eval --trajectories`).
        #[arg(long)]
        trajectories: PathBuf,
        /// Only this episode (default: every episode in the file).
        #[arg(long)]
        episode: Option<u64>,
        /// Folder for the pictures.
        #[arg(long)]
        out: PathBuf,
    },
    /// One self-contained HTML report: figures, evaluation table, configs, animated replays.
    Report {
        /// A run folder; repeat for several seeds or algorithms (a league goes to --league).
        #[arg(long, required_unless_present = "league")]
        run: Vec<PathBuf>,
        /// The HTML file to write; its figures also go to a folder beside it, named as the
        /// file without its extension plus `.figures` (report.html: report.figures/).
        #[arg(long)]
        out: PathBuf,
        /// Evaluation episodes per run and strategy.
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        episodes: u64,
        /// Evaluation seed (the evaluating commands' default).
        #[arg(long, default_value_t = DEFAULT_EVAL_SEED)]
        seed: u64,
        /// A line under the title (e.g. the budget and the command that made the runs).
        #[arg(long, default_value = "")]
        note: String,
        /// A `pursuit crossplay` table (OUT.json) to show as a heat map and a table.
        #[arg(long)]
        crossplay: Option<PathBuf>,
        /// A `pursuit league` folder: its payoff matrix as a heat map, its exploitability
        /// curve, and replays of its meta-strategies against each other.
        #[arg(long)]
        league: Option<PathBuf>,
        /// A baseline evaluated beside the runs (repeatable; default: scripted and random).
        #[arg(long = "baseline", value_parser = baselines(&Baseline::ALL))]
        baselines: Vec<Baseline>,
    },
    /// The paper's experiment: MADDPG, M3DDPG and PSO-M3DDPG for K seeds, evaluation,
    /// trajectory pictures and the report, from one command.
    Reproduce {
        /// `paper-2v2`, `paper-4v2` (or their `-inward` variants).
        #[arg(long, value_parser = PossibleValuesParser::new(PRESETS.map(|(name, _)| name)))]
        preset: String,
        /// Seeds per algorithm (1..=K).
        #[arg(long, default_value_t = 3)]
        seeds: u64,
        /// Training rounds per run (default: the preset's 3000).
        #[arg(long)]
        rounds: Option<u64>,
        /// Evaluation episodes per run and strategy (on the evaluating commands' default seed).
        #[arg(long, default_value_t = DEFAULT_EVAL_EPISODES)]
        episodes: u64,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// What made this binary's numbers, as JSON: the commit, whether its code was committed
    /// when built, the build profile and features, the version and the machine (the results
    /// scripts attach it to every data row).
    Provenance,
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
}

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Env-steps per second of a batched VecEnv under fixed random actions.
    Env {
        /// Scenario TOML file.
        #[arg(long)]
        config: PathBuf,
        /// Batch size B (not with --scaling, which sizes each batch itself).
        #[arg(long, default_value_t = 1024, conflicts_with = "scaling")]
        envs: usize,
        /// Steps of the whole batch (not with --scaling, which times each size itself).
        #[arg(long, default_value_t = 1000, conflicts_with = "scaling")]
        steps: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Instead: one line per team size (4v2 ... 128v64 on the preset's field and
        /// settings), with about 4096 / n envs each, and the per-agent rate against the first.
        #[arg(long)]
        scaling: bool,
        /// With --scaling: the sizes, e.g. `4v2,16v8,64v32`.
        #[arg(long, requires = "scaling", default_value = "4v2,8v4,16v8,32v16,64v32,128v64")]
        sizes: String,
        /// With --scaling: grow the field's sides and the step limit with sqrt(n / n0) (n0:
        /// the preset's pursuers), so that every size flies the preset's density (the swarm
        /// presets' rule); without it every size plays on the preset's field.
        #[arg(long, requires = "scaling")]
        keep_density: bool,
        /// What steps the batch: `pool` (`VecEnv::step_on` a `StepPool`, whose threads spin
        /// between steps) or `rayon` (`VecEnv::step` on a rayon pool).
        #[arg(long, value_parser = one_of::<Stepper>(Stepper::ALL.map(Stepper::name)), default_value = "pool")]
        stepper: Stepper,
        /// Override one scenario value, e.g. `--set observation.evader_slots=2` (repeatable;
        /// validated like the file; with --scaling, applied before each size's counts).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Milliseconds per full learner update (every agent's critic and actor) on a filled buffer.
    Train {
        /// Preset TOML file (its [train] gives the batch size and network widths).
        #[arg(long)]
        config: PathBuf,
        /// The learner (pso-m3ddpg's learner update is M3DDPG's; MAPPO's update is not timed
        /// here).
        #[arg(long, default_value = "m3ddpg", value_parser = one_of::<Algorithm>([Algorithm::Maddpg.name(), Algorithm::M3ddpg.name(), Algorithm::PsoM3ddpg.name()]))]
        algo: Algorithm,
        /// Timed updates.
        #[arg(long, default_value_t = 200)]
        updates: usize,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// One line per update shape instead: shared or separate networks, times the
        /// critic's `own` or `global` input (the preset's own first).
        #[arg(long)]
        all_shapes: bool,
        /// Which update code to time: `native` (hand-written, the CPU default), `candle`
        /// (the autograd reference) or `both`, timed one after the other per shape.
        #[arg(long, default_value = "native", value_parser = PossibleValuesParser::new(["native", "candle", "both"]))]
        backend: String,
        /// `cpu`, or `cuda` / `cuda:N` in a build with `--features cuda` (the candle
        /// backend then runs there; `native` is CPU-only).
        #[arg(long, default_value = "cpu")]
        device: String,
    },
}
