//! The AVX-512-BF16 part of the bf16 products (`VDPBF16PS`), for CPUs with AVX-512-BF16 and without
//! AMX (Intel Cooper Lake, AMD Zen 4 and later). It reads the same packed tiles as the AMX loop, so
//! packing, edges and the result contract are shared: for a result tile (bi, bj), row r, the 16
//! columns are one zmm accumulator; each k-pair p of the A tile row, (A[r][2p], A[r][2p + 1]), is
//! broadcast to the 16 lanes and multiplied with B tile row p, which holds (B[2p][c], B[2p + 1][c])
//! for the 16 columns c (VNNI order). `VDPBF16PS` adds both products to each lane in fp32.

use super::{ResultTile, T, TK};

/// Whether this CPU runs `VDPBF16PS` on zmm registers (AVX-512F and AVX-512-BF16).
pub(super) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512bf16")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// For every block (bi, bj) of `mb × nb` 16 × 16 result tiles: the sum over the `kb` k-blocks of
/// A tile (bi, k) · B tile (bj, k), handed to `sink` as 16 × 16 fp32; the contract of the AMX loop.
pub(super) fn product(a: &[u16], b: &[u16], mb: usize, nb: usize, kb: usize, mut sink: impl FnMut(usize, usize, &ResultTile)) {
    const TILE: usize = T * TK; // bf16 per A or B tile
    assert!(a.len() >= mb * kb * TILE && b.len() >= nb * kb * TILE, "packed operands too small");
    let mut out: ResultTile = [0.0; T * T];
    for bi in 0..mb {
        for bj in 0..nb {
            // SAFETY: the CPU has AVX-512F and AVX-512-BF16: the caller holds an AVX-512-BF16 Bf16Kernel, which only
            // the kernel search makes, after `available`; the tiles read are inside `a` and `b` (asserted above, tile
            // indices below mb·kb and nb·kb).
            #[cfg(target_arch = "x86_64")]
            unsafe {
                tile_product(&a[bi * kb * TILE..][..kb * TILE], &b[bj * kb * TILE..][..kb * TILE], kb, &mut out);
            }
            sink(bi, bj, &out);
        }
    }
}

/// One result tile: Σ over `kb` k-blocks of the A tile row-pairs times the B tile rows, into `out`.
///
/// # Safety
/// The CPU must support AVX-512F and AVX-512-BF16; `a` and `b` hold `kb` packed tiles each.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512bf16")]
unsafe fn tile_product(a: &[u16], b: &[u16], kb: usize, out: &mut ResultTile) {
    use std::arch::x86_64::*;
    const TILE: usize = T * TK;
    let mut acc = [_mm512_setzero_ps(); T];
    for bk in 0..kb {
        let (at, bt) = (&a[bk * TILE..][..TILE], &b[bk * TILE..][..TILE]);
        for p in 0..TK / 2 {
            // SAFETY: a 64-byte load of B tile row p, inside `bt` (p < 16, rows of 32 bf16).
            let row: __m512bh = unsafe { std::mem::transmute(_mm512_loadu_si512(bt[p * TK..].as_ptr().cast())) };
            for (r, acc) in acc.iter_mut().enumerate() {
                // SAFETY: the pair (A[r][2p], A[r][2p + 1]) as one unaligned 32-bit read inside `at` (r < 16,
                // 2p + 1 < 32), broadcast from memory; the register reinterpreted as 32 bf16 (both 512 bits).
                let a_pair: __m512bh = unsafe {
                    let pair = at.as_ptr().add(r * TK + 2 * p).cast::<i32>().read_unaligned();
                    std::mem::transmute(_mm512_set1_epi32(pair))
                };
                *acc = _mm512_dpbf16_ps(*acc, a_pair, row);
            }
        }
    }
    for (r, acc) in acc.iter().enumerate() {
        // SAFETY: a 64-byte store into row r of the 16 × 16 result tile (r < 16).
        unsafe { _mm512_storeu_ps(out[r * T..].as_mut_ptr(), *acc) };
    }
}
