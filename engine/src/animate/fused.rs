//! The fast path's sampling and [`LocalToModel`](super::LocalToModel) for x86-64 with AVX2 and FMA.
//!
//! [`sample`] takes [`ModelKeys::sample`](super::ModelKeys::sample)'s blocks
//! two at a time in 256-bit registers, with shorter polynomials. LocalToModel
//! takes the shape of ozz-animation's job: the local transforms `X(j)` of every
//! joint computed eight at a time and left in structure-of-arrays blocks on the
//! stack (no transpose back), then one walk down the parents-first order in
//! which each joint's matrix is its parent's times `X(j)` by twelve fused
//! multiply-adds, its coefficients broadcast straight from the blocks. The
//! joint's position is computed beside its matrix, off the walk's dependency
//! chain.
//!
//! The results differ from the baseline copy's only by the rounding of the
//! fused multiply-adds and the polynomials (tested: within 1e-5 on random
//! skeletons, 1e-6 for sampling). The fast path feeds
//! rendering only: the simulation never calls it, so replays do not depend
//! on which copy runs.

use std::arch::x86_64::{
    __m128, __m256, _CMP_GT_OQ, _mm_add_ps, _mm_broadcast_ss, _mm_castps_si128, _mm_fmadd_ps, _mm_load_ps,
    _mm_movehl_ps, _mm_mul_ps, _mm_setr_ps, _mm_store_ps, _mm_store_ss, _mm_storel_epi64, _mm256_add_ps,
    _mm256_castps256_ps128, _mm256_cmp_ps, _mm256_extractf128_ps, _mm256_fmadd_ps, _mm256_fmsub_ps,
    _mm256_fnmadd_ps, _mm256_movemask_ps, _mm256_mul_ps, _mm256_set_m128, _mm256_set1_ps, _mm256_shuffle_ps,
    _mm256_sub_ps, _mm256_unpackhi_ps, _mm256_unpacklo_ps,
};
use std::mem::MaybeUninit;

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

/// Eight `f32` lanes: two blocks of [`LANES`] joints side by side, the
/// first in the low half.
type V = __m256;

/// The lanes of `q`, `[x, y, z, w]`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn load_quat(q: &Quat) -> __m128 {
    // SAFETY: a `Quat` is four f32s, 16-byte aligned.
    unsafe { _mm_load_ps(std::ptr::from_ref(q).cast::<f32>()) }
}

/// `lo` and `hi` side by side.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn join(lo: F4, hi: F4) -> V {
    _mm256_set_m128(hi.into(), lo.into())
}

/// The two halves of `v`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn halves(v: V) -> (F4, F4) {
    (
        _mm256_castps256_ps128(v).into(),
        _mm256_extractf128_ps::<1>(v).into(),
    )
}

/// A quaternion block's lanes `[x, y, z, w]` beside another's.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn from_pair(lo: &[F4; 4], hi: &[F4; 4]) -> [V; 4] {
    [
        join(lo[0], hi[0]),
        join(lo[1], hi[1]),
        join(lo[2], hi[2]),
        join(lo[3], hi[3]),
    ]
}

/// The 4x4 transpose in each half: four vectors' components into lanes,
/// or back.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn transpose([a, b, c, d]: [V; 4]) -> [V; 4] {
    let (ab_lo, cd_lo) = (_mm256_unpacklo_ps(a, b), _mm256_unpacklo_ps(c, d));
    let (ab_hi, cd_hi) = (_mm256_unpackhi_ps(a, b), _mm256_unpackhi_ps(c, d));
    [
        _mm256_shuffle_ps::<0x44>(ab_lo, cd_lo),
        _mm256_shuffle_ps::<0xEE>(ab_lo, cd_lo),
        _mm256_shuffle_ps::<0x44>(ab_hi, cd_hi),
        _mm256_shuffle_ps::<0xEE>(ab_hi, cd_hi),
    ]
}

/// `X(j)` of eight joints from their local rotations in lanes `[x, y, z, w]` and their pivots.
///
/// The rotation matrix (as [`lanes::quat_to_matrix`](super::lanes::quat_to_matrix)
/// writes it) and `pivot − R · pivot`, coefficient-major as a [`Block`]'s.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn local_block([x, y, z, w]: [V; 4], p: [V; 3]) -> [V; 12] {
    let (x2, y2, z2) = (_mm256_add_ps(x, x), _mm256_add_ps(y, y), _mm256_add_ps(z, z));
    let (xx, xy, xz) = (_mm256_mul_ps(x, x2), _mm256_mul_ps(x, y2), _mm256_mul_ps(x, z2));
    let (yy, yz, zz) = (_mm256_mul_ps(y, y2), _mm256_mul_ps(y, z2), _mm256_mul_ps(z, z2));
    let (wx, wy, wz) = (_mm256_mul_ps(w, x2), _mm256_mul_ps(w, y2), _mm256_mul_ps(w, z2));
    let one = _mm256_set1_ps(1.0);
    let r = [
        _mm256_sub_ps(one, _mm256_add_ps(yy, zz)),
        _mm256_add_ps(xy, wz),
        _mm256_sub_ps(xz, wy),
        _mm256_sub_ps(xy, wz),
        _mm256_sub_ps(one, _mm256_add_ps(xx, zz)),
        _mm256_add_ps(yz, wx),
        _mm256_add_ps(xz, wy),
        _mm256_sub_ps(yz, wx),
        _mm256_sub_ps(one, _mm256_add_ps(xx, yy)),
    ];
    let t = |k: usize| {
        _mm256_fnmadd_ps(
            r[6 + k],
            p[2],
            _mm256_fnmadd_ps(r[3 + k], p[1], _mm256_fnmadd_ps(r[k], p[0], p[k])),
        )
    };
    let t = [t(0), t(1), t(2)];
    [
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], t[0], t[1], t[2],
    ]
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
    // Two blocks at a time, the last alone (its pair a copy, not kept);
    // joints past the rig's are identities.
    let (pivots, count) = (rig.pivots(), n.div_ceil(LANES));
    let quat = |j: usize| {
        F4::from(load_quat(
            locals.get(j).filter(|_| j < n).unwrap_or(&Quat::IDENTITY),
        ))
    };
    for b in (0..count).step_by(2) {
        let next = (b + 1).min(count - 1);
        // No closures handed to `array::map` and the like in this copy:
        // compiled without AVX2, they would not inline what they call.
        let (lo, hi) = (b * LANES, next * LANES);
        let q = [
            join(quat(lo), quat(hi)),
            join(quat(lo + 1), quat(hi + 1)),
            join(quat(lo + 2), quat(hi + 2)),
            join(quat(lo + 3), quat(hi + 3)),
        ];
        let (pl, ph) = (&pivots[b], &pivots[next]);
        let p = [join(pl[0], ph[0]), join(pl[1], ph[1]), join(pl[2], ph[2])];
        let x = local_block(transpose(q), p);
        let (mut low, mut high) = ([F4::ZERO; 12], [F4::ZERO; 12]);
        for k in 0..12 {
            (low[k], high[k]) = halves(x[k]);
        }
        blocks[b].write(low);
        if next > b {
            blocks[next].write(high);
        }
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
/// the sines and cosines ([`sinc_cos_of_square`]), two blocks at a time (the
/// last alone: its pair a copy, not stored).
#[target_feature(enable = "avx2,fma")]
pub(super) fn sample(blocks: &Blocks, t: f32, out: &mut [Quat]) {
    let t = _mm256_set1_ps(t);
    match blocks {
        Blocks::Linear(blocks) => {
            for (b, o) in blocks.chunks(2).zip(out.chunks_mut(2 * LANES)) {
                let (lo, hi) = (&b[0], b.last().unwrap_or(&b[0]));
                let x = _mm256_mul_ps(t, join(lo.half_angle, hi.half_angle));
                let (s_over_x, c) = sinc_cos_of_square(_mm256_mul_ps(x, x));
                let s = _mm256_mul_ps(x, s_over_x);
                let axis = |k: usize| _mm256_mul_ps(join(lo.axis[k], hi.axis[k]), s);
                let r = [axis(0), axis(1), axis(2), c];
                store_quats(quat_mul(from_pair(&lo.from, &hi.from), r), o);
            }
        }
        Blocks::Smooth(blocks) => {
            for (b, o) in blocks.chunks(2).zip(out.chunks_mut(2 * LANES)) {
                let (lo, hi) = (&b[0], b.last().unwrap_or(&b[0]));
                let at = |k: usize| {
                    let c = |i: usize| join(lo.cubic[i][k], hi.cubic[i][k]);
                    _mm256_mul_ps(_mm256_fmadd_ps(_mm256_fmadd_ps(c(0), t, c(1)), t, c(2)), t)
                };
                store_quats(
                    quat_mul(from_pair(&lo.from, &hi.from), exp([at(0), at(1), at(2)])),
                    o,
                );
            }
        }
    }
}

/// `exp(h)` of two blocks of rotation vectors (D9), as the baseline does.
///
/// The polynomials in lanes when every lane's half angle is at most π/2, else
/// [`exp_one`](super::poly::exp_one) lane by lane.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn exp([x, y, z]: [V; 3]) -> [V; 4] {
    use std::f32::consts::FRAC_PI_2;
    let x2 = _mm256_mul_ps(
        _mm256_set1_ps(0.25),
        _mm256_fmadd_ps(z, z, _mm256_fmadd_ps(y, y, _mm256_mul_ps(x, x))),
    );
    let wide = _mm256_cmp_ps::<_CMP_GT_OQ>(x2, _mm256_set1_ps(FRAC_PI_2 * FRAC_PI_2));
    if _mm256_movemask_ps(wide) != 0 {
        let (x, y, z) = (halves(x), halves(y), halves(z));
        let q = |l: usize| {
            let (x, y, z) = if l < LANES {
                (x.0[l], y.0[l], z.0[l])
            } else {
                (x.1[l - LANES], y.1[l - LANES], z.1[l - LANES])
            };
            F4::from(super::poly::exp_one(Vec3::new(x, y, z)))
        };
        return transpose([
            join(q(0), q(4)),
            join(q(1), q(5)),
            join(q(2), q(6)),
            join(q(3), q(7)),
        ]);
    }
    let (s_over_x, c) = sinc_cos_of_square(x2);
    let k = _mm256_mul_ps(_mm256_set1_ps(0.5), s_over_x);
    [_mm256_mul_ps(x, k), _mm256_mul_ps(y, k), _mm256_mul_ps(z, k), c]
}

/// `(sin x / x, cos x)` from `x2 = x²`, `x` in `[0, π/2]`, by Horner's rule in fused multiply-adds.
///
/// Near-minimax polynomials in `x²` of degrees 4 and 5 (Chebyshev fits on
/// `[0, π²/4]` by mpmath's `chebyfit`), both exactly 1 at 0. With the
/// coefficients rounded to f32 they are within 8e-9 and 2.6e-8 of the true
/// values there, below an f32's rounding; evaluated in f32 from a rounded `x²`,
/// within 1.2e-7 (tested).
#[target_feature(enable = "avx2,fma")]
#[inline]
fn sinc_cos_of_square(x2: V) -> (V, V) {
    let horner = |first: f32, rest: &[f32]| {
        rest.iter().fold(_mm256_set1_ps(first), |acc, &k| {
            _mm256_fmadd_ps(acc, x2, _mm256_set1_ps(k))
        })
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

/// The Hamilton product `a · b` of quaternions in lanes `[x, y, z, w]`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn quat_mul([x0, y0, z0, w0]: [V; 4], [x1, y1, z1, w1]: [V; 4]) -> [V; 4] {
    [
        _mm256_fmadd_ps(
            w0,
            x1,
            _mm256_fmadd_ps(x0, w1, _mm256_fmsub_ps(y0, z1, _mm256_mul_ps(z0, y1))),
        ),
        _mm256_fmadd_ps(
            w0,
            y1,
            _mm256_fmadd_ps(y0, w1, _mm256_fmsub_ps(z0, x1, _mm256_mul_ps(x0, z1))),
        ),
        _mm256_fmadd_ps(
            w0,
            z1,
            _mm256_fmadd_ps(z0, w1, _mm256_fmsub_ps(x0, y1, _mm256_mul_ps(y0, x1))),
        ),
        _mm256_fnmadd_ps(
            z0,
            z1,
            _mm256_fnmadd_ps(y0, y1, _mm256_fmsub_ps(w0, w1, _mm256_mul_ps(x0, x1))),
        ),
    ]
}

/// Lanes `[x, y, z, w]` of two blocks into as many quaternions as `out`
/// holds (at most twice [`LANES`]).
#[target_feature(enable = "avx2,fma")]
#[inline]
fn store_quats(q: [V; 4], out: &mut [Quat]) {
    let [a, b, c, d] = transpose(q);
    let v = [halves(a), halves(b), halves(c), halves(d)];
    for (l, o) in out.iter_mut().enumerate() {
        let q = if l < LANES { v[l].0 } else { v[l - LANES].1 };
        *o = Quat::from_vec4(q);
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
            let (s, c) = unsafe { sinc_cos_of_square(_mm256_set1_ps((x * x) as f32)) };
            let (s, c) = unsafe { (halves(s).0, halves(c).0) };
            let (s, c) = (f64::from(s.x) * x, f64::from(c.x));
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 1.2e-7, "worst error {worst:e}");
        // SAFETY: as above.
        let (s, c) = unsafe {
            let (s, c) = sinc_cos_of_square(_mm256_set1_ps(0.0));
            (halves(s).1, halves(c).1)
        };
        assert_eq!((s.x, c.x), (1.0, 1.0));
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
            let run = |fused: bool| {
                let (mut p, mut m) = (vec![Vec3::ZERO; n], vec![Affine3A::IDENTITY; n]);
                if fused {
                    // SAFETY: `available()` checked above.
                    unsafe { to_model(&rig, &locals, offset, &mut p, &mut m) };
                } else {
                    super::super::to_model_lanes(&rig, &locals, offset, &mut p, &mut m);
                }
                (p, m)
            };
            let ((p, m), (p0, m0)) = (run(true), run(false));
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
