//! Prints a scripted episode's trajectory (hand, mocap gap, slide) every few steps.
//! `cargo run --release -p rapierworld-env --example trace -- drawer-open [seed] [every]`
use rapierworld_env::{scripted_action, Env, EnvConfig};

fn main() {
    let mut args = std::env::args().skip(1);
    let task = args.next().unwrap_or_else(|| "drawer-open".into());
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    let every: u32 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let mut env = EnvConfig::new(&task).and_then(|c| c.build()).unwrap_or_else(|e| panic!("{e}"));
    let mut obs = env.reset(Some(seed)).unwrap();
    println!("step  hand(x y z)               mocap-hand (x y z)       slide     reward  success");
    for t in 1..=500 {
        let s = env.step(&scripted_action(env.config().task, &obs)).unwrap();
        obs = s.obs;
        if t % every == 0 || t <= 3 {
            let sc = env.scene().unwrap();
            let h = sc.hand_pos();
            let m = sc.mocap;
            println!(
                "{t:4}  {:+.4} {:+.4} {:+.4}   {:+.4} {:+.4} {:+.4}   {:+.4}  {:6.3}  {}",
                h[0],
                h[1],
                h[2],
                m[0] - h[0],
                m[1] - h[1],
                m[2] - h[2],
                env.slide().unwrap(),
                s.reward,
                s.info.success
            );
        }
    }
}
