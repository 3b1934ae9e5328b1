//! A multilayer perceptron with tanh hidden layers and a linear output, batched on
//! `matrixmultiply`'s sgemm, with hand-written backpropagation (checked against finite
//! differences in the tests).

use super::rng::Rng;

/// One fully connected layer, `y = W x + b`, `W` row-major (out × in).
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Inputs.
    pub inputs: usize,
    /// Outputs.
    pub outputs: usize,
    /// Weights, `outputs × inputs`.
    pub w: Vec<f32>,
    /// Biases.
    pub b: Vec<f32>,
}

/// The network.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    /// Layers, input side first; all but the last are followed by tanh.
    pub layers: Vec<Layer>,
}

/// Activations kept by [`Mlp::forward`] for [`Mlp::backward`].
#[derive(Clone, Debug, Default)]
pub struct Cache {
    /// The input of every layer, then the output: `batch × width` each.
    acts: Vec<Vec<f32>>,
    batch: usize,
}

/// Gradients shaped like the network.
#[derive(Clone, Debug, PartialEq)]
pub struct Grads {
    /// Per layer: weight gradients then bias gradients.
    pub layers: Vec<(Vec<f32>, Vec<f32>)>,
}

impl Grads {
    /// Zero gradients for `net`.
    pub fn zeros(net: &Mlp) -> Self {
        Grads {
            layers: net
                .layers
                .iter()
                .map(|l| (vec![0.0; l.w.len()], vec![0.0; l.b.len()]))
                .collect(),
        }
    }

    /// Sets every gradient to zero.
    pub fn clear(&mut self) {
        for (w, b) in &mut self.layers {
            w.iter_mut().for_each(|x| *x = 0.0);
            b.iter_mut().for_each(|x| *x = 0.0);
        }
    }

    /// Adds `other` into these gradients.
    pub fn add(&mut self, other: &Grads) {
        for ((w, b), (ow, ob)) in self.layers.iter_mut().zip(&other.layers) {
            w.iter_mut().zip(ow).for_each(|(x, y)| *x += y);
            b.iter_mut().zip(ob).for_each(|(x, y)| *x += y);
        }
    }

    /// Sum of squared gradients.
    pub fn norm_squared(&self) -> f64 {
        self.layers
            .iter()
            .flat_map(|(w, b)| w.iter().chain(b))
            .map(|x| (*x as f64) * (*x as f64))
            .sum()
    }

    /// Multiplies every gradient by `s`.
    pub fn scale(&mut self, s: f32) {
        for (w, b) in &mut self.layers {
            w.iter_mut().chain(b.iter_mut()).for_each(|x| *x *= s);
        }
    }
}

/// `a · b` in eight interleaved partial sums (a fixed order, so results repeat exactly; the
/// compiler vectorises it).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for j in 0..8 {
            acc[j] += x[j] * y[j];
        }
    }
    let mut sum = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        sum += x * y;
    }
    sum
}

/// tanh by the rational minimax fit on [−7.5, 7.5] that tract evaluates for ONNX `Tanh` in
/// f32, so a network trained here and its exported file compute the same function; a few ulps
/// from libm's and several times cheaper. Saturated inputs give ±(1 − 6e-7).
pub fn tanh(x: f32) -> f32 {
    let x = x.clamp(-7.5, 7.5);
    let x2 = x * x;
    let p = [
        -8.488_492_7e-14,
        5.277_853e-11,
        -2.022_500_4e-8,
        1.115_424_8e-5,
        3.103_95e-3,
        0.130_840_05,
        0.999_999_99,
    ]
    .iter()
    .fold(0.0f32, |acc, c| acc * x2 + c);
    let q = [2.546_136_6e-4, 2.449_515_4e-2, 0.464_173_3, 1.0]
        .iter()
        .fold(0.0f32, |acc, c| acc * x2 + c);
    p * x / q
}

/// `c (m×n) = alpha · a (m×k) · b (k×n) + beta · c`, all row-major unless the strides say
/// otherwise.
#[allow(clippy::too_many_arguments)]
fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    rsa: isize,
    csa: isize,
    b: &[f32],
    rsb: isize,
    csb: isize,
    beta: f32,
    c: &mut [f32],
    rsc: isize,
    csc: isize,
) {
    // SAFETY: the slices hold at least the elements the dimensions and strides address; the
    // callers below pass matching shapes (debug-checked).
    debug_assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            rsa,
            csa,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            rsc,
            csc,
        );
    }
}

impl Mlp {
    /// Layers of the given widths (`sizes[0]` inputs … last outputs). With `ortho`, weights
    /// are orthogonal with gain √2 for hidden layers and `out_gain` for the last (stable
    /// baselines' scheme), biases zero; otherwise uniform ±1/√inputs.
    pub fn new(sizes: &[usize], ortho: bool, out_gain: f64, rng: &mut Rng) -> Self {
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let (inputs, outputs) = (w[0], w[1]);
                let last = i + 2 == sizes.len();
                let weights = if ortho {
                    let gain = if last { out_gain } else { 2f64.sqrt() };
                    rng.orthogonal(outputs, inputs)
                        .into_iter()
                        .map(|x| (x * gain) as f32)
                        .collect()
                } else {
                    let s = 1.0 / (inputs as f64).sqrt();
                    (0..outputs * inputs)
                        .map(|_| (rng.uniform() * 2.0 - 1.0) as f32 * s as f32)
                        .collect()
                };
                Layer {
                    inputs,
                    outputs,
                    w: weights,
                    b: vec![0.0; outputs],
                }
            })
            .collect();
        Mlp { layers }
    }

    /// Input width.
    pub fn inputs(&self) -> usize {
        self.layers[0].inputs
    }

    /// Output width.
    pub fn outputs(&self) -> usize {
        self.layers.last().expect("layers").outputs
    }

    /// Parameter count.
    pub fn len(&self) -> usize {
        self.layers.iter().map(|l| l.w.len() + l.b.len()).sum()
    }

    /// True for a network without parameters (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Outputs for `batch` inputs in `x` (row-major); activations go to `cache`.
    pub fn forward<'c>(&self, x: &[f32], batch: usize, cache: &'c mut Cache) -> &'c [f32] {
        cache.batch = batch;
        cache.acts.resize(self.layers.len() + 1, Vec::new());
        cache.acts[0].clear();
        cache.acts[0].extend_from_slice(&x[..batch * self.inputs()]);
        for (i, l) in self.layers.iter().enumerate() {
            let (inp, out) = cache.acts.split_at_mut(i + 1);
            let (x, y) = (&inp[i], &mut out[0]);
            y.resize(batch * l.outputs, 0.0);
            for row in y.chunks_exact_mut(l.outputs) {
                row.copy_from_slice(&l.b);
            }
            gemm(
                batch,
                l.inputs,
                l.outputs,
                x,
                l.inputs as isize,
                1,
                &l.w,
                1,
                l.inputs as isize,
                1.0,
                y,
                l.outputs as isize,
                1,
            );
            if i + 1 < self.layers.len() {
                y.iter_mut().for_each(|v| *v = tanh(*v));
            }
        }
        &cache.acts[self.layers.len()]
    }

    /// Outputs for one input: a matrix-vector product per layer (sgemm would repack every
    /// weight matrix for a single row).
    pub fn run(&self, x: &[f32]) -> Vec<f32> {
        let mut cur = x[..self.inputs()].to_vec();
        for (i, l) in self.layers.iter().enumerate() {
            let mut y = l.b.clone();
            for (yo, row) in y.iter_mut().zip(l.w.chunks_exact(l.inputs)) {
                *yo += dot(row, &cur);
            }
            if i + 1 < self.layers.len() {
                y.iter_mut().for_each(|v| *v = tanh(*v));
            }
            cur = y;
        }
        cur
    }

    /// Adds into `grads` the gradients of a loss whose gradient with respect to the last
    /// forward pass's outputs is `dout` (`batch × outputs`).
    pub fn backward(&self, cache: &Cache, dout: &[f32], grads: &mut Grads) {
        let batch = cache.batch;
        let mut d = dout[..batch * self.outputs()].to_vec();
        for i in (0..self.layers.len()).rev() {
            let l = &self.layers[i];
            if i + 1 < self.layers.len() {
                // Through tanh: dz = dy · (1 − y²).
                for (g, y) in d.iter_mut().zip(&cache.acts[i + 1]) {
                    *g *= 1.0 - y * y;
                }
            }
            let x = &cache.acts[i];
            let (gw, gb) = &mut grads.layers[i];
            // dW (out × in) += dzᵀ (out × batch) · x (batch × in).
            gemm(
                l.outputs,
                batch,
                l.inputs,
                &d,
                1,
                l.outputs as isize,
                x,
                l.inputs as isize,
                1,
                1.0,
                gw,
                l.inputs as isize,
                1,
            );
            for row in d.chunks_exact(l.outputs) {
                gb.iter_mut().zip(row).for_each(|(g, v)| *g += v);
            }
            if i > 0 {
                // dx (batch × in) = dz (batch × out) · W (out × in).
                let mut dx = vec![0.0; batch * l.inputs];
                gemm(
                    batch,
                    l.outputs,
                    l.inputs,
                    &d,
                    l.outputs as isize,
                    1,
                    &l.w,
                    l.inputs as isize,
                    1,
                    0.0,
                    &mut dx,
                    l.inputs as isize,
                    1,
                );
                d = dx;
            }
        }
    }

    /// Every parameter block (each layer's weights, then its biases) with its gradients, in
    /// a fixed order (for the optimiser).
    pub fn params_mut<'a>(
        &'a mut self,
        grads: &'a Grads,
    ) -> impl Iterator<Item = (&'a mut [f32], &'a [f32])> + 'a {
        self.layers
            .iter_mut()
            .zip(&grads.layers)
            .flat_map(|(l, (gw, gb))| [(&mut l.w[..], &gw[..]), (&mut l.b[..], &gb[..])])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rational_tanh_is_within_a_few_ulps_of_libm_and_saturates_inside_one() {
        let mut worst = 0.0f32;
        for i in -200_000..=200_000 {
            let x = i as f32 * 1e-4;
            worst = worst.max((tanh(x) - x.tanh()).abs());
        }
        assert!(worst < 1e-6, "{worst}");
        for x in [8.0f32, 100.0, f32::MAX] {
            assert!(
                tanh(x) < 1.0 && tanh(x) > 0.999_999 && tanh(-x) == -tanh(x),
                "{x}"
            );
        }
        assert!(tanh(f32::NAN).is_nan());
    }

    #[test]
    fn one_input_runs_as_the_batched_forward_pass() {
        let mut rng = Rng::new(3);
        let net = Mlp::new(&[37, 16, 16, 5], true, 1.0, &mut rng);
        let x: Vec<f32> = (0..37).map(|_| rng.normal() as f32).collect();
        let mut cache = Cache::default();
        let batched = net.forward(&x, 1, &mut cache).to_vec();
        for (a, b) in net.run(&x).iter().zip(&batched) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let mut rng = Rng::new(3);
        let mut net = Mlp::new(&[5, 7, 6, 3], false, 1.0, &mut rng);
        let batch = 4;
        let x: Vec<f32> = (0..batch * 5).map(|_| rng.normal() as f32).collect();
        let target: Vec<f32> = (0..batch * 3).map(|_| rng.normal() as f32).collect();
        // L = ½ Σ (y − t)².
        let loss = |net: &Mlp| -> f64 {
            let mut c = Cache::default();
            let y = net.forward(&x, batch, &mut c);
            y.iter()
                .zip(&target)
                .map(|(a, b)| 0.5 * ((a - b) as f64).powi(2))
                .sum()
        };
        let mut cache = Cache::default();
        let y = net.forward(&x, batch, &mut cache).to_vec();
        let dout: Vec<f32> = y.iter().zip(&target).map(|(a, b)| a - b).collect();
        let mut grads = Grads::zeros(&net);
        net.backward(&cache, &dout, &mut grads);
        let flat: Vec<f32> = grads
            .layers
            .iter()
            .flat_map(|(w, b)| w.iter().chain(b).copied())
            .collect();
        let h = 1e-2f32;
        let mut worst: f64 = 0.0;
        for (k, analytic) in flat.iter().enumerate() {
            let nudge = |net: &mut Mlp, by: f32| {
                let mut i = k;
                for l in &mut net.layers {
                    if i < l.w.len() {
                        l.w[i] += by;
                        return;
                    }
                    i -= l.w.len();
                    if i < l.b.len() {
                        l.b[i] += by;
                        return;
                    }
                    i -= l.b.len();
                }
            };
            nudge(&mut net, h);
            let up = loss(&net);
            nudge(&mut net, -2.0 * h);
            let down = loss(&net);
            nudge(&mut net, h);
            let numeric = (up - down) / (2.0 * h as f64);
            let err = (numeric - *analytic as f64).abs()
                / (1e-3 + numeric.abs().max(analytic.abs() as f64));
            worst = worst.max(err);
        }
        assert!(worst < 2e-2, "worst relative error {worst}");
    }

    #[test]
    fn orthogonal_init_has_orthonormal_rows_scaled_by_the_gain() {
        let mut rng = Rng::new(1);
        let net = Mlp::new(&[8, 4, 2], true, 0.01, &mut rng);
        let w = &net.layers[0].w;
        for i in 0..4 {
            for j in 0..4 {
                let dot: f32 = (0..8).map(|k| w[i * 8 + k] * w[j * 8 + k]).sum();
                let want = if i == j { 2.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-4, "{i},{j}: {dot}");
            }
        }
        let out: f32 = net.layers[1].w.iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((out - 0.01 * 2f32.sqrt()).abs() < 1e-4, "{out}");
    }
}
