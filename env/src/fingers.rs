//! The two gripper fingers: slide joints on a position servo with stiff compliant limits, integrated
//! apart from the rapier world (implicit Euler at MuJoCo's timestep), and the tool-centre point they
//! define. Numbers from docs/reference/metaworld.md (Robot); docs/design/physics.md explains the model.

use crate::config::ENV_DT;

/// Finger slide ranges (docs/reference/metaworld.md, Robot): right [0, 0.04], left [-0.03, 0]; + closes the right finger.
pub const FINGER_RANGE: [[f64; 2]; 2] = [[0.0, 0.04], [-0.03, 0.0]];
/// Effective finger inertia: armature 100 + claw 0.0162 kg (docs/reference/metaworld.md, Robot).
const FINGER_MASS: f64 = 100.0162;
/// Finger joint damping, N·s/m.
const FINGER_DAMPING: f64 = 1000.0;
/// Position servo gain kp, N/m (targets ±1 m, so a near-constant force).
const FINGER_KP: f64 = 400.0;
/// Stiffness of the finger joint limits, N/m: 0.2 mm penetration under the 384 N servo force, which
/// reproduces MuJoCo's measured closed opening 0.296 and open q_r = -0.00017.
const FINGER_LIMIT_K: f64 = 1.9e6;
/// Critical damping of the finger limit spring.
const FINGER_LIMIT_C: f64 = 27_600.0;
/// Finger integration substeps per env step (implicit Euler, 2.5 ms each like MuJoCo's timestep).
const FINGER_SUBSTEPS: usize = 5;
/// Friction coefficient of the finger pads (docs/reference/metaworld.md, Robot: the pads' 2, the larger of any pair
/// they form, so also the coefficient of every finger contact).
pub const FINGER_FRICTION: f64 = 2.0;
/// Friction coefficient of the claws, the fingers' outer part, where the claw-and-pad models split them from the pads
/// (docs/reference/metaworld.md, Robot: 1, the claws' geom class default). A claw's contact with static geometry
/// (friction 1) has 1, half the merged finger's.
pub const CLAW_FRICTION: f64 = 1.0;
/// Height of the fingertips' midpoint below the hand body, m (docs/reference/metaworld.md, Observation).
pub const TCP_BELOW_HAND: f64 = 0.045;

/// Finger state: slide positions (m) and velocities (m/s), index 0 = right (`r_close`), 1 = left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fingers {
    pub q: [f64; 2],
    pub v: [f64; 2],
}

impl Fingers {
    /// Fully open and at rest, as after Meta-World's hand reset (q_r = -0.00017, q_l = +0.00017).
    pub fn open() -> Self {
        let pen = FINGER_KP * 1.0 / FINGER_LIMIT_K;
        Self { q: [-pen, pen], v: [0.0; 2] }
    }
    /// Fully closed and at rest (q_r ≈ 0.0402, q_l ≈ -0.0302).
    pub fn closed() -> Self {
        let q_r = (FINGER_KP * (1.0 - 0.04) + FINGER_LIMIT_K * 0.04) / (FINGER_KP + FINGER_LIMIT_K);
        let q_l = (FINGER_KP * (-1.0 + 0.03) - FINGER_LIMIT_K * 0.03) / (FINGER_KP + FINGER_LIMIT_K);
        Self { q: [q_r, q_l], v: [0.0; 2] }
    }

    /// Advances the fingers by one env step under gripper effort `a4` (clamped to [-1, 1] like
    /// MuJoCo's ctrlrange): f = kp (u − q) − c q̇ plus stiff limit springs, implicit Euler.
    pub fn advance(&mut self, a4: f64) {
        self.advance_loaded(a4, [FingerLoad::default(); 2]);
    }

    /// [`Fingers::advance`] with what each finger touches ([`FingerLoad`]): the load's force joins the servo's, and
    /// its friction limit resists the slide, per substep: it stops the finger where its impulse would (sticking),
    /// else takes that impulse off its momentum (slipping).
    pub fn advance_loaded(&mut self, a4: f64, loads: [FingerLoad; 2]) {
        let a4 = a4.clamp(-1.0, 1.0);
        let targets = [a4, -a4];
        let h = ENV_DT / FINGER_SUBSTEPS as f64;
        for _ in 0..FINGER_SUBSTEPS {
            for i in 0..2 {
                let (q0, v0) = (self.q[i], self.v[i]);
                let [lo, hi] = FINGER_RANGE[i];
                let mut lhs = FINGER_MASS + h * FINGER_DAMPING + h * h * FINGER_KP;
                let mut rhs = FINGER_MASS * v0 + h * FINGER_KP * (targets[i] - q0);
                // The limit spring always pushes back; its damping only resists going deeper
                // (a constraint never pulls the finger back into the limit).
                // Activation on the predicted position, so the spring acts within the substep that
                // would cross the limit (as MuJoCo's constraint does).
                let q_pred = q0 + h * v0;
                let limit = if q_pred < lo {
                    Some((lo, v0 < 0.0))
                } else if q_pred > hi {
                    Some((hi, v0 > 0.0))
                } else {
                    None
                };
                if let Some((l, deeper)) = limit {
                    lhs += h * h * FINGER_LIMIT_K + if deeper { h * FINGER_LIMIT_C } else { 0.0 };
                    rhs -= h * FINGER_LIMIT_K * (q0 - l);
                }
                rhs += h * loads[i].force;
                let v_free = rhs / lhs;
                // lhs is the substep's effective inertia, so lhs·|v| is the impulse that would stop the finger
                let friction = h * loads[i].friction_limit;
                let v1 = if lhs * v_free.abs() <= friction { 0.0 } else { v_free - v_free.signum() * friction / lhs };
                self.v[i] = v1;
                self.q[i] = q0 + h * v1;
            }
        }
    }

    /// Tool-centre point with the hand body at `hand`: the fingertips' midpoint,
    /// H + (0, (q_r + q_l)/2, −TCP_BELOW_HAND) (docs/reference/metaworld.md, Observation: `tcp_center`).
    pub fn tcp(&self, hand: [f64; 3]) -> [f64; 3] {
        [hand[0], hand[1] + 0.5 * (self.q[0] + self.q[1]), hand[2] - TCP_BELOW_HAND]
    }

    /// Gripper opening observation: clip(‖p_rightclaw − p_leftclaw‖ / 0.1, 0, 1).
    pub fn opening(&self) -> f64 {
        ((0.1 - self.q[0] + self.q[1]) / 0.1).clamp(0.0, 1.0)
    }
}

/// What one finger touches, as the contact solve of the last rapier step saw it (`FingerModel::ContactDriven`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FingerLoad {
    /// Contact force along the finger's slide (world y, + = +q), N.
    pub force: f64,
    /// Largest friction force against the slide, μ times the contact force across it, N.
    pub friction_limit: f64,
}

impl FingerLoad {
    /// The load of a total contact force `f` (world, N) on the finger, all of it on surfaces of friction
    /// `FINGER_FRICTION` (the merged finger).
    pub fn from_contact_force(f: [f64; 3]) -> Self {
        Self::on_surface(f, FINGER_FRICTION)
    }

    /// The load of a finger made of parts, each with the total contact force on it (world, N) and its friction
    /// coefficient: the forces along the slide add up, and so do the parts' friction limits.
    pub fn from_parts(parts: &[([f64; 3], f64)]) -> Self {
        parts
            .iter()
            .map(|&(f, mu)| Self::on_surface(f, mu))
            .reduce(|a, b| Self { force: a.force + b.force, friction_limit: a.friction_limit + b.friction_limit })
            .unwrap_or_default()
    }

    /// The load of contact force `f` (world, N) on a surface of friction coefficient `mu`.
    fn on_surface(f: [f64; 3], mu: f64) -> Self {
        Self { force: f[1], friction_limit: mu * (f[0] * f[0] + f[2] * f[2]).sqrt() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_fingers_load_adds_its_parts_each_with_its_own_friction() {
        let (claw, pad) = ([3.0, 10.0, 4.0], [0.0, -2.0, 1.0]);
        let load = FingerLoad::from_parts(&[(claw, CLAW_FRICTION), (pad, FINGER_FRICTION)]);
        assert_eq!(load.force, 8.0);
        assert_eq!(load.friction_limit, 1.0 * 5.0 + 2.0 * 1.0);
        // one part with the pads' friction is the merged finger
        assert_eq!(FingerLoad::from_parts(&[(claw, FINGER_FRICTION)]), FingerLoad::from_contact_force(claw));
        assert_eq!(FingerLoad::from_parts(&[]), FingerLoad::default());
    }

    #[test]
    fn friction_above_the_driving_force_holds_a_finger_and_below_it_slows_it() {
        let run = |limit: f64| {
            let mut f = Fingers::open();
            for _ in 0..4 {
                f.advance_loaded(1.0, [FingerLoad { force: 0.0, friction_limit: limit }; 2]);
            }
            f.q[0]
        };
        // at the open limit the servo (400 N) and the limit spring (400 N, the finger rests 0.2 mm in) both drive it
        let (free, slowed, held) = (run(0.0), run(200.0), run(1000.0));
        assert_eq!(held, Fingers::open().q[0], "1000 N of friction against an 800 N drive: the finger sticks");
        assert!(slowed > held && slowed < free, "200 N of friction: {slowed} between {held} and {free}");
        // a load along the slide adds to the servo's force
        let mut pushed = Fingers::open();
        for _ in 0..4 {
            pushed.advance_loaded(1.0, [FingerLoad { force: 400.0, friction_limit: 0.0 }; 2]);
        }
        assert!(pushed.q[0] > free, "{} > {free}", pushed.q[0]);
    }

    #[test]
    fn fingers_match_mujoco_timing() {
        // docs/reference/metaworld.md, Robot table: from open, a4 = +1: q_r ≈ 0.0042 after 4 steps, ≈ 0.0147 after 8, settles ≈ 0.0402.
        let mut f = Fingers::open();
        let mut q = vec![];
        for _ in 0..40 {
            f.advance(1.0);
            q.push(f.q[0]);
        }
        println!("q_r after 4/8/12/16 steps: {:.4} {:.4} {:.4} {:.4}", q[3], q[7], q[11], q[15]);
        assert!((q[3] - 0.0042).abs() < 0.001, "{:?}", &q[..16]);
        assert!((q[7] - 0.0147).abs() < 0.002, "{}", q[7]);
        assert!((q[39] - 0.0402).abs() < 0.0003, "{}", q[39]);
        assert!((f.opening() - 0.296).abs() < 0.002, "{}", f.opening());
        assert!((Fingers::closed().opening() - f.opening()).abs() < 1e-3);
        for _ in 0..40 {
            f.advance(-1.0);
        }
        assert!(f.q[0].abs() < 0.0005 && f.q[1].abs() < 0.0005);
        assert_eq!(f.opening(), 1.0);
        // Bang-bang efforts never push a finger more than 1 mm past its range (MuJoCo: 0.7 mm).
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            f.advance(if (k / 7) % 2 == 0 { 1.0 } else { -1.0 });
            for i in 0..2 {
                let [lo, hi] = FINGER_RANGE[i];
                worst = worst.max(lo - f.q[i]).max(f.q[i] - hi);
            }
        }
        assert!(worst < 0.001, "overshoot {worst}");
    }
}
