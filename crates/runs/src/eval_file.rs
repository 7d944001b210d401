//! `eval.jsonl`: a run's evaluation on fresh episodes, one `EvalStats` line per evader
//! strategy (`pursuit eval --run DIR --strategy all --out DIR/eval.jsonl`), which the results
//! tables read. Written whole and atomically: a reader sees the old file or the new one.

use crate::atomic_file::write_atomically;
use crate::error::Result;
use crate::logging::read_jsonl;
use pursuit_sim::EvalStats;
use std::path::Path;

/// The file's name inside a run folder.
pub const EVAL_FILE: &str = "eval.jsonl";

/// Writes `rows` to `path`, one JSON line each, through a temporary sibling renamed into
/// place, so that an interrupted write leaves any earlier file as it was.
pub fn write_eval_file(path: &Path, rows: &[EvalStats]) -> Result<()> {
    let mut text = String::new();
    for row in rows {
        text.push_str(&crate::printed::json_line(row));
        text.push('\n');
    }
    write_atomically(path, text.as_bytes())
}

/// Reads an evaluation file back.
pub fn read_eval_file(path: &Path) -> Result<Vec<EvalStats>> {
    read_jsonl(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pursuit_sim::StrategyChoice;

    fn stats(strategy: StrategyChoice, capture_rate: f64) -> EvalStats {
        EvalStats {
            episodes: 10,
            strategy,
            capture_rate,
            success_rate: 0.1,
            failure_rate: 0.8,
            truncated_rate: 0.1,
            mean_steps_to_success: None,
            collisions_per_episode: 0.0,
            escape_rate: 0.125,
            half_caught_rate: 0.5,
            mean_steps_to_half: Some(40.0),
            mean_steps: 120.5,
            mean_return: -3.25,
            mean_discounted_return: -1.5,
            gamma: 0.98,
            evaders: 2,
            episode_captures: None,
        }
    }

    #[test]
    fn rows_round_trip_and_a_rewrite_replaces_the_file_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(EVAL_FILE);
        let rows = vec![
            stats(StrategyChoice::Straight, 0.25),
            stats(StrategyChoice::Mix, 1.0 / 3.0),
        ];
        write_eval_file(&path, &rows).unwrap();
        // The file keeps 10 significant digits (crate::printed): 1/3 reads back as 0.3333333333.
        let read = read_eval_file(&path).unwrap();
        assert_eq!(read[0], rows[0]);
        assert_eq!(read[1].capture_rate, 0.3333333333);
        assert_eq!(StrategyChoice::Mix, read[1].strategy);
        write_eval_file(&path, &rows[1..]).unwrap();
        assert_eq!(read_eval_file(&path).unwrap(), read[1..]);
        assert!(!dir.path().join("eval.jsonl.partial").exists());
    }

    #[test]
    fn a_missing_folder_is_made_and_a_file_in_the_way_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("new").join(EVAL_FILE);
        write_eval_file(&path, &[]).unwrap();
        assert!(path.is_file());
        std::fs::write(dir.path().join("blocker"), "x").unwrap();
        let err = write_eval_file(&dir.path().join("blocker").join(EVAL_FILE), &[])
            .unwrap_err()
            .to_string();
        assert!(err.contains("blocker"), "{err}");
    }
}
