//! Adam as `torch.optim.Adam` computes it (the default β₁ = 0.9, β₂ = 0.999, ε = 1e-8, no weight
//! decay): over a flat f32 parameter vector, and over one f64 scalar (SAC's log α).

use super::kernels::{pair, simd_fn};

simd_fn! {
    /// The Adam update of a slice (coefficients k = [lr, 1/(1−β₁ᵗ), 1/(1−β₂ᵗ)]).
    fn adam_kernel(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], k: [f32; 3]) {
        let [lr, c1, c2] = k;
        for (((p, g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            let mm = *m * Adam::BETA1 + g * (1.0 - Adam::BETA1);
            let vv = *v * Adam::BETA2 + g * g * (1.0 - Adam::BETA2);
            // Subnormal moments are flushed to zero: arithmetic on them takes a microcode assist
            // (~100 cycles) on x86, and dead ReLU units leave many m decaying through that range.
            // Their share of θ's update is below 10⁻³⁰, far under f32 resolution of θ.
            *m = if mm.abs() < f32::MIN_POSITIVE { 0.0 } else { mm };
            *v = if vv < f32::MIN_POSITIVE { 0.0 } else { vv };
            *p -= lr * (*m * c1) / ((*v * c2).sqrt() + Adam::EPS);
        }
    }
}

/// Adam over a flat parameter vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    pub lr: f32,
    pub m: Vec<f32>,
    pub v: Vec<f32>,
    pub t: u64,
}

impl Adam {
    pub const BETA1: f32 = 0.9;
    pub const BETA2: f32 = 0.999;
    pub const EPS: f32 = 1e-8;

    pub fn new(len: usize, lr: f64) -> Self {
        Self { lr: lr as f32, m: vec![0.0; len], v: vec![0.0; len], t: 0 }
    }

    /// m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g², θ ← θ − lr · m̂ / (√v̂ + ε).
    pub fn step(&mut self, p: &mut [f32], g: &[f32]) {
        self.step_split(p, g, false);
    }

    /// [`Adam::step`] with the vector cut in two halves updated on two threads if `parallel`
    /// (the same arithmetic either way).
    pub fn step_split(&mut self, p: &mut [f32], g: &[f32], parallel: bool) {
        assert!(p.len() == self.m.len() && g.len() == p.len(), "Adam state does not match the parameters");
        self.t += 1;
        let t = self.t.min(i32::MAX as u64) as i32;
        let k = [self.lr, (1.0 - Self::BETA1.powi(t)).recip(), (1.0 - Self::BETA2.powi(t)).recip()];
        let h = p.len() / 2;
        let (p0, p1) = p.split_at_mut(h);
        let (g0, g1) = g.split_at(h);
        let (m0, m1) = self.m.split_at_mut(h);
        let (v0, v1) = self.v.split_at_mut(h);
        pair(parallel, || adam_kernel(p0, g0, m0, v0, k), || adam_kernel(p1, g1, m1, v1, k));
    }
}

/// Adam on one scalar (the log entropy coefficient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarAdam {
    pub lr: f64,
    pub m: f64,
    pub v: f64,
    pub t: u64,
}

impl ScalarAdam {
    pub const BETA1: f64 = 0.9;
    pub const BETA2: f64 = 0.999;
    pub const EPS: f64 = 1e-8;

    pub fn new(lr: f64) -> Self {
        Self { lr, m: 0.0, v: 0.0, t: 0 }
    }

    /// The parameter change for gradient `g` (to be added to the parameter).
    pub fn step(&mut self, g: f64) -> f64 {
        self.t += 1;
        self.m = Self::BETA1 * self.m + (1.0 - Self::BETA1) * g;
        self.v = Self::BETA2 * self.v + (1.0 - Self::BETA2) * g * g;
        let m_hat = self.m / (1.0 - Self::BETA1.powi(self.t as i32));
        let v_hat = self.v / (1.0 - Self::BETA2.powi(self.t as i32));
        -self.lr * m_hat / (v_hat.sqrt() + Self::EPS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapierworld_env::Rng;

    #[test]
    fn first_step_has_size_lr() {
        let mut a = Adam::new(3, 0.01);
        let mut p = vec![1.0f32, 2.0, 3.0];
        a.step(&mut p, &[0.5, -2.0, 0.0]);
        assert!((p[0] - 0.99).abs() < 1e-6 && (p[1] - 2.01).abs() < 1e-6 && p[2] == 3.0);
    }

    #[test]
    fn flushes_subnormal_moments_without_moving_theta_differently() {
        // m decays by β₁ each step once the gradient is 0; reaching the subnormal range it is set to 0
        let mut a = Adam::new(1, 1e-3);
        let mut p = [0.5f32];
        a.step(&mut p, &[1e-3]);
        let mut reference = p[0];
        let (mut m, mut v) = (f64::from(a.m[0]), f64::from(a.v[0]));
        for t in 2..2000 {
            a.step(&mut p, &[0.0]);
            m *= 0.9;
            v *= 0.999;
            let upd = 1e-3 * (m / (1.0 - 0.9f64.powi(t))) / ((v / (1.0 - 0.999f64.powi(t))).sqrt() + 1e-8);
            reference -= upd as f32;
            assert!(a.m[0] == 0.0 || a.m[0].abs() >= f32::MIN_POSITIVE, "step {t}: subnormal m {}", a.m[0]);
        }
        assert_eq!(a.m[0], 0.0);
        assert!((p[0] - reference).abs() < 1e-7, "{} vs {reference}", p[0]);
    }

    #[test]
    fn split_equals_serial() {
        let mut rng = Rng::seed_from_u64(9);
        let g: Vec<f32> = (0..1001).map(|_| rng.next_f64() as f32 - 0.5).collect();
        let (mut a, mut b) = (Adam::new(1001, 0.01), Adam::new(1001, 0.01));
        let (mut p, mut q) = (vec![0.1f32; 1001], vec![0.1f32; 1001]);
        for _ in 0..3 {
            a.step(&mut p, &g);
            b.step_split(&mut q, &g, true);
        }
        assert_eq!(p, q);
        assert_eq!(a, b);
    }
}
