//! The fast path's sampling and [`LocalToModel`](super::LocalToModel) for x86-64 with AVX2 and FMA.
//!
//! [`sample`] takes [`ModelKeys::sample`](super::ModelKeys::sample)'s blocks
//! two at a time in 256-bit registers, with shorter polynomials (or one at a
//! time in 128-bit ones, where that is faster: [`four_lanes`]). LocalToModel
//! takes the shape of ozz-animation's job: the local transforms `X(j)` of every
//! joint computed eight at a time and left in structure-of-arrays blocks on the
//! stack (no transpose back), then one walk down the parents-first order in
//! which each joint's matrix is its parent's times `X(j)` by twelve fused
//! multiply-adds, its coefficients broadcast straight from the blocks. The
//! joint's position is computed beside its matrix, off the walk's dependency
//! chain.
//!
//! Both widths run one set of formulas (the `width!` macro's), lane for lane
//! the same operations, so they give the same bits (tested).
//!
//! The results differ from the baseline copy's only by the rounding of the
//! fused multiply-adds and the polynomials (tested: within 1e-5 on random
//! skeletons, 1e-6 for sampling). The fast path feeds
//! rendering only: the simulation never calls it, so replays do not depend
//! on which copy runs.

use std::arch::x86_64::{
    __m128, __m256, _CMP_GT_OQ, _mm_add_ps, _mm_broadcast_ss, _mm_castps_si128, _mm_cmp_ps, _mm_fmadd_ps,
    _mm_fmsub_ps, _mm_fnmadd_ps, _mm_load_ps, _mm_movehl_ps, _mm_movemask_ps, _mm_mul_ps, _mm_set1_ps,
    _mm_setr_ps, _mm_shuffle_ps, _mm_store_ps, _mm_store_ss, _mm_storel_epi64, _mm_sub_ps, _mm_unpackhi_ps,
    _mm_unpacklo_ps, _mm256_add_ps, _mm256_castps256_ps128, _mm256_cmp_ps, _mm256_extractf128_ps,
    _mm256_fmadd_ps, _mm256_fmsub_ps, _mm256_fnmadd_ps, _mm256_movemask_ps, _mm256_mul_ps, _mm256_set_m128,
    _mm256_set1_ps, _mm256_shuffle_ps, _mm256_sub_ps, _mm256_unpackhi_ps, _mm256_unpacklo_ps,
};
use std::mem::MaybeUninit;
use std::sync::OnceLock;

use glam::{Affine3A, Quat, Vec3};

use super::Rig;
use super::blocks::Blocks;
use super::lanes::{F4, LANES};

/// The most joints this copy takes; it sizes its blocks on the stack (6 KiB).
///
/// Larger rigs (no biped needs as many) take the baseline copy.
pub(super) const MAX_FUSED_JOINTS: usize = 128;

/// Blocks of local transforms on the stack.
const BLOCKS: usize = MAX_FUSED_JOINTS.div_ceil(LANES);

/// One block's local transforms: coefficient `k` of lane `l` at `[k][l]`.
///
/// The coefficients are column-major: three rotation columns, then the
/// translation.
type Block = [F4; 12];

/// The lanes of `q`, `[x, y, z, w]`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn load_quat(q: &Quat) -> __m128 {
    // SAFETY: a `Quat` is four f32s, 16-byte aligned.
    unsafe { _mm_load_ps(std::ptr::from_ref(q).cast::<f32>()) }
}

/// `lo` and `hi` side by side in eight lanes, `lo` in the low half.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn join(lo: F4, hi: F4) -> __m256 {
    _mm256_set_m128(hi.into(), lo.into())
}

/// The two halves of eight lanes.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn halves(v: __m256) -> (F4, F4) {
    (
        _mm256_castps256_ps128(v).into(),
        _mm256_extractf128_ps::<1>(v).into(),
    )
}

/// `lo` in four lanes: one block at a time, `hi` the same block.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn single(lo: F4, _hi: F4) -> __m128 {
    lo.into()
}

/// Four lanes as both halves: one block, the second never stored.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn whole(v: __m128) -> (F4, F4) {
    (v.into(), v.into())
}

/// The copy's formulas at one width: `$per` blocks of [`LANES`] joints a
/// register of type `$v`, put together by `$pack` and taken apart by
/// `$unpack`, with that width's intrinsics. Each lane sees the same
/// operations at either width.
macro_rules! width {
    (
        $(#[$doc:meta])* mod $name:ident: $v:ty, $per:literal blocks, $pack:ident, $unpack:ident,
        $set1:ident, $add:ident, $sub:ident, $mul:ident, $fmadd:ident, $fmsub:ident, $fnmadd:ident,
        $cmp:ident, $movemask:ident, $unpacklo:ident, $unpackhi:ident, $shuffle:ident
    ) => {
        $(#[$doc])*
        pub(super) mod $name {
            use super::*;

            /// A register of lanes: [`PER`] blocks side by side.
            type V = $v;
            /// Blocks a register holds.
            const PER: usize = $per;

            /// A quaternion block's lanes `[x, y, z, w]` beside another's
            /// (or alone, at four lanes).
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn from_pair(lo: &[F4; 4], hi: &[F4; 4]) -> [V; 4] {
                [
                    $pack(lo[0], hi[0]),
                    $pack(lo[1], hi[1]),
                    $pack(lo[2], hi[2]),
                    $pack(lo[3], hi[3]),
                ]
            }

            /// The 4x4 transpose in each block: four vectors' components
            /// into lanes, or back.
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn transpose([a, b, c, d]: [V; 4]) -> [V; 4] {
                let (ab_lo, cd_lo) = ($unpacklo(a, b), $unpacklo(c, d));
                let (ab_hi, cd_hi) = ($unpackhi(a, b), $unpackhi(c, d));
                [
                    $shuffle::<0x44>(ab_lo, cd_lo),
                    $shuffle::<0xEE>(ab_lo, cd_lo),
                    $shuffle::<0x44>(ab_hi, cd_hi),
                    $shuffle::<0xEE>(ab_hi, cd_hi),
                ]
            }

            /// `X(j)` of a register's joints from their local rotations in
            /// lanes `[x, y, z, w]` and their pivots.
            ///
            /// The rotation matrix (as
            /// [`lanes::quat_to_matrix`](super::super::lanes::quat_to_matrix)
            /// writes it) and `pivot − R · pivot`, coefficient-major as a
            /// [`Block`]'s.
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn local_block([x, y, z, w]: [V; 4], p: [V; 3]) -> [V; 12] {
                let (x2, y2, z2) = ($add(x, x), $add(y, y), $add(z, z));
                let (xx, xy, xz) = ($mul(x, x2), $mul(x, y2), $mul(x, z2));
                let (yy, yz, zz) = ($mul(y, y2), $mul(y, z2), $mul(z, z2));
                let (wx, wy, wz) = ($mul(w, x2), $mul(w, y2), $mul(w, z2));
                let one = $set1(1.0);
                let r = [
                    $sub(one, $add(yy, zz)),
                    $add(xy, wz),
                    $sub(xz, wy),
                    $sub(xy, wz),
                    $sub(one, $add(xx, zz)),
                    $add(yz, wx),
                    $add(xz, wy),
                    $sub(yz, wx),
                    $sub(one, $add(xx, yy)),
                ];
                let t = |k: usize| $fnmadd(r[6 + k], p[2], $fnmadd(r[3 + k], p[1], $fnmadd(r[k], p[0], p[k])));
                let t = [t(0), t(1), t(2)];
                [
                    r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], t[0], t[1], t[2],
                ]
            }

            /// The local transforms of the rig's `n` joints into `blocks`
            /// ([`to_model`]'s first pass); joints past the rig's are
            /// identities, the last register's second block (where it has one
            /// and the rig no more joints) not kept.
            ///
            /// # Panics
            /// As [`to_model`].
            #[target_feature(enable = "avx2,fma")]
            pub(in super::super) fn local_blocks(
                rig: &Rig,
                locals: &[Quat],
                n: usize,
                blocks: &mut [MaybeUninit<Block>; BLOCKS],
            ) {
                let (pivots, count) = (rig.pivots(), n.div_ceil(LANES));
                let quat = |j: usize| {
                    F4::from(load_quat(
                        locals.get(j).filter(|_| j < n).unwrap_or(&Quat::IDENTITY),
                    ))
                };
                for b in (0..count).step_by(PER) {
                    let next = (b + PER - 1).min(count - 1);
                    // No closures handed to `array::map` and the like in this
                    // copy: compiled without AVX2, they would not inline what
                    // they call.
                    let (lo, hi) = (b * LANES, next * LANES);
                    let q = [
                        $pack(quat(lo), quat(hi)),
                        $pack(quat(lo + 1), quat(hi + 1)),
                        $pack(quat(lo + 2), quat(hi + 2)),
                        $pack(quat(lo + 3), quat(hi + 3)),
                    ];
                    let (pl, ph) = (&pivots[b], &pivots[next]);
                    let p = [$pack(pl[0], ph[0]), $pack(pl[1], ph[1]), $pack(pl[2], ph[2])];
                    let x = local_block(transpose(q), p);
                    let (mut low, mut high) = ([F4::ZERO; 12], [F4::ZERO; 12]);
                    for k in 0..12 {
                        (low[k], high[k]) = $unpack(x[k]);
                    }
                    blocks[b].write(low);
                    if next > b {
                        blocks[next].write(high);
                    }
                }
            }

            /// [`sample`]'s work: [`PER`] blocks at a time (the last alone:
            /// its pair a copy, not stored).
            #[target_feature(enable = "avx2,fma")]
            pub(in super::super) fn sample(blocks: &Blocks, t: f32, out: &mut [Quat]) {
                let t = $set1(t);
                match blocks {
                    Blocks::Linear(blocks) => {
                        for (b, o) in blocks.chunks(PER).zip(out.chunks_mut(PER * LANES)) {
                            let (lo, hi) = (&b[0], b.last().unwrap_or(&b[0]));
                            let x = $mul(t, $pack(lo.half_angle, hi.half_angle));
                            let (s_over_x, c) = sinc_cos_of_square($mul(x, x));
                            let s = $mul(x, s_over_x);
                            let axis = |k: usize| $mul($pack(lo.axis[k], hi.axis[k]), s);
                            let r = [axis(0), axis(1), axis(2), c];
                            store_quats(quat_mul(from_pair(&lo.from, &hi.from), r), o);
                        }
                    }
                    Blocks::Smooth(blocks) => {
                        for (b, o) in blocks.chunks(PER).zip(out.chunks_mut(PER * LANES)) {
                            let (lo, hi) = (&b[0], b.last().unwrap_or(&b[0]));
                            let at = |k: usize| {
                                let c = |i: usize| $pack(lo.cubic[i][k], hi.cubic[i][k]);
                                $mul($fmadd($fmadd(c(0), t, c(1)), t, c(2)), t)
                            };
                            store_quats(
                                quat_mul(from_pair(&lo.from, &hi.from), exp([at(0), at(1), at(2)])),
                                o,
                            );
                        }
                    }
                }
            }

            /// `exp(h)` of a register of rotation vectors (D9), as the
            /// baseline does.
            ///
            /// The polynomials in lanes when every lane's half angle is at
            /// most π/2, else
            /// [`exp_one`](super::super::poly::exp_one) lane by lane.
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn exp([x, y, z]: [V; 3]) -> [V; 4] {
                use std::f32::consts::FRAC_PI_2;
                let x2 = $mul($set1(0.25), $fmadd(z, z, $fmadd(y, y, $mul(x, x))));
                let wide = $cmp::<_CMP_GT_OQ>(x2, $set1(FRAC_PI_2 * FRAC_PI_2));
                if $movemask(wide) != 0 {
                    let (x, y, z) = ($unpack(x), $unpack(y), $unpack(z));
                    let q = |l: usize| {
                        let (x, y, z) = if l < LANES {
                            (x.0[l], y.0[l], z.0[l])
                        } else {
                            (x.1[l - LANES], y.1[l - LANES], z.1[l - LANES])
                        };
                        F4::from(super::super::poly::exp_one(Vec3::new(x, y, z)))
                    };
                    let last = (PER - 1) * LANES;
                    return transpose([
                        $pack(q(0), q(last)),
                        $pack(q(1), q(last + 1)),
                        $pack(q(2), q(last + 2)),
                        $pack(q(3), q(last + 3)),
                    ]);
                }
                let (s_over_x, c) = sinc_cos_of_square(x2);
                let k = $mul($set1(0.5), s_over_x);
                [$mul(x, k), $mul(y, k), $mul(z, k), c]
            }

            /// `(sin x / x, cos x)` from `x2 = x²`, `x` in `[0, π/2]`, by
            /// Horner's rule in fused multiply-adds.
            ///
            /// Near-minimax polynomials in `x²` of degrees 4 and 5
            /// (Chebyshev fits on `[0, π²/4]` by mpmath's `chebyfit`), both
            /// exactly 1 at 0. With the coefficients rounded to f32 they are
            /// within 8e-9 and 2.6e-8 of the true values there, below an
            /// f32's rounding; evaluated in f32 from a rounded `x²`, within
            /// 1.2e-7 (tested).
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            pub(in super::super) fn sinc_cos_of_square(x2: V) -> (V, V) {
                let horner = |first: f32, rest: &[f32]| {
                    rest.iter().fold($set1(first), |acc, &k| $fmadd(acc, x2, $set1(k)))
                };
                let s = horner(
                    2.605_107_6e-6,
                    &[-1.980_901_7e-4, 8.333_051e-3, -1.666_665_8e-1, 1.0],
                );
                let c = horner(
                    -2.605_065_7e-7,
                    &[2.476_011e-5, -1.388_836e-3, 4.166_663_6e-2, -0.5, 1.0],
                );
                (s, c)
            }

            /// The Hamilton product `a · b` of quaternions in lanes
            /// `[x, y, z, w]`.
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn quat_mul([x0, y0, z0, w0]: [V; 4], [x1, y1, z1, w1]: [V; 4]) -> [V; 4] {
                [
                    $fmadd(w0, x1, $fmadd(x0, w1, $fmsub(y0, z1, $mul(z0, y1)))),
                    $fmadd(w0, y1, $fmadd(y0, w1, $fmsub(z0, x1, $mul(x0, z1)))),
                    $fmadd(w0, z1, $fmadd(z0, w1, $fmsub(x0, y1, $mul(y0, x1)))),
                    $fnmadd(z0, z1, $fnmadd(y0, y1, $fmsub(w0, w1, $mul(x0, x1)))),
                ]
            }

            /// Lanes `[x, y, z, w]` of a register into as many quaternions
            /// as `out` holds (at most [`PER`] blocks').
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn store_quats(q: [V; 4], out: &mut [Quat]) {
                let [a, b, c, d] = transpose(q);
                let v = [$unpack(a), $unpack(b), $unpack(c), $unpack(d)];
                for (l, o) in out.iter_mut().enumerate() {
                    let q = if l < LANES { v[l].0 } else { v[l - LANES].1 };
                    *o = Quat::from_vec4(q);
                }
            }
        }
    };
}

width! {
    /// Two blocks of [`LANES`] joints side by side in 256-bit registers.
    mod eight: __m256, 2 blocks, join, halves,
    _mm256_set1_ps, _mm256_add_ps, _mm256_sub_ps, _mm256_mul_ps, _mm256_fmadd_ps, _mm256_fmsub_ps,
    _mm256_fnmadd_ps, _mm256_cmp_ps, _mm256_movemask_ps, _mm256_unpacklo_ps, _mm256_unpackhi_ps,
    _mm256_shuffle_ps
}

width! {
    /// One block of [`LANES`] joints in 128-bit registers.
    mod four: __m128, 1 blocks, single, whole,
    _mm_set1_ps, _mm_add_ps, _mm_sub_ps, _mm_mul_ps, _mm_fmadd_ps, _mm_fmsub_ps, _mm_fnmadd_ps,
    _mm_cmp_ps, _mm_movemask_ps, _mm_unpacklo_ps, _mm_unpackhi_ps, _mm_shuffle_ps
}

/// Whether this processor takes the copy at four lanes rather than eight.
///
/// Four where each 256-bit operation is two 128-bit halves ([`splits_256`]):
/// there the eight lanes' operations cost as much as two fours', and putting
/// two blocks side by side and apart again costs more (llvm-mca 14's Zen 1
/// model of these loops: the local transforms 4.8 cycles a joint at four
/// lanes, 9.9 at eight; the linear sampling 8.7 and 10.2; its Zen 3 model
/// has eight lanes ahead, 4.0 and 4.9 against 4.6 and 8.8); eight elsewhere. `OSSOS_FUSED_LANES=4` or `8`
/// chooses, for measuring one beside the other (any other value: the
/// processor's); read once.
pub(super) fn four_lanes() -> bool {
    static FOUR: OnceLock<bool> = OnceLock::new();
    *FOUR.get_or_init(|| match std::env::var("OSSOS_FUSED_LANES").as_deref() {
        Ok("4") => true,
        Ok("8") => false,
        _ => {
            let (vendor, family, model) = processor();
            splits_256(&vendor, family, model)
        }
    })
}

/// The processor's vendor string, family and model (CPUID leaves 0 and 1,
/// the extended family and model added as Intel and AMD define them).
fn processor() -> ([u8; 12], u32, u32) {
    use std::arch::x86_64::__cpuid;
    let id = __cpuid(0);
    let mut vendor = [0u8; 12];
    for (k, r) in [id.ebx, id.edx, id.ecx].into_iter().enumerate() {
        vendor[4 * k..4 * k + 4].copy_from_slice(&r.to_le_bytes());
    }
    let eax = __cpuid(1).eax;
    let (base_family, base_model) = ((eax >> 8) & 0xF, (eax >> 4) & 0xF);
    let family = if base_family == 0xF {
        base_family + ((eax >> 20) & 0xFF)
    } else {
        base_family
    };
    let model = if base_family == 0xF || base_family == 0x6 {
        (((eax >> 16) & 0xF) << 4) | base_model
    } else {
        base_model
    };
    (vendor, family, model)
}

/// Whether a processor of `vendor`, `family` and `model` does each 256-bit
/// operation as two 128-bit halves: AMD's Zen and Zen+ (family 17h below
/// model 30h; Zen 2, from 30h, has whole 256-bit units) and Hygon's Dhyana
/// (family 18h, a Zen).
fn splits_256(vendor: &[u8; 12], family: u32, model: u32) -> bool {
    match vendor {
        b"AuthenticAMD" => family == 0x17 && model < 0x30,
        b"HygonGenuine" => family == 0x18,
        _ => false,
    }
}

/// Whether the processor can run [`to_model`].
#[inline]
pub(super) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// [`LocalToModel::run`](super::LocalToModel::run)'s work, on slices of the rig's length.
///
/// The rig has at most [`MAX_FUSED_JOINTS`] joints.
///
/// # Panics
/// If a slice is shorter than the rig or the rig longer than [`MAX_FUSED_JOINTS`]
/// (the caller checks both).
#[target_feature(enable = "avx2,fma")]
pub(super) fn to_model(
    rig: &Rig,
    locals: &[Quat],
    root_offset: Vec3,
    positions: &mut [Vec3],
    matrices: &mut [Affine3A],
) {
    to_model_at(four_lanes(), rig, locals, root_offset, positions, matrices);
}

/// [`to_model`], its local transforms at four lanes if `four`, else eight.
#[target_feature(enable = "avx2,fma")]
fn to_model_at(
    four: bool,
    rig: &Rig,
    locals: &[Quat],
    root_offset: Vec3,
    positions: &mut [Vec3],
    matrices: &mut [Affine3A],
) {
    let n = rig.joint_count();
    assert!(
        n <= MAX_FUSED_JOINTS
            && rig.root() < n
            && locals.len() >= n
            && positions.len() >= n
            && matrices.len() >= n,
        "local-to-model over {n} joints with short outputs"
    );
    let mut blocks = [const { MaybeUninit::<Block>::uninit() }; BLOCKS];
    if four {
        four::local_blocks(rig, locals, n, &mut blocks);
    } else {
        eight::local_blocks(rig, locals, n, &mut blocks);
    }
    // Every block of the rig's joints is written: blocks 0 to `count`,
    // `count <= BLOCKS` (`n <= MAX_FUSED_JOINTS`); a rig with fewer pivot
    // blocks would have panicked at their indexing.
    let xs = blocks.as_ptr().cast::<f32>();
    // SAFETY (for `coefficient`'s callers): `j < n`, so its block is written.
    let coefficient = |j: usize, k: usize| -> *const f32 {
        debug_assert!(j < n && k < 12);
        xs.wrapping_add((j / LANES) * 12 * LANES + k * LANES + j % LANES)
    };

    let (parents, rest, root) = (rig.parents(), rig.rest(), rig.root());
    let x: [f32; 12] = std::array::from_fn(|k| {
        // SAFETY: `root < n` and `k < 12`: a written coefficient.
        unsafe { *coefficient(root, k) }
    });
    let o = root_offset;
    // The columns' fourth lanes are zero, and so stay every joint's (a
    // lane of rounding noise could grow down a chain into subnormals,
    // which cost the processor dearly).
    let mut held = [
        _mm_setr_ps(x[0], x[1], x[2], 0.0),
        _mm_setr_ps(x[3], x[4], x[5], 0.0),
        _mm_setr_ps(x[6], x[7], x[8], 0.0),
        _mm_setr_ps(x[9] + o.x, x[10] + o.y, x[11] + o.z, 0.0),
    ];
    let matrix_ptr = matrices.as_mut_ptr().cast::<f32>();
    // SAFETY: `root < n`, an aligned `Affine3A` of 16 f32s.
    unsafe {
        let m = matrix_ptr.add(16 * root);
        for (k, c) in held.iter().enumerate() {
            _mm_store_ps(m.add(4 * k), *c);
        }
    }
    positions[root] = rest[root] + root_offset;
    let mut last = root;
    for &j in &rig.order()[1..] {
        let j = usize::from(j);
        let p = usize::from(parents[j]);
        // No joint or parent named in the message: formatting them would
        // keep both on the stack at every joint (two stores each).
        assert!(p < n, "a joint's parent is outside the rig");
        // SAFETY: `j` and `p` are below `n`, the length of `matrices` and
        // `positions` at least (asserted above); an `Affine3A` is 16
        // 16-byte aligned f32s; the coefficients are written (see
        // `coefficient`); the two stores (neither needs alignment) write
        // the three floats of one `Vec3`.
        unsafe {
            let x = |k: usize| _mm_broadcast_ss(&*coefficient(j, k));
            // The previous joint's matrix is still in registers: most
            // joints hang from the one before them in the order, and a
            // load of what was just stored waits on the store buffer.
            let [c0, c1, c2, c3] = if p == last {
                held
            } else {
                let parent = matrix_ptr.add(16 * p);
                [
                    _mm_load_ps(parent),
                    _mm_load_ps(parent.add(4)),
                    _mm_load_ps(parent.add(8)),
                    _mm_load_ps(parent.add(12)),
                ]
            };
            // Two shorter chains, summed: the parent's matrix is the
            // previous joint's, just computed, so each joint waits on the
            // latency of these sums (a multiply and a fused multiply-add
            // beside a multiply, then an add: 11 cycles on Zen 1, where
            // three dependent fused multiply-adds take 15).
            let column = |k: usize| {
                _mm_add_ps(
                    _mm_mul_ps(c0, x(3 * k)),
                    _mm_fmadd_ps(c1, x(3 * k + 1), _mm_mul_ps(c2, x(3 * k + 2))),
                )
            };
            let (m0, m1, m2) = (column(0), column(1), column(2));
            let t = _mm_add_ps(
                _mm_fmadd_ps(c0, x(9), c3),
                _mm_fmadd_ps(c1, x(10), _mm_mul_ps(c2, x(11))),
            );
            let out = matrix_ptr.add(16 * j);
            _mm_store_ps(out, m0);
            _mm_store_ps(out.add(4), m1);
            _mm_store_ps(out.add(8), m2);
            _mm_store_ps(out.add(12), t);
            (last, held) = (j, [m0, m1, m2, t]);

            let r = &rest[j];
            let at = _mm_fmadd_ps(
                m2,
                _mm_broadcast_ss(&r.z),
                _mm_fmadd_ps(
                    m1,
                    _mm_broadcast_ss(&r.y),
                    _mm_fmadd_ps(m0, _mm_broadcast_ss(&r.x), t),
                ),
            );
            // x and y, then z: two plain stores, where a masked store of
            // the three is microcoded on AMD's cores (18 micro-ops on Zen
            // 3 in LLVM's model, one every 6 cycles).
            let position = positions.as_mut_ptr().add(j).cast::<f32>();
            _mm_storel_epi64(position.cast(), _mm_castps_si128(at));
            _mm_store_ss(position.add(2), _mm_movehl_ps(at, at));
        }
    }
}

/// [`ModelKeys::sample`](super::ModelKeys::sample)'s rotations at `t` in `[0, 1)`, with FMA.
///
/// The baseline's formulas with fused multiply-adds and shorter polynomials for
/// the sines and cosines, at the width this processor takes ([`four_lanes`]).
#[target_feature(enable = "avx2,fma")]
pub(super) fn sample(blocks: &Blocks, t: f32, out: &mut [Quat]) {
    sample_at(four_lanes(), blocks, t, out);
}

/// [`sample`] at four lanes if `four`, else eight.
#[target_feature(enable = "avx2,fma")]
pub(super) fn sample_at(four: bool, blocks: &Blocks, t: f32, out: &mut [Quat]) {
    if four {
        four::sample(blocks, t, out);
    } else {
        eight::sample(blocks, t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::random_rig;
    use super::*;

    #[test]
    fn shorter_polynomials_are_accurate_over_a_quarter_turn() {
        if !available() {
            return;
        }
        let mut worst = 0.0f64;
        for i in 0..=10_000 {
            let x = f64::from(i) / 10_000.0 * std::f64::consts::FRAC_PI_2;
            // SAFETY: `available()` checked above.
            let (s, c) = unsafe { eight::sinc_cos_of_square(_mm256_set1_ps((x * x) as f32)) };
            let (s, c) = unsafe { (halves(s).0, halves(c).0) };
            // The same bits at four lanes.
            // SAFETY: as above.
            let (s4, c4) = unsafe { four::sinc_cos_of_square(_mm_set1_ps((x * x) as f32)) };
            assert_eq!(
                (F4::from(s4).x.to_bits(), F4::from(c4).x.to_bits()),
                (s.x.to_bits(), c.x.to_bits())
            );
            let (s, c) = (f64::from(s.x) * x, f64::from(c.x));
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 1.2e-7, "worst error {worst:e}");
        // SAFETY: as above.
        let (s, c) = unsafe {
            let (s, c) = eight::sinc_cos_of_square(_mm256_set1_ps(0.0));
            (halves(s).1, halves(c).1)
        };
        assert_eq!((s.x, c.x), (1.0, 1.0));
    }

    #[test]
    fn four_lanes_where_256_bit_operations_are_halves() {
        // AMD's first Zen (the EPYC 7001's family 23, model 1) and Zen+,
        // Hygon's Dhyana; not Zen 2 to 5, nor Intel's.
        assert!(splits_256(b"AuthenticAMD", 0x17, 0x01));
        assert!(splits_256(b"AuthenticAMD", 0x17, 0x08));
        assert!(splits_256(b"AuthenticAMD", 0x17, 0x18));
        assert!(splits_256(b"HygonGenuine", 0x18, 0x00));
        assert!(!splits_256(b"AuthenticAMD", 0x17, 0x31));
        assert!(!splits_256(b"AuthenticAMD", 0x17, 0x71));
        assert!(!splits_256(b"AuthenticAMD", 0x19, 0x01));
        assert!(!splits_256(b"AuthenticAMD", 0x1A, 0x02));
        assert!(!splits_256(b"GenuineIntel", 0x06, 0x55));
        // This processor's, read as CPUID gives it.
        let (vendor, family, _) = processor();
        assert!(vendor.iter().all(u8::is_ascii), "{vendor:?}");
        assert!(family >= 6, "family {family}");
    }

    #[test]
    fn agrees_with_the_baseline_copy_on_random_skeletons() {
        if !available() {
            return;
        }
        for (case, n) in [1usize, 2, 3, 4, 5, 7, 8, 13, 20, 33, 67, 100, MAX_FUSED_JOINTS]
            .into_iter()
            .enumerate()
        {
            let (rig, locals) = random_rig(n, 17 + case as u64);
            let offset = Vec3::new(0.3, -0.1, 0.2);
            // The fused copy at eight lanes and at four, and the baseline.
            let run = |fused: Option<bool>| {
                let (mut p, mut m) = (vec![Vec3::ZERO; n], vec![Affine3A::IDENTITY; n]);
                if let Some(four) = fused {
                    // SAFETY: `available()` checked above.
                    unsafe { to_model_at(four, &rig, &locals, offset, &mut p, &mut m) };
                } else {
                    super::super::to_model_lanes(&rig, &locals, offset, &mut p, &mut m);
                }
                (p, m)
            };
            let ((p, m), (p4, m4), (p0, m0)) = (run(Some(false)), run(Some(true)), run(None));
            let bits = |p: &[Vec3], m: &[Affine3A]| {
                let p: Vec<[u32; 3]> = p.iter().map(|v| v.to_array().map(f32::to_bits)).collect();
                let m: Vec<[u32; 12]> = m.iter().map(|a| a.to_cols_array().map(f32::to_bits)).collect();
                (p, m)
            };
            assert_eq!(bits(&p4, &m4), bits(&p, &m), "n={n}: four lanes against eight");
            for j in 0..n {
                assert!(
                    (p[j] - p0[j]).length() < 1e-5,
                    "n={n} joint {j}: {} vs {}",
                    p[j],
                    p0[j]
                );
                // SAFETY: an `Affine3A` is four `Vec3A`s, each four f32s.
                let lanes: [f32; 16] = unsafe { std::mem::transmute(m[j]) };
                assert!(
                    lanes.iter().skip(3).step_by(4).all(|&w| w == 0.0),
                    "n={n} joint {j}: {lanes:?}"
                );
                let (a, b) = (m[j].to_cols_array(), m0[j].to_cols_array());
                assert!(
                    a.iter().zip(&b).all(|(a, b)| (a - b).abs() < 1e-5),
                    "n={n} joint {j}"
                );
            }
        }
    }
}
