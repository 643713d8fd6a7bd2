//! One tick of the world: decisions, animation, motion, effects.

use super::apart::Disc;
use super::layers::{advance, compose, interrupt};
use super::pool::{Chunks, Runs};
use super::{ARMOURS, Character, WEAPONS, World};
use crate::content::Content;
use crate::input::{TickInput, bits};
use crate::machine::Effect;

impl World {
    /// One tick with the player's `input`, in five passes.
    ///
    /// 1. Each character steps and composes its layers, reading only itself.
    /// 2. Strikes meet bodies ([`super::contact`]): a swing stops where it
    ///    touches, and the blow lands or is blocked.
    /// 3. As in character order, each decides on arrival (or reacts) and
    ///    moves, reading where the player and its partner stand
    ///    (`world::moves`).
    /// 4. The crowd is kept apart, and blades that lie in bodies push them
    ///    apart ([`super::contact`]); bouts are settled.
    /// 5. Each character plants its feet, reading only itself.
    ///
    /// Passes 1, 3 and 5 run on [`World::threads`] threads, and so do the
    /// search for the pairs that 4's separation pushes and the test of every
    /// blade that starts 4's blades; on one, 5 runs last character first.
    pub fn step(&mut self, content: &Content, input: TickInput) {
        self.step_to_strikes(content, input);
        self.step_from_strikes(content);
    }

    /// The tick up to its strikes pass (passes 1 and 2).
    fn step_to_strikes(&mut self, content: &Content, input: TickInput) {
        self.input = input;
        if input.has(bits::INTERP) {
            self.smooth = !self.smooth;
        }
        if input.has(bits::FEET) {
            self.plant = !self.plant;
        }
        if input.has(bits::CHALLENGE) {
            self.challenge(content);
        }
        self.characters[0].pending |=
            input.buttons & !(bits::BLOCK | bits::INTERP | bits::FEET | bits::CHALLENGE);
        if self.one_thread() {
            // The next character's own curve, if it plays one, is asked of
            // the cache while this one steps, and the motion of the one
            // after it (read at the next character to learn whether that one
            // plays its own curve).
            for i in 0..self.characters.len() {
                if let Some(far) = self.characters.get(i + 2) {
                    engine::cache::prefetch(&far.base.motion);
                }
                if let Some(next) = self.characters.get(i + 1) {
                    super::layers::prefetch(next);
                }
                layers(&mut self.characters[i], content);
            }
        } else {
            self.each(content, layers, |c, _| super::layers::prefetch(c));
        }
        // Strikes meet bodies where this tick's poses put them, while each
        // layer's curve is the one that brought it there.
        self.strikes(content);
    }

    /// The rest of the tick, from its decisions (passes 3 to 5).
    fn step_from_strikes(&mut self, content: &Content) {
        self.decide_and_move_all(content);
        for i in 0..self.characters.len() {
            for effect in self.moves.effects[i].into_iter().flatten() {
                self.apply_effect(i, effect);
            }
        }
        self.separate(content);
        // Before the feet are planted: a push moves a body, and its planted
        // feet hold where they are.
        self.blades_apart(content);
        self.settle_bouts(content);
        let plant = self.plant;
        let feet = |c: &mut Character, content: &Content| {
            if plant {
                super::plant::plant(c, content);
            } else {
                super::plant::release(c);
            }
        };
        if self.one_thread() {
            // From the last character to the first: the pass before ran
            // from the first to the last, so what it read last (still in
            // cache) is read first; and each character's feet and legs are
            // asked of the cache while the one before it is solved.
            for i in (0..self.characters.len()).rev() {
                if let Some(next) = i.checked_sub(1).filter(|_| plant) {
                    super::plant::prefetch(&self.characters[next], content);
                }
                feet(&mut self.characters[i], content);
            }
        } else {
            let ahead = |c: &Character, content: &Content| {
                if plant {
                    super::plant::prefetch(c, content);
                }
            };
            self.each(content, feet, ahead);
        }
        self.tick += 1;
    }

    /// The threads a pass splits the characters between: [`World::threads`],
    /// at most one a character. Every pass counts them so, so that all run
    /// on the one pool of that count.
    pub(super) fn shares(&self) -> usize {
        self.threads.get().min(self.characters.len())
    }

    /// Whether the per-character passes run on this thread alone: one
    /// thread asked, or one character.
    fn one_thread(&self) -> bool {
        self.shares() <= 1
    }

    /// Runs `f` on every character, on [`World::threads`] threads.
    ///
    /// Two or more for a crowd of two or more: this one and the world's
    /// kept helpers ([`super::pool`]), each taking the next run of
    /// neighbouring characters while any are left ([`Chunks`]), so that a
    /// thread whose characters cost less takes more of them.
    ///
    /// `ahead` is asked of each character of a run just before `f` runs on
    /// the one before it (a hint to the cache: it changes nothing).
    fn each(
        &mut self,
        content: &Content,
        f: impl Fn(&mut Character, &Content) + Sync,
        ahead: impl Fn(&Character, &Content) + Sync,
    ) {
        let threads = self.shares();
        debug_assert!(threads >= 2, "one thread runs its own loops");
        let len = self.characters.len();
        let characters = Runs::new(&mut self.characters);
        let chunks = Chunks::new(0..len);
        let job = |_share: usize| {
            while let Some(run) = chunks.take() {
                // SAFETY: each run is handed out once, in bounds, and the
                // pool returns only once every share is done with its runs.
                let part = unsafe { characters.run(run) };
                for k in 0..part.len() {
                    if let Some(next) = part.get(k + 1) {
                        ahead(next, content);
                    }
                    f(&mut part[k], content);
                }
            }
        };
        self.pool.get(threads - 1).run(&job);
    }

    fn apply_effect(&mut self, i: usize, effect: Effect) {
        match effect {
            Effect::CycleWeapon => {
                self.characters[i].weapon = (self.characters[i].weapon + 1) % WEAPONS.len()
            }
            Effect::CycleArmour => {
                self.characters[i].armour = (self.characters[i].armour + 1) % ARMOURS.len()
            }
            // The strike pose marks the swing; contact decides what it meets
            // (the contact pass).
            Effect::Strike => {}
        }
    }

    /// Character `i` is hit: its `hit` state (if its machine has one) interrupts whatever it does.
    ///
    /// From its current rotations (D7).
    pub fn hit(&mut self, i: usize, content: &Content) {
        // Between ticks its current rotations have the legs solved over
        // the layers: the interruption starts from those.
        self.characters[i].settle_solved();
        interrupt(
            &mut self.characters[i],
            content,
            crate::machine::HIT,
            self.smooth,
            &mut self.velocities,
        );
        self.characters[i].since_hit = 0;
    }

    /// Keeps characters from walking through each other ([`super::apart`]).
    ///
    /// In a fenced world, also out of the pillars and inside the fence
    /// ([`super::arena::confine`]).
    fn separate(&mut self, content: &Content) {
        let threads = self.shares();
        let pool = (threads > 1).then(|| self.pool.get(threads - 1));
        let apart = &mut self.apart;
        apart.discs.clear();
        apart.discs.extend(self.characters.iter().map(|c| Disc {
            at: c.position,
            scale: content.bodies[c.body].retarget.root_scale,
        }));
        apart.push(pool);
        for (c, push) in self.characters.iter_mut().zip(&apart.pushes) {
            if let Some(p) = push {
                c.position += *p;
            }
        }
        if self.fenced {
            for c in &mut self.characters {
                let radius = 0.45 * content.bodies[c.body].retarget.root_scale;
                c.position = super::arena::confine(c.position, radius);
            }
        }
    }
}

/// The first pass for one character (reading only it and the content):
/// it ages, steps its layers and composes them.
fn layers(c: &mut Character, content: &Content) {
    c.since_hit = c.since_hit.saturating_add(1);
    c.base.ticks = c.base.ticks.saturating_add(1);
    advance(&mut c.base, content, c.kind);
    if let Some(u) = &mut c.upper {
        u.ticks = u.ticks.saturating_add(1);
        advance(u, content, c.kind);
    }
    compose(c, content);
    c.swinging = super::contact::swing(c, content);
}

#[cfg(test)]
mod tests {
    use glam::DQuat;

    use super::*;
    use crate::world::Curve;

    fn content() -> Content {
        Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap()
    }

    /// The largest angle, radians, between two sets of local rotations.
    fn largest_turn(a: &[DQuat], b: &[DQuat]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| p.angle_between(*q))
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_hit_interrupts_from_the_current_rotations_without_a_pop() {
        let content = content();
        let mut world = World::new(&content, 3).unwrap();
        // The giant (character 1) is mid-way through its first transition:
        // every tick turns a joint by a few degrees.
        for _ in 0..7 {
            world.step(&content, TickInput::default());
        }
        // Its current rotations, the legs solved over the layers.
        let mut scratch = Vec::new();
        let before = world.characters[1].locals_now(&mut scratch).to_vec();
        world.hit(1, &content);
        let c = &world.characters[1];
        assert_eq!(content.machines[c.kind].states[c.base.state].name, "hit");
        assert_eq!(c.since_hit, 0);
        assert_eq!(c.base.motion.curve, Curve::Own, "the hit starts from where it is");
        assert_eq!(c.base.own.from_locals(), before.as_slice());
        world.step(&content, TickInput::default());
        let after = world.characters[1].locals_now(&mut scratch);
        let step = largest_turn(&before, after);
        assert!(step > 0.0 && step < 0.2, "one tick into the hit turns {step} rad");
    }

    #[test]
    fn ticks_count_and_characters_age() {
        let content = content();
        let mut world = World::new(&content, 1).unwrap();
        for _ in 0..5 {
            world.step(&content, TickInput::default());
        }
        assert_eq!(world.tick, 5);
        for c in &world.characters {
            assert!(c.base.ticks <= 5);
            assert_eq!(c.since_hit, u32::MAX, "nobody was hit");
        }
    }

    /// The player's input: the stick forward at `push` (of 127), buttons.
    fn forward(push: i8, buttons: u8) -> TickInput {
        TickInput {
            move_x: 0,
            move_y: push,
            yaw: 0,
            buttons,
        }
    }

    #[test]
    fn the_player_strikes_while_walking_on_two_layers() {
        let content = content();
        let mut world = World::new(&content, 1).unwrap();
        for _ in 0..40 {
            world.step(&content, forward(80, 0));
        }
        assert_eq!(world.state_name(0, &content), "walk");
        world.step(&content, forward(80, bits::ATTACK));
        let mut upper_seen = false;
        for _ in 0..30 {
            world.step(&content, forward(80, 0));
            let c = &world.characters[0];
            if let Some(u) = &c.upper {
                upper_seen = true;
                assert_eq!(world.upper_state_name(0, &content), Some("strike"));
                assert_eq!(world.state_name(0, &content), "walk", "the legs keep walking");
                let mask = &content.uppers[c.kind];
                for (j, l) in c.composed().iter().enumerate() {
                    let from = if mask[j] { u.locals[j] } else { c.base.locals[j] };
                    assert_eq!(*l, from, "joint {j} comes from its layer");
                }
                // The legs' thighs, shins and feet are the feet pass's (D10).
                let legs = content.bodies[c.body].legs.as_ref().unwrap();
                let solved = c.solved.expect("the legs solved");
                let mut scratch = Vec::new();
                let now = c.locals_now(&mut scratch);
                for (j, q) in solved {
                    assert!(legs.iter().any(|l| l.driven.contains(&j)));
                    assert_eq!(now[j], q, "joint {j} is the feet pass's");
                }
            }
        }
        assert!(upper_seen, "the attack played on the upper layer");
        let walked = world.characters[0].position.z;
        assert!(walked > 0.5, "the player walked on: {walked} m");
    }

    #[test]
    fn a_block_is_raised_at_once_between_two_poses_of_the_walk() {
        let content = content();
        let mut world = World::new(&content, 1).unwrap();
        // Into the walk, then on until the body is between two poses.
        for _ in 0..30 {
            world.step(&content, forward(80, 0));
        }
        while world.characters[0].base.motion.step < 3 {
            world.step(&content, forward(80, 0));
        }
        assert_eq!(world.state_name(0, &content), "walk");
        let m = &world.characters[0].base.motion;
        assert!(m.step < m.divisor, "between poses: {}/{}", m.step, m.divisor);
        world.step(&content, forward(80, bits::BLOCK));
        assert_eq!(
            world.upper_state_name(0, &content),
            Some("block"),
            "the walk's reaction raises the block on the tick it is held"
        );
        assert_eq!(world.state_name(0, &content), "walk", "the legs walk on");
    }

    /// Every blow of ten scripted bouts, looked at right after the strikes
    /// pass that found it: the striker's blade stopped where it touched the
    /// body it met, within a millimetre (the halving's precision on a sweep
    /// of a few centimetres a tick).
    #[test]
    fn a_strike_stops_where_its_blade_touches() {
        let content = content();
        let mut blows = 0;
        let mut deepest: f64 = f64::NEG_INFINITY;
        for seed in 1..=10 {
            let mut world = World::new(&content, seed).unwrap();
            let mut duel = crate::bout::Duelist::new(1);
            while world.tick < 2400 && world.bout_of(0).is_none_or(|b| b.won.is_none()) {
                let input = duel.input(&world, &content);
                let mut probe = world.clone();
                probe.step_to_strikes(&content, input);
                let tick = probe.tick;
                for (j, c) in probe.characters.clone().iter().enumerate() {
                    let Some(s) = c.struck.filter(|s| s.tick == tick) else {
                        continue;
                    };
                    blows += 1;
                    let (blade, radius) = probe.blade_of(s.by, &content).unwrap();
                    let mut capsules = Vec::new();
                    super::super::contact::capsules_in_world(&mut probe, j, &content, &mut capsules);
                    let d = super::super::contact::depth(blade[0], blade[1], radius, &capsules);
                    deepest = deepest.max(d);
                }
                world.step(&content, input);
            }
        }
        eprintln!("{blows} blows; the deepest a blade stopped: {deepest:.5} m");
        assert!(blows >= 40, "only {blows} blows");
        assert!(deepest < 0.001, "a blade stopped {deepest} m deep");
        assert!(
            deepest > -0.005,
            "a blade stopped {deepest} m short of the body it met"
        );
    }

    #[test]
    fn the_toggle_switches_every_character_to_the_papers_linear_form() {
        let content = content();
        let mut world = World::new(&content, 2).unwrap();
        assert!(world.smooth);
        world.step(&content, forward(0, bits::INTERP));
        assert!(!world.smooth);
        for _ in 0..200 {
            world.step(&content, TickInput::default());
        }
        for c in &world.characters {
            assert!(
                !matches!(c.base.motion.curve, Curve::Segment(_)),
                "{}: no smooth segment plays in the paper's form",
                c.name
            );
        }
        world.step(&content, forward(0, bits::INTERP));
        assert!(world.smooth);
        assert_eq!(
            world.characters[0].pending, 0,
            "the toggle is no press for the machine"
        );
    }
}
