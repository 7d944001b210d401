//! `pursuit clone`: clone a scripted teacher into an actor and evaluate both
//! (`pursuit_learn::apps::clone_diagnostic`), one JSON line per DAgger round and then one per
//! policy and strategy.

use anyhow::Result;
use pursuit_learn::apps::clone_diagnostic::{clone_beside_teacher, CloneRequest};
use serde_json::json;

/// Runs the diagnostic and prints its lines.
pub fn run(request: &CloneRequest<'_>) -> Result<()> {
    let (rounds, evals) = clone_beside_teacher(request, &*crate::interrupt::flag()?)?;
    for r in &rounds {
        println!(
            "{}",
            json!({"kind": "round", "round": r.round, "samples": r.samples,
            "visited_mse": r.visited_mse, "fitted_mse": r.fitted_mse})
        );
    }
    for e in &evals {
        println!(
            "{}",
            json!({"kind": "eval", "policy": e.policy, "stats": e.stats})
        );
    }
    Ok(())
}
