//! The start of the blades pass on several threads: every character placed,
//! and every blade tested against the bodies near it, at once.
//!
//! Both read only the characters as they stand at the start of the pass, so
//! the threads share no writes: each share places and tests the runs of
//! neighbouring characters it takes ([`Chunks`]), each with its own placer. What a share writes (a character's placement,
//! whether its blade lies in a body) is what the pass in character order
//! would find for it as long as nobody near it has been pushed, which that
//! pass checks ([`World::blades_apart`]).

use super::{Scratch, depth, may_reach, place_into, search_radius, span, within_span};
use crate::content::Content;
use crate::world::pool::Chunks;
use crate::world::{Character, Placer, World};

/// An address shared by the shares of one job, each reaching only its own
/// run of what it points to.
#[derive(Clone, Copy)]
struct Shared<T>(*mut T);

// SAFETY: the shares of a job reach disjoint runs (each its own placer),
// and the pool returns only once every share is done.
unsafe impl<T> Sync for Shared<T> {}

impl<T> Shared<T> {
    /// The run `range` of what it points to.
    ///
    /// # Safety
    /// `range` lies in what it points to, and no other share reaches it
    /// while the result lives.
    #[allow(clippy::mut_from_ref)]
    unsafe fn run(&self, range: std::ops::Range<usize>) -> &mut [T] {
        // SAFETY: as the caller promises.
        unsafe { std::slice::from_raw_parts_mut(self.0.add(range.start), range.len()) }
    }
}

impl World {
    /// Places every character not placed yet (on the scratch's placers) and
    /// marks in the scratch's `inside` each whose blade lies in a body it
    /// may meet, on `threads` threads (two or more); `stride` is the
    /// capsules a character's slots hold.
    pub(super) fn test_blades_at_once(&mut self, content: &Content, stride: usize, threads: usize) {
        let n = self.characters.len();
        let scratch = &mut self.contact;
        while scratch.placers.len() < threads - 1 {
            scratch.placers.push(Placer::new(content));
        }
        scratch.inside.clear();
        scratch.inside.resize(n, false);
        let pool = self.pool.get(threads - 1);
        let characters: &[Character] = &self.characters;
        {
            let placed = Shared(scratch.placed.as_mut_ptr());
            let blades = Shared(scratch.blades.as_mut_ptr());
            let capsules = Shared(scratch.capsules_of.as_mut_ptr());
            let placers = Shared(scratch.placers.as_mut_ptr());
            let first = Shared(std::ptr::from_mut(&mut self.placer));
            let chunks = Chunks::new(0..n);
            pool.run(&|share| {
                // SAFETY: each share reaches its own placer.
                let placer = unsafe {
                    if share == 0 {
                        &mut first.run(0..1)[0]
                    } else {
                        &mut placers.run(share - 1..share)[0]
                    }
                };
                while let Some(run) = chunks.take() {
                    // SAFETY: each run of the characters' slots is handed
                    // to one share alone.
                    let (placed, blades, capsules) = unsafe {
                        (
                            placed.run(run.clone()),
                            blades.run(run.clone()),
                            capsules.run(run.start * stride..run.end * stride),
                        )
                    };
                    for (k, c) in characters[run.clone()].iter().enumerate() {
                        // The next one's rotations asked of the cache while
                        // this one is placed (a hint, no bits).
                        if let Some(next) = characters.get(run.start + k + 1) {
                            engine::cache::prefetch(next.composed());
                        }
                        if !placed[k] {
                            let slots = &mut capsules[k * stride..(k + 1) * stride];
                            place_into(placer, c, content, &mut blades[k], slots);
                            placed[k] = true;
                        }
                    }
                }
            });
        }
        let mut marks = std::mem::take(&mut self.contact.inside);
        let scratch: &Scratch = &self.contact;
        let placer: &Placer = &self.placer;
        let inside = Shared(marks.as_mut_ptr());
        let chunks = Chunks::new(0..n);
        pool.run(&|_share| {
            while let Some(run) = chunks.take() {
                // SAFETY: each run is handed to one share alone.
                let inside = unsafe { inside.run(run.clone()) };
                for (k, i) in run.enumerate() {
                    inside[k] = blade_inside(i, characters, scratch, placer, stride, content);
                }
            }
        });
        self.contact.inside = marks;
    }
}

/// Whether the blade of character `i` (placed in `scratch`, as every
/// character is) lies in the body of one it may meet: the test of the
/// blades pass ([`World::near_blade`], then a body's depth), on the same
/// bits.
fn blade_inside(
    i: usize,
    characters: &[Character],
    scratch: &Scratch,
    placer: &Placer,
    stride: usize,
    content: &Content,
) -> bool {
    let c = &characters[i];
    let def = &content.bodies[c.body];
    let Some(blade) = def.blades[c.weapon] else {
        return false;
    };
    let mine = span(def, Some(&blade));
    let at = scratch.blades[i];
    let mut inside = false;
    scratch.grid.near(
        c.position,
        search_radius(def, Some(&blade), scratch.largest),
        |j| {
            let t = &characters[j];
            if inside
                || j == i
                || !within_span(c, t, mine, content)
                || !may_reach(at, &blade, t, placer, &scratch.extents, content)
            {
                return;
            }
            let count = content.bodies[t.body].capsules.len();
            // As the pass, which pushes unless the depth is at most zero
            // (so a NaN would push; `depth` gives none, folding with max).
            let d = depth(at[0], at[1], blade.radius, scratch.capsules(j, stride, count));
            inside = d > 0.0 || d.is_nan();
        },
    );
    inside
}
