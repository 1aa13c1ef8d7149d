//! Networks: the tanh-squashed Gaussian actor and the soft Q critic, as dfdx modules on the CPU.
//!
//! Both are MLPs with `L = R + 1` hidden layers of `H` ReLU units (PyTorch's default initialisation,
//! U(−1/√fan_in, 1/√fan_in) for weights and biases, which is also dfdx's). The actor ends in two linear
//! heads, the mean μ and log σ of a diagonal Gaussian over the pre-squash action u; the action is
//! a = tanh(u) (stable-baselines3's `SquashedDiagGaussianDistribution`). The critic maps the
//! concatenation (s, a) to one value.

use dfdx::prelude::*;

use rapierworld_env::{ACT_DIM, OBS_DIM};

/// The CPU device everything runs on.
pub type Dev = Cpu;
/// Input width of the critic: observation and action concatenated.
pub const CRITIC_IN: usize = OBS_DIM + ACT_DIM;
/// stable-baselines3's clamp of the actor's log σ.
pub const LOG_STD_MIN: f32 = -20.0;
pub const LOG_STD_MAX: f32 = 2.0;
/// stable-baselines3's epsilon in log(1 − tanh(u)² + ε).
pub const TANH_EPS: f32 = 1e-6;

/// A batch of rows with `N` columns.
pub type Batch<const N: usize, T = NoneTape> = Tensor<(usize, Const<N>), f32, Dev, T>;
/// A batch of scalars.
pub type Column<T = NoneTape> = Tensor<(usize,), f32, Dev, T>;
pub type Traced = OwnedTape<f32, Dev>;

type Trunk<const I: usize, const H: usize, const R: usize> = ((Linear<I, H>, ReLU), Repeated<(Linear<H, H>, ReLU), R>);
/// Actor architecture: trunk, then the μ and log σ heads.
pub type ActorArch<const H: usize, const R: usize> =
    (Trunk<OBS_DIM, H, R>, SplitInto<(Linear<H, ACT_DIM>, Linear<H, ACT_DIM>)>);
/// Critic architecture: trunk over (s, a), then one output.
pub type CriticArch<const H: usize, const R: usize> = (Trunk<CRITIC_IN, H, R>, Linear<H, 1>);
pub type ActorNet<const H: usize, const R: usize> = <ActorArch<H, R> as BuildOnDevice<Dev, f32>>::Built;
pub type CriticNet<const H: usize, const R: usize> = <CriticArch<H, R> as BuildOnDevice<Dev, f32>>::Built;

/// log of the density of N(0, 1) at 0: −½ ln 2π.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// Squashed-Gaussian log-probability and action from the heads' outputs and the noise ε.
///
/// u = μ + σ ε, a = tanh(u),
/// log π(a|s) = Σ_j [ −½ ε_j² − log σ_j − ½ ln 2π ] − Σ_j ln(1 − tanh(u_j)² + 1e−6).
/// (The Gaussian term is written with ε: (u − μ)/σ = ε exactly, as in PyTorch's graph.)
pub fn squash<T: Tape<f32, Dev> + Merge<NoneTape>>(
    mu: Batch<ACT_DIM, T>,
    log_std: Batch<ACT_DIM, T>,
    eps: Batch<ACT_DIM>,
) -> (Batch<ACT_DIM, T>, Column<T>)
where
    T: Merge<T>,
{
    let log_std = log_std.clamp(LOG_STD_MIN, LOG_STD_MAX);
    let std = log_std.with_empty_tape().exp();
    let gauss = (log_std.negate() - eps.clone().square() * 0.5 - HALF_LN_2PI).sum::<(usize,), Axis<1>>();
    let u = mu + std * eps;
    let a = u.tanh();
    let corr = (a.with_empty_tape().square().negate() + (1.0 + TANH_EPS)).ln().sum::<(usize,), Axis<1>>();
    (a, gauss - corr)
}

/// The actor π(a|s): helpers over the dfdx module.
#[derive(Clone)]
pub struct Actor<const H: usize, const R: usize> {
    pub net: ActorNet<H, R>,
}

impl<const H: usize, const R: usize> Actor<H, R> {
    pub fn new(dev: &Dev) -> Self {
        Self { net: dev.build_module::<ActorArch<H, R>, f32>() }
    }

    /// A sampled action and its log-probability, recording the graph on `obs`'s tape.
    pub fn sample_traced(&self, obs: Batch<OBS_DIM, Traced>, dev: &Dev) -> (Batch<ACT_DIM, Traced>, Column<Traced>) {
        let (mu, log_std) = self.net.forward(obs);
        let eps: Batch<ACT_DIM> = dev.sample_normal_like(mu.shape());
        squash(mu, log_std, eps)
    }

    /// A sampled action and its log-probability, without gradients.
    pub fn sample(&self, obs: Batch<OBS_DIM>, dev: &Dev) -> (Batch<ACT_DIM>, Column) {
        let (mu, log_std) = self.net.forward(obs);
        let eps: Batch<ACT_DIM> = dev.sample_normal_like(mu.shape());
        squash(mu, log_std, eps)
    }

    /// The deterministic action tanh(μ(s)).
    pub fn mean_action(&self, obs: Batch<OBS_DIM>) -> Batch<ACT_DIM> {
        let (mu, _) = self.net.forward(obs);
        mu.tanh()
    }
}

/// One soft Q network Q(s, a).
#[derive(Clone)]
pub struct Critic<const H: usize, const R: usize> {
    pub net: CriticNet<H, R>,
}

impl<const H: usize, const R: usize> Critic<H, R> {
    pub fn new(dev: &Dev) -> Self {
        Self { net: dev.build_module::<CriticArch<H, R>, f32>() }
    }

    /// Q(s, a) for a batch, with `a`'s tape (gradients flow into the action: the actor loss).
    /// The network's input is the row (a, s): the traced tensor goes first so that its tape is kept.
    pub fn q_traced(&self, obs: Batch<OBS_DIM>, act: Batch<ACT_DIM, Traced>) -> Column<Traced> {
        let n = obs.shape().0;
        let obs: Tensor<(usize, usize), f32, Dev> = obs.realize();
        let act: Tensor<(usize, usize), f32, Dev, Traced> = act.realize();
        let x: Batch<CRITIC_IN, Traced> = (act, obs).concat_along(Axis::<1>).realize();
        self.net.forward(x).reshape_like(&(n,))
    }

    /// Q(s, a) without gradients.
    pub fn q(&self, obs: Batch<OBS_DIM>, act: Batch<ACT_DIM>) -> Column {
        self.q_traced(obs, act.traced(Gradients::leaky())).retaped::<NoneTape>()
    }

    /// Q(s, a) with the critic's own parameters traced (the critic loss). `input` is (a, s) rows.
    pub fn q_train(&self, input: Batch<CRITIC_IN, Traced>) -> Column<Traced> {
        let n = input.shape().0;
        self.net.forward(input).reshape_like(&(n,))
    }
}

/// The critic's input rows (a, s) of a batch, for [`Critic::q_train`].
pub fn critic_input(obs: &[f32], act: &[f32], rows: usize) -> Vec<f32> {
    let mut x = Vec::with_capacity(rows * CRITIC_IN);
    for i in 0..rows {
        x.extend_from_slice(&act[i * ACT_DIM..(i + 1) * ACT_DIM]);
        x.extend_from_slice(&obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
    }
    x
}

/// All trainable parameters of a module, flattened in dfdx's visiting order.
pub fn flatten<M: TensorCollection<f32, Dev>>(m: &M) -> Vec<f32> {
    struct Collect(Vec<f32>);
    impl TensorVisitor<f32, Dev> for Collect {
        type Viewer = ViewTensorRef;
        type Err = <Dev as HasErr>::Err;
        type E2 = f32;
        type D2 = Dev;
        fn visit<S: Shape>(
            &mut self,
            _: TensorOptions<S, f32, Dev>,
            t: &Tensor<S, f32, Dev>,
        ) -> Result<Option<Tensor<S, f32, Dev>>, Self::Err> {
            self.0.extend(t.as_vec());
            Ok(None)
        }
    }
    let mut c = Collect(Vec::new());
    M::iter_tensors(&mut RecursiveWalker { m, f: &mut c }).expect("cpu visitor cannot fail");
    c.0
}

/// Loads parameters written by [`flatten`]; `Err` if the length does not match the module.
pub fn unflatten<M: TensorCollection<f32, Dev>>(m: &mut M, src: &[f32]) -> Result<(), String> {
    struct Load<'a>(&'a [f32], usize, bool);
    impl TensorVisitor<f32, Dev> for Load<'_> {
        type Viewer = ViewTensorMut;
        type Err = <Dev as HasErr>::Err;
        type E2 = f32;
        type D2 = Dev;
        fn visit<S: Shape>(
            &mut self,
            _: TensorOptions<S, f32, Dev>,
            t: &mut Tensor<S, f32, Dev>,
        ) -> Result<Option<Tensor<S, f32, Dev>>, Self::Err> {
            let n = t.shape().num_elements();
            if self.1 + n > self.0.len() {
                self.2 = true;
            } else {
                t.copy_from(&self.0[self.1..self.1 + n]);
            }
            self.1 += n;
            Ok(None)
        }
    }
    let expected = flatten(m).len();
    if expected != src.len() {
        return Err(format!("expected {expected} parameters, found {}", src.len()));
    }
    let mut l = Load(src, 0, false);
    M::iter_tensors(&mut RecursiveWalker { m, f: &mut l }).expect("cpu visitor cannot fail");
    if l.2 {
        return Err("parameter tensor sizes do not match".into());
    }
    Ok(())
}

/// Copies a batch of rows into a dfdx tensor.
pub fn batch<const N: usize>(dev: &Dev, rows: usize, data: Vec<f32>) -> Batch<N> {
    debug_assert_eq!(data.len(), rows * N);
    dev.tensor_from_vec(data, (rows, Const::<N>))
}
