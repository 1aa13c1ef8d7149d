//! Where every parameter of an MLP lives in its flat parameter vector, and how it is initialised.
//!
//! One [`Layout`] is the single definition of a network: the passes ([`super::mlp`]) read weights
//! through it, checkpoints store the flat vector in its order, and [`Layout::init`] draws the
//! initial values. Order: for every dense layer the weight `[out, in]` row-major, then the bias;
//! trunk layers first, then the heads (the order of PyTorch's `state_dict` for the same modules, and
//! of dfdx's visiting order, so checkpoints written before the runtime layout load unchanged).

use serde::{Deserialize, Serialize};

use rapierworld_env::Rng;
use rapierworld_env::{ACT_DIM, OBS_DIM};

/// The sizes of an env's observations and actions: runtime values, read from the env's spaces, so
/// that one agent serves any env with box spaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dims {
    pub obs: usize,
    pub act: usize,
}

impl Dims {
    /// RapierWorld's tasks: 39 observation and 4 action components (Meta-World's layout).
    pub const RAPIERWORLD: Dims = Dims { obs: OBS_DIM, act: ACT_DIM };

    /// Input width of the critic: action and observation concatenated, (a, s).
    pub fn critic_in(self) -> usize {
        self.obs + self.act
    }
}

/// Where one dense layer lives in a flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dense {
    /// Offset of the weight `[out, in]`, row-major.
    pub w: usize,
    /// Offset of the bias `[out]`.
    pub b: usize,
    pub inp: usize,
    pub out: usize,
}

/// The precision of a network's training passes: every matrix product in fp32, or with bf16 operands
/// and fp32 sums (`super::bf16`). Parameters, gradients, optimiser states and every other number stay
/// fp32 either way.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    #[default]
    Fp32,
    Bf16,
}

impl Precision {
    pub fn is_fp32(&self) -> bool {
        *self == Precision::Fp32
    }
}

/// An MLP: ReLU trunk layers of the widths of `net_arch`, then linear heads that all read the last
/// trunk layer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    pub input: usize,
    pub trunk: Vec<Dense>,
    pub heads: Vec<Dense>,
    /// Number of parameters.
    pub len: usize,
    /// The precision of its training passes (`forward`, `backward`); acting is always fp32.
    pub precision: Precision,
}

impl Layout {
    /// `input` columns, ReLU layers of `widths` (at least one), then one linear head per entry of `heads`.
    pub fn new(input: usize, widths: &[usize], heads: &[usize]) -> Self {
        assert!(!widths.is_empty(), "an MLP needs a hidden layer");
        let mut off = 0;
        let mut dense = |inp: usize, out: usize| {
            let d = Dense { w: off, b: off + inp * out, inp, out };
            off += inp * out + out;
            d
        };
        let mut inp = input;
        let trunk = widths
            .iter()
            .map(|&w| {
                let d = dense(inp, w);
                inp = w;
                d
            })
            .collect();
        let heads = heads.iter().map(|&o| dense(inp, o)).collect();
        Self { input, trunk, heads, len: off, precision: Precision::Fp32 }
    }

    /// The actor: observation in, heads μ and log σ (each `dims.act` wide).
    pub fn actor(dims: Dims, net_arch: &[usize]) -> Self {
        Self::new(dims.obs, net_arch, &[dims.act, dims.act])
    }

    /// The critic: (a, s) in, one value out.
    pub fn critic(dims: Dims, net_arch: &[usize]) -> Self {
        Self::new(dims.critic_in(), net_arch, &[1])
    }

    /// This layout with its training passes in `precision`.
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// Width of the first head (an actor's action size).
    pub fn head_width(&self) -> usize {
        self.heads.first().map_or(0, |d| d.out)
    }

    /// Width of the last trunk layer (what the heads read).
    pub fn last_width(&self) -> usize {
        self.trunk.last().map_or(self.input, |d| d.out)
    }

    /// The widest trunk layer (the size of the backward pass's scratch rows).
    pub fn max_width(&self) -> usize {
        self.trunk.iter().map(|d| d.out).max().unwrap_or(0)
    }

    /// Fresh parameters as PyTorch's `nn.Linear` initialises them: weights and biases of a layer with
    /// `fan_in` inputs uniform in [−1/√fan_in, 1/√fan_in] (`kaiming_uniform_(a=√5)` for the weight).
    /// Drawn from `rng` in layout order, so a network's initial values depend on its own stream only.
    pub fn init(&self, rng: &mut Rng) -> Vec<f32> {
        let mut p = vec![0.0f32; self.len];
        for d in self.trunk.iter().chain(&self.heads) {
            let bound = 1.0 / (d.inp as f64).sqrt();
            for v in &mut p[d.w..d.b + d.out] {
                *v = (bound * (2.0 * rng.next_f64() - 1.0)) as f32;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_are_contiguous_for_any_widths() {
        let l = Layout::actor(Dims::RAPIERWORLD, &[400, 300]);
        assert_eq!(l.trunk[0], Dense { w: 0, b: 39 * 400, inp: 39, out: 400 });
        assert_eq!(l.trunk[1], Dense { w: 39 * 400 + 400, b: 39 * 400 + 400 + 400 * 300, inp: 400, out: 300 });
        assert_eq!(l.heads[0].inp, 300);
        assert_eq!(l.len, 39 * 400 + 400 + 400 * 300 + 300 + 2 * (300 * 4 + 4));
        assert_eq!(l.heads[1].b + 4, l.len);
        assert_eq!((l.last_width(), l.max_width()), (300, 400));
        let c = Layout::critic(Dims::RAPIERWORLD, &[256, 256, 256]);
        assert_eq!(c.len, 43 * 256 + 256 + 2 * (256 * 256 + 256) + 256 + 1);
        // any env's sizes: Pendulum's 3 observation and 1 action components
        let p = Dims { obs: 3, act: 1 };
        assert_eq!(Layout::actor(p, &[64]).len, 3 * 64 + 64 + 2 * (64 + 1));
        assert_eq!((Layout::critic(p, &[64]).input, Layout::actor(p, &[64]).head_width()), (4, 1));
    }

    #[test]
    fn init_is_pytorch_uniform_per_layer_and_seeded() {
        let l = Layout::critic(Dims::RAPIERWORLD, &[64, 16]);
        let p = l.init(&mut Rng::seed_from_u64(7));
        assert_eq!(p, l.init(&mut Rng::seed_from_u64(7)), "same stream, same weights");
        assert_ne!(p, l.init(&mut Rng::seed_from_u64(8)));
        for d in l.trunk.iter().chain(&l.heads) {
            let bound = 1.0 / (d.inp as f32).sqrt();
            let layer = &p[d.w..d.b + d.out];
            assert!(layer.iter().all(|v| v.abs() <= bound), "inside ±1/√fan_in");
            // a uniform sample spans its interval: the largest |value| of 64+ draws is near the bound
            let widest = layer.iter().fold(0.0f32, |m, v| m.max(v.abs()));
            assert!(widest > 0.8 * bound, "layer of fan_in {}: widest {widest} vs bound {bound}", d.inp);
        }
    }
}
