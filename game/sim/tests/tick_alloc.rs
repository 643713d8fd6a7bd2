//! The tick of a crowd of 1,000 characters on one thread, under a counting
//! allocator: no tick allocates, nor a hit (an interruption from the
//! current rotations and velocity, D7 + D9), while thousands of motions
//! begin: decisions through the index table, transitions of their own, the
//! upper layer starting and fading. On two threads likewise, once its
//! first tick has started the helper thread ([`World::threads`]).

use std::path::Path;

use sim::World;
use sim::autopilot::Autopilot;
use testkit::alloc::allocations;

mod common;
use common::begun::{begun, motions};

#[global_allocator]
static ALLOCATOR: testkit::alloc::Counting = testkit::alloc::Counting;

#[test]
fn a_crowd_of_a_thousand_ticks_without_allocating() {
    let content = sim::Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
    let mut world = World::crowd(&content, 11, 1_000).unwrap();
    let mut pilot = Autopilot::default();
    let (mut begun_motions, mut uppers, mut hits) = (0, 0, 0);
    for tick in 0..300 {
        let input = pilot.input(&world, &content);
        let before = motions(&world);
        let stepped = allocations(|| world.step(&content, input));
        assert_eq!(stepped, 0, "tick {tick}: the tick allocated");
        begun_motions += begun(&before, &world);
        uppers += world.characters.iter().filter(|c| c.upper.is_some()).count();
        let i = (tick * 37) % 1_000;
        let hit = allocations(|| world.hit(i, &content));
        assert_eq!(hit, 0, "tick {tick}: the hit on {i} allocated");
        hits += 1;
    }
    println!("{begun_motions} motions begun, {uppers} upper layers playing (summed over ticks), {hits} hits");
    assert!(begun_motions >= 5_000, "only {begun_motions} motions began");
    assert!(
        uppers >= 1_000,
        "the upper layer played on {uppers} character-ticks"
    );
}

/// A crowd of `n` on `threads` threads: its first tick starts the helpers
/// and allocates, no later one does.
fn only_the_first_tick_allocates(n: usize, threads: usize) {
    let content = sim::Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap();
    let mut world = World::crowd(&content, 11, n).unwrap();
    world.threads = std::num::NonZeroUsize::new(threads).unwrap();
    let mut pilot = Autopilot::default();
    for tick in 0..120 {
        let input = pilot.input(&world, &content);
        let stepped = allocations(|| world.step(&content, input));
        if tick == 0 {
            assert!(stepped > 0, "the helper threads start at the first tick");
        } else {
            assert_eq!(stepped, 0, "{n} on {threads}: tick {tick} allocated");
        }
    }
}

#[test]
fn on_two_threads_only_the_first_tick_allocates_its_helper() {
    only_the_first_tick_allocates(1_000, 2);
}

/// As many threads as characters: every pass asks the one pool of the same
/// count (none started again a tick).
#[test]
fn with_a_thread_a_character_only_the_first_tick_allocates() {
    only_the_first_tick_allocates(3, 3);
}
