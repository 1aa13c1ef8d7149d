//! The rapier world of one episode: table, gripper on a compliant mocap coupling, and the drawer or
//! window with its sliding part (the fingers are `crate::fingers`'). All Meta-World numbers come from
//! docs/reference/metaworld.md, which gives each one's Meta-World source; docs/design/physics.md explains the model
//! and every deviation from MuJoCo.

use rapier3d::prelude::*;

use crate::config::{FingerModel, PhysicsConfig, ENV_DT};
use crate::fingers::{FingerLoad, Fingers, CLAW_FRICTION, FINGER_FRICTION};
use crate::geometry;

/// Hand coupling: natural frequency ω (rad/s) of the hand following its mocap target. Chosen so that
/// the hand lags 3.1 cm at full speed (measured, example `coupling`; MuJoCo: 3.2-4.1 cm) and hangs 4.5 mm below the target at rest
/// (MuJoCo: 4-5 mm); docs/reference/metaworld.md, Action.
pub const HAND_OMEGA: f64 = 46.7;
/// Hand coupling damping ratio ζ (MuJoCo fits: 0.75-1.2).
pub const HAND_ZETA: f64 = 1.0;
/// Mass of the dynamic hand body, kg. With ω this gives a coupling stiffness of about 10.9 kN/m, so
/// the hand can press about 1 kN against a limit with the target 10 cm away (MuJoCo: about 800 N).
pub const HAND_MASS: f64 = 5.0;
/// Coupling stiffness k = M ω² (N/m) and damping c = 2 ζ ω M (N·s/m).
pub const HAND_STIFFNESS: f64 = HAND_MASS * HAND_OMEGA * HAND_OMEGA;
pub const HAND_DAMPING: f64 = 2.0 * HAND_ZETA * HAND_OMEGA * HAND_MASS;
/// Static sag of the hand below its target under gravity, g / ω² (m).
pub const HAND_SAG: f64 = 9.81 / (HAND_OMEGA * HAND_OMEGA);
/// `FingerModel::Compliant`'s gripper base: pressed by a contact force F (N, the normal force on it over the last
/// step), it yields by F / `BASE_STIFFNESS` (m) into the hand, so the hand gets that much further. Pressed into the
/// window by a mocap target 26 cm ahead, MuJoCo's gripper base sinks 1.51 cm into the pane (a contact distance of
/// −0.0151, measured; docs/studies/fidelity.md, "Tracing the window-open gap"); the same lead pulls this hand with
/// HAND_STIFFNESS · 0.26 m = 2.83 kN, which gives 1.5 cm at 1.88·10⁵ N/m. Under the newtons of a light touch the base
/// moves by micrometres.
pub const BASE_STIFFNESS: f64 = 1.88e5;
/// The fraction of the way from the base's offset to F / k that it moves in one env step: the force is the last
/// step's (the base is placed outside rapier's solve, as the fingers are), and moving half way per step damps the
/// loop (the hand advances as the base yields, which eases the force: a contraction by HAND_STIFFNESS /
/// BASE_STIFFNESS = 0.06 per step).
pub const BASE_RESPONSE: f64 = 0.5;
/// The most the base yields (m): beyond 3 cm a contact is not a soft contact's sink any more.
pub const BASE_MAX_YIELD: f64 = 0.03;

/// Drawer slide range (docs/reference/metaworld.md, Tasks) and window slide range (docs/reference/metaworld.md, Tasks).
pub const DRAWER_RANGE: [f64; 2] = [-0.16, 0.0];
pub const WINDOW_RANGE: [f64; 2] = [0.0, 0.2];
/// Compliant slide limits: beyond its range the slide is pushed back by a spring-damper
/// (N/m, N·s/m), like MuJoCo's soft limits. MuJoCo's drawer limit lets the scripted drawer-open pull
/// reach q_d = -0.2026 (≈ 800 N over 4.3 cm); drawer-open success needs q_d ≤ -0.16, i.e. the drawer
/// at or past its limit (docs/reference/metaworld.md, Quirks kept or not). The window is stopped by contacts 1 mm past its limits in
/// MuJoCo (measured 0.2035 / -0.0037), hence a stiffer spring.
pub const DRAWER_LIMIT_SPRING: (f64, f64) = (30_000.0, 200.0);
pub const WINDOW_LIMIT_SPRING: (f64, f64) = (300_000.0, 600.0);
/// Rigid stops this far (m) beyond the compliant limits, which bound the slide whatever the force.
pub const HARD_STOP_MARGIN: f64 = 0.06;
/// Stiffness of the rigid stops' constraint (Hz).
const HARD_STOP_HZ: f64 = 1000.0;
/// Contact softness (natural frequency Hz, damping ratio). rapier scales contact stiffness with the
/// bodies' masses; its 30 Hz default lets the 5 kg hand push a finger through the 0.38 kg drawer's
/// handle under the ≈1 kN pull (measured: the finger reached the bar's axis), 300 Hz holds it (docs/design/physics.md).
pub const CONTACT_SOFTNESS: (f64, f64) = (300.0, 1.0);

const GROUP_STATIC: Group = Group::GROUP_1;
const GROUP_GRIPPER: Group = Group::GROUP_2;
const GROUP_OBJECT: Group = Group::GROUP_3;

/// The articulated object of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Articulation {
    /// Drawer body at P; the drawer slides along world y.
    Drawer { p: [f64; 3] },
    /// Window body at W; the pane slides along world x.
    Window { w: [f64; 3] },
}

impl Articulation {
    fn slide_axis(&self) -> usize {
        match self {
            Articulation::Drawer { .. } => 1,
            Articulation::Window { .. } => 0,
        }
    }
    /// The nominal slide range (m).
    pub fn range(&self) -> [f64; 2] {
        match self {
            Articulation::Drawer { .. } => DRAWER_RANGE,
            Articulation::Window { .. } => WINDOW_RANGE,
        }
    }
    fn limit_spring(&self) -> (f64, f64) {
        match self {
            Articulation::Drawer { .. } => DRAWER_LIMIT_SPRING,
            Articulation::Window { .. } => WINDOW_LIMIT_SPRING,
        }
    }
    fn joint_axis(&self) -> JointAxis {
        if self.slide_axis() == 0 {
            JointAxis::LinX
        } else {
            JointAxis::LinY
        }
    }
}

/// The physics state of one episode.
pub struct Scene {
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    gravity: Vector,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    hand: RigidBodyHandle,
    base_collider: ColliderHandle,
    /// How far the gripper base has yielded from its place on the hand (m, world frame; `FingerModel::Compliant`).
    base_yield: [f64; 3],
    coupling: ImpulseJointHandle,
    /// Each finger's collider: the merged finger, or its claw where the model splits claw and pad.
    finger_colliders: [ColliderHandle; 2],
    /// Each finger's pad, where the model splits claw and pad (`FingerModel::split_claws`).
    pad_colliders: Option<[ColliderHandle; 2]>,
    finger_model: FingerModel,
    object: RigidBodyHandle,
    object_joint: ImpulseJointHandle,
    object_rest: [f64; 3],
    articulation: Articulation,
    /// Mocap target position (m), clipped to the mocap box.
    pub mocap: [f64; 3],
    pub fingers: Fingers,
}

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0] as Real, a[1] as Real, a[2] as Real)
}

/// A box collider of `b`, its centre offset by `origin`.
fn cuboid(b: geometry::Cuboid, origin: [f64; 3]) -> ColliderBuilder {
    let c = [origin[0] + b.centre[0], origin[1] + b.centre[1], origin[2] + b.centre[2]];
    ColliderBuilder::cuboid(b.half[0] as Real, b.half[1] as Real, b.half[2] as Real).translation(v3(c))
}

fn capsule(c: &geometry::Capsule) -> ColliderBuilder {
    let (h, r) = (c.half_length as Real, c.radius as Real);
    let b = match c.axis {
        0 => ColliderBuilder::capsule_x(h, r),
        1 => ColliderBuilder::capsule_y(h, r),
        _ => ColliderBuilder::capsule_z(h, r),
    };
    b.translation(v3(c.centre))
}

/// Offset of a finger collider from the hand origin: the merged finger's centre, moved `outward` across the slide
/// (away from the other finger) for a claw (`geometry::CLAW_SHIFT`) or a pad (its negative).
fn finger_pose(i: usize, q: f64, outward: f64) -> Pose {
    let y = if i == 0 { -geometry::FINGER_OFFSET_Y - outward + q } else { geometry::FINGER_OFFSET_Y + outward + q };
    Pose::from_translation(v3([0.0, y, 0.0]))
}

/// The finger colliders of a model: per finger, its half extents, its centre's shift outward across the slide
/// (`finger_pose`) and its friction; the merged finger, or its claw then its pad.
fn finger_parts(model: FingerModel) -> Vec<([f64; 3], f64, f64)> {
    let [hx, hy, hz] = geometry::FINGER_HALF;
    if model.split_claws() {
        let half = [hx, geometry::FINGER_PART_HALF_Y, hz];
        vec![(half, geometry::CLAW_SHIFT, CLAW_FRICTION), (half, -geometry::CLAW_SHIFT, FINGER_FRICTION)]
    } else {
        vec![([hx, hy, hz], 0.0, FINGER_FRICTION)]
    }
}

impl Scene {
    /// Builds the scene with the hand at rest at `hand` (m), its mocap target `HAND_SAG` above it,
    /// the fingers in state `fingers`, and the articulation's slide at `q0`.
    pub fn new(articulation: Articulation, q0: f64, hand: [f64; 3], fingers: Fingers, physics: PhysicsConfig) -> Self {
        let params = IntegrationParameters {
            dt: ENV_DT as Real,
            num_solver_iterations: physics.substeps,
            length_unit: 0.1,
            contact_softness: SpringCoefficients::new(CONTACT_SOFTNESS.0 as Real, CONTACT_SOFTNESS.1 as Real),
            static_contact_softness: SpringCoefficients::new(2.0 * CONTACT_SOFTNESS.0 as Real, CONTACT_SOFTNESS.1 as Real),
            ..IntegrationParameters::default()
        };
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut joints = ImpulseJointSet::new();

        let static_groups = InteractionGroups::new(GROUP_STATIC, GROUP_GRIPPER, InteractionTestMode::And);
        let gripper_groups = InteractionGroups::new(GROUP_GRIPPER, GROUP_STATIC | GROUP_OBJECT, InteractionTestMode::And);
        let object_groups = InteractionGroups::new(GROUP_OBJECT, GROUP_GRIPPER, InteractionTestMode::And);
        let static_mat = |b: ColliderBuilder| {
            b.collision_groups(static_groups).friction(1.0).friction_combine_rule(CoefficientCombineRule::Max)
        };

        // Table top and retaining walls (docs/reference/metaworld.md, Scene).
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        for b in geometry::TABLE {
            colliders.insert_with_parent(static_mat(cuboid(b, [0.0; 3])), ground, &mut bodies);
        }

        // Articulated object: static part on the ground body, moving part on its own body (docs/reference/metaworld.md, Tasks).
        let (origin, statics, moving): ([f64; 3], &[geometry::Cuboid], Vec<ColliderBuilder>) = match articulation {
            Articulation::Drawer { p } => {
                let mut parts: Vec<ColliderBuilder> = geometry::DRAWER_BOX.iter().map(|&b| cuboid(b, [0.0; 3])).collect();
                parts.extend(geometry::DRAWER_HANDLE.iter().map(capsule));
                (p, &geometry::DRAWER_CASE, parts)
            }
            Articulation::Window { w } => {
                let mut parts: Vec<ColliderBuilder> = Vec::new();
                for (mount, post) in geometry::WINDOW_HANDLE_MOUNTS.iter().zip(&geometry::WINDOW_HANDLE) {
                    parts.push(
                        ColliderBuilder::cylinder(mount.half_height as Real, mount.radius as Real).translation(v3(mount.centre)),
                    );
                    parts.push(capsule(post));
                }
                parts.push(capsule(&geometry::WINDOW_HANDLE[2]));
                parts.extend(geometry::WINDOW_PANE.iter().map(|&b| cuboid(b, [0.0; 3])));
                (w, &geometry::WINDOW_FRAME, parts)
            }
        };
        for &b in statics {
            colliders.insert_with_parent(static_mat(cuboid(b, origin)), ground, &mut bodies);
        }
        let axis = articulation.slide_axis();
        let geometry::SlideDynamics { mass, damping } = match articulation {
            Articulation::Drawer { .. } => geometry::DRAWER_SLIDE,
            Articulation::Window { .. } => geometry::WINDOW_SLIDE,
        };
        let mut start = origin;
        start[axis] += q0;
        let object = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(v3(start))
                .enabled_translations(axis == 0, axis == 1, false)
                .lock_rotations()
                .linear_damping((damping / mass) as Real)
                .additional_mass(mass as Real)
                .can_sleep(false),
        );
        for part in moving {
            let part = part
                .density(0.0)
                .collision_groups(object_groups)
                .friction(1.0)
                .friction_combine_rule(CoefficientCombineRule::Max);
            colliders.insert_with_parent(part, object, &mut bodies);
        }
        let joint_axis = articulation.joint_axis();
        let range = articulation.range();
        let limit = GenericJointBuilder::new(JointAxesMask::empty())
            .local_anchor1(v3(origin))
            .local_anchor2(Vector::ZERO)
            .limits(joint_axis, [(range[0] - HARD_STOP_MARGIN) as Real, (range[1] + HARD_STOP_MARGIN) as Real])
            .softness(SpringCoefficients::new(HARD_STOP_HZ as Real, 1.0))
            .build();
        let object_joint = joints.insert(ground, object, limit, true);

        // Gripper: one dynamic hand body carrying the base and the two fingers (docs/reference/metaworld.md, Robot).
        let hand_body = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(v3(hand))
                .lock_rotations()
                .additional_mass(HAND_MASS as Real)
                .can_sleep(false),
        );
        let gripper = |b: ColliderBuilder, friction: Real| {
            b.density(0.0).collision_groups(gripper_groups).friction(friction).friction_combine_rule(CoefficientCombineRule::Max)
        };
        let base_collider =
            colliders.insert_with_parent(gripper(cuboid(geometry::GRIPPER_BASE, [0.0; 3]), 1.0), hand_body, &mut bodies);
        // per part (the merged finger, or claw then pad), both fingers' colliders
        let parts: Vec<[ColliderHandle; 2]> = finger_parts(physics.fingers)
            .into_iter()
            .map(|([hx, hy, hz], outward, friction)| {
                [0, 1].map(|i| {
                    let b = ColliderBuilder::cuboid(hx as Real, hy as Real, hz as Real).position(finger_pose(
                        i,
                        fingers.q[i],
                        outward,
                    ));
                    colliders.insert_with_parent(gripper(b, friction as Real), hand_body, &mut bodies)
                })
            })
            .collect();
        let (finger_colliders, pad_colliders) = (parts[0], parts.get(1).copied());
        // Compliant coupling hand <- mocap target: three linear force-based PD motors on a free joint.
        let (k, c) = (HAND_STIFFNESS, HAND_DAMPING);
        let mocap = [hand[0], hand[1], hand[2] + HAND_SAG];
        let mut coupling = GenericJointBuilder::new(JointAxesMask::empty());
        for (i, ax) in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ].into_iter().enumerate() {
            coupling =
                coupling.motor_model(ax, MotorModel::ForceBased).motor_position(ax, mocap[i] as Real, k as Real, c as Real);
        }
        let coupling = joints.insert(ground, hand_body, coupling.build(), true);

        Self {
            pipeline: PhysicsPipeline::new(),
            params,
            gravity: Vector::new(0.0, 0.0, -9.81),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::default(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            joints,
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            hand: hand_body,
            base_collider,
            base_yield: [0.0; 3],
            coupling,
            finger_colliders,
            pad_colliders,
            finger_model: physics.fingers,
            object,
            object_joint,
            object_rest: origin,
            articulation,
            mocap,
            fingers,
        }
    }

    /// Advances one env step (0.0125 s) with the mocap target already moved and gripper effort `a4`.
    pub fn step(&mut self, a4: f64) {
        // the contacts of the last step (one step of delay: the fingers and the compliant base are placed outside
        // rapier's solve), in one pass over the contact pairs; the base's force costs no extra pass, and only the
        // compliant models use it
        let (loads, base) =
            if self.finger_model.contact_driven_fingers() { self.finger_loads() } else { ([FingerLoad::default(); 2], [0.0; 3]) };
        self.fingers.advance_loaded(a4, loads);
        let claw_shift = if self.pad_colliders.is_some() { geometry::CLAW_SHIFT } else { 0.0 };
        for i in 0..2 {
            let q = self.fingers.q[i];
            if let Some(c) = self.colliders.get_mut(self.finger_colliders[i]) {
                c.set_position_wrt_parent(finger_pose(i, q, claw_shift));
            }
            if let Some(c) = self.pad_colliders.and_then(|pads| self.colliders.get_mut(pads[i])) {
                c.set_position_wrt_parent(finger_pose(i, q, -geometry::CLAW_SHIFT));
            }
        }
        if self.finger_model.compliant_base() {
            self.yield_base(base);
        }
        let (k, c) = (HAND_STIFFNESS as Real, HAND_DAMPING as Real);
        if let Some(j) = self.joints.get_mut(self.coupling, true) {
            for (i, ax) in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ].into_iter().enumerate() {
                j.data.set_motor_position(ax, self.mocap[i] as Real, k, c);
            }
        }
        // Compliant limit: a spring toward the violated end of the range, switched per env step.
        let q = self.slide();
        let [lo, hi] = self.articulation.range();
        let axis = self.articulation.joint_axis();
        if let Some(j) = self.joints.get_mut(self.object_joint, true) {
            let end = if q < lo {
                Some(lo)
            } else if q > hi {
                Some(hi)
            } else {
                None
            };
            match end {
                Some(end) => {
                    let (k, c) = self.articulation.limit_spring();
                    j.data.set_motor_model(axis, MotorModel::ForceBased);
                    j.data.set_motor_position(axis, end as Real, k as Real, c as Real);
                }
                None => j.data.motor_axes.remove(axis.into()),
            }
        }
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// How far the gripper base has yielded from its place on the hand (m, world frame, away from what presses it):
    /// zero where the base is rigid (every model but `FingerModel::Compliant`).
    pub fn base_offset(&self) -> [f64; 3] {
        self.base_yield
    }

    /// World position of the hand body (obs 0-2), m.
    pub fn hand_pos(&self) -> [f64; 3] {
        let t = self.bodies[self.hand].translation();
        [t.x as f64, t.y as f64, t.z as f64]
    }

    /// Hand velocity, m/s.
    pub fn hand_vel(&self) -> [f64; 3] {
        let v = self.bodies[self.hand].linvel();
        [v.x as f64, v.y as f64, v.z as f64]
    }

    /// Tool-centre point (the fingertips' midpoint) of the hand and fingers now: [`Fingers::tcp`].
    pub fn tcp(&self) -> [f64; 3] {
        self.fingers.tcp(self.hand_pos())
    }

    /// Slide joint position of the articulation (q_d or q_w), m.
    pub fn slide(&self) -> f64 {
        let axis = self.articulation.slide_axis();
        let t = self.bodies[self.object].translation();
        [t.x as f64, t.y as f64, t.z as f64][axis] - self.object_rest[axis]
    }

    /// Slide joint velocity, m/s.
    pub fn slide_vel(&self) -> f64 {
        let v = self.bodies[self.object].linvel();
        [v.x as f64, v.y as f64, v.z as f64][self.articulation.slide_axis()]
    }

    /// True when every dynamic quantity is finite and rapier did not quarantine anything in the last
    /// step (rapier disables a body whose state went non-finite and restores its last pose: the
    /// episode would go on silently with wrong physics).
    pub fn is_finite(&self) -> bool {
        if !self.pipeline.quarantine().is_empty() {
            return false;
        }
        let all = [self.hand_pos(), self.hand_vel(), self.base_offset()];
        all.iter().flatten().all(|x| x.is_finite())
            && self.slide().is_finite()
            && self.slide_vel().is_finite()
            && self.fingers.q.iter().chain(self.fingers.v.iter()).all(|x| x.is_finite())
    }

    /// Test hook: makes the hand's velocity NaN, as a solver blow-up would.
    #[cfg(test)]
    pub(crate) fn corrupt_hand_velocity(&mut self) {
        self.bodies[self.hand].set_linvel(Vector::new(Real::NAN, 0.0, 0.0), true);
    }

    /// The articulation of this scene.
    pub fn articulation(&self) -> Articulation {
        self.articulation
    }

    /// What the gripper (base or fingers) is in contact with after the last step, by kind: the
    /// static geometry (table, walls, drawer case, window frame) and the moving object. For
    /// diagnosis: where a learned policy's hand gets stopped.
    pub fn gripper_contacts(&self) -> GripperContacts {
        let mut out = GripperContacts::default();
        for pair in self.narrow_phase.contact_pairs().filter(|p| p.has_any_active_contact()) {
            let kinds = [pair.collider1, pair.collider2].map(|h| self.collider_kind(h));
            if kinds.contains(&ColliderKind::Gripper) {
                out.static_geometry |= kinds.contains(&ColliderKind::Static);
                out.object |= kinds.contains(&ColliderKind::Object);
            }
        }
        out
    }

    /// The total contact force (world, N) on each finger over the last step: the normal impulses of its active
    /// contacts over the step's duration (rapier reports each contact's impulse on the pair's first collider
    /// along the normal from the first to the second, so the finger gets −n·impulse as first, +n·impulse as
    /// second). Friction impulses are left out: they act along the surfaces the finger touches, and the friction
    /// that resists the finger's own slide is [`FingerLoad`]'s.
    pub fn finger_contact_forces(&self) -> [[f64; 3]; 2] {
        let claws = self.contact_forces(self.finger_colliders);
        match self.pad_colliders {
            Some(pads) => {
                let pads = self.contact_forces(pads);
                [0, 1].map(|i| [0, 1, 2].map(|k| claws[i][k] + pads[i][k]))
            }
            None => claws,
        }
    }

    /// What each finger touched in the last step ([`FingerLoad`], each part with its own friction) and the normal
    /// contact force on the gripper base (world, N), in one pass over the contact pairs.
    fn finger_loads(&self) -> ([FingerLoad; 2], [f64; 3]) {
        let [c0, c1] = self.finger_colliders;
        match self.pad_colliders {
            None => {
                let [f0, f1, base] = self.contact_forces([c0, c1, self.base_collider]);
                ([f0, f1].map(FingerLoad::from_contact_force), base)
            }
            Some([p0, p1]) => {
                let [f0, f1, g0, g1, base] = self.contact_forces([c0, c1, p0, p1, self.base_collider]);
                let load = |claw, pad| FingerLoad::from_parts(&[(claw, CLAW_FRICTION), (pad, FINGER_FRICTION)]);
                ([load(f0, g0), load(f1, g1)], base)
            }
        }
    }

    /// The total normal contact force (world, N) on each of `colliders` over the last step, as
    /// [`Scene::finger_contact_forces`] computes it, in one pass over the contact pairs.
    fn contact_forces<const N: usize>(&self, colliders: [ColliderHandle; N]) -> [[f64; 3]; N] {
        let mut out = [[0.0; 3]; N];
        for pair in self.narrow_phase.contact_pairs().filter(|p| p.has_any_active_contact()) {
            for (i, &collider) in colliders.iter().enumerate() {
                let sign = match (pair.collider1 == collider, pair.collider2 == collider) {
                    (true, _) => -1.0,
                    (_, true) => 1.0,
                    _ => continue,
                };
                for m in pair.manifolds() {
                    let impulse: f64 = m.points.iter().map(|p| p.data.impulse as f64).sum();
                    let n = m.data.normal;
                    for (k, c) in [n.x, n.y, n.z].into_iter().enumerate() {
                        out[i][k] += sign * c as f64 * impulse / ENV_DT;
                    }
                }
            }
        }
        out
    }

    /// Moves the compliant gripper base `BASE_RESPONSE` of the way toward F / `BASE_STIFFNESS`, F = `force` the normal
    /// contact force on it over the last step, at most `BASE_MAX_YIELD` from its place on the hand. The base stays a collider
    /// of the hand body, so an impact is as inelastic as with the rigid base (a base on a light body of its own, tried
    /// first, made impacts elastic and flung the window pane at twice the hand's speed).
    fn yield_base(&mut self, force: [f64; 3]) {
        for (k, f) in force.iter().enumerate() {
            self.base_yield[k] += BASE_RESPONSE * (f / BASE_STIFFNESS - self.base_yield[k]);
        }
        let norm = self.base_yield.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > BASE_MAX_YIELD {
            self.base_yield = self.base_yield.map(|x| x * BASE_MAX_YIELD / norm);
        }
        let mut centre = geometry::GRIPPER_BASE.centre;
        for (c, y) in centre.iter_mut().zip(self.base_yield) {
            *c += y;
        }
        if let Some(c) = self.colliders.get_mut(self.base_collider) {
            c.set_position_wrt_parent(Pose::from_translation(v3(centre)));
        }
    }

    /// The smallest distance (m) between the gripper (base and fingers) and any other collider:
    /// 0 where they touch or overlap. Where the pull-lever module may start (its reset draws hand
    /// positions until the gripper is clear).
    pub fn gripper_clearance(&self) -> f64 {
        let mut clearance = f64::INFINITY;
        let (gripper, others): (Vec<_>, Vec<_>) =
            self.colliders.iter().partition(|(h, _)| self.collider_kind(*h) == ColliderKind::Gripper);
        for (_, g) in &gripper {
            for (_, o) in &others {
                // Every shape pair here (cuboid, capsule, cylinder) is supported by parry's
                // dispatcher; an unsupported one would count as touching.
                let d = rapier3d::parry::query::distance(g.position(), g.shape(), o.position(), o.shape())
                    .map_or(0.0, |d| d.distance as f64);
                clearance = clearance.min(d);
            }
        }
        clearance
    }

    fn collider_kind(&self, handle: ColliderHandle) -> ColliderKind {
        match self.colliders.get(handle).and_then(|c| c.parent()) {
            Some(p) if p == self.hand => ColliderKind::Gripper,
            Some(p) if p == self.object => ColliderKind::Object,
            _ => ColliderKind::Static,
        }
    }

    /// Iterates over every collider shape with its world pose (for rendering).
    pub fn colliders(&self) -> impl Iterator<Item = (&Collider, ColliderKind)> + '_ {
        self.colliders.iter().map(move |(h, c)| (c, self.collider_kind(h)))
    }
}

/// The gripper's contacts after a step ([`Scene::gripper_contacts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GripperContacts {
    /// Touches the table, a wall, the drawer case or the window frame.
    pub static_geometry: bool,
    /// Touches the drawer or the window pane.
    pub object: bool,
}

/// What a collider belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColliderKind {
    Static,
    Gripper,
    Object,
}
