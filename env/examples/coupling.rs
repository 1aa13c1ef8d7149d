//! Measures the hand coupling in free air: rest sag below the mocap target and steady lag at full
//! speed (0.8 m/s) along +x and +z.
//! `cargo run --release -p rapierworld-env --example coupling`
use rapierworld_env::{Env, EnvConfig, Task};

fn main() {
    let mut env = EnvConfig::for_task(Task::DrawerOpen).build().expect("config");
    env.reset(Some(0)).expect("reset");
    for _ in 0..40 {
        env.step(&[0.0, 0.0, 0.0, -1.0]).expect("step");
    }
    let s = env.scene().expect("scene");
    println!("rest sag below target: {:.2} mm", (s.mocap[2] - s.hand_pos()[2]) * 1e3);
    for (axis, name) in [(0usize, "+x"), (2, "+z")] {
        env.reset(Some(0)).expect("reset");
        let mut a = [0.0f32, 0.0, 0.0, -1.0];
        a[axis] = 1.0;
        for _ in 0..25 {
            env.step(&a).expect("step");
        }
        let s = env.scene().expect("scene");
        let lag = s.mocap[axis] - s.hand_pos()[axis];
        let sag = if axis == 2 { rapierworld_env::HAND_SAG } else { 0.0 };
        println!("steady lag at 0.8 m/s along {name}: {:.1} cm", (lag - sag) * 100.0);
    }
}
