//! The `pursuit` command: rollouts, training, evaluation, reports and benchmarks of the
//! multi-UAV pursuit-evasion game (docs/model.md). `args.rs` defines the command line; this
//! file hands its typed values to the crates, which hold the logic.

mod args;
mod clone;
mod figures;
mod interrupt;
mod league;
mod provenance;
mod report;
mod reproduce;
mod rollout;
mod scenario_file;
mod train;

use anyhow::{ensure, Context, Result};
use args::{BenchCommand, Cli, Command};
use clap::Parser;
use pursuit_learn::apps::bench::{bench_train, TrainBenchRequest};
use pursuit_learn::parts::behaviour_clone::CloneConfig;
use pursuit_learn::parts::crossplay::EvaderTeam;
use pursuit_learn::parts::evaluate::{eval, eval_against_evaders, EvalRequest, Pursuers};
use pursuit_learn::Member;
use pursuit_sim::bench::{bench_env, bench_env_scaling, parse_sizes};
use pursuit_sim::Baseline;

fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// candle's matrix products spread over rayon threads on their own, which is slower for the
/// small matrices here; parallelism comes one level up (environments, agents, swarm
/// members). candle reads RAYON_NUM_THREADS on every product, so the global pool is built
/// first with all cores and the variable then pins candle to one thread.
fn configure_threads() {
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(all_cores())
        .build_global();
    std::env::set_var("RAYON_NUM_THREADS", "1");
}

/// Errors are printed as one line, `error: what: why: cause`, and exit with status 1; no
/// backtrace whatever RUST_BACKTRACE says (a user's bad input is not a bug report).
fn main() {
    let result = run(Cli::parse());
    if let Err(e) = &result {
        eprintln!("error: {}", one_line(e));
    }
    // Every command stopped by Ctrl-C exits as the shell's convention for SIGINT has it
    // (130), after writing what it keeps (a run's checkpoint): a script can tell it from a
    // finished command (0) and a failed one (1).
    if interrupt::requested() {
        std::process::exit(130);
    }
    if result.is_err() {
        std::process::exit(1);
    }
}

/// Says that a two-sided preset given without learned evaders plays the one-sided game.
pub(crate) fn one_sided_note(config: &std::path::Path) {
    eprintln!(
        "note: {}'s evaders learn (evaders.policy = \"learned\"); without --evaders this plays the \
         one-sided game, the pursuers against the scripted manoeuvres. For the two-sided game: \
         `pursuit eval --config C --policy P --evaders RUN|LEAGUE|flee`.",
        config.display()
    );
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
            | Command::Exploit { .. }
            | Command::League { .. }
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
            set,
        } => rollout::run(&config, &set, policy, seed, episodes, &out),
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
                    algo,
                    seed,
                },
                (Some(config), None) => train::TrainRequest::Fresh {
                    config,
                    algo,
                    seed: seed.unwrap_or(0),
                    out: out.expect("clap requires --out with --config"),
                    overrides: set,
                },
                (None, None) => unreachable!("clap requires --config or --resume"),
            };
            train::run(request, episodes, &device)
        }
        Command::Plot { run, out, reference } => figures::plot(&run, &out, &reference),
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
            crossplay,
            league,
            baselines,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            let matrix = crossplay
                .map(|path| pursuit_runs::crossplay_file::CrossplayMatrix::read(&path))
                .transpose()?;
            let baselines = if baselines.is_empty() {
                vec![Baseline::Scripted, Baseline::Random]
            } else {
                baselines
            };
            report::run(
                &pursuit_learn::apps::report::ReportRequest {
                    runs: &run,
                    episodes,
                    seed,
                    subtitle: &note,
                    crossplay: matrix,
                    league: league.as_deref(),
                    baselines: &baselines,
                },
                &out,
            )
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
            evaders,
            member,
            checkpoint,
            strategy,
            episodes,
            seed,
            trajectories,
            out,
            gamma,
            per_episode,
            set,
        } => {
            let pursuers = match (policy, run) {
                (Some(baseline), None) => Pursuers::Baseline {
                    run: scenario_file::load_with(config.as_deref().expect("clap requires --config"), &set)?,
                    baseline,
                },
                (None, Some(dir)) => Pursuers::Run {
                    other: match &config {
                        Some(path) => Some((scenario_file::load(path)?, path.display().to_string())),
                        None => None,
                    },
                    dir,
                    member: member.unwrap_or(Member::Learner),
                    which: checkpoint,
                },
                _ => anyhow::bail!("give exactly one of --policy and --run"),
            };
            if let Some(evaders) = evaders {
                ensure!(
                    out.is_none(),
                    "--out is for the one-sided game; a cross-play line is printed (--trajectories writes its episodes)"
                );
                let team = EvaderTeam::parse(&evaders);
                let line = eval_against_evaders(pursuers, team, episodes, seed, trajectories.as_deref())
                    .with_context(|| format!("cannot play the evaders {}", team.name()))?;
                println!("{}", pursuit_runs::printed::json_line(&line));
                return Ok(());
            }
            match &pursuers {
                Pursuers::Baseline { run, .. } if run.scenario.learned_evaders() => {
                    one_sided_note(config.as_deref().expect("a baseline has --config"))
                }
                _ => {}
            }
            if let Pursuers::Run { dir, .. } = &pursuers {
                ensure!(
                    !pursuit_runs::league_file::LeagueState::is_league(dir),
                    "{} is a league: its meta-strategy plays the two-sided game; give --evaders (a two-sided run, a league, or `flee`)",
                    dir.display()
                );
            }
            for path in out.iter().chain(trajectories.iter()) {
                pursuit_runs::atomic_file::prepare_output(path)?;
            }
            let request = EvalRequest {
                strategies: &args::strategy_set(&strategy),
                episodes,
                seed,
                gamma,
                trajectories: trajectories.as_deref(),
                out: out.as_deref(),
                per_episode,
            };
            for stats in eval(pursuers, &request, &*interrupt::flag()?).with_context(|| "cannot evaluate")? {
                println!("{}", pursuit_runs::printed::json_line(&stats));
            }
            Ok(())
        }
        Command::Exploit {
            run,
            side,
            episodes,
            seed,
            out,
            eval_episodes,
            eval_seed,
            eval_every,
            patience,
            min_delta,
        } => {
            ensure!(
                episodes >= 1 && eval_episodes >= 1 && eval_every >= 1,
                "--episodes, --eval-episodes and --eval-every must be at least 1"
            );
            ensure!(
                min_delta.is_finite() && min_delta >= 0.0,
                "--min-delta must be a finite number at least 0, got {min_delta}"
            );
            let request = pursuit_learn::apps::exploit::ExploitRequest {
                source: &run,
                side,
                episodes,
                seed,
                out: &out,
                eval_episodes,
                eval_seed,
                eval_every,
                patience,
                min_delta,
            };
            let stop = interrupt::flag()?;
            let line = pursuit_learn::apps::exploit::exploit(&request, &stop)
                .with_context(|| format!("cannot exploit the {side} of {}", run.display()))?;
            match line {
                Some(line) => println!("{}", pursuit_runs::printed::json_line(&line)),
                None => eprintln!(
                    "interrupted; the same command resumes the exploit from {}'s checkpoint",
                    out.display()
                ),
            }
            Ok(())
        }
        Command::League {
            config,
            out,
            iterations,
            episodes,
            init_episodes,
            algo,
            seed,
            payoff_episodes,
            payoff_seed,
            set,
        } => league::run(
            &config,
            &set,
            &out,
            pursuit_learn::apps::league::LeagueRequest {
                algorithm: algo.name().to_string(),
                seed,
                init_episodes: init_episodes.unwrap_or(episodes),
                episodes,
                payoff_episodes,
                payoff_seed,
            },
            iterations,
        ),
        Command::Crossplay {
            runs,
            episodes,
            seed,
            out,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            for path in [out.with_extension("json"), out.with_extension("csv")] {
                pursuit_runs::atomic_file::prepare_output(&path)?;
            }
            let table = pursuit_learn::parts::crossplay::crossplay_matrix(&runs, episodes, seed)?;
            table.write(&out)?;
            println!("{}", pursuit_runs::printed::json_line(&table));
            Ok(())
        }
        Command::Provenance => {
            println!("{}", pursuit_runs::printed::json_line(&provenance::provenance()));
            Ok(())
        }
        Command::Bound {
            config,
            strategy,
            episodes,
            seed,
            set,
        } => {
            ensure!(episodes >= 1, "--episodes must be at least 1, got {episodes}");
            let file = scenario_file::load_with(&config, &set)?;
            let bound = pursuit_sim::capture_bound(&file.scenario, strategy, episodes, seed)?;
            println!("{}", pursuit_runs::printed::json_line(&bound));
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
            let which = checkpoint.unwrap_or_else(|| pursuit_learn::run::checkpoint::default_which(&run));
            let check = pursuit_learn::apps::value_check::value_check(&run, which, strategy, episodes, seed)?;
            println!("{}", pursuit_runs::printed::json_line(&check));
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
        } => clone::run(&pursuit_learn::apps::clone_diagnostic::CloneRequest {
            run: &scenario_file::load_with(&config, &set)?,
            teacher,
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
                    keep_density,
                    stepper,
                    set,
                },
        } => {
            let scenario = scenario_file::load_with(&config, &set)?.scenario;
            let threads = threads.unwrap_or_else(all_cores);
            if scaling {
                for line in
                    bench_env_scaling(&scenario, &parse_sizes(&sizes)?, threads, stepper, keep_density)?
                {
                    println!("{}", pursuit_runs::printed::json_line(&line));
                }
            } else {
                let line = bench_env(&scenario, envs, steps, threads, stepper)?;
                println!("{}", pursuit_runs::printed::json_line(&line));
            }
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
            let request = TrainBenchRequest {
                run: &scenario_file::load(&config)?,
                algorithm: algo,
                updates,
                threads: threads.unwrap_or_else(all_cores),
                all_shapes,
                backends: &args::backend_set(&backend),
                device: &pursuit_learn::nets::device::parse_device(&device)?,
            };
            for line in bench_train(&request)? {
                println!("{}", pursuit_runs::printed::json_line(&line));
            }
            Ok(())
        }
    }
}
