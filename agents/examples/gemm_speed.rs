//! GFLOP/s of the f32 GEMM shapes of one SAC update (batch 256, 256 hidden), one thread, with the gemm crate the
//! agents use. `cargo run --release -p rapierworld-agents --example gemm_speed`
use std::time::Instant;
#[allow(clippy::too_many_arguments)] // the raw gemm call's strides, one per argument
fn mm(m: usize, n: usize, k: usize, dst: &mut [f32], a: &[f32], acs: isize, ars: isize, b: &[f32], bcs: isize, brs: isize) {
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            false,
            a.as_ptr(),
            acs,
            ars,
            b.as_ptr(),
            bcs,
            brs,
            0.0f32,
            1.0f32,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}
fn main() {
    let (b, h) = (256usize, 256usize);
    let x = vec![0.5f32; b * h];
    let w = vec![0.25f32; h * h];
    let mut y = vec![0.0f32; b * h];
    for (name, f) in [("fwd Y=XW^T", 0), ("dW=dZ^T X", 1), ("dX=dZ W", 2)] {
        let reps = 2000;
        let t = Instant::now();
        for _ in 0..reps {
            match f {
                0 => mm(b, h, h, &mut y, &x, 1, h as isize, &w, h as isize, 1),
                1 => mm(h, h, b, &mut y, &x, b as isize, 1, &w, h as isize, 1),
                _ => mm(b, h, h, &mut y, &x, 1, h as isize, &w, h as isize, 1),
            }
        }
        let dt = t.elapsed().as_secs_f64();
        println!("{name}: {:.1} GFLOP/s ({:.1} us)", reps as f64 * 2.0 * (b * h * h) as f64 / dt / 1e9, dt / reps as f64 * 1e6);
    }
    // small-K first layer 256x43 -> 256
    let reps = 5000;
    let x2 = vec![0.5f32; b * 43];
    let w2 = vec![0.25f32; h * 43];
    let t = Instant::now();
    for _ in 0..reps {
        mm(b, h, 43, &mut y, &x2, 1, 43, &w2, 43, 1);
    }
    let dt = t.elapsed().as_secs_f64();
    println!("first layer: {:.1} GFLOP/s", reps as f64 * 2.0 * (b * h * 43) as f64 / dt / 1e9);
}
