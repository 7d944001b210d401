//! The meta-game of a league (issue 32): a Nash equilibrium of a two-player zero-sum matrix
//! game, by regret matching+ (Tammelin 2014) with alternating updates and linearly weighted
//! averages, the iterative solver counterfactual-regret methods use on normal-form games.
//!
//! The row player (the pursuers' population) maximises `payoff[r][c]` (the capture rate of
//! row r against column c), the column player (the evaders') minimises it. The solver stops
//! once the averaged strategies' exploitability gap, best row response to the column mix less
//! best column response to the row mix, is at most `tolerance`, or after `max_iterations`;
//! the gap is returned, so a caller sees how exact the equilibrium is.

/// An approximate equilibrium of a zero-sum matrix game.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The row player's mixed strategy (sums to 1).
    pub rows: Vec<f64>,
    /// The column player's mixed strategy (sums to 1).
    pub columns: Vec<f64>,
    /// The row mix's guaranteed payoff and the column mix's ceiling, averaged: the game's value
    /// within `gap / 2`.
    pub value: f64,
    /// Best row response to the column mix less best column response to the row mix: 0 at an
    /// exact equilibrium.
    pub gap: f64,
    /// Iterations run.
    pub iterations: usize,
}

/// Why a payoff matrix cannot be solved: what is wrong, with the cell.
pub fn check_payoffs(payoff: &[Vec<f64>]) -> Result<(), String> {
    let columns = payoff.first().map_or(0, Vec::len);
    if payoff.is_empty() || columns == 0 {
        return Err("the payoff matrix is empty: each side needs at least one member".into());
    }
    for (r, row) in payoff.iter().enumerate() {
        if row.len() != columns {
            return Err(format!(
                "payoff row {r} has {} entries, row 0 has {columns}",
                row.len()
            ));
        }
        if let Some(c) = row.iter().position(|x| !x.is_finite()) {
            return Err(format!("payoff[{r}][{c}] is {}, not a finite number", row[c]));
        }
    }
    Ok(())
}

/// The equilibrium of `payoff` (rows maximise, columns minimise) to within `tolerance` of
/// exploitability gap, in at most `max_iterations` iterations.
pub fn solve(payoff: &[Vec<f64>], tolerance: f64, max_iterations: usize) -> Result<Equilibrium, String> {
    check_payoffs(payoff)?;
    let (n, m) = (payoff.len(), payoff[0].len());
    let (mut regret_r, mut regret_c) = (vec![0.0; n], vec![0.0; m]);
    let (mut sum_r, mut sum_c) = (vec![0.0; n], vec![0.0; m]);
    let mut current_c = vec![1.0 / m as f64; m];
    let mut result = summarise(payoff, &vec![1.0 / n as f64; n], &current_c, 0);
    for t in 1..=max_iterations.max(1) {
        // Rows respond to the columns' current strategy, then columns to the rows' new one.
        let current_r = from_regrets(&regret_r);
        let row_values: Vec<f64> = (0..n).map(|r| dot(&payoff[r], &current_c)).collect();
        let expected = dot(&row_values, &current_r);
        for (g, v) in regret_r.iter_mut().zip(&row_values) {
            *g = (*g + v - expected).max(0.0);
        }
        let current_r = from_regrets(&regret_r);
        let column_values: Vec<f64> = (0..m)
            .map(|c| (0..n).map(|r| current_r[r] * payoff[r][c]).sum())
            .collect();
        let expected = dot(&column_values, &current_c);
        for (g, v) in regret_c.iter_mut().zip(&column_values) {
            *g = (*g + expected - v).max(0.0);
        }
        current_c = from_regrets(&regret_c);
        // Linear averaging: iteration t weighs t.
        for (s, x) in sum_r.iter_mut().zip(&current_r) {
            *s += t as f64 * x;
        }
        for (s, x) in sum_c.iter_mut().zip(&current_c) {
            *s += t as f64 * x;
        }
        if t % 16 == 0 || t == max_iterations {
            result = summarise(payoff, &normalised(&sum_r), &normalised(&sum_c), t);
            if result.gap <= tolerance {
                break;
            }
        }
    }
    Ok(result)
}

/// The strategies with their value and exploitability gap.
fn summarise(payoff: &[Vec<f64>], rows: &[f64], columns: &[f64], iterations: usize) -> Equilibrium {
    let best_row = payoff
        .iter()
        .map(|r| dot(r, columns))
        .fold(f64::NEG_INFINITY, f64::max);
    let best_column = (0..columns.len())
        .map(|c| payoff.iter().zip(rows).map(|(r, x)| x * r[c]).sum::<f64>())
        .fold(f64::INFINITY, f64::min);
    Equilibrium {
        rows: rows.to_vec(),
        columns: columns.to_vec(),
        value: 0.5 * (best_row + best_column),
        gap: best_row - best_column,
        iterations,
    }
}

/// The strategy proportional to the positive regrets, uniform when none is positive.
fn from_regrets(regret: &[f64]) -> Vec<f64> {
    let total: f64 = regret.iter().sum();
    if total > 0.0 {
        regret.iter().map(|g| g / total).collect()
    } else {
        vec![1.0 / regret.len() as f64; regret.len()]
    }
}

fn normalised(weights: &[f64]) -> Vec<f64> {
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| w / total).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], eps: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= eps)
    }

    #[test]
    fn matching_pennies_is_half_and_half_with_value_zero() {
        let game = vec![vec![1.0, -1.0], vec![-1.0, 1.0]];
        let eq = solve(&game, 1e-4, 100_000).unwrap();
        assert!(eq.gap <= 1e-4, "{eq:?}");
        assert!(
            close(&eq.rows, &[0.5, 0.5], 1e-3) && close(&eq.columns, &[0.5, 0.5], 1e-3),
            "{eq:?}"
        );
        assert!(eq.value.abs() <= 1e-3);
    }

    #[test]
    fn rock_paper_scissors_is_a_third_each() {
        let game = vec![vec![0.0, -1.0, 1.0], vec![1.0, 0.0, -1.0], vec![-1.0, 1.0, 0.0]];
        let eq = solve(&game, 1e-4, 100_000).unwrap();
        let third = [1.0 / 3.0; 3];
        assert!(
            close(&eq.rows, &third, 1e-3) && close(&eq.columns, &third, 1e-3),
            "{eq:?}"
        );
    }

    #[test]
    fn a_dominated_strategy_gets_no_weight() {
        // Row 1 is dominated by row 0; then column 0 is the columns' best: value 0.3, by hand.
        let game = vec![vec![0.3, 0.6], vec![0.2, 0.5]];
        let eq = solve(&game, 1e-6, 100_000).unwrap();
        assert!(
            close(&eq.rows, &[1.0, 0.0], 1e-3) && close(&eq.columns, &[1.0, 0.0], 1e-3),
            "{eq:?}"
        );
        assert!((eq.value - 0.3).abs() <= 1e-3, "{eq:?}");
    }

    #[test]
    fn an_asymmetric_game_has_its_hand_computed_mix() {
        // [[3, 0], [1, 2]]: rows mix (1/4, 3/4), columns (1/2, 1/2), value 3/2 (by the
        // indifference equations 3p + (1 - p) = 2 (1 - p), 3q = q + 2 (1 - q)).
        let game = vec![vec![3.0, 0.0], vec![1.0, 2.0]];
        let eq = solve(&game, 1e-5, 200_000).unwrap();
        assert!(
            close(&eq.rows, &[0.25, 0.75], 1e-3) && close(&eq.columns, &[0.5, 0.5], 1e-3),
            "{eq:?}"
        );
        assert!((eq.value - 1.5).abs() <= 1e-3);
    }

    #[test]
    fn bad_matrices_are_refused_by_cell() {
        assert!(solve(&[], 1e-3, 10).unwrap_err().contains("empty"));
        let ragged = vec![vec![0.0, 1.0], vec![0.5]];
        assert!(solve(&ragged, 1e-3, 10).unwrap_err().contains("row 1 has 1"));
        let nan = vec![vec![0.0, f64::NAN]];
        assert!(solve(&nan, 1e-3, 10).unwrap_err().contains("payoff[0][1] is NaN"));
    }
}
