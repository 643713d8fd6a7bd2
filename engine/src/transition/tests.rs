//! The transitions' tests: the worked example, the ends, composition, the smooth (Hermite) form.

use super::*;
use crate::pose::{joint_positions, world_rotations};
use crate::rotation::{angle_between, swing};
use crate::skeleton::Skeleton;

fn n(k: u32) -> NonZeroU32 {
    NonZeroU32::new(k).unwrap()
}

fn paper() -> (Skeleton, Pose) {
    let rest = Skeleton::parse("rest.pts", b"j1 - 0 0 0\nj2 j1 0 1 0\nj3 j2 0 2 0\n").unwrap();
    let b = Skeleton::parse("b.pts", b"j1 - 0 0 0\nj2 j1 1 0 0\nj3 j2 1 0 1\n").unwrap();
    let pose = Pose::from_skeleton(&rest, &b).unwrap();
    (rest, pose)
}

/// technique.md part 4: the paper's figures 5 to 7 with numbers.
#[test]
fn worked_example_at_half_way() {
    let (rest, b) = paper();
    let tr = Transition::between(&Pose::rest(&rest), &b, n(2));
    let kf = tr.keyframes();
    assert_eq!(kf[0].angle, 0.0);
    assert!((kf[1].angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!((kf[1].axis - DVec3::NEG_Z).length() < 1e-12);
    assert!((kf[2].axis - DVec3::X).length() < 1e-12);

    let mut locals = vec![DQuat::IDENTITY; 3];
    let mut worlds = locals.clone();
    let mut pos = vec![DVec3::ZERO; 3];
    let root = tr.step(1, &mut locals);
    joint_positions(&rest, &locals, root, &mut worlds, &mut pos);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let want = [
        DVec3::ZERO,
        DVec3::new(h, h, 0.0),
        DVec3::new(0.5 + h, 0.5 + h, h),
    ];
    for (p, w) in pos.iter().zip(want) {
        assert!((*p - w).length() < 1e-6, "{p} vs {w}");
    }
    // Holding j3's *world* axis (0, -1, 0) fixed instead gives another
    // motion: technique.md's (1.207107, 1.414214, 0.5).
    let other = pos[1]
        + DQuat::from_axis_angle(DVec3::NEG_Y, std::f64::consts::FRAC_PI_4) * (worlds[1] * rest.bone(2));
    assert!(
        (other - DVec3::new(0.5 + h, 2.0 * h, 0.5)).length() < 1e-6,
        "{other}"
    );
}

#[test]
fn ends_are_exact_and_steps_clamp() {
    let (rest, b) = paper();
    let a = Pose::rest(&rest);
    let tr = Transition::between(&a, &b, n(3));
    let mut l = vec![DQuat::IDENTITY; 3];
    tr.step(0, &mut l);
    assert_eq!(l, a.locals);
    tr.step(3, &mut l);
    assert_eq!(l, b.locals);
    tr.step(99, &mut l);
    assert_eq!(l, b.locals);
    tr.sample(f64::NAN, &mut l);
    assert_eq!(l, a.locals);
    assert_eq!(step_fraction(1, n(4)), 0.25);
}

#[test]
fn in_betweens_are_the_slerp() {
    let (rest, b) = paper();
    let tr = Transition::between(&Pose::rest(&rest), &b, n(10));
    let mut l = vec![DQuat::IDENTITY; 3];
    for k in 0..=10 {
        let t = f64::from(k) / 10.0;
        tr.sample(t, &mut l);
        for (got, end) in l.iter().zip(&b.locals) {
            let s = DQuat::IDENTITY.slerp(*end, t);
            assert!(angle_between(*got, s) < 1e-9);
        }
    }
}

/// Three poses of a two-bone arm, the forearm bending by a different amount in each.
///
/// The upper arm points along +Y, then +X, then +Z.
fn octant_poses() -> (Skeleton, [Pose; 3]) {
    let rest = Skeleton::parse("r.pts", b"root - 0 0 0\nupper root 0 1 0\nfore upper 0 2 0\n").unwrap();
    let p = |name: &str, text: &str| {
        Pose::from_skeleton(&rest, &Skeleton::parse(name, text.as_bytes()).unwrap()).unwrap()
    };
    let a = p("a.pts", "root - 0 0 0\nupper root 0 1 0\nfore upper 0.6 1.8 0\n");
    let b = p("b.pts", "root - 0 0 0\nupper root 1 0 0\nfore upper 1.8 0 0.6\n");
    let c = p("c.pts", "root - 0 0 0\nupper root 0 0 1\nfore upper 0 0.6 1.8\n");
    (rest, [a, b, c])
}

/// D7: chaining A → B → C → A by composition leaves every local rotation on A's canonical value.
///
/// For 10,000 laps, each transition starting from the current rotations.
#[test]
fn composed_laps_do_not_drift() {
    let (rest, [a, b, c]) = octant_poses();
    let mut current = a.locals.clone();
    let mut root = a.root_offset;
    let mut scratch = current.clone();
    for _ in 0..10_000 {
        for target in [&b, &c, &a] {
            let tr = Transition::from_current(&current, root, target, n(4));
            for k in 1..=4 {
                root = tr.step(k, &mut scratch);
            }
            current.copy_from_slice(&scratch);
        }
    }
    assert_eq!(current.len(), rest.len());
    for (j, (got, want)) in current.iter().zip(&a.locals).enumerate() {
        let drift = angle_between(*got, *want);
        assert!(drift <= 1e-5, "joint {j} drifted {drift} rad");
    }
}

/// Why D3 exists: the literal method twists each bone about itself on every lap.
///
/// It extracts each transition directly from the two pose files as world swings
/// and stacks them onto the character: after A → B → C → A each bone's
/// direction comes back, twisted by the area of the spherical triangle swept
/// (here an octant, π/2), and again on every lap.
#[test]
fn literal_world_swings_do_drift() {
    let (rest, [a, b, c]) = octant_poses();
    let positions = |p: &Pose| {
        let mut w = vec![DQuat::IDENTITY; 3];
        let mut x = vec![DVec3::ZERO; 3];
        joint_positions(&rest, &p.locals, p.root_offset, &mut w, &mut x);
        x
    };
    // The literal transition between two pose files: T(root) = I,
    // T(j) = swing(T(parent) · bone_A(j), bone_B(j)) · T(parent).
    let literal = |from: &[DVec3], to: &[DVec3]| {
        let mut t = vec![DQuat::IDENTITY; 3];
        for &j in rest.order() {
            if let Some(p) = rest.parent(j) {
                let s = swing(t[p] * (from[j] - from[p]), to[j] - to[p]);
                t[j] = (s * t[p]).normalize();
            }
        }
        t
    };
    let (pa, pb, pc) = (positions(&a), positions(&b), positions(&c));
    let lap = [literal(&pa, &pb), literal(&pb, &pc), literal(&pc, &pa)];
    let mut world = vec![DQuat::IDENTITY; 3];
    world_rotations(&rest, &a.locals, &mut world);
    let start = world.clone();
    let mut twist_after = Vec::new();
    for _ in 0..3 {
        for t in &lap {
            for j in 0..3 {
                world[j] = (t[j] * world[j]).normalize();
            }
        }
        // The upper arm points where it started...
        assert!((world[1] * DVec3::Y - start[1] * DVec3::Y).length() < 1e-9);
        twist_after.push(angle_between(world[1], start[1]));
    }
    // ...but has twisted about itself by a quarter turn more each lap
    // (angles fold into [0, π]: π/2, π, 3π/2 ≡ π/2).
    let quarter = std::f64::consts::FRAC_PI_2;
    for (got, want) in twist_after.iter().zip([quarter, 2.0 * quarter, quarter]) {
        assert!((got - want).abs() < 1e-9, "{twist_after:?}");
    }
}
/// A two-joint arm whose forearm folds by almost π between the poses
/// (the inverse Jacobian's hardest case).
pub(crate) fn folding_arm() -> (Skeleton, Pose, Pose) {
    let rest = Skeleton::parse("r.pts", b"root - 0 1 0\nupper root 0 2 0\nfore upper 0 3 0\n").unwrap();
    let p = |name: &str, text: &str| {
        Pose::from_skeleton(&rest, &Skeleton::parse(name, text.as_bytes()).unwrap()).unwrap()
    };
    let a = p(
        "a.pts",
        "root - 0 1 0\nupper root 0.6 1.8 0\nfore upper 1.4 2.4 0.1\n",
    );
    let b = p(
        "b.pts",
        "root - 0.3 1.2 -0.4\nupper root 1.3 1.2 -0.4\nfore upper 0.3 1.2 -0.39\n",
    );
    (rest, a, b)
}

fn velocity(angular: [DVec3; 3], root: DVec3) -> Velocity {
    Velocity {
        angular: angular.to_vec(),
        root,
    }
}

/// D9's special case: slopes equal to the secant are D4's line.
#[test]
fn hermite_with_the_linear_velocities_is_the_linear_transition() {
    let (_, a, b) = folding_arm();
    let linear = Transition::between(&a, &b, n(6));
    let mut w = [DVec3::ZERO; 3];
    let root = linear.velocity(0.3, &mut w);
    let v = velocity(w, root);
    let smooth = Transition::hermite(&a.locals, a.root_offset, &v, &b, &v, n(6));
    assert!(!smooth.is_linear() && linear.is_linear());
    assert_eq!(smooth.keyframes(), linear.keyframes());
    let (mut x, mut y) = ([DQuat::IDENTITY; 3], [DQuat::IDENTITY; 3]);
    for k in 0..=60 {
        let t = f64::from(k) / 60.0;
        let (rx, ry) = (smooth.sample(t, &mut x), linear.sample(t, &mut y));
        assert!((rx - ry).length() < 1e-12, "t = {t}");
        for (p, q) in x.iter().zip(&y) {
            assert!(angle_between(*p, *q) < 1e-12, "t = {t}");
        }
    }
}

/// Exact at both ends, in rotations and in velocities (through
/// `J_r(Δ)⁻¹`, here at an angle near π).
#[test]
fn hermite_ends_are_exact_in_pose_and_velocity() {
    let (_, a, b) = folding_arm();
    assert!(Transition::between(&a, &b, n(1)).keyframes()[2].angle > 3.0);
    let start = velocity(
        [
            DVec3::ZERO,
            DVec3::new(0.02, -0.05, 0.01),
            DVec3::new(0.1, 0.0, -0.03),
        ],
        DVec3::new(0.01, 0.0, -0.02),
    );
    let end = velocity(
        [
            DVec3::ZERO,
            DVec3::new(-0.04, 0.0, 0.06),
            DVec3::new(0.0, 0.08, 0.05),
        ],
        DVec3::new(0.0, 0.03, 0.0),
    );
    let tr = Transition::hermite(&a.locals, a.root_offset, &start, &b, &end, n(9));
    let mut l = [DQuat::IDENTITY; 3];
    assert_eq!(tr.step(0, &mut l), a.root_offset);
    assert_eq!(l.as_slice(), a.locals.as_slice());
    assert_eq!(tr.step(9, &mut l), b.root_offset);
    assert_eq!(l.as_slice(), b.locals.as_slice());
    let mut w = [DVec3::ZERO; 3];
    for (t, want) in [(0.0, &start), (1.0, &end)] {
        let root = tr.velocity(t, &mut w);
        assert!((root - want.root).length() < 1e-15);
        for (got, want) in w.iter().zip(&want.angular) {
            assert!((*got - *want).length() < 1e-12, "t = {t}: {got} vs {want}");
        }
    }
}

/// `velocity` is the derivative of `sample`.
///
/// The body-frame rotation vector of `L(t)⁻¹ · L(t + ε)` over `ε · n` ticks,
/// and the root's difference quotient.
#[test]
fn velocity_is_the_derivative_of_sample() {
    let (_, a, b) = folding_arm();
    let start = velocity(
        [
            DVec3::ZERO,
            DVec3::new(0.3, -0.5, 0.1),
            DVec3::new(0.4, 0.2, -0.3),
        ],
        DVec3::new(0.1, 0.0, -0.2),
    );
    let end = velocity(
        [DVec3::ZERO, DVec3::new(-0.2, 0.1, 0.6), DVec3::new(0.0, 0.5, 0.5)],
        DVec3::new(0.0, 0.3, 0.1),
    );
    let tr = Transition::hermite(&a.locals, a.root_offset, &start, &b, &end, n(4));
    let e = 1e-6;
    let (mut l0, mut l1, mut w) = ([DQuat::IDENTITY; 3], [DQuat::IDENTITY; 3], [DVec3::ZERO; 3]);
    for k in 1..20 {
        let t = f64::from(k) / 20.0;
        let r0 = tr.sample(t - e, &mut l0);
        let r1 = tr.sample(t + e, &mut l1);
        let root = tr.velocity(t, &mut w);
        assert!(((r1 - r0) / (2.0 * e * 4.0) - root).length() < 1e-7);
        for j in 0..3 {
            let d = AxisAngle::from_quat(l0[j].conjugate() * l1[j]);
            let numeric = d.axis * d.angle / (2.0 * e * 4.0);
            assert!(
                (numeric - w[j]).length() < 1e-6,
                "t = {t} joint {j}: {numeric} vs {}",
                w[j]
            );
        }
    }
}

/// D7 with D9: interrupting a smooth transition neither pops nor kinks, and ends on its target.
///
/// The interruption starts from the current rotations and velocities; the end
/// is exact.
#[test]
fn a_smooth_interruption_neither_pops_nor_kinks() {
    let (_, a, b) = folding_arm();
    let start = velocity(
        [DVec3::ZERO, DVec3::new(0.1, 0.0, 0.2), DVec3::X * 0.3],
        DVec3::Y * 0.05,
    );
    let tr = Transition::hermite(&a.locals, a.root_offset, &start, &b, &Velocity::zero(3), n(10));
    let mut current = [DQuat::IDENTITY; 3];
    let root = tr.sample(0.37, &mut current);
    let mut w = [DVec3::ZERO; 3];
    let root_velocity = tr.velocity(0.37, &mut w);
    let now = velocity(w, root_velocity);
    let back = Transition::hermite(&current, root, &now, &a, &Velocity::zero(3), n(7));
    let mut first = [DQuat::IDENTITY; 3];
    assert_eq!(back.step(0, &mut first), root);
    assert_eq!(first, current);
    let mut w0 = [DVec3::ZERO; 3];
    let r0 = back.velocity(0.0, &mut w0);
    assert!((r0 - now.root).length() < 1e-15);
    for (x, y) in w0.iter().zip(&now.angular) {
        assert!((*x - *y).length() < 1e-15);
    }
    let mut last = [DQuat::IDENTITY; 3];
    assert_eq!(back.step(7, &mut last), a.root_offset);
    assert_eq!(last.as_slice(), a.locals.as_slice());
}

/// D6: a retargeted smooth transition is the original's, joint by joint through the map.
///
/// The root is scaled; a retargeted linear one is still `from_current`'s.
#[test]
fn retargeting_carries_the_tangents() {
    let (_, a, b) = folding_arm();
    let start = velocity(
        [DVec3::ZERO, DVec3::new(0.1, 0.0, 0.2), DVec3::X * 0.3],
        DVec3::Y * 0.05,
    );
    let end = velocity([DVec3::ZERO, DVec3::Z * 0.2, DVec3::Y * 0.1], DVec3::X * 0.02);
    let tr = Transition::hermite(&a.locals, a.root_offset, &start, &b, &end, n(5));
    let map = Retarget {
        map: vec![0, 2, 1],
        root_scale: 2.0,
    };
    let re = tr.retarget(&map);
    let (mut x, mut y) = ([DQuat::IDENTITY; 3], [DQuat::IDENTITY; 3]);
    let (mut wx, mut wy) = ([DVec3::ZERO; 3], [DVec3::ZERO; 3]);
    for k in 0..=10 {
        let t = f64::from(k) / 10.0;
        let rx = tr.sample(t, &mut x);
        let ry = re.sample(t, &mut y);
        assert!((rx * 2.0 - ry).length() < 1e-12);
        assert_eq!([x[0], x[2], x[1]], y);
        let vx = tr.velocity(t, &mut wx);
        let vy = re.velocity(t, &mut wy);
        assert!((vx * 2.0 - vy).length() < 1e-12);
        assert_eq!([wx[0], wx[2], wx[1]], wy);
    }
    let linear = Transition::between(&a, &b, n(5));
    let to = Pose {
        name: String::new(),
        locals: vec![b.locals[0], b.locals[2], b.locals[1]],
        root_offset: b.root_offset * 2.0,
    };
    let want = Transition::from_current(
        &[a.locals[0], a.locals[2], a.locals[1]],
        a.root_offset * 2.0,
        &to,
        n(5),
    );
    assert_eq!(linear.retarget(&map), want);
}

/// Rewriting a transition in place gives what building one gives, and keeps its storage.
///
/// The smooth form's curves are gone when it is made linear again.
#[test]
fn a_transition_rewritten_in_place_is_the_one_built() {
    let (_, a, b) = folding_arm();
    let v = velocity([DVec3::new(0.1, -0.2, 0.05); 3], DVec3::new(0.0, 0.01, 0.0));
    let mut tr = Transition::with_capacity(3);
    assert_eq!(tr.keyframes().len(), 0);
    tr.set_hermite(&a.locals, a.root_offset, &v, &b, &v, n(7));
    assert_eq!(
        tr,
        Transition::hermite(&a.locals, a.root_offset, &v, &b, &v, n(7))
    );
    let storage = tr.from_locals().as_ptr();
    tr.set_from_current(&b.locals, b.root_offset, &a, n(4));
    assert_eq!(tr, Transition::from_current(&b.locals, b.root_offset, &a, n(4)));
    assert!(tr.is_linear() && tr.cubics().is_none());
    tr.set_hermite(&b.locals, b.root_offset, &v, &a, &v, n(5));
    assert_eq!(
        tr,
        Transition::hermite(&b.locals, b.root_offset, &v, &a, &v, n(5))
    );
    assert_eq!(tr.from_locals().as_ptr(), storage, "the storage is kept");
}

/// The folding arm's smooth transition (nine steps, the same velocity at
/// both ends), and its two poses.
fn smooth_folding() -> (Transition, Pose, Pose) {
    let (_, a, b) = folding_arm();
    let v = velocity(
        [
            DVec3::new(0.01, 0.02, -0.03),
            DVec3::new(0.02, -0.05, 0.01),
            DVec3::new(0.1, 0.0, -0.03),
        ],
        DVec3::ZERO,
    );
    let tr = Transition::hermite(&a.locals, a.root_offset, &v, &b, &v, n(9));
    (tr, a, b)
}

/// The smooth form samples its joints two at a time in the lanes of a pair.
///
/// The last of an odd count goes alone; each has the bits of its own
/// `L_A(j) · exp(h_j(t))`, normalised, `w` made positive.
#[test]
fn smooth_joints_sampled_in_pairs_have_the_bits_of_one_at_a_time() {
    let (tr, a, _) = smooth_folding();
    let cubics = tr.cubics().expect("smooth");
    let mut l = [DQuat::IDENTITY; 3];
    for k in 1..9 {
        let t = f64::from(k) / 9.0;
        tr.sample(t, &mut l);
        for (j, got) in l.iter().enumerate() {
            // The cubic as glam's operators write it (`at` runs the shared formula).
            let h = &cubics[j];
            let at = ((h.a * t + h.b) * t + h.c) * t;
            assert_eq!(
                at.to_array().map(f64::to_bits),
                h.at(t).to_array().map(f64::to_bits)
            );
            let one = positive_w((a.locals[j] * exp(at)).normalize());
            assert_eq!(
                got.to_array().map(f64::to_bits),
                one.to_array().map(f64::to_bits),
                "t = {t}, joint {j}"
            );
        }
    }
}

/// One joint sampled alone has the bits of the whole pose's sampling, at
/// the ends, between them and past them, linear and smooth (the smooth
/// one's joints two at a time in lanes, the last alone).
#[test]
fn a_joint_sampled_alone_has_the_bits_of_the_whole_pose() {
    let (smooth, a, b) = smooth_folding();
    let linear = Transition::between(&a, &b, n(7));
    let mut l = [DQuat::IDENTITY; 3];
    for tr in [&smooth, &linear] {
        for k in -2..=14 {
            let t = f64::from(k) / 12.0;
            tr.sample(t, &mut l);
            for (j, whole) in l.iter().enumerate() {
                assert_eq!(
                    tr.sample_joint(t, j).to_array().map(f64::to_bits),
                    whole.to_array().map(f64::to_bits),
                    "t = {t}, joint {j}"
                );
            }
        }
        assert_eq!(tr.sample_joint(f64::NAN, 1), tr.from_locals()[1]);
    }
}
