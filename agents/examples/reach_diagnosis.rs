//! Why a learned reach policy does or does not succeed: where its hand ends, how close it gets, what it
//! touches on the way, and how the reach reward's slope looks near the target (issue 23; the output is
//! in docs/data/pilot/reach/diagnosis/).
//!
//! `cargo run --release -p rapierworld-agents --example reach_diagnosis -- CHECKPOINT [episodes]`
//! `cargo run --release -p rapierworld-agents --example reach_diagnosis -- --slopes`
//!
//! Per episode (deterministic actions; start seeds 1 000 000 + k as in training evaluations, then as
//! many fresh starts from seeds 2 000 000 + k): success at any step, first success step, closest and
//! final distance ‖hand − r‖, the final offset hand − r (cm), the hand's final speed, and the steps
//! in contact with static geometry (table, frame, case) and with the moving object. An episode ends where the
//! env ends it: at the horizon, and in module version v3 also at the first success (so "final" is there).
use rapierworld_agents::load_policy;
use rapierworld_env::{nominal_start_hand, Env, EnvConfig, Module, ModuleVersion, PhysicsConfig, Task};
use rapierworld_env::{reach_point, ModuleConstants, ModuleRewards};

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Reach reward and its slope (per cm, toward the target) at distances near the target, for the
/// task's central task vector, in module version `version`.
fn slopes(version: ModuleVersion) {
    println!("module version {}", version.name());
    println!("task          margin_m  R(d) at d = 0, 1, 2, 3, 5, 10 cm  |  dR/d(-d) per cm at 1, 3, 6, 10 cm");
    for task in Task::ALL {
        let (lo, hi) = task.task_vector_box();
        let v = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
        let obj = task.object_point(v, task.initial_slide());
        let k = ModuleConstants::new(task, version, nominal_start_hand(task), obj);
        let r = reach_point(task, version, obj);
        let at = |d: f64| ModuleRewards::compute(task, &k, [r[0], r[1], r[2] + d], obj, task.initial_slide()).reach_reward;
        let values: Vec<String> = [0.0, 0.01, 0.02, 0.03, 0.05, 0.10].iter().map(|&d| format!("{:.3}", at(d))).collect();
        // Central differences away from the success radius (where a bonus would be a step).
        let slope: Vec<String> = [0.01, 0.03, 0.06, 0.10]
            .iter()
            .map(|&d| {
                let h = 1e-4;
                format!("{:.4}", (at(d - h) - at(d + h)) / (2.0 * h) * 0.01)
            })
            .collect();
        println!("{:13} {:.3}     {}  |  {}", task.name(), k.reach_margin, values.join(" "), slope.join(" "));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--slopes") {
        ModuleVersion::ALL.into_iter().for_each(slopes);
        return;
    }
    let path = std::path::Path::new(args.get(1).expect("usage: reach_diagnosis CHECKPOINT [episodes] | --slopes"));
    let episodes: u64 = args.get(2).map_or(20, |e| e.parse().expect("episodes: a number"));
    let (mut policy, header) = load_policy(path, 0).expect("a policy or agent checkpoint");
    // the finger model the networks trained on (a header without one: the kinematic model)
    let physics = PhysicsConfig::with_fingers(header.finger_model().expect("a known finger model"));
    let version = header.module_version().expect("a known module version");
    let config = EnvConfig::new(&header.task).unwrap().module(Some(Module::Reach)).module_version(version);
    let mut env = config.physics(physics).build().unwrap();
    let horizon = env.horizon();
    println!("checkpoint {} (task {}, module reach), {episodes} episodes per start set", path.display(), header.task);
    println!(
        "starts  seed     success first  min_cm  final_cm  final hand-r (cm)        speed_cm/s  static  object  first_contact"
    );
    for (label, base) in [("eval", 1_000_000u64), ("fresh", 2_000_000)] {
        let (mut successes, mut finals, mut mins, mut statics) = (0, vec![], vec![], 0u64);
        for e in 0..episodes {
            let mut obs = env.reset(Some(base + e)).unwrap();
            let (mut first, mut min_d, mut n_static, mut n_object, mut first_contact) = (None, f64::MAX, 0, 0, None);
            let (mut last_off, mut last_speed) = ([0.0; 3], 0.0);
            for t in 1..=horizon {
                let action = policy.act(&obs, true);
                let step = env.step(&action).unwrap();
                let scene = env.scene().unwrap();
                let hand = scene.hand_pos();
                let obj = [step.obs[4] as f64, step.obs[5] as f64, step.obs[6] as f64];
                let r = reach_point(env.config().task, version, obj);
                let d = dist(hand, r);
                min_d = min_d.min(d);
                if step.info.reach_success > 0.0 && first.is_none() {
                    first = Some(t);
                }
                let c = scene.gripper_contacts();
                n_static += u32::from(c.static_geometry);
                n_object += u32::from(c.object);
                if (c.static_geometry || c.object) && first_contact.is_none() {
                    first_contact = Some(t);
                }
                last_off = [hand[0] - r[0], hand[1] - r[1], hand[2] - r[2]];
                let v = scene.hand_vel();
                last_speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                obs = step.obs;
                if step.terminated || step.truncated {
                    break;
                }
            }
            let fin = (last_off[0].powi(2) + last_off[1].powi(2) + last_off[2].powi(2)).sqrt();
            successes += u32::from(first.is_some());
            finals.push(fin);
            mins.push(min_d);
            statics += u64::from(n_static > 0);
            let show = |x: Option<u32>| x.map_or("-".to_string(), |t| t.to_string());
            println!(
                "{label:6}  {:7}  {:7} {:5}  {:6.2}  {:8.2}  ({:+6.2}, {:+6.2}, {:+6.2})  {:10.2}  {:6}  {:6}  {}",
                base + e,
                first.is_some(),
                show(first),
                100.0 * min_d,
                100.0 * fin,
                100.0 * last_off[0],
                100.0 * last_off[1],
                100.0 * last_off[2],
                100.0 * last_speed,
                n_static,
                n_object,
                show(first_contact)
            );
        }
        finals.sort_by(f64::total_cmp);
        mins.sort_by(f64::total_cmp);
        let q = |v: &[f64], p: f64| 100.0 * v[((v.len() - 1) as f64 * p).round() as usize];
        println!(
            "{label}: success {successes}/{episodes}; final distance (cm) min {:.2} median {:.2} max {:.2}; closest (cm) median {:.2}; episodes touching static geometry {statics}/{episodes}",
            q(&finals, 0.0),
            q(&finals, 0.5),
            q(&finals, 1.0),
            q(&mins, 0.5)
        );
    }
}
