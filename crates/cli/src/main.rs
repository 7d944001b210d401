//! The `pursuit` command: rollouts, training, evaluation and benchmarks of the multi-UAV
//! pursuit-evasion game (SPEC.md). Parsing lives here; validated settings live in the crates.

mod baseline;
mod bench;
mod clone;
mod eval;
mod figures;
mod interrupt;
mod output_file;
mod report;
mod reproduce;
mod rollout;
mod scenario_file;
mod train;

use anyhow::{ensure, Result};
use clap::{ArgGroup, Parser, Subcommand, ValueEnum};
use pursuit_learn::behaviour_clone::CloneConfig;
use pursuit_learn::config::UpdateBackend;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "pursuit",
    version,
    about = "Multi-UAV pursuit-evasion: simulate, evaluate, benchmark"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `--algo`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AlgoArg {
    Maddpg,
    M3ddpg,
    PsoM3ddpg,
}

/// `--policy`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum PolicyArg {
    Random,
    Scripted,
    /// The interceptor that chases the evader about to leave first (docs/training.md).
    ScriptedExitAware,
}

/// `pursuit clone --teacher`: the scripted policies worth cloning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TeacherArg {
    Scripted,
    ScriptedExitAware,
}

/// `--strategy`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum StrategyArg {
    Straight,
    Curve,
    Intelligent,
    Mix,
}

/// The name clap parsed, which the library's own parsers take.
fn arg_name(value: impl ValueEnum) -> String {
    value
        .to_possible_value()
        .expect("no variant is skipped")
        .get_name()
        .to_string()
}

#[derive(Subcommand)]
enum Command {
    /// Play episodes with a baseline policy and write them as JSON Lines trajectories.
    Rollout {
        /// Scenario TOML file (e.g. configs/paper-4v2.toml).
        #[arg(long)]
        config: PathBuf,
        /// Baseline policy.
        #[arg(long, value_enum, default_value = "scripted")]
        policy: PolicyArg,
        /// Seed of the whole rollout; episode k uses a seed derived from it.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Number of episodes.
        #[arg(long, default_value_t = 1)]
        episodes: u64,
        /// Output .jsonl file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Train pursuers (MADDPG, M3DDPG or PSO-M3DDPG) into a run folder, or resume a stopped run.
    #[command(group(ArgGroup::new("start").required(true).args(["config", "resume"])))]
    Train {
        /// Preset TOML file (scenario plus [train]).
        #[arg(long, requires_all = ["algo", "out"], conflicts_with = "resume")]
        config: Option<PathBuf>,
        /// The learner.
        #[arg(long, value_enum)]
        algo: Option<AlgoArg>,
        /// Run seed: networks, exploration and episodes all derive from it (default 0). With
        /// --resume it must match the run's own, if given.
        #[arg(long)]
        seed: Option<u64>,
        /// Total training episodes (default: the preset's train.episodes).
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
        /// Scenario TOML file (required with --policy; with --run it replaces the run's own).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Baseline policy.
        #[arg(long, value_enum, requires = "config")]
        policy: Option<PolicyArg>,
        /// A run folder: evaluate its trained actors (no exploration noise).
        #[arg(long)]
        run: Option<PathBuf>,
        /// With a PSO-M3DDPG run, `best` evaluates the swarm's best member instead of the learner.
        #[arg(long, requires = "run")]
        member: Option<String>,
        /// With --run: `best` (the best periodic evaluation, `checkpoint/best`) or `last`;
        /// default: best when the run has one, else last.
        #[arg(long, requires = "run")]
        checkpoint: Option<String>,
        /// Evader strategy.
        #[arg(long, value_enum, default_value = "mix")]
        strategy: StrategyArg,
        /// Number of episodes.
        #[arg(long, default_value_t = 200)]
        episodes: u64,
        /// Seed of the evaluation.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Also write the episodes as trajectories to this file.
        #[arg(long)]
        trajectories: Option<PathBuf>,
        /// With --policy: override one value of --config (repeatable), as `train --set`.
        #[arg(long = "set", value_name = "KEY=VALUE", requires = "policy")]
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
        #[arg(long, value_enum, default_value = "scripted")]
        teacher: TeacherArg,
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
        #[arg(long, default_value_t = 500)]
        eval_episodes: u64,
        /// Seed of the evaluation episodes.
        #[arg(long, default_value_t = 1000000)]
        eval_seed: u64,
    },
    /// Compare a run's critics with the returns its actors measure on fresh episodes: mean
    /// Q against mean return, RMSE, correlation, and both per 10 steps of an episode.
    ValueCheck {
        /// The run folder.
        #[arg(long)]
        run: PathBuf,
        /// `best` or `last`; default: best when the run has one, else last.
        #[arg(long)]
        checkpoint: Option<String>,
        /// Evader strategy.
        #[arg(long, value_enum, default_value = "mix")]
        strategy: StrategyArg,
        /// Number of episodes.
        #[arg(long, default_value_t = 200)]
        episodes: u64,
        /// Seed of the episodes.
        #[arg(long, default_value_t = 1000000)]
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
        /// A run folder; repeat for several seeds or algorithms.
        #[arg(long, required = true)]
        run: Vec<PathBuf>,
        /// The HTML file to write (figures also go to FILE.figures/).
        #[arg(long)]
        out: PathBuf,
        /// Evaluation episodes per run and strategy.
        #[arg(long, default_value_t = 100)]
        episodes: u64,
        /// Evaluation seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// A line under the title (e.g. the budget and the command that made the runs).
        #[arg(long, default_value = "")]
        note: String,
    },
    /// The paper's experiment: MADDPG, M3DDPG and PSO-M3DDPG for K seeds, evaluation,
    /// trajectory pictures and the report, from one command.
    Reproduce {
        /// `paper-2v2`, `paper-4v2` (or their `-inward` variants).
        #[arg(long)]
        preset: String,
        /// Seeds per algorithm (1..=K).
        #[arg(long, default_value_t = 3)]
        seeds: u64,
        /// Training rounds per run (default: the preset's 3000).
        #[arg(long)]
        rounds: Option<u64>,
        /// Evaluation episodes per run and strategy.
        #[arg(long, default_value_t = 200)]
        episodes: u64,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Env-steps per second of a batched VecEnv under fixed random actions.
    Env {
        /// Scenario TOML file.
        #[arg(long)]
        config: PathBuf,
        /// Batch size B.
        #[arg(long, default_value_t = 1024)]
        envs: usize,
        /// Steps of the whole batch.
        #[arg(long, default_value_t = 1000)]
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
        /// What steps the batch: `pool` (`VecEnv::step_on` a `StepPool`, whose threads spin
        /// between steps) or `rayon` (`VecEnv::step` on a rayon pool).
        #[arg(long, value_enum, default_value = "pool")]
        stepper: StepperArg,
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
        /// The learner (pso-m3ddpg's learner update is M3DDPG's).
        #[arg(long, value_enum, default_value = "m3ddpg")]
        algo: AlgoArg,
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
        #[arg(long, value_enum, default_value = "native")]
        backend: BackendArg,
        /// `cpu`, or `cuda` / `cuda:N` in a build with `--features cuda` (the candle
        /// backend then runs there; `native` is CPU-only).
        #[arg(long, default_value = "cpu")]
        device: String,
    },
}

/// `bench env --stepper`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StepperArg {
    /// A `StepPool`.
    Pool,
    /// rayon.
    Rayon,
}

/// `bench train --backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// The hand-written CPU update.
    Native,
    /// candle's graph.
    Candle,
    /// Both, side by side.
    Both,
}

fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// candle's matrix products spread over rayon threads on their own, which is slower for the
/// small matrices here; parallelism comes one level up (environments, agents, swarm
/// members). candle reads RAYON_NUM_THREADS on every product, so the global pool is built
/// first with all cores and the variable then pins candle to one thread.
/// Most worker threads `bench` starts.
const MAX_THREADS: usize = 256;

fn configure_threads() {
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(all_cores())
        .build_global();
    std::env::set_var("RAYON_NUM_THREADS", "1");
}

/// Errors are printed as one line, `error: what: why: cause`, and exit with status 1; no
/// backtrace whatever RUST_BACKTRACE says (a user's bad input is not a bug report).
fn main() {
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {}", one_line(&e));
        std::process::exit(1);
    }
}

/// The error and its causes as `what: why: cause`, each cause once: errors that already
/// print their source's text are not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

fn run(cli: Cli) -> Result<()> {
    configure_threads();
    // The commands that poll for Ctrl-C between episodes take it over; the others keep the
    // default (the process ends at once, and their outputs are written atomically).
    if matches!(
        cli.command,
        Command::Train { .. }
            | Command::Reproduce { .. }
            | Command::Eval { .. }
            | Command::Report { .. }
            | Command::Clone { .. }
            | Command::ValueCheck { .. }
    ) {
        interrupt::flag()?;
    }
    match cli.command {
        Command::Rollout {
            config,
            policy,
            seed,
            episodes,
            out,
        } => rollout::run(&config, &arg_name(policy), seed, episodes, &out),
        Command::Train {
            config,
            algo,
            seed,
            episodes,
            out,
            resume,
            restart,
            set,
            device,
        } => {
            let request = match (config, resume) {
                (_, Some(dir)) => train::TrainRequest::Resume {
                    dir,
                    restart,
                    algo: algo.map(arg_name),
                    seed,
                },
                (Some(config), None) => train::TrainRequest::Fresh {
                    config,
                    algo: arg_name(algo.expect("clap requires --algo with --config")),
                    seed: seed.unwrap_or(0),
                    out: out.expect("clap requires --out with --config"),
                    overrides: set,
                },
                (None, None) => unreachable!("clap requires --config or --resume"),
            };
            train::run(request, episodes, &device)
        }
        Command::Plot { run, out } => figures::plot(&run, &out),
        Command::Reproduce {
            preset,
            seeds,
            rounds,
            episodes,
            out,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            reproduce::run(&preset, seeds, rounds, episodes, &out)
        }
        Command::Report {
            run,
            out,
            episodes,
            seed,
            note,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            report::run(&run, &out, episodes, seed, &note)
        }
        Command::Render {
            trajectories,
            episode,
            out,
        } => figures::render(&trajectories, episode, &out),
        Command::Eval {
            config,
            policy,
            run,
            member,
            checkpoint,
            strategy,
            episodes,
            seed,
            trajectories,
            set,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            let stats = match (policy, run) {
                (Some(policy), None) => eval::run_baseline(
                    config.as_deref().expect("clap requires --config with --policy"),
                    &set,
                    &arg_name(policy),
                    &arg_name(strategy),
                    episodes,
                    seed,
                    trajectories.as_deref(),
                )?,
                (None, Some(run)) => eval::run_trained(
                    &run,
                    member.as_deref(),
                    checkpoint.as_deref(),
                    config.as_deref(),
                    &arg_name(strategy),
                    episodes,
                    seed,
                    trajectories.as_deref(),
                )?,
                _ => anyhow::bail!("give exactly one of --policy and --run"),
            };
            println!("{}", serde_json::to_string(&stats)?);
            Ok(())
        }
        Command::ValueCheck {
            run,
            checkpoint,
            strategy,
            episodes,
            seed,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            let which = eval::parse_checkpoint(checkpoint.as_deref(), &run)?;
            let strategy = eval::parse_strategy(&arg_name(strategy))?;
            let check = pursuit_learn::value_check::value_check(&run, which, strategy, episodes, seed)?;
            println!("{}", serde_json::to_string(&check)?);
            Ok(())
        }
        Command::Clone {
            config,
            set,
            seed,
            teacher,
            rounds,
            episodes_per_round,
            epochs,
            batch_size,
            lr,
            eval_episodes,
            eval_seed,
        } => clone::run(clone::CloneRequest {
            config: &config,
            overrides: &set,
            teacher: &arg_name(teacher),
            clone: CloneConfig {
                rounds,
                episodes_per_round,
                epochs,
                batch_size,
                lr,
                seed,
            },
            eval_episodes,
            eval_seed,
        }),
        Command::Bench {
            what:
                BenchCommand::Env {
                    config,
                    envs,
                    steps,
                    threads,
                    scaling,
                    sizes,
                    stepper,
                    set,
                },
        } => {
            ensure!(envs >= 1, "--envs must be at least 1, got {envs}");
            ensure!(steps >= 1, "--steps must be at least 1, got {steps}");
            let threads =
                threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            ensure!(
                (1..=MAX_THREADS).contains(&threads),
                "--threads must be in 1..={MAX_THREADS}, got {threads}"
            );
            if scaling {
                for line in bench::env_scaling(&config, &set, &sizes, threads, stepper == StepperArg::Rayon)?
                {
                    println!("{}", serde_json::to_string(&line)?);
                }
                return Ok(());
            }
            let result = bench::env(&config, &set, envs, steps, threads, stepper == StepperArg::Rayon)?;
            println!("{}", serde_json::to_string(&result)?);
            Ok(())
        }
        Command::Bench {
            what:
                BenchCommand::Train {
                    config,
                    algo,
                    updates,
                    threads,
                    all_shapes,
                    backend,
                    device,
                },
        } => {
            ensure!(updates >= 1, "--updates must be at least 1, got {updates}");
            let threads = threads.unwrap_or_else(all_cores);
            ensure!(
                (1..=MAX_THREADS).contains(&threads),
                "--threads must be in 1..={MAX_THREADS}, got {threads}"
            );
            let backends: &[UpdateBackend] = match backend {
                BackendArg::Native => &[UpdateBackend::Native],
                BackendArg::Candle => &[UpdateBackend::Candle],
                BackendArg::Both => &[UpdateBackend::Native, UpdateBackend::Candle],
            };
            let device = pursuit_learn::device::parse_device(&device)?;
            ensure!(
                device.is_cpu() || backend == BackendArg::Candle,
                "--backend native runs only on the CPU; use --backend candle with --device cuda"
            );
            for line in bench::train(
                &config,
                &arg_name(algo),
                updates,
                threads,
                all_shapes,
                backends,
                &device,
            )? {
                println!("{}", serde_json::to_string(&line)?);
            }
            Ok(())
        }
    }
}
