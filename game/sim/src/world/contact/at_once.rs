//! The start of the blades pass on several threads: every character placed,
//! and every blade tested against the bodies near it, at once.
//!
//! Both read only the characters as they stand at the start of the pass, so
//! the threads share no writes: each share places and tests the runs of
//! neighbouring characters it takes ([`Chunks`]), each with its own placer. What a share writes (a character's placement,
//! whether its blade lies in a body) is what the pass in character order
//! would find for it as long as nobody near it has been pushed, which that
//! pass checks ([`World::blades_apart`]).

use super::{
    AllSlots, Placed, Reach, Scratch, depth, may_reach, place_into, place_pair_into, search_radius,
    within_span,
};
use crate::content::Content;
use crate::world::pool::{Chunks, PerShare, Runs};
use crate::world::{Character, Placer, World};

impl World {
    /// Places every character not placed yet (on the scratch's placers; two
    /// of one body in a run at once, [`Placer::place_touched_pair`]) and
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
            let placed = Runs::new(&mut scratch.placed);
            let blades = Runs::new(&mut scratch.blades);
            let capsules = Runs::new(&mut scratch.capsules_of);
            let balls = Runs::new(&mut scratch.balls);
            let placers = PerShare::new(&mut self.placer, &mut scratch.placers);
            let chunks = Chunks::new(0..n);
            pool.run(&|share| {
                // SAFETY: each share reaches its own placer.
                let placer = unsafe { placers.get(share) };
                while let Some(run) = chunks.take() {
                    // SAFETY: each run of the characters' slots is handed
                    // to one share alone.
                    let (placed, mut slots) = unsafe {
                        (
                            placed.run(run.clone()),
                            AllSlots {
                                blades: blades.run(run.clone()),
                                capsules: capsules.run(run.start * stride..run.end * stride),
                                balls: balls.run(run.clone()),
                                stride,
                            },
                        )
                    };
                    let run = &characters[run];
                    for (k, c) in run.iter().enumerate() {
                        // The next one's rotations asked of the cache while
                        // this one is placed (a hint, no bits).
                        if let Some(next) = run.get(k + 1) {
                            engine::cache::prefetch(next.composed());
                        }
                        if placed[k] == Placed::Body {
                            continue;
                        }
                        // Two of one body are placed at once, in lanes.
                        let second =
                            (k + 1..run.len()).find(|&m| placed[m] != Placed::Body && run[m].body == c.body);
                        let Some(m) = second else {
                            place_into(placer, c, content, slots.of(k));
                            placed[k] = Placed::Body;
                            continue;
                        };
                        place_pair_into(placer, [c, &run[m]], content, slots.two(k, m));
                        (placed[k], placed[m]) = (Placed::Body, Placed::Body);
                    }
                }
            });
        }
        let mut marks = std::mem::take(&mut self.contact.inside);
        let scratch: &Scratch = &self.contact;
        let placer: &Placer = &self.placer;
        let inside = Runs::new(&mut marks);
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
    let reach = Reach::new(def, &blade, scratch.largest);
    let at = scratch.blades[i];
    let mut inside = false;
    scratch.grid.near(
        c.position,
        search_radius(def, Some(&blade), scratch.largest),
        |j| {
            let t = &characters[j];
            if inside
                || j == i
                || !within_span(c, t, reach, content)
                || !may_reach(at, &blade, t, placer, &scratch.extents, content)
            {
                return;
            }
            if scratch.balls[j].clears(at[0], at[1], blade.radius) {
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
