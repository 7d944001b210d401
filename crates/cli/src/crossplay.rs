//! `pursuit crossplay`: every pursuer side against every evader side of the two-sided game
//! (docs/model.md §9). Rows: each run's trained pursuers, then the scripted interceptor and
//! the random policy. Columns: each run's trained evaders, then the scripted manoeuvres
//! (`mix`, the one-sided game). A cell is the share of evaders caught (captured or by the
//! wall; against `mix`, captured). Runs are grouped by algorithm into a second table of means
//! and 95 % intervals over the cells of each pair of groups. Writes `OUT.json` and `OUT.csv`.

use crate::eval::{self, Pursuers};
use anyhow::{ensure, Context, Result};
use pursuit_learn::{ActorPolicy, Member};
use pursuit_runs::identity::RunIdentity;
use pursuit_sim::{Baseline, StrategyChoice};
use pursuit_viz::report::{CrossplayGroup, CrossplayMatrix};
use std::path::{Path, PathBuf};

/// Plays the matrix for `runs` (two-sided run folders of one scenario's team sizes).
pub fn run(runs: &[PathBuf], episodes: u64, seed: u64, out: &Path) -> Result<CrossplayMatrix> {
    ensure!(!runs.is_empty(), "give at least one --run");
    let mut groups_of_runs = Vec::new();
    for dir in runs {
        // Each run must have trained evaders; say so before the first long evaluation.
        ActorPolicy::team_from_run(dir, 1, pursuit_learn::run::checkpoint::Which::Last)
            .with_context(|| format!("{} cannot take part in cross-play", dir.display()))?;
        let identity =
            RunIdentity::read(dir).with_context(|| format!("cannot read the run in {}", dir.display()))?;
        groups_of_runs.push(identity.algorithm);
    }
    let name = |dir: &Path| dir.display().to_string();
    let mut pursuers: Vec<String> = runs.iter().map(|d| name(d)).collect();
    pursuers.extend(["scripted".to_string(), "random".to_string()]);
    let mut evaders: Vec<String> = runs.iter().map(|d| name(d)).collect();
    evaders.push("mix".to_string());
    let config = runs[0].join("config.toml");
    let mut caught = Vec::new();
    for row in 0..pursuers.len() {
        let side = |k: usize| -> Pursuers<'_> {
            match k {
                k if k < runs.len() => Pursuers::Run {
                    dir: &runs[k],
                    member: Member::Learner,
                    which: None,
                    config: None,
                },
                k => Pursuers::Baseline {
                    config: &config,
                    overrides: &[],
                    baseline: if k == runs.len() {
                        Baseline::Scripted
                    } else {
                        Baseline::Random
                    },
                },
            }
        };
        let mut cells = Vec::with_capacity(evaders.len());
        for dir in runs {
            cells.push(eval::run_duel(side(row), dir, episodes, seed)?.stats.caught_rate);
        }
        let request = eval::EvalRequest {
            strategies: &[StrategyChoice::Mix],
            episodes,
            seed,
            gamma: None,
            trajectories: None,
            out: None,
        };
        cells.push(eval::run(side(row), &request)?[0].capture_rate);
        caught.push(cells);
    }
    // A run's group is its algorithm; a baseline row or column is a group of its own.
    let group_of = |k: usize, names: &[String]| match groups_of_runs.get(k) {
        Some(algorithm) => algorithm.clone(),
        None => names[k].clone(),
    };
    let row_groups: Vec<String> = (0..pursuers.len()).map(|r| group_of(r, &pursuers)).collect();
    let column_groups: Vec<String> = (0..evaders.len()).map(|c| group_of(c, &evaders)).collect();
    // Each pair of groups with its cells, in the order the matrix first meets it.
    let mut cells_of: Vec<((&String, &String), Vec<f64>)> = Vec::new();
    for (r, p) in row_groups.iter().enumerate() {
        for (c, e) in column_groups.iter().enumerate() {
            match cells_of.iter_mut().find(|(key, _)| *key == (p, e)) {
                Some((_, values)) => values.push(caught[r][c]),
                None => cells_of.push(((p, e), vec![caught[r][c]])),
            }
        }
    }
    let groups: Vec<CrossplayGroup> = cells_of
        .into_iter()
        .map(|((p, e), values)| {
            let (mean, interval) = pursuit_viz::report::mean_interval(&values);
            CrossplayGroup {
                pursuers: p.clone(),
                evaders: e.clone(),
                cells: values.len(),
                mean,
                interval,
            }
        })
        .collect();
    let table = CrossplayMatrix {
        episodes,
        seed,
        pursuers,
        evaders,
        caught,
        groups,
    };
    write(&table, out)?;
    Ok(table)
}

/// `OUT.json` (the whole table) and `OUT.csv` (the matrix, a header row of evader sides).
fn write(table: &CrossplayMatrix, out: &Path) -> Result<()> {
    let json = out.with_extension("json");
    std::fs::write(&json, serde_json::to_string_pretty(table)? + "\n")
        .with_context(|| format!("cannot write {}", json.display()))?;
    let mut csv = format!("pursuers,{}\n", table.evaders.join(","));
    for (name, row) in table.pursuers.iter().zip(&table.caught) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
        csv.push_str(&format!("{name},{}\n", cells.join(",")));
    }
    let path = out.with_extension("csv");
    std::fs::write(&path, csv).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
