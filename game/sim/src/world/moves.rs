//! The decisions pass (the tick's third): in character order, each decides
//! where a layer arrives (or reacts) and moves over the ground.
//!
//! A character reads itself, the player (character 0) and its partner, as
//! they stand when its turn comes: the player has moved (it goes first), a
//! partner before it in the order has moved, one after it has not. On
//! [`World::threads`] threads the player goes first, then the others in
//! runs of neighbours ([`Chunks`]), each run in order on whichever thread
//! takes it, all but those linked by partnership (either way, and on
//! along the links) to a pair split across two runs; those go last, in
//! order. Each thus reads what it reads in the order of one thread: the
//! same bits on any count of threads.

use std::marker::PhantomData;

use glam::DVec3;

use super::combat::Bout;
use super::decide::{Context, arrived_base, arrived_upper, react_base};
use super::layers::Velocities;
use super::pool::{CHUNK, Chunks, PerShare};
use super::{Character, World};
use crate::content::Content;
use crate::input::TickInput;
use crate::machine::Effect;

/// The effects of a character's arrivals in a tick: its body layer's, then
/// its upper layer's.
pub(super) type Effects = [Option<Effect>; 2];

/// The pass's view of the world: the characters behind an address (each
/// share of the pass moves its own) and what else the pass reads.
///
/// While a share decides for character `i`, it reads characters `i`, 0 and
/// `i`'s partner, and writes `i` and the effects of `i` alone; the pass
/// hands out the characters so that no other share writes those
/// ([`World::decide_and_move_all`]). It holds the characters and effects
/// borrowed mutably for its life.
pub(super) struct Moves<'w> {
    characters: *mut Character,
    effects: *mut Effects,
    len: usize,
    /// The bouts that are won (and still shown).
    won: &'w [Bout],
    reactions: bool,
    input: TickInput,
    speeds: (f64, f64),
    smooth: bool,
    _world: PhantomData<(&'w mut [Character], &'w mut [Effects])>,
}

// SAFETY: the shares of the pass read and write characters as the type's
// doc says: none writes what another reads or writes.
unsafe impl Sync for Moves<'_> {}

// The shares reach characters on several threads through `Moves`: what a
// character holds must be fit for that (no `Rc`, no `Cell`).
const _: () = {
    const fn shared_across_threads<T: Send + Sync>() {}
    shared_across_threads::<Character>();
};

impl<'w> Moves<'w> {
    /// The view of `characters` and their `effects` (one slot each), with
    /// the bouts `won` and the world's reactions, input, speeds and
    /// smoothness.
    fn new(
        characters: &'w mut [Character],
        effects: &'w mut [Effects],
        won: &'w [Bout],
        (reactions, input, speeds, smooth): (bool, TickInput, (f64, f64), bool),
    ) -> Moves<'w> {
        assert_eq!(characters.len(), effects.len(), "an effects slot a character");
        Moves {
            len: characters.len(),
            characters: characters.as_mut_ptr(),
            effects: effects.as_mut_ptr(),
            won,
            reactions,
            input,
            speeds,
            smooth,
            _world: PhantomData,
        }
    }

    /// Character `k`.
    ///
    /// # Safety
    /// No other share writes character `k` while the result lives (the
    /// pass's order: `k` is the character decided for, the player or its
    /// partner).
    pub(super) unsafe fn character(&self, k: usize) -> &Character {
        assert!(k < self.len, "character {k} of {}", self.len);
        // SAFETY: in bounds; the caller promises no share writes it.
        unsafe { &*self.characters.add(k) }
    }

    /// Character `i`, to move.
    ///
    /// # Safety
    /// Only the share deciding for `i` calls it, and no other reference to
    /// character `i` is used while the result lives.
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn character_mut(&self, i: usize) -> &mut Character {
        assert!(i < self.len, "character {i} of {}", self.len);
        // SAFETY: in bounds; the caller promises it is the only reference.
        unsafe { &mut *self.characters.add(i) }
    }

    /// Whether `i` and `j` fought a bout that is won (and still shown):
    /// [`Bout::won_between`] of any bout, asked of the few won.
    fn bout_won_between(&self, i: usize, j: usize) -> bool {
        self.won.iter().any(|b| b.won_between(i, j))
    }

    /// Character `i` decides where a layer arrives and moves over the
    /// ground, with `v` for scratch; the effects of its arrivals go to its
    /// slot of the pass's effects.
    ///
    /// # Safety
    /// Only this share decides for `i`, and no share writes the player or
    /// `i`'s partner meanwhile (the pass's order).
    unsafe fn decide_and_move(&self, i: usize, content: &Content, v: &mut Velocities) {
        let smooth = self.smooth;
        let mut effects: Effects = [None, None];
        // What it knows, found at most once, before either layer's
        // decision, as before; and only when one decides. Each `&mut` to
        // the character is taken after what was read of it is done with.
        let mut context = None;
        // SAFETY (for every call below): as the caller promises; `c` is not
        // used once a `&mut` to the character is taken.
        let (arrived, reacts) = {
            let c = unsafe { self.character(i) };
            let reactions = &content.machines[c.kind].states[c.base.state].reactions;
            (c.base.motion.step >= c.base.motion.divisor, !reactions.is_empty())
        };
        if arrived {
            let known = *context.insert(unsafe { self.context(i, content) });
            effects[0] = arrived_base(unsafe { self.character_mut(i) }, content, &known, smooth, v);
        } else if reacts {
            let known = *context.insert(unsafe { self.context(i, content) });
            react_base(unsafe { self.character_mut(i) }, content, &known, smooth, v);
        }
        let upper_arrives = unsafe { self.character(i) }
            .upper
            .as_ref()
            .is_some_and(|u| u.motion.step >= u.motion.divisor);
        if upper_arrives {
            let known = context.unwrap_or_else(|| unsafe { self.context(i, content) });
            effects[1] = arrived_upper(unsafe { self.character_mut(i) }, content, &known, smooth, v);
        }
        // SAFETY: in bounds (the character's; `new` holds a slot each), and
        // only the share deciding for `i` writes its slot.
        unsafe { *self.effects.add(i) = effects };
        // SAFETY: as the caller promises; the target is a copy, read
        // before the character is taken to move.
        let target = unsafe { self.face_target(i, content) };
        let c = unsafe { self.character_mut(i) };
        super::locomotion::locomote(c, i == 0, target, self.speeds, self.input, content);
    }

    /// Where character `i` wants to face: its partner; the next patrol
    /// corner while it walks or runs; the player when near.
    ///
    /// # Safety
    /// As [`Moves::decide_and_move`]'s.
    unsafe fn face_target(&self, i: usize, content: &Content) -> Option<DVec3> {
        // SAFETY (here and below): as the caller promises, none of `i`, its
        // partner and the player is written meanwhile.
        let c = unsafe { self.character(i) };
        if let Some(p) = c.partner {
            return (!self.bout_won_between(i, p)).then(|| unsafe { self.character(p) }.position);
        }
        let moving = content.machines[c.kind].states[c.base.state].gait != crate::machine::Gait::None;
        if moving && content.machines[c.kind].name == "patrol" {
            return Some(super::locomotion::patrol_corner(c.home, c.waypoint));
        }
        let player = unsafe { self.character(0) }.position;
        if i != 0 && super::locomotion::flat(player - c.position).length() < super::NEAR {
            return Some(player);
        }
        None
    }

    /// What character `i` knows for its decisions.
    ///
    /// In a bout that is won, its partner is out of sight: neither near nor
    /// far, and it waits.
    ///
    /// # Safety
    /// As [`Moves::decide_and_move`]'s.
    unsafe fn context(&self, i: usize, content: &Content) -> Context {
        // SAFETY: as the caller promises: these three are not written
        // meanwhile.
        let (c, player) = unsafe { (self.character(i), self.character(0)) };
        let partner = c
            .partner
            .filter(|&p| !self.bout_won_between(i, p))
            .map(|p| unsafe { self.character(p) });
        let partner_distance = partner.map_or(f64::INFINITY, |p| {
            super::locomotion::flat(p.position - c.position).length()
        });
        // Sparring closes to the shorter of the two reaches: where either
        // can strike the other.
        let theirs = partner.map_or(f64::INFINITY, |p| super::contact::reach(content, p));
        let mine = super::contact::reach(content, c);
        let reach = mine.min(theirs);
        let reads = self.reactions || i == 0;
        let partner_attacks = reads
            && partner.is_some_and(|p| {
                super::contact::winds_up(p, content).is_some_and(|t| t.ticks >= c.reaction)
                    && partner_distance < theirs + 0.5
            });
        // An opening is struck from as far as its own blade reaches.
        let partner_open = reads
            && partner_distance < mine + 0.3
            && partner.is_some_and(|p| super::contact::open(p, content));
        Context {
            player_distance: if i == 0 {
                f64::INFINITY
            } else {
                super::locomotion::flat(player.position - c.position).length()
            },
            partner_distance,
            partner_attacks,
            partner_open,
            reach,
            input: if i == 0 { Some(self.input) } else { None },
        }
    }
}

/// The run ([`Chunks`] of the characters but the player) character `k`
/// (not the player) is in.
fn run_of(k: usize) -> usize {
    (k - 1) / CHUNK
}

/// The pass's scratch: not state.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// Each character's effects this tick.
    pub(super) effects: Vec<Effects>,
    /// Whether each character decides after the shares, on this thread.
    last: Vec<bool>,
    /// The scratch velocities of the helper threads' shares (the calling
    /// thread's are the world's).
    velocities: Vec<Velocities>,
    /// The bouts won, this tick (copies): a decision asks whether two
    /// fought one for every character, and the won are few of the bouts.
    won: Vec<Bout>,
}

impl Scratch {
    /// Scratch for a crowd of `n`, grown so that no tick on one thread allocates.
    pub(super) fn for_crowd(n: usize) -> Scratch {
        Scratch {
            effects: Vec::with_capacity(n),
            last: Vec::with_capacity(n),
            velocities: Vec::new(),
            won: Vec::with_capacity(n),
        }
    }
}

impl World {
    /// The decisions pass, its effects left in the scratch's `effects`.
    pub(super) fn decide_and_move_all(&mut self, content: &Content) {
        let n = self.characters.len();
        let threads = self.shares();
        let scratch = &mut self.moves;
        scratch.effects.clear();
        scratch.effects.resize(n, [None, None]);
        if threads > 1 {
            let joints = content.skeleton.len();
            while scratch.velocities.len() < threads - 1 {
                scratch.velocities.push(Velocities::new(joints));
            }
            scratch.last.clear();
            scratch.last.resize(n, false);
            mark_last(&self.characters, &mut scratch.last);
        }
        scratch.won.clear();
        let won = self.bouts.iter().filter(|b| b.won.is_some());
        scratch.won.extend(won.cloned());
        let moves = Moves::new(
            &mut self.characters,
            &mut scratch.effects,
            &scratch.won,
            (self.reactions, self.input, self.speeds, self.smooth),
        );
        if threads <= 1 {
            for i in 0..n {
                // SAFETY: one thread decides for every character in turn.
                unsafe { moves.decide_and_move(i, content, &mut self.velocities) };
            }
            return;
        }
        // SAFETY: the player first, on this thread alone.
        unsafe { moves.decide_and_move(0, content, &mut self.velocities) };
        let velocities = PerShare::new(&mut self.velocities, &mut scratch.velocities);
        let last: &[bool] = &scratch.last;
        let chunks = Chunks::new(1..n);
        let job = |share: usize| {
            // SAFETY: each share its own scratch (`threads - 1` helpers').
            let v = unsafe { velocities.get(share) };
            while let Some(run) = chunks.take() {
                for i in run {
                    if !last[i] {
                        // SAFETY: the run is this share's alone, and `i`'s
                        // partner is in it or is the player, who has gone
                        // (`mark_last`); nobody outside the run reads `i`.
                        unsafe { moves.decide_and_move(i, content, v) };
                    }
                }
            }
        };
        self.pool.get(threads - 1).run(&job);
        // SAFETY: the shares are done; share 0's scratch, on this thread.
        let mine = unsafe { velocities.get(0) };
        for (i, _) in last.iter().enumerate().filter(|&(_, &l)| l) {
            // SAFETY: the shares are done; the rest in order, here.
            unsafe { moves.decide_and_move(i, content, mine) };
        }
    }
}

/// Marks in `last` every character that must decide after the runs: one
/// whose partner is in another run, and, until none is left, one whose
/// partner is marked or who is the partner of one marked (the player, who
/// goes first, is nobody's to wait for).
fn mark_last(characters: &[Character], last: &mut [bool]) {
    let n = characters.len();
    let partner = |k: usize| characters[k].partner.filter(|&p| p != 0 && p < n);
    for i in 1..n {
        if let Some(p) = partner(i)
            && run_of(p) != run_of(i)
        {
            last[i] = true;
            last[p] = true;
        }
    }
    loop {
        let mut changed = false;
        for i in 1..n {
            if let Some(p) = partner(i)
                && last[i] != last[p]
            {
                last[i] = true;
                last[p] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partners_in_two_runs_and_those_who_read_them_go_last() {
        let content =
            crate::Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets"))
                .unwrap();
        for n in [7, 41, 100, 301] {
            let mut world = World::crowd(&content, 1, n).unwrap();
            // A partner read by a second character too (the player's
            // challenge leaves such pairs for a while).
            world.characters[n - 1].partner = Some(2);
            let mut last = vec![false; n];
            mark_last(&world.characters, &mut last);
            assert!(!last[0], "the player goes first");
            for (i, c) in world.characters.iter().enumerate().skip(1) {
                let Some(p) = c.partner.filter(|&p| p != 0) else {
                    continue;
                };
                assert_eq!(last[i], last[p], "{n}: {i} and its partner {p}");
                if !last[i] {
                    assert_eq!(run_of(i), run_of(p), "{n}: {i} reads across runs");
                }
            }
            // Across runs it goes last; in one (a small crowd) it need not.
            let across = run_of(n - 1) != run_of(2);
            assert_eq!(last[n - 1] && last[2], across, "{n}: the pair across the crowd");
            let later = last.iter().filter(|&&l| l).count();
            assert!(n < 40 || later < n / 4, "{n}: {later} go last");
        }
    }

    #[test]
    fn the_runs_take_every_character_but_the_player_once() {
        for n in 1..100 {
            let chunks = Chunks::new(1..n);
            let mut seen = vec![0; n];
            while let Some(run) = chunks.take() {
                for k in run {
                    assert_eq!(run_of(k), (k - 1) / CHUNK);
                    seen[k] += 1;
                }
            }
            let want: Vec<u32> = (0..n).map(|k| u32::from(k > 0)).collect();
            assert_eq!(seen, want, "{n} characters");
        }
    }
}
