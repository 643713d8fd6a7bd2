//! A scripted player, for tests, golden replays and benchmarks.
//!
//! It visits every other character in turn (running when far, walking when
//! close), then challenges it to a bout (sparring characters take it up) and
//! fights it as [`crate::bout::Duelist`] does (blocks what it reads, strikes
//! openings) until the bout is won or a minute has passed; it attacks the
//! others, then blocks, waves and swaps weapon and armour before moving on; on
//! the way it strikes, blocks and waves on the move, and it switches between
//! smooth and linear in-betweens once per visit. Camera yaw stays 0, so forward
//! is +Z.

use crate::content::Content;
use crate::input::{TickInput, bits};
use crate::world::World;

/// The longest the autopilot fights one bout, ticks.
const BOUT_LIMIT: u32 = 3_600;

/// The autopilot's state: whom it visits and for how long it has stood by.
#[derive(Debug, Clone, Default)]
pub struct Autopilot {
    target: usize,
    near_ticks: u32,
    /// Ticks spent walking or running towards the target.
    going_ticks: u32,
    /// Ticks spent fighting the target's bout.
    bout_ticks: u32,
}

impl Autopilot {
    /// The input for the next tick of `world` (of `content`).
    pub fn input(&mut self, world: &World, content: &Content) -> TickInput {
        let n = world.characters.len();
        if n < 2 {
            return TickInput::default();
        }
        if self.target == 0 || self.target >= n {
            self.target = 1;
        }
        let me = world.characters[0].position;
        let d = world.characters[self.target].position - me;
        let dist = d.length();
        // Near: within its blade's reach of the target, or as near as the two
        // bodies let each other come.
        let me_c = &world.characters[0];
        let them = &world.characters[self.target];
        let scale = |c: &crate::world::Character| content.bodies[c.body].retarget.root_scale;
        let near = (0.9 * crate::world::contact::reach(content, me_c)).max(0.5 * (scale(me_c) + scale(them)));
        if dist > near && self.near_ticks == 0 {
            let dir = d / dist;
            let speed = if dist > 6.0 { 127.0 } else { 80.0 };
            self.going_ticks += 1;
            // On the way: strike, block and wave while walking or running
            // (the upper layer, D11).
            let buttons = match self.going_ticks % 240 {
                60 => bits::ATTACK,
                120..=150 => bits::BLOCK,
                200 => bits::WAVE,
                _ => 0,
            };
            // With yaw 0, move_x pushes towards -X and move_y towards +Z.
            return TickInput {
                move_x: (-dir.x * speed) as i8,
                move_y: (dir.z * speed) as i8,
                yaw: 0,
                buttons,
            };
        }
        let fighting = world
            .bout_of(0)
            .is_some_and(|b| b.won.is_none() && b.sides.contains(&self.target));
        if self.near_ticks > 0 && fighting && self.bout_ticks < BOUT_LIMIT {
            self.bout_ticks += 1;
            return crate::bout::Duelist::new(self.target).input(world, content);
        }
        self.near_ticks += 1;
        let t = self.near_ticks;
        let buttons = match t {
            1 => bits::ATTACK | bits::CHALLENGE,
            _ if t < 180 && t % 45 == 1 => bits::ATTACK,
            200..=240 => bits::BLOCK,
            250 => bits::WAVE,
            280 => bits::WEAPON,
            330 => bits::ARMOUR,
            // Every other visit in the paper's linear form (D4).
            380 => bits::INTERP,
            _ => 0,
        };
        if t > 400 {
            self.near_ticks = 0;
            self.bout_ticks = 0;
            self.target = self.target % (n - 1) + 1;
        }
        // Aims: a light push of the stick towards the target while it is
        // not faced, before the strikes (t < 180).
        let facing = glam::DVec3::new(libm::sin(me_c.heading()), 0.0, libm::cos(me_c.heading()));
        let (move_x, move_y) = if t < 180 && dist > 1e-9 && facing.dot(d / dist) < AIMED {
            ((-d.x / dist * 24.0) as i8, (d.z / dist * 24.0) as i8)
        } else {
            (0, 0)
        };
        TickInput {
            move_x,
            move_y,
            yaw: 0,
            buttons,
        }
    }
}

/// The cosine of the largest angle off its target at which the autopilot strikes without aiming.
const AIMED: f64 = 0.95;
