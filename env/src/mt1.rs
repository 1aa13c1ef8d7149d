//! Meta-World MT1 task vectors (docs/reference/metaworld.md, MT1): the 50 task vectors that
//! `gymnasium.make("Meta-World/MT1", env_name=..., seed=S)` builds, reproduced bit for bit.
//!
//! Meta-World reseeds NumPy's legacy global generator (MT19937, `init_genrand(S)`), performs 50
//! resets of a throwaway env, each drawing two task vectors `low + (high − low) · U` with three
//! 53-bit doubles each, and keeps the second vector of every reset.

use crate::config::Task;

/// Number of task vectors per MT1 task.
pub const MT1_TASKS: usize = 50;

/// The Mersenne Twister MT19937 with NumPy's legacy `random_sample` doubles.
#[derive(Clone)]
pub struct Mt19937 {
    mt: [u32; 624],
    index: usize,
}

impl Mt19937 {
    /// `init_genrand(seed)`, as `numpy.random.seed(seed)` does for a 32-bit integer seed.
    pub fn new(seed: u32) -> Self {
        let mut mt = [0u32; 624];
        mt[0] = seed;
        for i in 1..624 {
            mt[i] = 1_812_433_253u32.wrapping_mul(mt[i - 1] ^ (mt[i - 1] >> 30)).wrapping_add(i as u32);
        }
        Self { mt, index: 624 }
    }

    /// Next 32-bit output.
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= 624 {
            for i in 0..624 {
                let y = (self.mt[i] & 0x8000_0000) | (self.mt[(i + 1) % 624] & 0x7fff_ffff);
                let mut v = self.mt[(i + 397) % 624] ^ (y >> 1);
                if y & 1 != 0 {
                    v ^= 0x9908_b0df;
                }
                self.mt[i] = v;
            }
            self.index = 0;
        }
        let mut y = self.mt[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^= y >> 18;
        y
    }

    /// A double in [0, 1): ((a ≫ 5) · 2²⁶ + (b ≫ 6)) / 2⁵³.
    pub fn next_f64(&mut self) -> f64 {
        let a = (self.next_u32() >> 5) as f64;
        let b = (self.next_u32() >> 6) as f64;
        (a * 67_108_864.0 + b) / 9_007_199_254_740_992.0
    }
}

/// The 50 MT1 task vectors of `task` for constructor seed `seed` (Meta-World `Meta-World/MT1`).
pub fn mt1_task_vectors(task: Task, seed: u32) -> Vec<[f64; 3]> {
    let (low, high) = task.task_vector_box();
    let mut rng = Mt19937::new(seed);
    let mut draw = || {
        let mut v = [0.0; 3];
        for i in 0..3 {
            v[i] = low[i] + (high[i] - low[i]) * rng.next_f64();
        }
        v
    };
    (0..MT1_TASKS)
        .map(|_| {
            let _first = draw();
            draw()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mt19937_reference_output() {
        // First outputs of init_genrand(5489), the reference implementation's default seed.
        let mut r = Mt19937::new(5489);
        assert_eq!(r.next_u32(), 3_499_211_612);
        assert_eq!(r.next_u32(), 581_869_302);
        // numpy.random.seed(0); numpy.random.random_sample() == 0.5488135039273248
        let mut r = Mt19937::new(0);
        assert_eq!(r.next_f64(), 0.5488135039273248);
    }

    #[test]
    fn task_vectors_match_metaworlds_seed_0() {
        let d = mt1_task_vectors(Task::DrawerOpen, 0);
        let expect = [0.008977, -0.023312, -0.082574, 0.059832];
        for (i, e) in expect.iter().enumerate() {
            assert!((d[i][0] - e).abs() < 5e-7, "{i}: {:?}", d[i]);
            assert_eq!(d[i][1], 0.9);
        }
        assert!((d[42][0] - -0.083316).abs() < 5e-7);
        assert!((d[49][0] - 0.072438).abs() < 5e-7);
        let w = mt1_task_vectors(Task::WindowOpen, 0);
        assert!((w[0][0] - 0.008977).abs() < 5e-7 && (w[0][1] - 0.784731).abs() < 5e-7);
        assert!((w[49][1] - 0.894584).abs() < 5e-7 && w[0][2] == 0.16);
        let c = mt1_task_vectors(Task::WindowClose, 0);
        assert!((c[0][1] - 0.813548).abs() < 5e-7 && c[0][0] == 0.0 && c[0][2] == 0.2);
        assert!((c[42][1] - 0.832829).abs() < 5e-7);
    }
}
