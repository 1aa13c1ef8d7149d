//! A whole action sequence run from one reset: the no-overhead reference for the Python face (the
//! bindings' `rollout`) and for tests that compare trajectories.

use crate::api::{Env, ACT_DIM, OBS_DIM};
use crate::error::EnvError;

/// What a rollout produced: T + 1 observations (the reset's first) and T rewards and flags.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rollout {
    /// `(T + 1) × OBS_DIM`, row-major.
    pub obs: Vec<f32>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
}

/// Resets `env` with `seed` and steps it with `actions` (`T × ACT_DIM`, row-major), stopping at the
/// first error (a step after the episode ended is one: the sequence must fit the episode).
pub fn rollout(env: &mut dyn Env, seed: u64, actions: &[f32]) -> Result<Rollout, EnvError> {
    if !actions.len().is_multiple_of(ACT_DIM) {
        return Err(EnvError::ActionLength { expected: ACT_DIM, got: actions.len() % ACT_DIM });
    }
    let t = actions.len() / ACT_DIM;
    let mut r = Rollout {
        obs: Vec::with_capacity((t + 1) * OBS_DIM),
        rewards: Vec::with_capacity(t),
        terminated: Vec::with_capacity(t),
        truncated: Vec::with_capacity(t),
    };
    r.obs.extend_from_slice(&env.reset(Some(seed))?);
    for a in actions.chunks_exact(ACT_DIM) {
        let s = env.step(a)?;
        r.obs.extend_from_slice(&s.obs);
        r.rewards.push(s.reward);
        r.terminated.push(s.terminated);
        r.truncated.push(s.truncated);
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EnvConfig;

    #[test]
    fn a_rollout_equals_stepping_by_hand_and_stops_at_the_horizon() {
        let actions: Vec<f32> = (0..40).map(|i| ((i * 7 % 11) as f32 / 5.0) - 1.0).collect();
        let mut env = EnvConfig::new("window-open").unwrap().horizon(10).build().unwrap();
        let r = rollout(&mut env, 3, &actions).unwrap();
        let mut by_hand = EnvConfig::new("window-open").unwrap().horizon(10).build().unwrap();
        let mut obs = by_hand.reset(Some(3)).unwrap().to_vec();
        for (k, a) in actions.chunks_exact(ACT_DIM).enumerate() {
            let s = by_hand.step(a).unwrap();
            assert_eq!(s.reward, r.rewards[k]);
            obs.extend_from_slice(&s.obs);
        }
        assert_eq!(obs, r.obs);
        assert_eq!(r.truncated.iter().filter(|t| **t).count(), 1, "truncated exactly at step 10");
        // one step past the horizon is an error, not a silent reset
        let mut env = EnvConfig::new("window-open").unwrap().horizon(10).build().unwrap();
        let too_long: Vec<f32> = vec![0.0; 11 * ACT_DIM];
        assert!(matches!(rollout(&mut env, 3, &too_long), Err(EnvError::EpisodeOver { .. })));
        assert!(matches!(rollout(&mut env, 3, &[0.0; 5]), Err(EnvError::ActionLength { .. })));
    }
}
