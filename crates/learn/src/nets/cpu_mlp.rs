//! A hand-written f32 multilayer perceptron for the CPU: forward and backward passes over
//! row-major buffers, one gemm call per layer and direction, bias and ReLU applied in the
//! same pass over the output, and every buffer kept from one call to the next.
//!
//! It exists for the M3DDPG update (`native_update.rs`). For 64-wide layers candle's graph spends
//! more time allocating a buffer per operation and walking the graph than multiplying, and
//! its backward pass cannot skip the weight gradients that MAAL and the actor's objective do
//! not need. The parameters are laid out as `Mlp::flatten` lays them (layer by layer, weight
//! (in, out) row-major, then bias), so they move between the two without reordering.

use gemm::{gemm, Parallelism};
use std::ops::Range;

/// The widths `[input, hidden.., output]` of a ReLU network with a linear output layer
/// (the caller applies tanh where the network has one).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MlpShape {
    widths: Vec<usize>,
}

impl MlpShape {
    /// A network with these layer widths.
    pub fn new(widths: &[usize]) -> Self {
        assert!(widths.len() >= 2, "a network needs an input and an output width");
        MlpShape {
            widths: widths.to_vec(),
        }
    }

    /// The layer widths, input first.
    pub fn widths(&self) -> &[usize] {
        &self.widths
    }

    /// Number of dense layers.
    pub fn layers(&self) -> usize {
        self.widths.len() - 1
    }

    /// Input width.
    pub fn input(&self) -> usize {
        self.widths[0]
    }

    /// Output width.
    pub fn output(&self) -> usize {
        self.widths[self.widths.len() - 1]
    }

    /// Total parameter count (weights and biases).
    pub fn parameter_count(&self) -> usize {
        self.widths.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Offsets of layer k's weight and bias in the flat parameter vector.
    fn offsets(&self, k: usize) -> (usize, usize) {
        let before: usize = self.widths[..k + 1].windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        (before, before + self.widths[k] * self.widths[k + 1])
    }

    /// Forward pass over the rows already written into `tape.input_mut`; the linear output
    /// (rows x output) is `tape.output()`. The hidden activations stay on the tape for
    /// `backward`.
    pub fn forward(&self, params: &[f32], tape: &mut Tape) {
        assert_eq!(params.len(), self.parameter_count(), "parameter vector length");
        let rows = tape.rows;
        tape.acts.resize_with(self.layers() + 1, Vec::new);
        for k in 0..self.layers() {
            let (fan_in, fan_out) = (self.widths[k], self.widths[k + 1]);
            let (w_at, b_at) = self.offsets(k);
            let (before, after) = tape.acts.split_at_mut(k + 1);
            let x = &before[k][..rows * fan_in];
            let out = &mut after[0];
            out.resize(rows * fan_out, 0.0);
            matmul(
                rows,
                fan_out,
                fan_in,
                out,
                View::rows(x, fan_in),
                View::rows(&params[w_at..b_at], fan_out),
                false,
            );
            // The bias joins in the pass that applies ReLU, not as a copy into every row
            // before the product: gemm adds its sum to what it finds in the output, so
            // bias + sum there and sum + bias here are the same float.
            let bias = &params[b_at..b_at + fan_out];
            let relu = k + 1 < self.layers();
            for row in out.chunks_exact_mut(fan_out) {
                if relu {
                    for (v, &b) in row.iter_mut().zip(bias) {
                        *v = (*v + b).max(0.0);
                    }
                } else {
                    for (v, &b) in row.iter_mut().zip(bias) {
                        *v += b;
                    }
                }
            }
        }
    }

    /// Backward pass of the last `forward` on `tape`: `d_out` (rows x output) is the
    /// gradient of a loss with respect to the linear output. Writes the parameter gradient
    /// into `grads` (overwritten) and, for `d_input = (out, columns)`, the gradient with
    /// respect to those input columns only (rows x columns.len(), MAAL and the actor need just
    /// the action columns), each when given.
    pub fn backward(
        &self,
        params: &[f32],
        tape: &mut Tape,
        d_out: &[f32],
        mut grads: Option<&mut [f32]>,
        mut d_input: Option<(&mut Vec<f32>, Range<usize>)>,
    ) {
        let rows = tape.rows;
        let layers = self.layers();
        assert_eq!(d_out.len(), rows * self.output(), "output gradient length");
        if let Some(g) = grads.as_deref() {
            assert_eq!(g.len(), self.parameter_count(), "gradient vector length");
        }
        let Tape { acts, dz, dh, .. } = tape;
        dz.clear();
        dz.extend_from_slice(d_out);
        for k in (0..layers).rev() {
            let (fan_in, fan_out) = (self.widths[k], self.widths[k + 1]);
            let (w_at, b_at) = self.offsets(k);
            let x = &acts[k][..rows * fan_in];
            if let Some(g) = grads.as_deref_mut() {
                // dW = x^T dz, db = the column sums of dz.
                matmul(
                    fan_in,
                    fan_out,
                    rows,
                    &mut g[w_at..b_at],
                    View::transposed(x, fan_in),
                    View::rows(dz, fan_out),
                    false,
                );
                let db = &mut g[b_at..b_at + fan_out];
                db.fill(0.0);
                for row in dz.chunks_exact(fan_out) {
                    for (d, v) in db.iter_mut().zip(row) {
                        *d += v;
                    }
                }
            }
            if k == 0 {
                if let Some((out, columns)) = d_input.take() {
                    assert!(columns.end <= fan_in, "input columns beyond the input width");
                    let width = columns.len();
                    out.resize(rows * width, 0.0);
                    let w_rows = &params[w_at + columns.start * fan_out..w_at + columns.end * fan_out];
                    matmul(
                        rows,
                        width,
                        fan_out,
                        out,
                        View::rows(dz, fan_out),
                        View::transposed(w_rows, fan_out),
                        false,
                    );
                }
                break;
            }
            // dh = dz W^T, then through the ReLU below it (its output is x).
            dh.resize(rows * fan_in, 0.0);
            matmul(
                rows,
                fan_in,
                fan_out,
                dh,
                View::rows(dz, fan_out),
                View::transposed(&params[w_at..b_at], fan_out),
                false,
            );
            // An unconditional store of a select: the loop vectorises.
            for (d, &a) in dh.iter_mut().zip(x) {
                *d = if a > 0.0 { *d } else { 0.0 };
            }
            std::mem::swap(dz, dh);
        }
    }
}

/// One pass's activations and the backward pass's scratch, reused between calls.
#[derive(Debug, Clone, Default)]
pub struct Tape {
    rows: usize,
    /// acts[0]: the input; acts[k]: layer k's output (after ReLU for hidden layers).
    acts: Vec<Vec<f32>>,
    dz: Vec<f32>,
    dh: Vec<f32>,
}

impl Tape {
    /// The input buffer for `rows` rows of `width` numbers (to be filled, then `forward`).
    pub fn input_mut(&mut self, rows: usize, width: usize) -> &mut [f32] {
        self.rows = rows;
        if self.acts.is_empty() {
            self.acts.push(Vec::new());
        }
        self.acts[0].resize(rows * width, 0.0);
        &mut self.acts[0][..rows * width]
    }

    /// The input of the last forward pass, `rows` rows of `width` numbers.
    pub fn input(&self, rows: usize, width: usize) -> &[f32] {
        &self.acts[0][..rows * width]
    }

    /// The linear output of the last forward pass (rows x output).
    pub fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], |v| v.as_slice())
    }
}

/// A matrix operand: its data and the distance between consecutive rows and columns.
struct View<'a> {
    data: &'a [f32],
    row_stride: usize,
    col_stride: usize,
}

impl<'a> View<'a> {
    /// A row-major matrix with `cols` columns.
    fn rows(data: &'a [f32], cols: usize) -> Self {
        View {
            data,
            row_stride: cols,
            col_stride: 1,
        }
    }

    /// The transpose of a row-major matrix with `cols` columns.
    fn transposed(data: &'a [f32], cols: usize) -> Self {
        View {
            data,
            row_stride: 1,
            col_stride: cols,
        }
    }
}

/// c (m x n, row-major) = [c +] a (m x k) b (k x n).
fn matmul(m: usize, n: usize, k: usize, c: &mut [f32], a: View<'_>, b: View<'_>, accumulate: bool) {
    assert!(c.len() >= m * n, "matmul output too short");
    // The last element each operand is read at must lie inside its slice.
    let last = |v: &View<'_>, r: usize, cl: usize| {
        if r == 0 || cl == 0 {
            0
        } else {
            (r - 1) * v.row_stride + (cl - 1) * v.col_stride + 1
        }
    };
    assert!(last(&a, m, k) <= a.data.len(), "matmul lhs too short");
    assert!(last(&b, k, n) <= b.data.len(), "matmul rhs too short");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            c[..m * n].fill(0.0);
        }
        return;
    }
    // SAFETY: the asserts above keep every index gemm reads (a, b) or writes (c) inside its
    // slice; c does not alias a or b (it is borrowed mutably).
    unsafe {
        gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.data.as_ptr(),
            a.col_stride as isize,
            a.row_stride as isize,
            b.data.as_ptr(),
            b.col_stride as isize,
            b.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same network evaluated by plain loops.
    fn reference_forward(widths: &[usize], params: &[f32], x: &[f32], rows: usize) -> Vec<Vec<f32>> {
        let mut acts = vec![x.to_vec()];
        let mut at = 0;
        for k in 0..widths.len() - 1 {
            let (fi, fo) = (widths[k], widths[k + 1]);
            let w = &params[at..at + fi * fo];
            let b = &params[at + fi * fo..at + fi * fo + fo];
            at += fi * fo + fo;
            let prev = acts.last().unwrap();
            let mut out = vec![0.0f32; rows * fo];
            for r in 0..rows {
                for o in 0..fo {
                    let mut s = b[o] as f64;
                    for i in 0..fi {
                        s += prev[r * fi + i] as f64 * w[i * fo + o] as f64;
                    }
                    out[r * fo + o] = if k + 2 < widths.len() { s.max(0.0) } else { s } as f32;
                }
            }
            acts.push(out);
        }
        acts
    }

    fn params(count: usize, seed: u32) -> Vec<f32> {
        // A fixed, irregular sequence in [-1, 1].
        (0..count)
            .map(|i| (((i as u32).wrapping_mul(2654435761).wrapping_add(seed) >> 8) as f32 / 8388608.0) - 1.0)
            .collect()
    }

    #[test]
    fn forward_matches_plain_loops() {
        let widths = [5, 7, 6, 3];
        let shape = MlpShape::new(&widths);
        let p = params(shape.parameter_count(), 1);
        let rows = 4;
        let x = params(rows * 5, 2);
        let mut tape = Tape::default();
        tape.input_mut(rows, 5).copy_from_slice(&x);
        shape.forward(&p, &mut tape);
        let want = reference_forward(&widths, &p, &x, rows);
        for (a, b) in tape.output().iter().zip(want.last().unwrap()) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn backward_matches_finite_differences() {
        // loss = sum_r sum_o c_o y_ro, checked against central differences in f64 loops.
        let widths = [4, 6, 5, 2];
        let shape = MlpShape::new(&widths);
        let p = params(shape.parameter_count(), 3);
        let rows = 3;
        let x = params(rows * 4, 4);
        let c = [0.7f32, -1.3];
        let loss = |p: &[f32], x: &[f32]| -> f64 {
            let acts = reference_forward(&widths, p, x, rows);
            acts.last()
                .unwrap()
                .chunks(2)
                .map(|r| r[0] as f64 * c[0] as f64 + r[1] as f64 * c[1] as f64)
                .sum()
        };
        let mut tape = Tape::default();
        tape.input_mut(rows, 4).copy_from_slice(&x);
        shape.forward(&p, &mut tape);
        let d_out: Vec<f32> = (0..rows).flat_map(|_| c).collect();
        let mut grads = vec![0.0; p.len()];
        let mut d_in = Vec::new();
        shape.backward(&p, &mut tape, &d_out, Some(&mut grads), Some((&mut d_in, 0..4)));
        let h = 1e-3f32;
        for k in 0..p.len() {
            let (mut up, mut down) = (p.clone(), p.clone());
            up[k] += h;
            down[k] -= h;
            let fd = (loss(&up, &x) - loss(&down, &x)) / (2.0 * h as f64);
            assert!(
                (fd - grads[k] as f64).abs() < 2e-3,
                "param {k}: {fd} vs {}",
                grads[k]
            );
        }
        for k in 0..x.len() {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[k] += h;
            down[k] -= h;
            let fd = (loss(&p, &up) - loss(&p, &down)) / (2.0 * h as f64);
            assert!(
                (fd - d_in[k] as f64).abs() < 2e-3,
                "input {k}: {fd} vs {}",
                d_in[k]
            );
        }
    }
}
