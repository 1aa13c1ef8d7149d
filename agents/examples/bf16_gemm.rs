//! The bf16 products (AMX tiles or AVX-512-BF16, fp32 sums; `RAPIERWORLD_BF16_KERNEL=avx512bf16` picks the latter) against the fp32 ones (gemm) on the GEMM shapes of a SAC step:
//! GFLOP/s of each, one thread, the right operand packed once (as a weight is once per optimizer step).
//! `cargo run --release -p rapierworld-agents --example bf16_gemm`
use std::time::Instant;

use rapierworld_agents::bf16::{self, PackedB};
use rapierworld_agents::{matmul, Precision, View};

fn rate(flop: f64, mut f: impl FnMut()) -> f64 {
    f();
    let (mut n, t) = (0u32, Instant::now());
    while t.elapsed().as_secs_f64() < 0.3 {
        f();
        n += 1;
    }
    flop * f64::from(n) / t.elapsed().as_secs_f64() / 1e9
}

fn main() {
    let kernel = match bf16::kernel() {
        Ok(k) => k,
        Err(why) => {
            eprintln!("no bf16 kernel: {why}");
            std::process::exit(1);
        }
    };
    println!("| m × k · k × n | fp32 (gemm) GFLOP/s | bf16 ({}), B packed once | bf16 / fp32 | bf16, both packed per product | bf16 / fp32 |", kernel.name());
    println!("|---|---|---|---|---|---|");
    for (m, k, n) in
        [(256, 39, 64), (256, 64, 64), (256, 43, 256), (256, 256, 256), (256, 256, 8), (256, 1024, 256), (1024, 256, 256)]
    {
        let a: Vec<f32> = (0..m * k).map(|i| (i % 13) as f32 * 0.1 - 0.6).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i % 7) as f32 * 0.1 - 0.3).collect();
        let mut c = vec![0.0f32; m * n];
        let flop = 2.0 * (m * n * k) as f64;
        let fp32 = rate(flop, || matmul(m, n, k, &mut c, false, View::rows(&a, k), View::rows(&b, n)));
        let packed = PackedB::new(k, n, View::rows(&b, n));
        let mut buf = bf16::PackedA::default();
        let bf = rate(flop, || bf16::matmul_packed(kernel, m, &mut c, false, View::rows(&a, k), &packed, &mut buf));
        let mut work = bf16::Bf16Work::default();
        let both =
            rate(flop, || bf16::matmul(Precision::Bf16, m, n, k, &mut c, false, View::rows(&a, k), View::rows(&b, n), &mut work));
        println!("| {m} × {k} · {k} × {n} | {fp32:.1} | {bf:.1} | {:.2}x | {both:.1} | {:.2}x |", bf / fp32, both / fp32);
    }
}
