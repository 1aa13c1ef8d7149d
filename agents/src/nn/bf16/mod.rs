//! bf16 matrix products with fp32 accumulation (the opt-in `Precision::Bf16`): the operands are
//! rounded to bf16 (round to nearest, ties to even), the products summed in fp32, on this CPU's AMX
//! tiles (`TDPBF16PS`, the `amx` submodule) or, where AMX is missing, AVX-512-BF16 (`VDPBF16PS`, the
//! `avx512` submodule). The same contract as [`super::matmul`]: dst (`m×n`, row-major) = lhs (`m×k`) ·
//! rhs (`k×n`), added to dst if `acc`, operands as [`View`]s.
//!
//! Exactness of the edges: the operands are packed into zero-padded tiles (16 rows × 32 k of A, 16
//! k-pairs × 16 columns of B in AMX's VNNI order; both kernels read the same tiles), so a padded row,
//! column or k contributes exact zeros; the valid part of each 16 × 16 result tile is then written to
//! dst. Every shape works: 39 inputs, 1, 4 or 8 outputs, batch remainders.
//!
//! A weight matrix used by many products can be packed once ([`PackedB`]) and reused.
//!
//! The kernel is found once per process ([`kernel`]); `RAPIERWORLD_BF16_KERNEL` (`amx`, `avx512bf16` or
//! `none`; unset: the best there is) restricts the choice, to test the fallback or the refusal on a CPU
//! that has both.

mod amx;
mod avx512;
#[cfg(target_arch = "x86_64")]
mod pack_hw;

use std::sync::OnceLock;

use super::kernels::{self, simd_fn, View};
use super::layout::Precision;

/// K elements of one A tile row (64 bytes of bf16), and of one B tile's k-pairs × 2.
const TK: usize = 32;
/// Rows of an A tile and columns of a B tile (and of a C tile: 16 × 16 fp32).
const T: usize = 16;

/// 16 rows × 16 fp32 of one result tile, as both kernels hand them over.
type ResultTile = [f32; T * T];

/// A bf16 kernel this machine runs. Only [`kernel`] (and this module) makes one, after checking the CPU and the OS,
/// so holding one proves its instructions are there: the products' unsafe code relies on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bf16Kernel(Kind);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// AMX-BF16 tiles (`TDPBF16PS`), with the tile state granted by Linux.
    Amx,
    /// AVX-512-BF16 (`VDPBF16PS` on zmm registers), where AMX is missing.
    Avx512Bf16,
}

impl Bf16Kernel {
    const AMX: Self = Self(Kind::Amx);
    const AVX512_BF16: Self = Self(Kind::Avx512Bf16);

    /// The kernel's name, as `RAPIERWORLD_BF16_KERNEL` spells it.
    pub fn name(self) -> &'static str {
        match self.0 {
            Kind::Amx => "amx",
            Kind::Avx512Bf16 => "avx512bf16",
        }
    }
}

/// The environment variable that restricts the kernel choice (module docs).
pub const KERNEL_VAR: &str = "RAPIERWORLD_BF16_KERNEL";

/// The bf16 kernel of this machine, or why there is none (which CPUID bits or OS permission are
/// missing), in words a user can act on.
pub fn kernel() -> Result<Bf16Kernel, String> {
    static FOUND: OnceLock<Result<Bf16Kernel, String>> = OnceLock::new();
    FOUND
        .get_or_init(|| {
            let choice = std::env::var(KERNEL_VAR).unwrap_or_default();
            let off = |name: &str| format!("{name} switched off by {KERNEL_VAR}={choice}");
            match choice.as_str() {
                "" | "auto" => select(avx512f(), amx::enable, avx512::available()),
                "amx" => select(avx512f(), amx::enable, false),
                "avx512bf16" => select(avx512f(), || Err(off("AMX")), avx512::available()),
                "none" => select(avx512f(), || Err(off("AMX")), false),
                other => Err(format!("{KERNEL_VAR}={other} is not a bf16 kernel: expected amx, avx512bf16 or none")),
            }
        })
        .clone()
}

/// What both kernels need besides their own instructions: they write their result tiles with AVX-512F
/// (`store_tile`), which every CPU with AMX or AVX-512-BF16 has.
fn avx512f() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx512f");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// What a bf16 kernel needs, in the words of the errors.
const NEEDS: &str = "bf16 training needs AMX-BF16 (Intel Sapphire Rapids or later) or AVX-512-BF16 (Intel Cooper \
                     Lake, AMD Zen 4 or later)";

/// AMX where it is there and granted (`amx` says), else AVX-512-BF16 if `avx512bf16`, else why neither; none
/// without `avx512f`. The CPU's answers come in as arguments so that the test can switch each off.
fn select(avx512f: bool, amx: impl FnOnce() -> Result<Bf16Kernel, String>, avx512bf16: bool) -> Result<Bf16Kernel, String> {
    if !avx512f {
        return Err(format!("{NEEDS}, both with AVX-512F, and this CPU lacks AVX-512F"));
    }
    match amx() {
        Ok(k) => Ok(k),
        Err(_) if avx512bf16 => Ok(Bf16Kernel::AVX512_BF16),
        Err(why) => Err(format!("{NEEDS}, and this machine has neither: {why}; no AVX-512-BF16")),
    }
}

/// The kernels this machine can run (the tests run every product on each).
#[cfg(test)]
fn available_kernels() -> Vec<Bf16Kernel> {
    let mut k: Vec<Bf16Kernel> = kernel().into_iter().collect();
    if avx512::available() && !k.contains(&Bf16Kernel::AVX512_BF16) {
        k.push(Bf16Kernel::AVX512_BF16);
    }
    k
}

/// f32 → bf16, rounded to nearest with ties to even, NaN made quiet, denormals to a zero of their sign: the bits of
/// `VCVTNE2PS2BF16`, which packs on the machines that have it (`pack_hw`; both products treat bf16 denormals as
/// zero anyway). Branch-free and inlined, so that the portable packing loops (compiled per instruction set)
/// vectorise it.
#[inline(always)]
pub fn to_bf16(x: f32) -> u16 {
    let b = x.to_bits();
    let rounded = (b.wrapping_add(0x7FFF + ((b >> 16) & 1)) >> 16) as u16;
    let (nan, denormal) = ((b & 0x7FFF_FFFF) > 0x7F80_0000, b & 0x7F80_0000 == 0);
    if nan {
        ((b >> 16) | 0x40) as u16
    } else if denormal {
        ((b >> 16) & 0x8000) as u16
    } else {
        rounded
    }
}

simd_fn! {
    /// `to_bf16` over a contiguous run, compiled as the packing loops are (the tests compare its vectorised bits
    /// with the scalar calls').
    #[cfg(test)]
    fn to_bf16_run(src: &[f32], dst: &mut [u16]) {
        for (d, x) in dst.iter_mut().zip(src) {
            *d = to_bf16(*x);
        }
    }
}

/// bf16 → f32 (exact).
pub fn from_bf16(h: u16) -> f32 {
    f32::from_bits(u32::from(h) << 16)
}

/// Whether packing rounds with the CPU's instruction (`pack_hw`), which every machine with a bf16 kernel has.
fn hw_packing() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        pack_hw::available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn blocks(n: usize, b: usize) -> usize {
    n.div_ceil(b)
}

/// A left operand (`m×k`) in A tiles: for each 16-row block, each 32-k block, 16 rows of 32 bf16. The buffer is
/// kept from product to product (allocated once at the largest shape).
#[derive(Debug, Clone, Default)]
pub struct PackedA {
    data: Vec<u16>,
}

impl PackedA {
    fn pack(&mut self, m: usize, k: usize, a: View<'_>) {
        self.pack_by(m, k, a, hw_packing());
    }

    /// With the CPU's conversion (`pack_hw`) if `hw`, else the portable loop: the same tiles.
    fn pack_by(&mut self, m: usize, k: usize, a: View<'_>, hw: bool) {
        // no zeroing here: either loop writes every position of every tile it packs (padding included)
        self.data.resize(blocks(m, T) * blocks(k, TK) * T * TK, 0);
        #[cfg(target_arch = "x86_64")]
        if hw {
            check(m, k, &a);
            // SAFETY: `hw` only where `pack_hw::available` (hw_packing, or the tests' own check); the view is inside
            // its data (checked).
            return unsafe { pack_hw::pack_a(m, k, a.data, a.rs, a.cs, &mut self.data) };
        }
        let _ = hw;
        pack_a_tiles(m, k, a.data, a.rs, a.cs, &mut self.data);
    }
}

simd_fn! {
    /// `pack_a`'s loop, compiled per instruction set so that the conversions inline and vectorise.
    fn pack_a_tiles(m: usize, k: usize, data: &[f32], rs: usize, cs: usize, out: &mut [u16]) {
        let (mb, kb) = (m.div_ceil(T), k.div_ceil(TK));
        for bi in 0..mb {
            for bk in 0..kb {
                let tile = &mut out[(bi * kb + bk) * T * TK..][..T * TK];
                let (cols, rows) = (TK.min(k - bk * TK), T.min(m - bi * T));
                if rows < T || cols < TK {
                    tile.fill(0); // an edge tile: its padding must be exact zeros; the others are overwritten whole
                }
                if cs == 1 {
                    // row-major: each tile row is a contiguous run of the source row
                    for r in 0..rows {
                        let src = &data[(bi * T + r) * rs + bk * TK..][..cols];
                        for (d, x) in tile[r * TK..r * TK + cols].iter_mut().zip(src) {
                            *d = to_bf16(*x);
                        }
                    }
                } else if rs == 1 {
                    // transposed (∂yᵀ): each tile column is a contiguous run of the source, converted into
                    // `cols_first` (so it vectorises), then moved to the tile rows, a 32 × 16 transpose
                    let mut cols_first = [[0u16; T]; TK];
                    for (c, col) in cols_first.iter_mut().enumerate().take(cols) {
                        let src = &data[bi * T + (bk * TK + c) * cs..][..rows];
                        for (d, x) in col.iter_mut().zip(src) {
                            *d = to_bf16(*x);
                        }
                    }
                    for r in 0..rows {
                        for (c, d) in tile[r * TK..r * TK + cols].iter_mut().enumerate() {
                            *d = cols_first[c][r];
                        }
                    }
                } else {
                    // strided both ways
                    for c in 0..cols {
                        for r in 0..rows {
                            tile[r * TK + c] = to_bf16(data[(bi * T + r) * rs + (bk * TK + c) * cs]);
                        }
                    }
                }
            }
        }
    }
}

/// A right operand (`k×n`) packed into B tiles once, for any number of products.
#[derive(Debug, Clone, Default)]
pub struct PackedB {
    k: usize,
    n: usize,
    /// For each 16-column block, each 32-k block: 16 k-pairs × 16 columns × 2 bf16 (VNNI order).
    data: Vec<u16>,
}

impl PackedB {
    /// Packs `b` (`k×n`); `self` keeps its buffer, so repacking a matrix of the same shape allocates nothing.
    pub fn pack(&mut self, k: usize, n: usize, b: View<'_>) {
        self.pack_by(k, n, b, hw_packing());
    }

    /// With the CPU's conversion (`pack_hw`) if `hw`, else the portable loop: the same tiles.
    fn pack_by(&mut self, k: usize, n: usize, b: View<'_>, hw: bool) {
        self.k = k;
        self.n = n;
        // no zeroing here: either loop writes every position of every tile it packs (padding included)
        self.data.resize(blocks(n, T) * blocks(k, TK) * T * TK, 0);
        #[cfg(target_arch = "x86_64")]
        if hw {
            check(k, n, &b);
            // SAFETY: as in PackedA::pack_by.
            return unsafe { pack_hw::pack_b(k, n, b.data, b.rs, b.cs, &mut self.data) };
        }
        let _ = hw;
        pack_b_tiles(k, n, b.data, b.rs, b.cs, &mut self.data);
    }

    pub fn new(k: usize, n: usize, b: View<'_>) -> Self {
        let mut p = Self::default();
        p.pack(k, n, b);
        p
    }
}

simd_fn! {
    /// `PackedB::pack`'s loop (VNNI order: tile row kk/2 holds the column pairs (B[kk][c], B[kk + 1][c])),
    /// compiled per instruction set.
    fn pack_b_tiles(k: usize, n: usize, data: &[f32], rs: usize, cs: usize, out: &mut [u16]) {
        let (nb, kb) = (n.div_ceil(T), k.div_ceil(TK));
        for bj in 0..nb {
            for bk in 0..kb {
                let tile = &mut out[(bj * kb + bk) * T * TK..][..T * TK];
                let (ks, cols) = (TK.min(k - bk * TK), T.min(n - bj * T));
                if ks < TK || cols < T {
                    tile.fill(0); // an edge tile: its padding must be exact zeros; the others are overwritten whole
                }
                if rs == 1 {
                    // transposed (the forward pass's Wᵀ): each column is a contiguous run over k, whose pairs
                    // (k = 2p, 2p + 1) go to tile row p. Converted a column at a time into `pairs` (contiguous, so
                    // it vectorises), then moved to the tile row by row, a 16 × 16 transpose of bf16 pairs.
                    let mut pairs = [[0u16; TK]; T];
                    for (c, col) in pairs.iter_mut().enumerate().take(cols) {
                        let src = &data[(bj * T + c) * cs + bk * TK..][..ks];
                        for (d, x) in col.iter_mut().zip(src) {
                            *d = to_bf16(*x);
                        }
                    }
                    for p in 0..ks.div_ceil(2) {
                        let row = &mut tile[p * TK..][..2 * cols];
                        for (c, d) in row.chunks_exact_mut(2).enumerate() {
                            (d[0], d[1]) = (pairs[c][2 * p], pairs[c][2 * p + 1]); // (a 2-element slice copy calls memmove)
                        }
                    }
                } else if cs == 1 {
                    // row-major (activations, ∂x's W): two source rows at a time make one tile row of pairs
                    for kk in (0..ks).step_by(2) {
                        let r0 = &data[(bk * TK + kk) * rs + bj * T..][..cols];
                        let dst = &mut tile[(kk / 2) * TK..][..2 * cols];
                        if kk + 1 < ks {
                            let r1 = &data[(bk * TK + kk + 1) * rs + bj * T..][..cols];
                            for ((d, x0), x1) in dst.chunks_exact_mut(2).zip(r0).zip(r1) {
                                d[0] = to_bf16(*x0);
                                d[1] = to_bf16(*x1);
                            }
                        } else {
                            for (d, x0) in dst.chunks_exact_mut(2).zip(r0) {
                                d[0] = to_bf16(*x0);
                            }
                        }
                    }
                } else {
                    for kk in 0..ks {
                        let row = (bk * TK + kk) * rs + bj * T * cs;
                        for c in 0..cols {
                            tile[(kk / 2) * TK + 2 * c + kk % 2] = to_bf16(data[row + c * cs]);
                        }
                    }
                }
            }
        }
    }
}

/// Buffers of the bf16 products, reused from call to call, and the kernel they run on.
#[derive(Debug, Clone, Default)]
pub struct Bf16Work {
    a: PackedA,
    b: PackedB,
    /// The kernel to use instead of this machine's best ([`kernel`]); the tests run every kernel there is.
    kernel: Option<Bf16Kernel>,
}

impl Bf16Work {
    /// Buffers whose products run on `kernel`.
    pub fn on(kernel: Bf16Kernel) -> Self {
        Self { kernel: Some(kernel), ..Self::default() }
    }
}

/// dst (`m×n`) = lhs (`m×k`) · rhs (`k×n`) (+ dst if `acc`) in `precision`: gemm's fp32 product, or bf16
/// operands with fp32 sums, both operands packed by this call ([`matmul_packed`] takes a right operand packed
/// before). The one entry of the MLP passes' products.
#[allow(clippy::too_many_arguments)]
pub fn matmul(
    precision: Precision,
    m: usize,
    n: usize,
    k: usize,
    dst: &mut [f32],
    acc: bool,
    lhs: View<'_>,
    rhs: View<'_>,
    work: &mut Bf16Work,
) {
    let Precision::Bf16 = precision else {
        return kernels::matmul(m, n, k, dst, acc, lhs, rhs);
    };
    // a bf16 network is built only where the kernel exists (SacConfig::validate)
    let kernel = work.kernel.unwrap_or_else(|| kernel().expect("a bf16 network on a machine without a bf16 kernel"));
    check(m, k, &lhs);
    check(k, n, &rhs);
    work.b.pack(k, n, rhs);
    let Bf16Work { a, b, .. } = work;
    matmul_packed(kernel, m, dst, acc, lhs, b, a);
}

/// dst (`m×n`) = lhs (`m×k`) · rhs (+ dst if `acc`), `rhs` packed by [`PackedB`]; `a` is the left
/// operand's packing buffer.
pub fn matmul_packed(kernel: Bf16Kernel, m: usize, dst: &mut [f32], acc: bool, lhs: View<'_>, rhs: &PackedB, a: &mut PackedA) {
    let (n, k) = (rhs.n, rhs.k);
    if m == 0 || n == 0 {
        return;
    }
    assert!(dst.len() >= m * n, "matmul destination too small");
    check(m, k, &lhs);
    if k == 0 {
        if !acc {
            dst[..m * n].fill(0.0);
        }
        return;
    }
    a.pack(m, k, lhs);
    let (mb, nb, kb) = (blocks(m, T), blocks(n, T), blocks(k, TK));
    let mut dst = Dst { data: &mut dst[..m * n], m, n, acc };
    match kernel.0 {
        Kind::Amx => amx::product(&a.data, &rhs.data, mb, nb, kb, &mut dst),
        Kind::Avx512Bf16 => avx512::product(&a.data, &rhs.data, mb, nb, kb, |bi, bj, tile| dst.write(bi, bj, tile)),
    }
}

/// A product's destination: `m × n` row-major, written or (`acc`) added to.
struct Dst<'a> {
    data: &'a mut [f32],
    m: usize,
    n: usize,
    acc: bool,
}

impl Dst<'_> {
    /// Whether result tile (bi, bj) lies whole inside the destination (the AMX loop then loads and stores it there
    /// directly).
    fn full(&self, bi: usize, bj: usize) -> bool {
        (bi + 1) * T <= self.m && (bj + 1) * T <= self.n
    }

    /// The valid part of result tile (bi, bj) into the destination: every element lies in exactly one result tile,
    /// so it is written (or, accumulating, added to) once.
    fn write(&mut self, bi: usize, bj: usize, tile: &ResultTile) {
        let (rows, cols, n) = (T.min(self.m - bi * T), T.min(self.n - bj * T), self.n);
        let start = (bi * T) * n + bj * T;
        let end = start + (rows - 1) * n + cols;
        // SAFETY: both kernels exist only on CPUs with AVX-512F (`select`); the tile's rows × cols lie in
        // data[start..end] at stride n (cols ≤ 16).
        unsafe { store_tile(&mut self.data[start..end], n, rows, tile, self.acc) };
    }
}

/// The first `rows` rows of a result tile into `dst` (its rows `stride` apart, the last `dst.len() − (rows − 1) ·
/// stride` ≤ 16 wide: every row is that wide), = or += if `acc`, a masked load and store per row: a slice copy of a
/// partial row calls memmove, which cost a tenth of a bf16 step, and one call per tile (not per row) keeps the
/// calls across the target-feature boundary few.
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn store_tile(dst: &mut [f32], stride: usize, rows: usize, tile: &ResultTile, acc: bool) {
    use std::arch::x86_64::*;
    let cols = dst.len() - (rows - 1) * stride;
    assert!((1..=T).contains(&cols) && (1..=T).contains(&rows));
    let mask: __mmask16 = ((1u32 << cols) - 1) as __mmask16;
    for r in 0..rows {
        // SAFETY: a full 16-float load of tile row r (r < 16); the masked load and store touch only the first
        // `cols` floats of row r of dst, which end at most at dst.len() (checked above).
        unsafe {
            let p = dst.as_mut_ptr().add(r * stride);
            let mut v = _mm512_loadu_ps(tile.as_ptr().add(r * T));
            if acc {
                v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(mask, p));
            }
            _mm512_mask_storeu_ps(p, mask, v);
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
unsafe fn store_tile(_: &mut [f32], _: usize, _: usize, _: &ResultTile, _: bool) {
    unreachable!("no Bf16Kernel exists off x86-64");
}

fn check(r: usize, c: usize, v: &View<'_>) {
    assert!(r == 0 || c == 0 || (r - 1) * v.rs + (c - 1) * v.cs < v.data.len(), "matrix view out of bounds");
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapierworld_env::Rng;

    #[test]
    fn the_vectorised_conversion_gives_the_scalar_bits() {
        let mut rng = Rng::seed_from_u64(9);
        let mut xs: Vec<f32> = (0..4096).map(|_| f32::from_bits(rng.next_u64() as u32)).collect();
        xs.extend([f32::NAN, f32::INFINITY, -f32::INFINITY, f32::MIN_POSITIVE / 3.0, 0.0, -0.0, f32::MAX]);
        let mut got = vec![0u16; xs.len()];
        to_bf16_run(&xs, &mut got);
        for (x, g) in xs.iter().zip(&got) {
            assert_eq!(*g, to_bf16(*x), "{x:e} ({:#010x})", x.to_bits());
        }
    }

    /// The CPU's conversion (`pack_hw`) and the portable loops pack the same tiles, bit for bit, for every layout
    /// (row-major, transposed, strided both ways), edge shapes and any bits (NaN, ±∞, denormals, ties), into
    /// buffers left dirty by a larger product.
    #[test]
    fn the_cpus_packing_and_the_portable_one_write_the_same_tiles() {
        #[cfg(target_arch = "x86_64")]
        if !pack_hw::available() {
            return;
        }
        let mut rng = Rng::seed_from_u64(11);
        let mut bits = |len: usize| -> Vec<f32> {
            let mut v: Vec<f32> = (0..len).map(|_| f32::from_bits(rng.next_u64() as u32)).collect();
            let specials = [f32::NAN, -f32::NAN, f32::INFINITY, -f32::INFINITY, f32::MIN_POSITIVE / 3.0, -1e-40, 0.0, -0.0];
            for (i, s) in specials.iter().enumerate() {
                v[(i * 37) % len] = *s;
            }
            v[len / 2] = 1.0 + 2f32.powi(-8); // a tie
            v
        };
        let (mut hw_a, mut sw_a, mut hw_b, mut sw_b) =
            (PackedA::default(), PackedA::default(), PackedB::default(), PackedB::default());
        for (r, c) in [(64, 96), (256, 39), (37, 64), (1, 8), (16, 32), (17, 33), (48, 1), (5, 300)] {
            let data = bits(r * c * 2);
            let views = [View::rows(&data, c), View::t(&data, r), View { data: &data, rs: 2 * c, cs: 2 }];
            for v in views {
                hw_a.pack_by(r, c, v, true);
                sw_a.pack_by(r, c, v, false);
                assert_eq!(hw_a.data, sw_a.data, "A {r}×{c} rs {} cs {}", v.rs, v.cs);
                hw_b.pack_by(r, c, v, true);
                sw_b.pack_by(r, c, v, false);
                assert_eq!(hw_b.data, sw_b.data, "B {r}×{c} rs {} cs {}", v.rs, v.cs);
            }
        }
    }

    #[test]
    fn bf16_rounding_is_to_nearest_even() {
        assert_eq!(to_bf16(1.0), 0x3F80);
        // 1 + 2^-8 is halfway between 1 and 1 + 2^-7: ties to even (1.0); just above rounds up
        assert_eq!(to_bf16(1.0 + 2f32.powi(-8)), 0x3F80);
        assert_eq!(to_bf16(f32::from_bits(0x3F80_8001)), 0x3F81);
        // 1 + 3 · 2^-8 is halfway between 1 + 2^-7 (odd) and 1 + 2^-6: up to even
        assert_eq!(to_bf16(1.0 + 3.0 * 2f32.powi(-8)), 0x3F82);
        assert!(from_bf16(to_bf16(f32::NAN)).is_nan());
        assert_eq!(from_bf16(to_bf16(-0.0)).to_bits(), (-0.0f32).to_bits());
        // denormals go to a zero of their sign, as VCVTNE2PS2BF16 (and both products) treat them
        assert_eq!(to_bf16(f32::from_bits(0x007F_FFFF)), 0x0000);
        assert_eq!(to_bf16(-f32::MIN_POSITIVE / 2.0), 0x8000);
        assert_eq!(to_bf16(f32::MIN_POSITIVE), 0x0080);
        for x in [0.1f32, -3.7, 1e-20, 6.5e4, 1e30] {
            assert!(((from_bf16(to_bf16(x)) - x) / x).abs() <= 2f32.powi(-8), "{x}");
        }
    }

    /// The product of every GEMM of a SAC step of these networks (forward, ∂x and ∂W of each dense
    /// layer, batch 256 and the one-row act), against the f64 product of the unrounded operands,
    /// within bf16's bound: |Σ a b − Σ ã b̃| ≤ (2u + u²) Σ |a b| with u = 2⁻⁸ (each operand's rounding),
    /// plus fp32 summation, ≤ k 2⁻²³ Σ |a b|.
    #[test]
    #[ignore = "slow (every GEMM shape of a 3 x 256 step): make test runs it, make check does not"]
    fn every_gemm_shape_of_a_step_is_within_bf16s_bound() {
        let kernels = available_kernels();
        if kernels.is_empty() {
            eprintln!("no bf16 kernel on this machine: {}", kernel().unwrap_err());
            return;
        }
        let mut rng = Rng::seed_from_u64(3);
        // one set of buffers per kernel for every shape: a buffer packed at one shape and reused at another must not
        // leak the old values into the new padding
        let mut works: Vec<Bf16Work> = kernels.iter().map(|&k| Bf16Work::on(k)).collect();
        let mut shapes = vec![];
        for arch in [vec![64, 64], vec![256, 256, 256], vec![400, 300]] {
            for (input, out) in [(39, 4 * 2), (43, 1)] {
                let widths: Vec<usize> = std::iter::once(input).chain(arch.iter().copied()).chain([out]).collect();
                for w in widths.windows(2) {
                    for rows in [256, 1, 37] {
                        shapes.push((rows, w[1], w[0], false, false)); // forward: x · Wᵀ
                        shapes.push((rows, w[0], w[1], false, false)); // ∂x = ∂y · W
                        shapes.push((w[1], w[0], rows, true, false)); // ∂W = ∂yᵀ · x
                    }
                }
            }
        }
        for (m, n, k, lhs_t, _) in shapes {
            let a: Vec<f32> = (0..m * k).map(|_| (rng.next_f64() * 2.0 - 1.0) as f32).collect();
            let b: Vec<f32> = (0..k * n).map(|_| (rng.next_f64() * 2.0 - 1.0) as f32).collect();
            let lhs = if lhs_t { View::t(&a, m) } else { View::rows(&a, k) };
            let (ai, bi) =
                (|i: usize, t: usize| if lhs_t { a[t * m + i] } else { a[i * k + t] }, |t: usize, j: usize| b[t * n + j]);
            let start: Vec<f32> = (0..m * n).map(|_| rng.next_f64() as f32).collect();
            for acc in [false, true] {
                for (&kernel, work) in kernels.iter().zip(works.iter_mut()) {
                    let mut c = start.clone();
                    matmul(Precision::Bf16, m, n, k, &mut c, acc, lhs, View::rows(&b, n), work);
                    for i in 0..m {
                        for j in 0..n {
                            let exact: f64 = (0..k).map(|t| f64::from(ai(i, t)) * f64::from(bi(t, j))).sum();
                            let mag: f64 = (0..k).map(|t| (f64::from(ai(i, t)) * f64::from(bi(t, j))).abs()).sum();
                            let u = 2f64.powi(-8);
                            let bound = (2.0 * u + u * u + k as f64 * 2f64.powi(-23)) * mag + 1e-30;
                            let base = if acc { f64::from(start[i * n + j]) } else { 0.0 };
                            let err = (f64::from(c[i * n + j]) - base - exact).abs();
                            let at = format!("{kernel:?} {m}×{k}·{k}×{n} at ({i}, {j})");
                            assert!(err <= bound + 2f64.powi(-23) * base.abs(), "{at}: {err} > {bound}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_prepacked_operand_gives_the_same_product_and_edges_are_exact() {
        for kernel in available_kernels() {
            prepacked_and_edges(kernel);
        }
    }

    /// What `to_bf16`'s flush of denormals relies on: both products read a bf16 denormal operand as zero (a normal
    /// one as itself), so rounding an fp32 denormal to zero first changes no product.
    #[test]
    fn both_products_read_bf16_denormals_as_zero() {
        for kernel in available_kernels() {
            let (m, n, k) = (16, 16, 32);
            let a = vec![1.0f32; m * k];
            for (bits, want) in [(0x0001u16, 0.0f32), (0x0080, 32.0 * f32::MIN_POSITIVE)] {
                let mut b = PackedB::new(k, n, View::rows(&vec![0.0f32; k * n], n));
                b.data.fill(bits); // every element of the (unpadded) right operand is this bf16
                let (mut c, mut buf) = (vec![f32::NAN; m * n], PackedA::default());
                matmul_packed(kernel, m, &mut c, false, View::rows(&a, k), &b, &mut buf);
                assert!(c.iter().all(|&x| x == want), "{kernel:?} bf16 {bits:#06x}: {} (want {want:e})", c[0]);
            }
        }
    }

    fn prepacked_and_edges(kernel: Bf16Kernel) {
        // operands exactly representable in bf16 with exact fp32 sums: the product is exact
        let (m, n, k) = (33, 17, 41);
        let a: Vec<f32> = (0..m * k).map(|i| ((i % 7) as f32 - 3.0) * 0.25).collect();
        let b: Vec<f32> = (0..k * n).map(|i| ((i % 5) as f32 - 2.0) * 0.5).collect();
        let mut want = vec![0.0f32; m * n];
        for i in 0..m {
            for j in 0..n {
                want[i * n + j] = (0..k).map(|t| a[i * k + t] * b[t * n + j]).sum();
            }
        }
        let packed = PackedB::new(k, n, View::rows(&b, n));
        let (mut c, mut buf) = (vec![f32::NAN; m * n], PackedA::default());
        matmul_packed(kernel, m, &mut c, false, View::rows(&a, k), &packed, &mut buf);
        assert_eq!(c, want);
        // a transposed right operand (the forward pass's Wᵀ) packs to the same tiles
        let bt: Vec<f32> = (0..n * k).map(|i| b[(i % k) * n + i / k]).collect();
        let mut c2 = vec![0.0f32; m * n];
        matmul(Precision::Bf16, m, n, k, &mut c2, false, View::rows(&a, k), View::t(&bt, k), &mut Bf16Work::on(kernel));
        assert_eq!(c2, want, "{kernel:?}");
    }

    /// Reused buffers: a product at a smaller k after one with non-finite operands in the same buffers is exact. Both
    /// operands' padding must be zero, not stale: 0 · ∞ and 0 · NaN are NaN, so a stale value on either side would
    /// reach the valid results.
    #[test]
    fn stale_values_in_reused_buffers_never_reach_a_product() {
        for kernel in available_kernels() {
            let mut work = Bf16Work::on(kernel);
            let (m, n) = (16, 16);
            let (inf, nan) = (vec![f32::INFINITY; m * 64], vec![f32::NAN; 64 * n]);
            let mut c = vec![0.0f32; m * n];
            matmul(Precision::Bf16, m, n, 64, &mut c, false, View::rows(&inf, 64), View::rows(&nan, n), &mut work);
            let k = 39;
            let a: Vec<f32> = (0..m * k).map(|i| ((i % 7) as f32 - 3.0) * 0.25).collect();
            let b: Vec<f32> = (0..k * n).map(|i| ((i % 5) as f32 - 2.0) * 0.5).collect();
            matmul(Precision::Bf16, m, n, k, &mut c, false, View::rows(&a, k), View::rows(&b, n), &mut work);
            for i in 0..m {
                for j in 0..n {
                    let want: f32 = (0..k).map(|t| a[i * k + t] * b[t * n + j]).sum();
                    assert_eq!(c[i * n + j], want, "{kernel:?} ({i}, {j})");
                }
            }
        }
    }

    #[test]
    fn the_kernel_choice_falls_back_to_avx512_bf16_and_names_what_is_missing() {
        let no_amx = || Err("this CPU lacks AMX-BF16 and AMX-TILE".to_string());
        assert_eq!(select(true, || Ok(Bf16Kernel::AMX), true), Ok(Bf16Kernel::AMX));
        assert_eq!(select(true, no_amx, true), Ok(Bf16Kernel::AVX512_BF16));
        let why = select(true, no_amx, false).unwrap_err();
        for part in ["AMX-BF16", "AVX-512-BF16", "lacks AMX-BF16 and AMX-TILE", "neither"] {
            assert!(why.contains(part), "{why:?} should name {part}");
        }
        // a CPU without AVX-512F (AMD Zen 3, say) gets neither kernel, whatever else it reports
        for (amx, bf16) in [(true, true), (false, true), (false, false)] {
            let why = select(false, || if amx { Ok(Bf16Kernel::AMX) } else { no_amx() }, bf16).unwrap_err();
            for part in ["AMX-BF16", "AVX-512-BF16", "lacks AVX-512F"] {
                assert!(why.contains(part), "{why:?} should name {part}");
            }
        }
    }
}
