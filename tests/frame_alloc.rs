//! The game's per-frame path without a GPU, under a counting allocator: the
//! autopilot plays the arena (seed 1) for 600 ticks of warm-up, then 2,400
//! more, each tick stepping the simulation ([`World::step`]), copying the
//! snapshot ([`Snapshot::capture`]) and posing every character between the
//! last two snapshots ([`Presenter::update`], without the overlay's labels).
//!
//! What it proves, and what it does not:
//! - the presenter allocates nothing, on any frame;
//! - the tick allocates nothing where no character begins a motion (a tick
//!   on which every track steps on within the transition it had), and such
//!   ticks are a good share of the run. A tick on which some track begins a
//!   motion does allocate today: the pose names cloned into the new
//!   [`sim::world::Motion`] (`sim/src/world/motion.rs`: `start`,
//!   `arrived_base`, `arrived_upper`, `start_upper`, `interrupt`), the
//!   table's lookup by an owned pair (`IndexTable::index`,
//!   `sim/src/table.rs`), a transition of its own boxed with its rotations
//!   and velocities (`own`, `velocity_of`; the engine's
//!   `Transition::from_current`, `Transition::hermite`, `Velocity::zero`
//!   and its clone), the upper layer's fade copying the rotations
//!   (`start_upper`), and the list of strikes in `World::step`
//!   (`sim/src/world/tick.rs`). Those ticks are not counted here;
//! - the snapshot is not counted either: it allocates every tick, the
//!   overlay's label (`format!` in `Snapshot::capture`) and the list of
//!   worn parts (`Character::wears`); and with the overlay's labels on,
//!   the presenter clones each label.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use engine::render::Camera;
use game::app::{Loaded, Presenter, Snapshot};
use glam::{Affine3A, Vec3};
use sim::World;
use sim::autopilot::Autopilot;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts, per thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: the caller upholds `alloc`'s contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: the caller upholds `realloc`'s contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

const WARM_UP: u32 = 600;
const TICKS: u32 = 2_400;

/// Each track's transition (from, to) and step, and whether the upper layer
/// plays and fades: equal from one tick to the next but for the steps, no
/// track began a motion.
type Tracks = Vec<(String, String, u32, Option<(String, String, u32)>, bool)>;

fn tracks(world: &World) -> Tracks {
    world
        .characters
        .iter()
        .map(|c| {
            let m = &c.base.motion;
            let upper = c.upper.as_ref().map(|u| &u.motion);
            (
                m.from.clone(),
                m.to.clone(),
                m.step,
                upper.map(|u| (u.from.clone(), u.to.clone(), u.step)),
                c.fade.is_some(),
            )
        })
        .collect()
}

/// Whether every track of `after` steps on (by one, or stays at its end)
/// within the transition it had in `before`.
fn steady(before: &Tracks, after: &Tracks) -> bool {
    let on = |a: u32, b: u32| b == a || b == a + 1;
    before.iter().zip(after).all(|(a, b)| {
        (&a.0, &a.1, a.4) == (&b.0, &b.1, b.4)
            && on(a.2, b.2)
            && match (&a.3, &b.3) {
                (None, None) => true,
                (Some(u), Some(v)) => (&u.0, &u.1) == (&v.0, &v.1) && on(u.2, v.2),
                _ => false,
            }
    })
}

#[test]
fn the_presenter_and_the_steady_ticks_allocate_nothing() {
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
    let (mut steady_ticks, mut presented) = (0, 0);
    let mut last_palette: Vec<Affine3A> = Vec::new();
    let mut palettes_moved = 0;
    for tick in 0..WARM_UP + TICKS {
        let counted = tick >= WARM_UP;
        let input = pilot.input(&world);
        std::mem::swap(&mut prev, &mut cur);
        let before = tracks(&world);
        let stepped = allocations(|| world.step(content, input));
        if counted && steady(&before, &tracks(&world)) {
            steady_ticks += 1;
            assert_eq!(stepped, 0, "tick {tick}: a steady tick allocated");
        }
        cur.capture(&world, content);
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
    println!("{steady_ticks} steady ticks of {TICKS}, {presented} frames, palette moved on {palettes_moved}");
    assert_eq!(presented, TICKS);
    assert!(
        steady_ticks >= TICKS / 3,
        "only {steady_ticks} of {TICKS} ticks were steady: the check covers too little"
    );
    assert!(
        palettes_moved >= TICKS * 9 / 10,
        "the player's palette moved on {palettes_moved} frames"
    );
}
