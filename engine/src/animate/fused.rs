//! [`LocalToModel`](super::LocalToModel) written for x86-64 processors with
//! AVX2 and FMA, in the shape of ozz-animation's job: the local transforms
//! `X(j)` of every joint computed [`LANES`] at a time and left in
//! structure-of-arrays blocks on the stack (no transpose back), then one
//! walk down the parents-first order in which each joint's matrix is its
//! parent's times `X(j)` by twelve fused multiply-adds, its coefficients
//! broadcast straight from the blocks. The joint's position is computed
//! beside its matrix, off the walk's dependency chain.
//!
//! The results differ from the baseline copy's only by the rounding of the
//! fused multiply-adds (tested to stay within 1e-5 on random skeletons). The fast path feeds
//! rendering only: the simulation never calls it, so replays do not depend
//! on which copy runs.

use std::arch::x86_64::{
    __m128, _mm_add_ps, _mm_broadcast_ss, _mm_cmpgt_ps, _mm_fmadd_ps, _mm_fmsub_ps, _mm_fnmadd_ps,
    _mm_load_ps, _mm_maskstore_ps, _mm_movehl_ps, _mm_movelh_ps, _mm_movemask_ps, _mm_mul_ps, _mm_set1_ps,
    _mm_setr_epi32, _mm_setr_ps, _mm_store_ps, _mm_sub_ps, _mm_unpackhi_ps, _mm_unpacklo_ps,
};
use std::mem::MaybeUninit;

use glam::{Affine3A, Quat, Vec3};

use super::Rig;
use super::lanes::{F4, LANES};
use super::rig::Blocks;

/// The most joints this copy takes, which sizes its blocks on the stack
/// (6 KiB; a frame of the skeleton's bound, 48 KiB, cost a quarter of a
/// 20-joint job in probing and cache misses). Larger rigs (no biped needs
/// as many) take the baseline copy.
pub(super) const MAX_JOINTS: usize = 128;

/// Blocks of local transforms on the stack.
const BLOCKS: usize = MAX_JOINTS.div_ceil(LANES);

/// One block's local transforms: coefficient `k` of lane `l` at `[k][l]`,
/// the coefficients column-major (three rotation columns, then the
/// translation).
type Block = [F4; 12];

/// The lanes of `q`, `[x, y, z, w]`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn load_quat(q: &Quat) -> __m128 {
    // SAFETY: a `Quat` is four f32s, 16-byte aligned.
    unsafe { _mm_load_ps(std::ptr::from_ref(q).cast::<f32>()) }
}

/// The 4x4 transpose: four vectors' components into lanes, or back.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn transpose([a, b, c, d]: [__m128; 4]) -> [__m128; 4] {
    let (ab_lo, cd_lo) = (_mm_unpacklo_ps(a, b), _mm_unpacklo_ps(c, d));
    let (ab_hi, cd_hi) = (_mm_unpackhi_ps(a, b), _mm_unpackhi_ps(c, d));
    [
        _mm_movelh_ps(ab_lo, cd_lo),
        _mm_movehl_ps(cd_lo, ab_lo),
        _mm_movelh_ps(ab_hi, cd_hi),
        _mm_movehl_ps(cd_hi, ab_hi),
    ]
}

/// `X(j)` of four joints from their local rotations in lanes `[x, y, z,
/// w]` and their pivots: the rotation matrix (as
/// [`lanes::quat_to_matrix`] writes it) and `pivot − R · pivot`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn local_block([x, y, z, w]: [__m128; 4], pivot: &[F4; 3]) -> Block {
    let (x2, y2, z2) = (_mm_add_ps(x, x), _mm_add_ps(y, y), _mm_add_ps(z, z));
    let (xx, xy, xz) = (_mm_mul_ps(x, x2), _mm_mul_ps(x, y2), _mm_mul_ps(x, z2));
    let (yy, yz, zz) = (_mm_mul_ps(y, y2), _mm_mul_ps(y, z2), _mm_mul_ps(z, z2));
    let (wx, wy, wz) = (_mm_mul_ps(w, x2), _mm_mul_ps(w, y2), _mm_mul_ps(w, z2));
    let one = _mm_set1_ps(1.0);
    let r = [
        _mm_sub_ps(one, _mm_add_ps(yy, zz)),
        _mm_add_ps(xy, wz),
        _mm_sub_ps(xz, wy),
        _mm_sub_ps(xy, wz),
        _mm_sub_ps(one, _mm_add_ps(xx, zz)),
        _mm_add_ps(yz, wx),
        _mm_add_ps(xz, wy),
        _mm_sub_ps(yz, wx),
        _mm_sub_ps(one, _mm_add_ps(xx, yy)),
    ];
    let p = pivot.map(__m128::from);
    let t = |k: usize| {
        _mm_fnmadd_ps(
            r[6 + k],
            p[2],
            _mm_fnmadd_ps(r[3 + k], p[1], _mm_fnmadd_ps(r[k], p[0], p[k])),
        )
    };
    let t = [t(0), t(1), t(2)];
    std::array::from_fn(|k| F4::from(if k < 9 { r[k] } else { t[k - 9] }))
}

/// Whether the processor can run [`to_model`].
#[inline]
pub(super) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// [`LocalToModel::run`](super::LocalToModel::run)'s work, its slices of
/// the rig's length (checked by the caller) and the rig of at most
/// [`MAX_JOINTS`] joints.
///
/// # Panics
/// If a slice is shorter than the rig or the rig longer than [`MAX_JOINTS`]
/// (the caller checks both).
#[target_feature(enable = "avx2,fma")]
pub(super) fn to_model(
    rig: &Rig,
    locals: &[Quat],
    root_offset: Vec3,
    positions: &mut [Vec3],
    matrices: &mut [Affine3A],
) {
    let n = rig.len();
    debug_assert_eq!(rig.pivots().len(), n.div_ceil(LANES));
    assert!(
        n <= MAX_JOINTS && locals.len() >= n && positions.len() >= n && matrices.len() >= n,
        "local-to-model over {n} joints with short outputs"
    );
    let mut blocks = [const { MaybeUninit::<Block>::uninit() }; BLOCKS];
    let full = n / LANES;
    for (b, pivot) in rig.pivots().iter().enumerate() {
        let q = if b < full {
            let q = &locals[b * LANES..][..LANES];
            std::array::from_fn(|l| load_quat(&q[l]))
        } else {
            // The last block, padded with identities.
            let mut q = [Quat::IDENTITY; LANES];
            q[..n - b * LANES].copy_from_slice(&locals[b * LANES..n]);
            std::array::from_fn(|l| load_quat(&q[l]))
        };
        blocks[b].write(local_block(transpose(q), pivot));
    }
    // Every block of the rig's joints is written: the rig has one pivot
    // block and `locals` one chunk per block of `n` joints, `n <= MAX_JOINTS`.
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
    let xyz = _mm_setr_epi32(-1, -1, -1, 0);
    let mut last = root;
    for &j in &rig.order()[1..] {
        let j = usize::from(j);
        let p = usize::from(parents[j]);
        assert!(p < n, "joint {j}'s parent {p} is outside the rig");
        // SAFETY: `j` and `p` are below `n`, the length of `matrices` and
        // `positions` at least (asserted above); an `Affine3A` is 16
        // 16-byte aligned f32s; the coefficients are written (see
        // `coefficient`); the masked store writes the three floats of one
        // `Vec3`.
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
            let column = |k: usize| {
                _mm_fmadd_ps(
                    c2,
                    x(3 * k + 2),
                    _mm_fmadd_ps(c1, x(3 * k + 1), _mm_mul_ps(c0, x(3 * k))),
                )
            };
            let (m0, m1, m2) = (column(0), column(1), column(2));
            let t = _mm_fmadd_ps(c2, x(11), _mm_fmadd_ps(c1, x(10), _mm_fmadd_ps(c0, x(9), c3)));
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
            _mm_maskstore_ps(positions.as_mut_ptr().add(j).cast::<f32>(), xyz, at);
        }
    }
}

/// [`Keys::sample`](super::Keys::sample)'s rotations at `t` in `[0, 1)`:
/// the baseline's formulas with fused multiply-adds and shorter
/// polynomials for the sines and cosines ([`sinc_cos_of_square`]).
#[target_feature(enable = "avx2,fma")]
pub(super) fn sample(blocks: &Blocks, t: f32, out: &mut [Quat]) {
    let t = _mm_set1_ps(t);
    match blocks {
        Blocks::Linear(blocks) => {
            for (b, o) in blocks.iter().zip(out.chunks_mut(LANES)) {
                let x = _mm_mul_ps(t, b.half_angle.into());
                let (s_over_x, c) = sinc_cos_of_square(_mm_mul_ps(x, x));
                let s = _mm_mul_ps(x, s_over_x);
                let [ax, ay, az] = b.axis.map(__m128::from);
                let r = [_mm_mul_ps(ax, s), _mm_mul_ps(ay, s), _mm_mul_ps(az, s), c];
                store_quats(quat_mul(b.from.map(__m128::from), r), o);
            }
        }
        Blocks::Smooth(blocks) => {
            for (b, o) in blocks.iter().zip(out.chunks_mut(LANES)) {
                let [ca, cb, cc] = b.cubic;
                let at = |k: usize| {
                    let h = _mm_fmadd_ps(_mm_fmadd_ps(ca[k].into(), t, cb[k].into()), t, cc[k].into());
                    _mm_mul_ps(h, t)
                };
                let h = [at(0), at(1), at(2)];
                store_quats(quat_mul(b.from.map(__m128::from), exp(h)), o);
            }
        }
    }
}

/// `exp(h)` of a block of rotation vectors (D9): the polynomials in lanes
/// when every lane's half angle is at most π/2, else
/// [`exp_one`](super::rig::exp_one) lane by lane, as the baseline does.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn exp([x, y, z]: [__m128; 3]) -> [__m128; 4] {
    use std::f32::consts::FRAC_PI_2;
    let x2 = _mm_mul_ps(
        _mm_set1_ps(0.25),
        _mm_fmadd_ps(z, z, _mm_fmadd_ps(y, y, _mm_mul_ps(x, x))),
    );
    if _mm_movemask_ps(_mm_cmpgt_ps(x2, _mm_set1_ps(FRAC_PI_2 * FRAC_PI_2))) != 0 {
        let (x, y, z) = (F4::from(x), F4::from(y), F4::from(z));
        let q: [__m128; LANES] =
            std::array::from_fn(|l| load_quat(&super::rig::exp_one(Vec3::new(x[l], y[l], z[l]))));
        return transpose(q);
    }
    let (s_over_x, c) = sinc_cos_of_square(x2);
    let k = _mm_mul_ps(_mm_set1_ps(0.5), s_over_x);
    [_mm_mul_ps(x, k), _mm_mul_ps(y, k), _mm_mul_ps(z, k), c]
}

/// `(sin x / x, cos x)` from `x2 = x²`, `x` in `[0, π/2]`, by Horner's
/// rule in fused multiply-adds: near-minimax polynomials in `x²` of degrees
/// 4 and 5 (Chebyshev fits on `[0, π²/4]`, by mpmath's `chebyfit`), within
/// 4.3e-9 and 2.3e-10 of the true values there, below an f32's rounding
/// (evaluated in f32 from a rounded `x²`, within 1.1e-7: tested); both are
/// exactly 1 at 0. Four and five steps where the baseline's Taylor
/// polynomials take six and seven.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn sinc_cos_of_square(x2: __m128) -> (__m128, __m128) {
    let horner = |first: f32, rest: &[f32]| {
        rest.iter().fold(_mm_set1_ps(first), |acc, &k| {
            _mm_fmadd_ps(acc, x2, _mm_set1_ps(k))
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
fn quat_mul([x0, y0, z0, w0]: [__m128; 4], [x1, y1, z1, w1]: [__m128; 4]) -> [__m128; 4] {
    [
        _mm_fmadd_ps(
            w0,
            x1,
            _mm_fmadd_ps(x0, w1, _mm_fmsub_ps(y0, z1, _mm_mul_ps(z0, y1))),
        ),
        _mm_fmadd_ps(
            w0,
            y1,
            _mm_fmadd_ps(y0, w1, _mm_fmsub_ps(z0, x1, _mm_mul_ps(x0, z1))),
        ),
        _mm_fmadd_ps(
            w0,
            z1,
            _mm_fmadd_ps(z0, w1, _mm_fmsub_ps(x0, y1, _mm_mul_ps(y0, x1))),
        ),
        _mm_fnmadd_ps(
            z0,
            z1,
            _mm_fnmadd_ps(y0, y1, _mm_fmsub_ps(w0, w1, _mm_mul_ps(x0, x1))),
        ),
    ]
}

/// Lanes `[x, y, z, w]` into as many quaternions as `out` holds (at most
/// [`LANES`]).
#[target_feature(enable = "avx2,fma")]
#[inline]
fn store_quats(q: [__m128; 4], out: &mut [Quat]) {
    for (o, v) in out.iter_mut().zip(transpose(q)) {
        // SAFETY: a `Quat` is four f32s, 16-byte aligned.
        unsafe { _mm_store_ps(std::ptr::from_mut(o).cast::<f32>(), v) };
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::skeleton::Skeleton;

    /// A random skeleton of `n` joints (chains with branches, as the
    /// benchmark's) and random unit local rotations.
    pub(in crate::animate) fn random_rig(n: usize, seed: u64) -> (Rig, Vec<Quat>) {
        let mut s = seed;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut text = String::from("j0 - 0 1 0\n");
        let mut rest = vec![glam::DVec3::Y];
        for i in 1..n {
            let p = if next() < 0.2 {
                i - 1
            } else {
                ((next() + 0.5) * i as f64) as usize
            };
            let at = rest[p] + glam::DVec3::new(next(), next(), next()) * 0.6 + glam::DVec3::splat(1e-3);
            rest.push(at);
            text.push_str(&format!("j{i} j{p} {} {} {}\n", at.x, at.y, at.z));
        }
        let skel = Skeleton::parse("random.pts", text.as_bytes()).unwrap();
        let locals = (0..n)
            .map(|_| {
                Quat::from_xyzw(next() as f32, next() as f32, next() as f32, next() as f32 + 0.6).normalize()
            })
            .collect();
        (Rig::new(&skel), locals)
    }

    #[test]
    fn shorter_polynomials_are_accurate_over_a_quarter_turn() {
        if !available() {
            return;
        }
        let mut worst = 0.0f64;
        for i in 0..=10_000 {
            let x = f64::from(i) / 10_000.0 * std::f64::consts::FRAC_PI_2;
            // SAFETY: `available()` checked above.
            let (s, c) = unsafe { sinc_cos_of_square(_mm_set1_ps((x * x) as f32)) };
            let (s, c) = (f64::from(F4::from(s).x) * x, f64::from(F4::from(c).x));
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 1.2e-7, "worst error {worst:e}");
        // SAFETY: as above.
        let (s, c) = unsafe { sinc_cos_of_square(_mm_set1_ps(0.0)) };
        assert_eq!((F4::from(s).x, F4::from(c).x), (1.0, 1.0));
    }

    #[test]
    fn agrees_with_the_baseline_copy_on_random_skeletons() {
        if !available() {
            return;
        }
        for (case, n) in [1usize, 2, 3, 4, 5, 7, 8, 13, 20, 33, 67, 100, MAX_JOINTS]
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
