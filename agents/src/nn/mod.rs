//! The numerical layer under the agents: network layouts and their initialisation, the fused MLP
//! passes, Adam, and the squashed Gaussian. Nothing here knows about SAC.

mod adam;
pub mod bf16;
mod gaussian;
mod kernels;
mod layout;
mod mlp;
mod vmath;

pub use adam::{Adam, ScalarAdam};
pub use gaussian::{act, fill_normal, squash, LOG_STD_MAX, LOG_STD_MIN, TANH_EPS};
pub use kernels::{add_assign, matmul, pair, polyak, View};
#[cfg(test)]
pub use layout::Dense;
pub use layout::{Dims, Layout, Precision};
pub use mlp::{backward, forward, Acts, Scratch};
