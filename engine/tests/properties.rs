//! Property tests over random skeletons (2 to 64 joints, point-file lines in
//! random order) and random poses with the reference bone lengths.

use std::f64::consts::PI;
use std::fmt::Write;
use std::num::NonZeroU32;

use engine::pose::{bone_lengths, joint_positions};
use engine::reference::reference_joint_positions;
use engine::{Pose, Skeleton, Transition};
use glam::{DQuat, DVec3};
use proptest::prelude::*;

/// A random skeleton and two random poses of it, as point-file texts.
#[derive(Debug, Clone)]
struct Case {
    rest: String,
    a: String,
    b: String,
    /// Positions of A and B by joint index `j{i}`.
    a_positions: Vec<DVec3>,
    b_positions: Vec<DVec3>,
    t: f64,
}

fn direction(v: (f64, f64, f64), axis_aligned: bool) -> DVec3 {
    let d = DVec3::new(v.0, v.1, v.2);
    let d = if d.length() < 0.1 { DVec3::Y } else { d.normalize() };
    if !axis_aligned {
        return d;
    }
    // Snap to the dominant axis: bones parallel and opposite to their
    // parents' carried bones, the degenerate cases of D4.
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        DVec3::X * d.x.signum()
    } else if a.y >= a.z {
        DVec3::Y * d.y.signum()
    } else {
        DVec3::Z * d.z.signum()
    }
}

/// Positions of a skeleton whose joint `i` hangs from `parents[i]` with a bone
/// of `lengths[i]` along `dirs[i]`.
fn place(root: DVec3, parents: &[usize], lengths: &[f64], dirs: &[DVec3]) -> Vec<DVec3> {
    let mut p = vec![root; parents.len()];
    for i in 1..parents.len() {
        p[i] = p[parents[i]] + dirs[i] * lengths[i];
    }
    p
}

fn text(order: &[usize], parents: &[usize], positions: &[DVec3]) -> String {
    let mut s = String::from("# generated\n");
    for &i in order {
        let parent = if i == 0 {
            "-".to_owned()
        } else {
            format!("j{}", parents[i])
        };
        let p = positions[i];
        writeln!(s, "j{i}\t{parent} {} {} {}", p.x, p.y, p.z).unwrap();
    }
    s
}

type Triple = (f64, f64, f64);

fn triple() -> impl Strategy<Value = Triple> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
}

fn case() -> impl Strategy<Value = Case> {
    (2usize..=64, any::<bool>()).prop_flat_map(|(n, axis_aligned)| {
        let vecs = || proptest::collection::vec(triple(), n);
        (
            proptest::collection::vec(0.0..1.0f64, n),
            proptest::collection::vec(0.05..1.0f64, n),
            (vecs(), vecs(), vecs()),
            (triple(), triple(), triple()),
            Just((0..n).collect::<Vec<_>>()).prop_shuffle(),
            0.0..1.0f64,
        )
            .prop_map(move |(pick, lengths, (rd, ad, bd), (r0, a0, b0), order, t)| {
                let parents: Vec<usize> = (0..n)
                    .map(|i| {
                        if i == 0 {
                            0
                        } else {
                            ((pick[i] * i as f64) as usize).min(i - 1)
                        }
                    })
                    .collect();
                let dirs =
                    |v: &[Triple]| -> Vec<DVec3> { v.iter().map(|&v| direction(v, axis_aligned)).collect() };
                let root = |v: Triple| DVec3::new(v.0, v.1 + 1.0, v.2);
                let rest = place(root(r0), &parents, &lengths, &dirs(&rd));
                let a_positions = place(root(a0), &parents, &lengths, &dirs(&ad));
                let b_positions = place(root(b0), &parents, &lengths, &dirs(&bd));
                Case {
                    rest: text(&order, &parents, &rest),
                    a: text(&order, &parents, &a_positions),
                    b: text(&order, &parents, &b_positions),
                    a_positions,
                    b_positions,
                    t,
                }
            })
    })
}

struct Loaded {
    rest: Skeleton,
    a: Pose,
    b: Pose,
    /// Joint id of `j{i}`.
    ids: Vec<usize>,
}

fn load(c: &Case) -> Loaded {
    let rest = Skeleton::parse("rest.pts", c.rest.as_bytes()).expect("valid rest");
    let pose =
        |name, text: &str| Pose::from_skeleton(&rest, &Skeleton::parse(name, text.as_bytes()).unwrap());
    let a = pose("a.pts", &c.a).expect("valid A");
    let b = pose("b.pts", &c.b).expect("valid B");
    let ids = (0..rest.len())
        .map(|i| rest.find(&format!("j{i}")).unwrap())
        .collect();
    Loaded { rest, a, b, ids }
}

fn positions_at(l: &Loaded, tr: &Transition, t: f64) -> Vec<DVec3> {
    let n = l.rest.len();
    let mut locals = vec![DQuat::IDENTITY; n];
    let mut worlds = locals.clone();
    let mut pos = vec![DVec3::ZERO; n];
    let root = tr.sample(t, &mut locals);
    assert!(locals.iter().all(|q| !q.is_nan()));
    joint_positions(&l.rest, &locals, root, &mut worlds, &mut pos);
    pos
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn ends_match_the_pose_files_and_bones_keep_their_length(c in case()) {
        let l = load(&c);
        let tr = Transition::between(&l.a, &l.b, NonZeroU32::new(8).unwrap());
        for kf in tr.keyframes() {
            prop_assert!((0.0..=PI).contains(&kf.angle), "angle {}", kf.angle);
            prop_assert!((kf.axis.length() - 1.0).abs() < 1e-9);
        }
        let rest_lengths = bone_lengths(&l.rest, &l.rest.joints().iter().map(|j| j.rest).collect::<Vec<_>>());
        for t in [0.0, c.t, 0.5, 1.0] {
            let pos = positions_at(&l, &tr, t);
            prop_assert!(pos.iter().all(|p| p.is_finite()));
            for (got, want) in bone_lengths(&l.rest, &pos).iter().zip(&rest_lengths) {
                prop_assert!((got - want).abs() <= 1e-9 * want.max(1.0), "t={t}: {got} vs {want}");
            }
            let target = if t == 0.0 { Some(&c.a_positions) } else if t == 1.0 { Some(&c.b_positions) } else { None };
            if let Some(target) = target {
                for (i, want) in target.iter().enumerate() {
                    let got = pos[l.ids[i]];
                    prop_assert!((got - *want).length() < 1e-5, "t={t} j{i}: {got} vs {want}");
                }
            }
        }
    }

    /// D8: the paper's literal recursion agrees with the quaternion path.
    #[test]
    fn the_reference_path_agrees_with_quaternion_kinematics(c in case()) {
        let l = load(&c);
        let tr = Transition::between(&l.a, &l.b, NonZeroU32::new(8).unwrap());
        for t in [0.0, c.t, 1.0] {
            let fast = positions_at(&l, &tr, t);
            let slow = reference_joint_positions(&l.rest, &tr, t);
            for (f, s) in fast.iter().zip(&slow) {
                prop_assert!((*f - *s).length() < 1e-9, "t={t}: {f} vs {s}");
            }
        }
    }

    /// D7: a transition that interrupts another starts on the last frame
    /// shown (no pop) and ends exactly on its target's canonical rotations.
    #[test]
    fn interruptions_neither_pop_nor_drift(c in case()) {
        let l = load(&c);
        let n = l.rest.len();
        let tr = Transition::between(&l.a, &l.b, NonZeroU32::new(8).unwrap());
        let mut shown = vec![DQuat::IDENTITY; n];
        let root = tr.sample(c.t, &mut shown);
        let back = Transition::from_current(&shown, root, &l.a, NonZeroU32::new(5).unwrap());
        let mut first = vec![DQuat::IDENTITY; n];
        prop_assert_eq!(back.step(0, &mut first), root);
        prop_assert_eq!(&first, &shown);
        let mut last = vec![DQuat::IDENTITY; n];
        prop_assert_eq!(back.step(5, &mut last), l.a.root_offset);
        prop_assert_eq!(&last, &l.a.locals);
    }
}
