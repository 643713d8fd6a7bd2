//! Part swaps on a live character, and a frame's work allocating nothing
//! before or after them (counted by a global allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::num::NonZeroU32;
use std::path::Path;

use engine::animate::{Body, Figure, SkinMode};
use engine::model::Model;
use engine::{Pose, Skeleton, Transition};
use glam::Vec3;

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

fn assets() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

#[test]
fn swapping_parts_mid_motion_shows_them_at_once_and_allocates_nothing() {
    let rest = Skeleton::load(&assets().join("skeleton/rest.pts")).unwrap();
    let pose = |n: &str| {
        Pose::from_skeleton(
            &rest,
            &Skeleton::load(&assets().join(format!("skeleton/{n}.pts"))).unwrap(),
        )
        .unwrap()
    };
    let tr = Transition::between(
        &pose("idle_a"),
        &pose("attack_windup"),
        NonZeroU32::new(18).unwrap(),
    );
    let dir = assets().join("bodies/knight");
    let body = Body::new(
        Model::load(&dir.join("knight.obj"), &dir.join("knight.pts")).unwrap(),
        &rest,
    )
    .unwrap();
    let keys = body.keys(&tr);
    let mut fig = Figure::new(&body);
    fig.skin_mode = SkinMode::DualQuaternion;
    assert_eq!(fig.wear(&body, "sword", true), 1);

    let sword = body.model.find_part("rhand.sword").unwrap();
    let axe = body.model.find_part("rhand.axe").unwrap();
    let frame = |fig: &mut Figure, k: u32| {
        fig.pose(&body, &keys, k as f32 / 18.0).unwrap();
        fig.skin(&body).unwrap();
    };
    let before = allocations(|| {
        for k in 0..9 {
            frame(&mut fig, k);
        }
    });
    assert_eq!(before, 0, "frames before the swap allocated");

    // Between frame 8 and 9: the sword goes, the axe comes, in mid-swing.
    let swapped = allocations(|| {
        assert_eq!(fig.wear(&body, "sword", false), 1);
        assert_eq!(fig.wear(&body, "axe", true), 1);
    });
    assert_eq!(swapped, 0, "the swap allocated");
    let after = allocations(|| frame(&mut fig, 9));
    assert_eq!(after, 0, "the frame after the swap allocated");
    assert!(fig.visible[axe] && !fig.visible[sword]);

    // The axe shows in the pose of that moment: its vertices moved by the
    // right hand's matrix of frame 9.
    let hand = body
        .model
        .find_part("rhand.axe")
        .map(|p| body.model.parts[p].joint)
        .unwrap();
    let m = fig.matrices[hand];
    for v in body.model.part_vertices(axe) {
        let v = v as usize;
        let want = m.transform_point3(body.model.positions[v]);
        assert!((fig.skinned.positions.get(v) - want).length() < 1e-6);
        assert!(
            (want - body.model.positions[v]).length() > 1e-3,
            "the hand has moved"
        );
    }
    // Nothing else was rebuilt: the body's vertex data is untouched and the
    // figure's buffers kept their size.
    assert_eq!(fig.skinned.positions.len(), body.rigid.len());
    assert_ne!(fig.positions[hand], Vec3::ZERO);
}
