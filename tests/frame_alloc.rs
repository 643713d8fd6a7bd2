//! The game's per-frame path without a GPU, under a counting allocator.
//!
//! - The arena (seed 1, the autopilot playing): 600 ticks of warm-up, then
//!   2,400 more, each stepping the simulation ([`World::step`]), copying the
//!   snapshot ([`Snapshot::capture`]) and posing every character between
//!   the last two snapshots ([`Presenter::update`], without the overlay's
//!   labels). Neither the tick, nor the snapshot (its labels and the HUD's
//!   bout line are written into the last tick's strings), nor the presenter
//!   allocates, on any tick past the warm-up.
//!
//! Not counted: with the overlay's labels on, the presenter clones each
//! label. A world on more than one thread starts its helper threads (and
//! their scratch) at its first tick, which allocates ([`World::threads`]).

use std::path::Path;

use engine::render::Camera;
use game::app::{Loaded, Presenter, Snapshot};
use glam::{Affine3A, Vec3};
use sim::autopilot::Autopilot;
use testkit::alloc::allocations;

#[path = "../game/sim/tests/common/begun.rs"]
mod begun;
use begun::{begun, motions};

#[global_allocator]
static ALLOCATOR: testkit::alloc::Counting = testkit::alloc::Counting;

const WARM_UP: u32 = 600;
const TICKS: u32 = 2_400;

#[test]
fn the_presenter_and_the_ticks_allocate_nothing() {
    let loaded = Loaded::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")).unwrap();
    let content = &loaded.content;
    let mut world = loaded.world(1).unwrap();
    let mut pilot = Autopilot::default();
    let (mut prev, mut cur) = (Snapshot::default(), Snapshot::default());
    cur.capture(&world, content);
    let mut presenter = Presenter::new(&loaded.bodies, &cur);
    let camera = Camera {
        eye: Vec3::new(0.0, 5.0, -8.0),
        target: Vec3::ZERO,
        fov_y: 1.0,
    };
    let (mut begun_motions, mut presented, mut in_bout) = (0, 0, 0);
    let mut last_palette: Vec<Affine3A> = Vec::new();
    let mut palettes_moved = 0;
    for tick in 0..WARM_UP + TICKS {
        let counted = tick >= WARM_UP;
        let input = pilot.input(&world, content);
        std::mem::swap(&mut prev, &mut cur);
        let before = motions(&world);
        let stepped = allocations(|| world.step(content, input));
        assert_eq!(stepped, 0, "tick {tick}: the tick allocated");
        begun_motions += begun(&before, &world);
        let captured = allocations(|| cur.capture(&world, content));
        if counted {
            assert_eq!(captured, 0, "tick {tick}: the snapshot allocated");
            in_bout += u32::from(world.bout_of(0).is_some());
        }
        // A frame between the two ticks, as the window draws one.
        let alpha = (tick % 7) as f32 / 7.0;
        let posed = allocations(|| presenter.update(&loaded.bodies, &prev, &cur, alpha, false));
        if counted {
            assert_eq!(posed, 0, "tick {tick}: the presenter allocated");
            presented += 1;
        }
        // The presenter did pose: the player's world palette changes.
        let (mut draws, mut skeletons) = (Vec::new(), Vec::new());
        let frame = presenter.frame(&cur, camera, false, &[], &mut draws, &mut skeletons);
        let palette = frame.characters[0].palette;
        palettes_moved += u32::from(counted && palette != last_palette.as_slice());
        last_palette = palette.to_vec();
    }
    println!(
        "{begun_motions} motions begun, {presented} frames, palette moved on {palettes_moved}, {in_bout} ticks in a bout"
    );
    assert_eq!(presented, TICKS);
    // The HUD's bout line was written on counted ticks too.
    assert!(in_bout > 0, "no counted tick had the player in a bout");
    // A snapshot new to a bout: its second capture reuses what the first
    // made (a bout that starts after the warm-up, into either snapshot).
    while world.bout_of(0).is_none() {
        let input = pilot.input(&world, content);
        world.step(content, input);
        assert!(world.tick < 20_000, "the player never fights again");
    }
    let mut fresh = Snapshot::default();
    fresh.capture(&world, content);
    assert_eq!(
        allocations(|| fresh.capture(&world, content)),
        0,
        "a second capture in a bout allocated"
    );
    assert!(begun_motions >= 200, "only {begun_motions} motions began");
    assert!(
        palettes_moved >= TICKS * 9 / 10,
        "the player's palette moved on {palettes_moved} frames"
    );
}
