//! The `pursuit` command: rollouts, evaluation and benchmarks of the multi-UAV
//! pursuit-evasion game (SPEC.md). Parsing lives here; validated settings live in the crates.

mod baseline;
mod bench;
mod eval;
mod output_file;
mod rollout;
mod scenario_file;

use anyhow::{ensure, Result};
use clap::{Parser, Subcommand};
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

#[derive(Subcommand)]
enum Command {
    /// Play episodes with a baseline policy and write them as JSON Lines trajectories.
    Rollout {
        /// Scenario TOML file (e.g. configs/paper-4v2.toml).
        #[arg(long)]
        config: PathBuf,
        /// `random` or `scripted`.
        #[arg(long, default_value = "scripted")]
        policy: String,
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
    /// Evaluate a policy against one evader strategy and print one JSON line of rates.
    Eval {
        /// Scenario TOML file.
        #[arg(long)]
        config: PathBuf,
        /// Baseline policy: `random` or `scripted`.
        #[arg(long)]
        policy: String,
        /// `straight`, `curve`, `intelligent` or `mix`.
        #[arg(long, default_value = "mix")]
        strategy: String,
        /// Number of episodes.
        #[arg(long, default_value_t = 200)]
        episodes: u64,
        /// Seed of the evaluation.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Also write the episodes as trajectories to this file.
        #[arg(long)]
        trajectories: Option<PathBuf>,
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
    },
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Rollout {
            config,
            policy,
            seed,
            episodes,
            out,
        } => rollout::run(&config, &policy, seed, episodes, &out),
        Command::Eval {
            config,
            policy,
            strategy,
            episodes,
            seed,
            trajectories,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            let stats = eval::run_baseline(
                &config,
                &policy,
                &strategy,
                episodes,
                seed,
                trajectories.as_deref(),
            )?;
            println!("{}", serde_json::to_string(&stats)?);
            Ok(())
        }
        Command::Bench {
            what:
                BenchCommand::Env {
                    config,
                    envs,
                    steps,
                    threads,
                },
        } => {
            ensure!(envs >= 1, "--envs must be at least 1, got {envs}");
            ensure!(steps >= 1, "--steps must be at least 1, got {steps}");
            let threads =
                threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            ensure!(threads >= 1, "--threads must be at least 1, got {threads}");
            let result = bench::env(&config, envs, steps, threads)?;
            println!("{}", serde_json::to_string(&result)?);
            Ok(())
        }
    }
}
