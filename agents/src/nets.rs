//! Networks: the tanh-squashed Gaussian actor and the soft Q critic. dfdx defines the architectures
//! and initialises them; training runs on their flat parameter vectors ([`crate::mlp`]).
//!
//! Both are MLPs with `L = R + 1` hidden layers of `H` ReLU units (PyTorch's default initialisation,
//! U(−1/√fan_in, 1/√fan_in) for weights and biases, which is also dfdx's). The actor ends in two linear
//! heads, the mean μ and log σ of a diagonal Gaussian over the pre-squash action u; the action is
//! a = tanh(u) (stable-baselines3's `SquashedDiagGaussianDistribution`). The critic maps the
//! concatenation (s, a) to one value.

use dfdx::prelude::*;

use rapierworld_env::{ACT_DIM, OBS_DIM};

pub use crate::mlp::Layout;

/// The CPU device everything runs on.
pub type Dev = Cpu;
/// Input width of the critic: observation and action concatenated.
pub const CRITIC_IN: usize = OBS_DIM + ACT_DIM;
/// stable-baselines3's clamp of the actor's log σ.
pub const LOG_STD_MIN: f32 = -20.0;
pub const LOG_STD_MAX: f32 = 2.0;
/// stable-baselines3's epsilon in log(1 − tanh(u)² + ε).
pub const TANH_EPS: f32 = 1e-6;


type Trunk<const I: usize, const H: usize, const R: usize> = ((Linear<I, H>, ReLU), Repeated<(Linear<H, H>, ReLU), R>);
/// Actor architecture: trunk, then the μ and log σ heads.
pub type ActorArch<const H: usize, const R: usize> =
    (Trunk<OBS_DIM, H, R>, SplitInto<(Linear<H, ACT_DIM>, Linear<H, ACT_DIM>)>);
/// Critic architecture: trunk over (s, a), then one output.
pub type CriticArch<const H: usize, const R: usize> = (Trunk<CRITIC_IN, H, R>, Linear<H, 1>);
pub type ActorNet<const H: usize, const R: usize> = <ActorArch<H, R> as BuildOnDevice<Dev, f32>>::Built;
pub type CriticNet<const H: usize, const R: usize> = <CriticArch<H, R> as BuildOnDevice<Dev, f32>>::Built;

/// The actor π(a|s): its parameters, flat in dfdx's order (see [`crate::mlp`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Actor<const H: usize, const R: usize> {
    pub params: Vec<f32>,
}

impl<const H: usize, const R: usize> Actor<H, R> {
    /// A freshly initialised actor (dfdx builds and initialises it from `dev`'s RNG).
    pub fn new(dev: &Dev) -> Self {
        Self { params: flatten(&dev.build_module::<ActorArch<H, R>, f32>()) }
    }

    pub fn layout() -> Layout {
        Layout::actor(H, R + 1)
    }

    /// An actor from a flat parameter vector; `Err` if its length does not fit the shape.
    pub fn from_params(params: Vec<f32>) -> Result<Self, String> {
        check_len(params.len(), Self::layout().len)?;
        Ok(Self { params })
    }

    /// The same network as a dfdx module.
    pub fn to_dfdx(&self, dev: &Dev) -> ActorNet<H, R> {
        let mut net = dev.build_module::<ActorArch<H, R>, f32>();
        unflatten(&mut net, &self.params).expect("layout matches the dfdx architecture");
        net
    }
}

/// One soft Q network Q(s, a) over the input row (a, s), flat parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Critic<const H: usize, const R: usize> {
    pub params: Vec<f32>,
}

impl<const H: usize, const R: usize> Critic<H, R> {
    pub fn new(dev: &Dev) -> Self {
        Self { params: flatten(&dev.build_module::<CriticArch<H, R>, f32>()) }
    }

    pub fn layout() -> Layout {
        Layout::critic(H, R + 1)
    }

    pub fn from_params(params: Vec<f32>) -> Result<Self, String> {
        check_len(params.len(), Self::layout().len)?;
        Ok(Self { params })
    }

    pub fn to_dfdx(&self, dev: &Dev) -> CriticNet<H, R> {
        let mut net = dev.build_module::<CriticArch<H, R>, f32>();
        unflatten(&mut net, &self.params).expect("layout matches the dfdx architecture");
        net
    }
}

fn check_len(found: usize, expected: usize) -> Result<(), String> {
    if found == expected {
        Ok(())
    } else {
        Err(format!("expected {expected} parameters, found {found}"))
    }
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

