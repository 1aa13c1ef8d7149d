//! Writes a PPM image of a task after `steps` scripted steps:
//! `cargo run --release -p rapierworld-env --example render -- drawer-open 60 out.ppm`
use rapierworld_env::{scripted_action, Env, EnvConfig};

fn main() {
    let mut args = std::env::args().skip(1);
    let task = args.next().unwrap_or_else(|| "drawer-open".into());
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    let path = args.next().unwrap_or_else(|| "frame.ppm".into());
    let mut env = EnvConfig::new(&task).and_then(|c| c.build()).unwrap_or_else(|e| panic!("{e}"));
    let mut obs = env.reset(Some(0)).expect("reset");
    for _ in 0..steps {
        obs = env.step(&scripted_action(env.config().task, &obs)).expect("step").obs;
    }
    let img = env.render(480, 360).expect("render");
    let mut data = format!("P6\n{} {}\n255\n", img.width, img.height).into_bytes();
    data.extend_from_slice(&img.rgb);
    std::fs::write(&path, data).expect("write");
    println!("wrote {path}");
}
