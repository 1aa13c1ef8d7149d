//! Packing with the CPU's own bf16 conversion (`VCVTNE2PS2BF16`, AVX-512-BF16), for the machines every bf16
//! kernel runs on. It writes the same tiles as the parent module's portable loops, bit for bit (the tests compare
//! them), and both kernels' machines have it; it exists because the portable rounding is about ten instructions per
//! 16 floats and the transposed operands were moved a bf16 pair at a time, which made packing a third of a bf16
//! step. Here one instruction rounds 32 floats, pairs are interleaved by one `VPERMW`, and the transposed
//! operands go through a 16 × 16 transpose of 32-bit pairs in registers; every tile is written whole (padding
//! included), so nothing is zeroed first.
//!
//! Rounding: to nearest with ties to even, NaN made quiet, fp32 denormals to a zero of their sign: what
//! `VCVTNE2PS2BF16` does, and what `super::to_bf16` does (the AMX and AVX-512-BF16 products treat bf16 denormals
//! as zero anyway).

use std::arch::x86_64::*;

use super::{T, TK};

/// Whether this CPU has the instructions used here (AVX-512F, AVX-512BW, AVX-512-BF16), checked once.
pub(super) fn available() -> bool {
    static HAS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *HAS.get_or_init(|| {
        is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512bw") && is_x86_feature_detected!("avx512bf16")
    })
}

/// The first `n` (≤ 16) lanes.
fn mask16(n: usize) -> __mmask16 {
    ((1u32 << n) - 1) as __mmask16
}

/// `n` (≤ 16) floats from `p`, zeros in the other lanes; no load at all for n = 0.
///
/// # Safety
/// `p .. p + n` must be readable.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn load(p: *const f32, n: usize) -> __m512 {
    if n == 0 {
        return _mm512_setzero_ps();
    }
    // SAFETY: a masked load touches only the n lanes the caller vouches for.
    unsafe { _mm512_maskz_loadu_ps(mask16(n), p) }
}

/// `src` (≤ 32 floats, contiguous) rounded to bf16 in the 32 u16 lanes of a zmm, zeros past its end.
#[inline]
#[target_feature(enable = "avx512f,avx512bf16")]
fn run32(src: &[f32]) -> __m512i {
    let (lo, hi) = (src.len().min(T), src.len().saturating_sub(T));
    assert!(hi <= T);
    // SAFETY: lanes 0..lo and T..T + hi of `src`, inside it.
    let (a, b) = unsafe { (load(src.as_ptr(), lo), load(src.as_ptr().wrapping_add(T), hi)) };
    // the lower 16 bf16 from the second operand: [a | b]
    m512i(_mm512_cvtne2ps_pbh(b, a))
}

/// Two runs `x0`, `x1` (≤ 16 floats each) rounded and interleaved: u32 lane c = (bf16(x0[c]), bf16(x1[c])), the low
/// half first; zeros past their ends.
#[inline]
#[target_feature(enable = "avx512f,avx512bw,avx512bf16")]
fn pairs16(x0: &[f32], x1: &[f32]) -> __m512i {
    assert!(x0.len() <= T && x1.len() <= T);
    // SAFETY: the first len() lanes of each run, inside it.
    let (a, b) = unsafe { (load(x0.as_ptr(), x0.len()), load(x1.as_ptr(), x1.len())) };
    const IDX: [i16; 32] = {
        let mut v = [0i16; 32];
        let mut c = 0;
        while c < 16 {
            v[2 * c] = c as i16;
            v[2 * c + 1] = 16 + c as i16;
            c += 1;
        }
        v
    };
    // SAFETY: a 64-byte load of a 64-byte constant.
    let idx = unsafe { _mm512_loadu_si512(IDX.as_ptr().cast()) };
    _mm512_permutexvar_epi16(idx, m512i(_mm512_cvtne2ps_pbh(b, a)))
}

fn m512i(v: __m512bh) -> __m512i {
    // SAFETY: both are 512 bits of plain data.
    unsafe { std::mem::transmute(v) }
}

/// The 16 × 16 transpose of 32-bit lanes of `a` (lane j of row i to lane i of row j: three stages of in-lane unpacks
/// and 128-bit shuffles, 64 instructions), stored as a tile's 16 rows.
#[inline]
#[target_feature(enable = "avx512f")]
fn store_transposed(a: &[__m512i; 16], tile: &mut [u16]) {
    let mut t = [_mm512_setzero_si512(); 16];
    for i in (0..16).step_by(2) {
        t[i] = _mm512_unpacklo_epi32(a[i], a[i + 1]);
        t[i + 1] = _mm512_unpackhi_epi32(a[i], a[i + 1]);
    }
    // u[4g + m], 128-bit lane L: column 4L + m of rows 4g .. 4g + 3
    let mut u = [_mm512_setzero_si512(); 16];
    for i in (0..16).step_by(4) {
        u[i] = _mm512_unpacklo_epi64(t[i], t[i + 2]);
        u[i + 1] = _mm512_unpackhi_epi64(t[i], t[i + 2]);
        u[i + 2] = _mm512_unpacklo_epi64(t[i + 1], t[i + 3]);
        u[i + 3] = _mm512_unpackhi_epi64(t[i + 1], t[i + 3]);
    }
    // row 4L + m of the result: lane L of u[m], u[4 + m], u[8 + m], u[12 + m]
    for m in 0..4 {
        let v0 = _mm512_shuffle_i32x4::<0x44>(u[m], u[4 + m]);
        let v1 = _mm512_shuffle_i32x4::<0xEE>(u[m], u[4 + m]);
        let v2 = _mm512_shuffle_i32x4::<0x44>(u[8 + m], u[12 + m]);
        let v3 = _mm512_shuffle_i32x4::<0xEE>(u[8 + m], u[12 + m]);
        store_row(tile, m, _mm512_shuffle_i32x4::<0x88>(v0, v2));
        store_row(tile, 4 + m, _mm512_shuffle_i32x4::<0xDD>(v0, v2));
        store_row(tile, 8 + m, _mm512_shuffle_i32x4::<0x88>(v1, v3));
        store_row(tile, 12 + m, _mm512_shuffle_i32x4::<0xDD>(v1, v3));
    }
}

/// Writes row `r` (< 16, 64 bytes) of a tile (512 bf16).
#[inline]
#[target_feature(enable = "avx512f")]
fn store_row(tile: &mut [u16], r: usize, v: __m512i) {
    assert!(r < T && tile.len() >= T * TK);
    // SAFETY: row r's 32 u16 lie inside `tile` (asserted).
    unsafe { _mm512_storeu_si512(tile.as_mut_ptr().add(r * TK).cast(), v) };
}

/// `super::pack_a_tiles` with the CPU's conversion: for each 16-row block, each 32-k block, 16 rows of 32 bf16.
///
/// # Safety
/// The CPU must have what [`available`] checks. The view must lie inside `data` (the caller's `check`).
#[target_feature(enable = "avx512f,avx512bw,avx512bf16")]
pub(super) unsafe fn pack_a(m: usize, k: usize, data: &[f32], rs: usize, cs: usize, out: &mut [u16]) {
    let (mb, kb) = (m.div_ceil(T), k.div_ceil(TK));
    let zero = _mm512_setzero_si512();
    for bi in 0..mb {
        for bk in 0..kb {
            let tile = &mut out[(bi * kb + bk) * T * TK..][..T * TK];
            let (cols, rows) = (TK.min(k - bk * TK), T.min(m - bi * T));
            if cs == 1 {
                // row-major: tile row r is a contiguous run of source row r
                for r in 0..T {
                    store_row(tile, r, if r < rows { run32(&data[(bi * T + r) * rs + bk * TK..][..cols]) } else { zero });
                }
            } else if rs == 1 {
                // transposed (∂yᵀ): each k is a contiguous run over the tile's rows; k-pair q of all 16 rows is one
                // register of pairs (lane r), and the transpose makes register r the tile's row r
                let mut v = [zero; 16];
                for (q, v) in v.iter_mut().enumerate().take(cols.div_ceil(2)) {
                    let col = |c: usize| if c < cols { &data[bi * T + (bk * TK + c) * cs..][..rows] } else { &[][..] };
                    *v = pairs16(col(2 * q), col(2 * q + 1));
                }
                store_transposed(&v, tile);
            } else {
                // strided both ways: gathered element by element into a contiguous row
                let mut row = [0.0f32; TK];
                for r in 0..T {
                    for (c, x) in row.iter_mut().enumerate().take(cols) {
                        *x = if r < rows { data[(bi * T + r) * rs + (bk * TK + c) * cs] } else { 0.0 };
                    }
                    store_row(tile, r, run32(&row[..cols]));
                }
            }
        }
    }
}

/// `super::pack_b_tiles` with the CPU's conversion: for each 16-column block, each 32-k block, 16 k-pairs × 16
/// columns × 2 bf16 (VNNI order).
///
/// # Safety
/// As [`pack_a`].
#[target_feature(enable = "avx512f,avx512bw,avx512bf16")]
pub(super) unsafe fn pack_b(k: usize, n: usize, data: &[f32], rs: usize, cs: usize, out: &mut [u16]) {
    let (nb, kb) = (n.div_ceil(T), k.div_ceil(TK));
    let zero = _mm512_setzero_si512();
    for bj in 0..nb {
        for bk in 0..kb {
            let tile = &mut out[(bj * kb + bk) * T * TK..][..T * TK];
            let (ks, cols) = (TK.min(k - bk * TK), T.min(n - bj * T));
            if rs == 1 {
                // transposed (the forward pass's Wᵀ): column c is a contiguous run over k, whose 16 pairs are one
                // register (lane p); the transpose makes register p the tile's row p
                let mut v = [zero; 16];
                for (c, v) in v.iter_mut().enumerate().take(cols) {
                    *v = run32(&data[(bj * T + c) * cs + bk * TK..][..ks]);
                }
                store_transposed(&v, tile);
            } else if cs == 1 {
                // row-major: source rows 2p and 2p + 1 make tile row p
                let row = |kk: usize| if kk < ks { &data[(bk * TK + kk) * rs + bj * T..][..cols] } else { &[][..] };
                for p in 0..T {
                    store_row(tile, p, pairs16(row(2 * p), row(2 * p + 1)));
                }
            } else {
                // strided both ways: gathered element by element into two contiguous runs
                let mut pair = [[0.0f32; T]; 2];
                for p in 0..T {
                    for (h, run) in pair.iter_mut().enumerate() {
                        let kk = 2 * p + h;
                        for (c, x) in run.iter_mut().enumerate().take(cols) {
                            *x = if kk < ks { data[(bk * TK + kk) * rs + (bj * T + c) * cs] } else { 0.0 };
                        }
                    }
                    store_row(tile, p, pairs16(&pair[0][..cols], &pair[1][..cols]));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_register_transpose_is_a_transpose() {
        if !available() {
            return;
        }
        let a: [[u32; 16]; 16] = std::array::from_fn(|i| std::array::from_fn(|j| (i * 16 + j) as u32));
        let mut tile = [0u16; T * TK];
        // SAFETY: this CPU has AVX-512F (`available`); 64-byte loads of 16 u32 rows.
        unsafe {
            let regs: [__m512i; 16] = std::array::from_fn(|i| _mm512_loadu_si512(a[i].as_ptr().cast()));
            store_transposed(&regs, &mut tile);
        }
        for i in 0..16 {
            for j in 0..16 {
                let got = u32::from(tile[j * TK + 2 * i]) | (u32::from(tile[j * TK + 2 * i + 1]) << 16);
                assert_eq!(got, a[i][j], "({i}, {j})");
            }
        }
    }
}
