//! D10's two-bone IK: both legs of one character solved toward planted
//! targets (the per-character cost of the feet pass, FK of the legs not
//! included). Target on this machine: under 0.2 µs for two legs.

use criterion::{Criterion, criterion_group, criterion_main};
use engine::ik::solve_two_bone;
use glam::DVec3;
use std::hint::black_box;

fn legs(c: &mut Criterion) {
    // The biped's legs (assets/skeleton/rest.pts), knees slightly bent, and
    // targets a few centimetres off, as a planted foot asks mid-stride.
    let legs = [
        (
            DVec3::new(0.10, 0.93, 0.0),
            DVec3::new(0.11, 0.52, 0.03),
            DVec3::new(0.11, 0.09, -0.02),
            DVec3::new(0.12, 0.09, 0.01),
        ),
        (
            DVec3::new(-0.10, 0.93, 0.0),
            DVec3::new(-0.11, 0.52, 0.02),
            DVec3::new(-0.11, 0.10, -0.03),
            DVec3::new(-0.10, 0.09, -0.05),
        ),
    ];
    c.bench_function("ik_two_legs", |b| {
        b.iter(|| {
            for &(hip, knee, ankle, target) in black_box(&legs) {
                black_box(solve_two_bone(hip, knee, ankle, target, DVec3::Z));
            }
        });
    });
}

criterion_group!(benches, legs);
criterion_main!(benches);
