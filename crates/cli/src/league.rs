//! `pursuit league`: reads the preset (with `--set` overrides), grows the league in its folder
//! (`pursuit_learn::apps::league`), and prints each finished iteration's row and the final
//! state as JSON lines. Ctrl-C stops it between units of work; the same command resumes it.

use anyhow::{Context, Result};
use pursuit_learn::apps::league::{league, LeagueEnd, LeagueRequest};
use std::path::Path;

/// Grows the league in `out` to `iterations` iterations.
pub fn run(config: &Path, set: &[String], out: &Path, request: LeagueRequest, iterations: u64) -> Result<()> {
    let run = crate::scenario_file::load_with(config, set)?;
    let stop = crate::interrupt::flag()?;
    let mut print = |row: &pursuit_learn::apps::league::LeagueRow| {
        println!("{}", pursuit_runs::printed::json_line(row));
    };
    let end = league(&run, out, &request, iterations, &stop, &mut print)
        .with_context(|| format!("cannot grow the league in {}", out.display()))?;
    match end {
        LeagueEnd::Finished(state) => println!("{}", pursuit_runs::printed::json_line(&state)),
        LeagueEnd::Interrupted => eprintln!(
            "interrupted; the same command resumes the league in {}",
            out.display()
        ),
    }
    Ok(())
}
