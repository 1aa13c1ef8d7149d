//! The scene's geometry and the articulations' mass facts, as named tables (m, kg): the table, the
//! drawer and window models, the gripper. Collision boxes are fits of Meta-World's collision geoms
//! (docs/reference/metaworld.md, Scene, Robot and Tasks, which give each one's Meta-World source); docs/design/physics.md
//! says where the fit departs from the meshes. `crate::scene` builds the rapier world from these.

/// A box collider: centre and half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    pub centre: [f64; 3],
    pub half: [f64; 3],
}

const fn cuboid(centre: [f64; 3], half: [f64; 3]) -> Cuboid {
    Cuboid { centre, half }
}

/// A capsule collider along one axis: centre, half length of its segment and radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    pub axis: usize,
    pub centre: [f64; 3],
    pub half_length: f64,
    pub radius: f64,
}

const fn capsule(axis: usize, centre: [f64; 3], half_length: f64, radius: f64) -> Capsule {
    Capsule { axis, centre, half_length, radius }
}

/// A cylinder collider along y: centre, half height and radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    pub centre: [f64; 3],
    pub half_height: f64,
    pub radius: f64,
}

/// The table top (top face at z = 0) and its four retaining walls, 0.12 high: front, back, right, left.
pub const TABLE: [Cuboid; 5] = [
    cuboid([0.0, 0.6, -0.46], [0.7, 0.4, 0.46]),
    cuboid([0.0, 0.21, 0.06], [0.7, 0.01, 0.06]),
    cuboid([0.0, 0.99, 0.06], [0.7, 0.01, 0.06]),
    cuboid([0.69, 0.6, 0.06], [0.01, 0.38, 0.06]),
    cuboid([-0.69, 0.6, 0.06], [0.01, 0.38, 0.06]),
];

/// The drawer's static case, relative to the task vector P: left and right walls, back wall, floor, lid.
pub const DRAWER_CASE: [Cuboid; 5] = [
    cuboid([-0.11, 0.0, 0.084], [0.008, 0.1, 0.084]),
    cuboid([0.11, 0.0, 0.084], [0.008, 0.1, 0.084]),
    cuboid([0.0, 0.092, 0.076], [0.102, 0.008, 0.076]),
    cuboid([0.0, -0.008, 0.014], [0.102, 0.092, 0.014]),
    cuboid([0.0, 0.0, 0.16], [0.102, 0.1, 0.008]),
];

/// The drawer's sliding box, relative to its rest origin P: front, back, right and left sides, bottom.
pub const DRAWER_BOX: [Cuboid; 5] = [
    cuboid([0.0, -0.092, 0.098], [0.1, 0.008, 0.052]),
    cuboid([0.0, 0.072, 0.098], [0.1, 0.008, 0.052]),
    cuboid([0.092, -0.01, 0.098], [0.008, 0.074, 0.052]),
    cuboid([-0.092, -0.01, 0.098], [0.008, 0.074, 0.052]),
    cuboid([0.0, -0.01, 0.038], [0.1, 0.09, 0.008]),
];

/// The drawer's handle, on the sliding box: two posts from the front (along y, at x = ∓0.05) and the bar across
/// them (along x).
pub const DRAWER_HANDLE: [Capsule; 3] = [
    capsule(1, [-0.05, -0.13, 0.09], 0.03, 0.009),
    capsule(1, [0.05, -0.13, 0.09], 0.03, 0.009),
    capsule(0, [0.0, -0.16, 0.09], 0.05, 0.009),
];

/// The window's static parts, relative to the task vector W. The frame: left and right jambs, base, bottom and
/// top rails; the fixed pane: top and bottom rails, glass, middle bar, right and left stiles.
pub const WINDOW_FRAME: [Cuboid; 11] = [
    cuboid([-0.216, 0.0, 0.0], [0.015, 0.03, 0.181]),
    cuboid([0.216, 0.0, 0.0], [0.015, 0.03, 0.181]),
    cuboid([0.0, 0.0, -0.192], [0.25, 0.06, 0.01]),
    cuboid([0.0, 0.0, -0.166], [0.201, 0.03, 0.015]),
    cuboid([0.0, 0.0, 0.166], [0.201, 0.03, 0.015]),
    cuboid([0.1, 0.013, 0.14], [0.08, 0.012, 0.01]),
    cuboid([0.1, 0.013, -0.14], [0.08, 0.012, 0.01]),
    cuboid([0.1, 0.008, 0.0], [0.08, 0.001, 0.13]),
    cuboid([0.1, 0.004, 0.0], [0.08, 0.003, 0.005]),
    cuboid([0.19, 0.013, 0.0], [0.01, 0.012, 0.15]),
    cuboid([0.01, 0.013, 0.0], [0.01, 0.012, 0.15]),
];

/// The window's handle on the sliding pane, relative to its rest origin W: at z = ∓0.045 a short cylinder (the
/// mount) and a post toward the robot (along y), then the bar joining the posts (along z).
pub const WINDOW_HANDLE_MOUNTS: [Cylinder; 2] = [
    Cylinder { centre: [-0.014, -0.028, -0.045], half_height: 0.003, radius: 0.012 },
    Cylinder { centre: [-0.014, -0.028, 0.045], half_height: 0.003, radius: 0.012 },
];
pub const WINDOW_HANDLE: [Capsule; 3] = [
    capsule(1, [-0.014, -0.06, -0.045], 0.035, 0.008),
    capsule(1, [-0.014, -0.06, 0.045], 0.035, 0.008),
    capsule(2, [-0.014, -0.095, 0.0], 0.045, 0.008),
];

/// The sliding pane, relative to W: right stile (carrying the handle), left stile, top and bottom rails, glass,
/// middle bar.
pub const WINDOW_PANE: [Cuboid; 6] = [
    cuboid([-0.014, -0.013, 0.0], [0.014, 0.012, 0.15]),
    cuboid([-0.19, -0.013, 0.0], [0.01, 0.012, 0.15]),
    cuboid([-0.104, -0.013, 0.14], [0.076, 0.012, 0.01]),
    cuboid([-0.104, -0.013, -0.14], [0.076, 0.012, 0.01]),
    cuboid([-0.104, -0.018, 0.0], [0.076, 0.001, 0.13]),
    cuboid([-0.104, -0.022, 0.0], [0.076, 0.003, 0.005]),
];

/// A sliding part's dynamics: moving mass plus the slide's armature (kg) and the slide's damping (N·s/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideDynamics {
    pub mass: f64,
    pub damping: f64,
}

/// The drawer: 0.38 kg + 0.001 armature, damping 2 (docs/reference/metaworld.md, Tasks).
pub const DRAWER_SLIDE: SlideDynamics = SlideDynamics { mass: 0.381, damping: 2.0 };
/// The window pane: 0.6378 kg + 0.001 armature, damping 2 (docs/reference/metaworld.md, Tasks).
pub const WINDOW_SLIDE: SlideDynamics = SlideDynamics { mass: 0.6388, damping: 2.0 };

/// The gripper base, on the hand body: a box fit of the "eGripperBase" hull.
pub const GRIPPER_BASE: Cuboid = cuboid([-0.003, 0.0, 0.066], [0.027, 0.052, 0.027]);
/// Each finger (claw and pad merged into one box): half extents, and its y offset from the hand at q = 0 (the right
/// finger at −, the left at +).
pub const FINGER_HALF: [f64; 3] = [0.015, 0.0045, 0.045];
pub const FINGER_OFFSET_Y: f64 = 0.0485;
/// The claw-and-pad finger models (`FingerModel::KinematicClaws`, `CompliantClaws`) split each finger into Meta-World's
/// two boxes (docs/reference/metaworld.md, Robot): the claw, outer, and its pad 3 mm inward, each 3 mm half thick
/// across the slide and as long and wide as the merged finger, so together they fill the merged box. Half thickness
/// of each part, and each part's centre across the slide from the merged finger's (+ = outward: the claw; the pad
/// at −).
pub const FINGER_PART_HALF_Y: f64 = 0.003;
pub const CLAW_SHIFT: f64 = 0.0015;
