//! The simulation's tick over a crowd of 1,000 characters (AI, sampling,
//! layers, locomotion), with planted feet (D10) and without: the
//! difference is the feet pass (forward kinematics of each body, locks,
//! two-bone IK of both legs). `cargo bench -p sim --bench tick`.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use sim::input::TickInput;
use sim::{Content, World};

fn crowd(c: &mut Criterion) {
    let content = Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).expect("assets");
    for (name, plant) in [("tick_1000_feet_on", true), ("tick_1000_feet_off", false)] {
        let mut world = World::crowd(&content, 7, 1000).expect("crowd");
        world.plant = plant;
        // Past the start, so every character is in motion.
        for _ in 0..120 {
            world.step(&content, TickInput::default());
        }
        c.bench_function(name, |b| b.iter(|| world.step(&content, TickInput::default())));
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = crowd
}
criterion_main!(benches);
