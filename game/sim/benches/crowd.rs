//! The simulation's full tick over a crowd (`cargo bench -p sim --bench
//! crowd`): AI through the index table, sampling, layers, locomotion,
//! separation and planted feet (D10: forward kinematics down each leg and
//! two-bone IK), the state hash excluded. 1,000 and 2,000 characters, on
//! one thread and two ([`World::threads`]: the per-character passes, the
//! decisions and the blades' first test in runs handed to either thread,
//! the same bits); and 2,000 with the feet off, whose difference from the
//! first is the feet pass.

use std::num::NonZeroUsize;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use sim::input::TickInput;
use sim::{Content, World};

fn crowd(c: &mut Criterion) {
    let content = Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).expect("assets");
    let cases = [
        ("tick_1000_1_thread", 1000, 1, true),
        ("tick_2000_1_thread", 2000, 1, true),
        ("tick_2000_2_threads", 2000, 2, true),
        ("tick_2000_1_thread_feet_off", 2000, 1, false),
    ];
    for (name, n, threads, plant) in cases {
        let mut world = World::crowd(&content, 7, n).expect("crowd");
        world.plant = plant;
        world.threads = NonZeroUsize::new(threads).expect("threads");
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
