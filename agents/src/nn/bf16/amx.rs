//! The AMX part of the bf16 products: finding AMX-BF16, asking Linux for the tile state, and the
//! tile loop. All of the crate's inline assembly is here (stable `asm!`: the AMX intrinsics are not
//! stable Rust).
//!
//! Tiles: tmm0–tmm3 accumulate a 2 × 2 block of 16 × 16 fp32 result tiles, tmm4–tmm5 hold two tiles
//! of 16 rows × 32 bf16 of the left operand, tmm6–tmm7 two of 16 k-pairs × 16 columns of the right one
//! (VNNI order), packed by the parent module; `TDPBF16PS` adds each A·B product in fp32, four per
//! four tile loads. Where the blocks do not pair up (an odd number of row or column blocks) a block is
//! computed alone in tmm0 from tmm4 and tmm6.

use super::{Bf16Kernel, Dst, ResultTile, T};

/// Finds AMX-BF16 and AMX-TILE (CPUID leaf 7) and asks Linux for the tile data state
/// (`arch_prctl(ARCH_REQ_XCOMP_PERM, XFEATURE_XTILEDATA)`), once per process.
pub(super) fn enable() -> Result<Bf16Kernel, String> {
    #[cfg(all(target_arch = "x86_64", target_os = "linux"))]
    {
        use std::arch::x86_64::__cpuid_count;
        // CPUID leaf 7 subleaf 0 is defined when leaf 0 reports a maximum leaf of at least 7 (checked below)
        let (max_leaf, leaf7) = (__cpuid_count(0, 0).eax, __cpuid_count(7, 0));
        let (bf16, tile) = (max_leaf >= 7 && leaf7.edx & (1 << 22) != 0, max_leaf >= 7 && leaf7.edx & (1 << 24) != 0);
        if !(bf16 && tile) {
            let missing = [(!bf16).then_some("AMX-BF16"), (!tile).then_some("AMX-TILE")];
            return Err(format!("this CPU lacks {}", missing.into_iter().flatten().collect::<Vec<_>>().join(" and ")));
        }
        const ARCH_REQ_XCOMP_PERM: u64 = 0x1023;
        const XFEATURE_XTILEDATA: u64 = 18;
        let ret: i64;
        // SAFETY: the arch_prctl system call (158 on x86-64 Linux) with two integer arguments; it reads
        // and writes no memory of ours, and the registers the syscall instruction clobbers (rcx, r11)
        // are declared.
        unsafe {
            std::arch::asm!(
                "syscall",
                inlateout("rax") 158i64 => ret,
                in("rdi") ARCH_REQ_XCOMP_PERM,
                in("rsi") XFEATURE_XTILEDATA,
                lateout("rcx") _,
                lateout("r11") _,
                options(nostack),
            );
        }
        if ret != 0 {
            return Err(format!("Linux refused the AMX tile state (arch_prctl ARCH_REQ_XCOMP_PERM returned {ret})"));
        }
        Ok(Bf16Kernel::AMX)
    }
    #[cfg(not(all(target_arch = "x86_64", target_os = "linux")))]
    {
        Err("bf16 training needs AMX on x86-64 Linux".into())
    }
}

/// The 64-byte tile configuration: palette 1, tmm0–tmm7 of 16 rows × 64 bytes.
#[repr(C, align(64))]
struct TileConfig([u8; 64]);

impl TileConfig {
    fn new() -> Self {
        let mut c = [0u8; 64];
        c[0] = 1; // palette 1
        for t in 0..8 {
            c[16 + 2 * t] = 64; // bytes per row (u16, little-endian)
            c[48 + t] = 16; // rows
        }
        Self(c)
    }
}

/// Starts accumulator `$t` for result tile ($bi, $bj): loaded from the destination where the tile lies whole inside
/// it and the product accumulates, zeroed otherwise.
macro_rules! start_tile {
    ($t:literal, $dst:expr, $bi:expr, $bj:expr) => {{
        let (bi, bj) = ($bi, $bj);
        if $dst.acc && $dst.full(bi, bj) {
            let p = $dst.data[bi * T * $dst.n + bj * T..].as_ptr();
            asm!(concat!("tileloadd ", $t, ", [{p} + {s}*1]"), p = in(reg) p, s = in(reg) $dst.n * 4, options(nostack, readonly));
        } else {
            asm!(concat!("tilezero ", $t), options(nostack, nomem));
        }
    }};
}

/// Ends accumulator `$t`: stored straight into the destination where the tile lies whole inside it, else through
/// `$out` and `Dst::write` (which keeps the valid part and adds if accumulating).
macro_rules! finish_tile {
    ($t:literal, $dst:expr, $out:expr, $bi:expr, $bj:expr) => {{
        let (bi, bj) = ($bi, $bj);
        if $dst.full(bi, bj) {
            let p = $dst.data[bi * T * $dst.n + bj * T..].as_mut_ptr();
            asm!(concat!("tilestored [{p} + {s}*1], ", $t), p = in(reg) p, s = in(reg) $dst.n * 4, options(nostack));
        } else {
            asm!(concat!("tilestored [{o} + {s}*1], ", $t), o = in(reg) $out.as_mut_ptr(), s = in(reg) 64usize, options(nostack));
            $dst.write(bi, bj, &$out);
        }
    }};
}

/// For every block (bi, bj) of `mb × nb` 16 × 16 result tiles: the sum over the `kb` k-blocks of A tile (bi, k) ·
/// B tile (bj, k), into `dst` (added to it if `dst.acc`). `a` and `b` are the packed operands (`mb·kb` and `nb·kb`
/// tiles of 512 bf16). A tile that lies whole inside `dst` is loaded from it (accumulating) and stored into it by
/// the tile instructions themselves, at `dst`'s row stride; an edge tile goes through a 16 × 16 buffer.
pub(super) fn product(a: &[u16], b: &[u16], mb: usize, nb: usize, kb: usize, dst: &mut Dst<'_>) {
    const TILE: usize = 512; // bf16 per A or B tile
    assert!(a.len() >= mb * kb * TILE && b.len() >= nb * kb * TILE, "packed operands too small");
    assert!(mb == dst.m.div_ceil(T) && nb == dst.n.div_ceil(T) && dst.data.len() >= dst.m * dst.n);
    let cfg = TileConfig::new();
    let mut out: ResultTile = [0.0; 256];
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `enable` found AMX and was granted the tile state (an AMX Bf16Kernel exists only then);
    // every tile load reads 16 rows of 64 bytes at stride 64 from a tile index below mb·kb (A) or nb·kb
    // (B), inside `a` or `b` (asserted above); a result tile is loaded from or stored into `dst` only where it lies
    // whole inside it (`Dst::full`: 16 rows of 64 bytes at the row stride n·4 from element (16 bi, 16 bj), the last
    // ending at (16 bi + 15) n + 16 bj + 16 ≤ m n), else stored into `out` (16 rows of 64 bytes); the tile state is
    // released at the end.
    unsafe {
        use std::arch::asm;
        asm!("ldtilecfg [{}]", in(reg) cfg.0.as_ptr(), options(nostack, readonly));
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        let at = |bi: usize, bk: usize| pa.add((bi * kb + bk) * TILE);
        let bt = |bj: usize, bk: usize| pb.add((bj * kb + bk) * TILE);
        let s = 64usize;
        for bi in (0..mb).step_by(2) {
            for bj in (0..nb).step_by(2) {
                if bi + 1 < mb && bj + 1 < nb {
                    start_tile!("tmm0", dst, bi, bj);
                    start_tile!("tmm1", dst, bi, bj + 1);
                    start_tile!("tmm2", dst, bi + 1, bj);
                    start_tile!("tmm3", dst, bi + 1, bj + 1);
                    for bk in 0..kb {
                        asm!(
                            "tileloadd tmm4, [{a0} + {s}*1]",
                            "tileloadd tmm6, [{b0} + {s}*1]",
                            "tdpbf16ps tmm0, tmm4, tmm6",
                            "tileloadd tmm7, [{b1} + {s}*1]",
                            "tdpbf16ps tmm1, tmm4, tmm7",
                            "tileloadd tmm5, [{a1} + {s}*1]",
                            "tdpbf16ps tmm2, tmm5, tmm6",
                            "tdpbf16ps tmm3, tmm5, tmm7",
                            a0 = in(reg) at(bi, bk),
                            a1 = in(reg) at(bi + 1, bk),
                            b0 = in(reg) bt(bj, bk),
                            b1 = in(reg) bt(bj + 1, bk),
                            s = in(reg) s,
                            options(nostack, readonly),
                        );
                    }
                    finish_tile!("tmm0", dst, out, bi, bj);
                    finish_tile!("tmm1", dst, out, bi, bj + 1);
                    finish_tile!("tmm2", dst, out, bi + 1, bj);
                    finish_tile!("tmm3", dst, out, bi + 1, bj + 1);
                    continue;
                }
                for i in bi..(bi + 2).min(mb) {
                    for j in bj..(bj + 2).min(nb) {
                        start_tile!("tmm0", dst, i, j);
                        for bk in 0..kb {
                            asm!(
                                "tileloadd tmm4, [{a0} + {s}*1]",
                                "tileloadd tmm6, [{b0} + {s}*1]",
                                "tdpbf16ps tmm0, tmm4, tmm6",
                                a0 = in(reg) at(i, bk),
                                b0 = in(reg) bt(j, bk),
                                s = in(reg) s,
                                options(nostack, readonly),
                            );
                        }
                        finish_tile!("tmm0", dst, out, i, j);
                    }
                }
            }
        }
        asm!("tilerelease", options(nostack, nomem));
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (cfg, &mut out, dst, mb, nb, kb);
        unreachable!("no Bf16Kernel exists off x86-64");
    }
}
