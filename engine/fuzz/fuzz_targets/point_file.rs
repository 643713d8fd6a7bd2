//! Fuzzes the point-file parser (D2) and everything built on a file it
//! accepts. The input is a reference file, optionally followed by a NUL byte
//! and a pose file. Nothing may panic; an accepted pair must give finite
//! rotations and positions, and the reference path must agree with the
//! quaternion path.
#![no_main]

use std::num::NonZeroU32;

use engine::pose::joint_positions;
use engine::reference::reference_joint_positions;
use engine::{Pose, Skeleton, Transition};
use glam::{DQuat, DVec3};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (rest_bytes, pose_bytes) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let Ok(rest) = Skeleton::parse("rest.pts", rest_bytes) else {
        return;
    };
    let pose_skeleton = match pose_bytes {
        Some(bytes) => match Skeleton::parse("pose.pts", bytes) {
            Ok(s) => s,
            Err(_) => return,
        },
        None => rest.clone(),
    };
    let Ok(pose) = Pose::from_skeleton(&rest, &pose_skeleton) else {
        return;
    };
    assert!(pose.locals.iter().all(|q| q.is_finite() && q.is_normalized()));
    let tr = Transition::between(&Pose::rest(&rest), &pose, NonZeroU32::new(4).unwrap());
    let n = rest.len();
    let mut locals = vec![DQuat::IDENTITY; n];
    let mut worlds = locals.clone();
    let mut positions = vec![DVec3::ZERO; n];
    let root = tr.step(2, &mut locals);
    joint_positions(&rest, &locals, root, &mut worlds, &mut positions);
    let slow = reference_joint_positions(&rest, &tr, 0.5);
    for (f, s) in positions.iter().zip(&slow) {
        assert!(f.is_finite() && s.is_finite());
        // Positions reach 1e9 m: compare relative to their size.
        assert!((*f - *s).length() <= 1e-6 * f.length().max(1.0), "{f} vs {s}");
    }
});
