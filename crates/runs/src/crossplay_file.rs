//! `pursuit crossplay`'s table (OUT.json): the two-sided game's every pursuer side against
//! every evader side, and the cells grouped by algorithm with a mean and a 95 % interval.
//! Written by `pursuit-learn`'s cross-play, read by the report (`pursuit-viz`).

use crate::atomic_file::write_atomically;
use crate::error::{Result, RunError};
use std::path::Path;

/// A cross-play matrix (`pursuit crossplay` writes it as OUT.json): pursuer sides by evader
/// sides, with its grouped summary.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CrossplayMatrix {
    /// Episodes per cell.
    pub episodes: u64,
    /// Evaluation seed.
    pub seed: u64,
    /// Row names.
    pub pursuers: Vec<String>,
    /// Column names.
    pub evaders: Vec<String>,
    /// caught[row][column], in [0, 1].
    pub caught: Vec<Vec<f64>>,
    /// exit_episodes[row][column]: the share of episodes in which an evader left the field.
    #[serde(default)]
    pub exit_episodes: Vec<Vec<f64>>,
    /// The cells grouped by algorithm.
    pub groups: Vec<CrossplayGroup>,
}

/// One pair of groups (an algorithm, or a baseline) of a cross-play summary.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CrossplayGroup {
    /// The pursuers' group.
    pub pursuers: String,
    /// The evaders' group.
    pub evaders: String,
    /// Cells averaged.
    pub cells: usize,
    /// Mean caught rate.
    pub mean: f64,
    /// 95 % half-width over the cells; none (`null`) for a group of one cell.
    #[serde(default)]
    pub interval: Option<f64>,
}

/// Mean and half-width of a 95 % interval (Student's t over the values; 0 for one value).
pub fn mean_interval(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, 0.0);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    // Two-sided 97.5 % quantiles of Student's t for 1..10 degrees of freedom, then normal.
    const T: [f64; 10] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    ];
    let t = T.get(n - 2).copied().unwrap_or(1.96);
    (mean, t * (var / n as f64).sqrt())
}

impl CrossplayMatrix {
    /// Writes `OUT.json` (the whole table) and `OUT.csv` (the matrix, a header row of evader
    /// sides) beside `out`.
    pub fn write(&self, out: &Path) -> Result<()> {
        let json = out.with_extension("json");
        let text = crate::printed::json_pretty(self) + "\n";
        write_atomically(&json, text.as_bytes())?;
        let mut csv = format!("pursuers,{}\n", self.evaders.join(","));
        for (name, row) in self.pursuers.iter().zip(&self.caught) {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
            csv.push_str(&format!("{name},{}\n", cells.join(",")));
        }
        write_atomically(&out.with_extension("csv"), csv.as_bytes())
    }

    /// Reads a table `pursuit crossplay` wrote (its OUT.json), checking that its shapes agree.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| RunError::io(path, e))?;
        let table: CrossplayMatrix = serde_json::from_str(&text).map_err(|e| RunError::Folder {
            path: path.to_path_buf(),
            reason: format!("not a `pursuit crossplay` table: {e}"),
        })?;
        let (rows, columns) = (table.pursuers.len(), table.evaders.len());
        if table.caught.len() != rows || table.caught.iter().any(|r| r.len() != columns) {
            return Err(RunError::Folder {
                path: path.to_path_buf(),
                reason: format!(
                    "its matrix is not {rows} x {columns} (a row per pursuer side, a cell per evader side)"
                ),
            });
        }
        Ok(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_use_student_t_and_none_for_one_value() {
        assert_eq!(mean_interval(&[0.4]), (0.4, 0.0));
        let (mean, half) = mean_interval(&[0.2, 0.4]);
        assert!((mean - 0.3).abs() < 1e-12);
        // s = 0.1414, t(1) = 12.706: 12.706 * 0.1414 / sqrt(2) = 1.2706
        assert!((half - 1.2706).abs() < 1e-4, "{half}");
        assert!(mean_interval(&[]).0.is_nan());
    }

    #[test]
    fn a_table_round_trips_and_a_ragged_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let table = CrossplayMatrix {
            episodes: 3,
            seed: 9,
            pursuers: vec!["a".into(), "b".into()],
            evaders: vec!["a".into()],
            caught: vec![vec![0.5], vec![0.25]],
            exit_episodes: vec![vec![0.0], vec![0.0]],
            groups: vec![CrossplayGroup {
                pursuers: "maddpg".into(),
                evaders: "maddpg".into(),
                cells: 1,
                mean: 0.5,
                interval: None,
            }],
        };
        table.write(&dir.path().join("t")).unwrap();
        assert_eq!(CrossplayMatrix::read(&dir.path().join("t.json")).unwrap(), table);
        let text = std::fs::read_to_string(dir.path().join("t.json")).unwrap();
        assert!(
            text.contains("\"interval\": null"),
            "a group of one cell has no interval: {text}"
        );
        let mut ragged = table.clone();
        ragged.caught[1].push(0.1);
        ragged.write(&dir.path().join("r")).unwrap();
        let err = CrossplayMatrix::read(&dir.path().join("r.json"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("r.json") && err.contains("2 x 1"), "{err}");
    }
}
