//! The snapshot: what the renderer needs of the world at one tick, copied out of the simulation.
//!
//! It is never written back. Rotations are already retargeted to each body's
//! joints (D6) and in f32, the fast path's form.

use std::fmt::Write;

use engine::animate::retarget_locals;
use engine::render::Flash;
use glam::{Quat, Vec3};
use sim::world::Blow;
use sim::world::combat::Bout;
use sim::{Content, World};

/// What the renderer needs of one character at one tick.
#[derive(Debug, Clone, Default)]
pub(super) struct CharacterShot {
    pub(super) body: usize,
    pub(super) locals: Vec<Quat>,
    pub(super) root_offset: Vec3,
    pub(super) position: Vec3,
    pub(super) heading: f32,
    pub(super) wears: Vec<&'static str>,
    pub(super) label: String,
    pub(super) player: bool,
    /// The points its feet are held at (D10): each ankle's and toe's lock,
    /// while it holds more than half.
    pub(super) contacts: [Option<Vec3>; 4],
    /// The flash of a blow it took or blocked, and how much is left.
    pub(super) flash: Option<(Flash, f32)>,
    /// The name of a swap it just made, shown over its head.
    pub(super) callout: Option<&'static str>,
}

/// A snapshot of the simulation at one tick: copied out of the world, read
/// by the renderer, never written back.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    pub(super) tick: u64,
    pub(super) characters: Vec<CharacterShot>,
    /// The player's bout as the HUD says it (while `in_bout`; its storage
    /// kept between bouts).
    bout_line: String,
    /// Whether the player is in a bout.
    in_bout: bool,
    /// Out of a bout, who the challenge would take up (the HUD's prompt;
    /// its storage kept), and whether anyone would.
    prompt: String,
    prompt_near: bool,
    /// A blow the player took or landed at this tick, and how hard it
    /// should shake a gamepad (0 to 1).
    pub(super) jolt: Option<f32>,
    /// Scratch: a character's current rotations where its legs are solved
    /// ([`sim::world::Character::locals_now`]).
    now: Vec<glam::DQuat>,
}

/// Bytes kept for a character's label and for the bout's line.
///
/// More than the demo's names and states need; a longer one grows its string
/// once.
const LABEL_ROOM: usize = 256;

/// Ticks a blow's flash lasts.
pub const FLASH_TICKS: u64 = 12;

impl Snapshot {
    /// The player's bout, as the HUD says it.
    pub fn bout(&self) -> Option<&str> {
        self.in_bout.then_some(self.bout_line.as_str())
    }

    /// Out of a bout, the challenge's prompt (whom it would take up, or that
    /// nobody is near enough), and whether anyone would.
    pub fn prompt(&self) -> Option<(&str, bool)> {
        (!self.in_bout).then_some((self.prompt.as_str(), self.prompt_near))
    }

    /// Names each character's last swap while it shows (`callouts` at this tick).
    pub(super) fn name_swaps(&mut self, callouts: &super::callouts::Callouts) {
        for (i, s) in self.characters.iter_mut().enumerate() {
            s.callout = callouts.shown(i, self.tick);
        }
    }

    /// Copies what the renderer needs out of `world` (reusing buffers).
    pub fn capture(&mut self, world: &World, content: &Content) {
        self.tick = world.tick;
        self.in_bout = match world.bout_of(0) {
            Some(b) => {
                bout_line(&mut self.bout_line, world, b);
                true
            }
            None => {
                reuse(&mut self.prompt);
                let near = world.challengeable(content);
                self.prompt_near = near.is_some();
                let _ = match near {
                    Some((j, d)) => write!(
                        self.prompt,
                        "C / RB: challenge the {} ({d:.1} m)",
                        world.characters[j].name
                    ),
                    None => write!(
                        self.prompt,
                        "C / RB challenges a sparring partner: nobody within {:.0} m",
                        sim::world::NEAR
                    ),
                };
                false
            }
        };
        self.jolt = None;
        self.characters
            .resize_with(world.characters.len(), CharacterShot::default);
        for (i, (s, c)) in self.characters.iter_mut().zip(&world.characters).enumerate() {
            let retarget = &content.bodies[c.body].retarget;
            s.body = c.body;
            s.locals.resize(retarget.map.len(), Quat::IDENTITY);
            // Sizes come from the content: the body's joints, the skeleton's.
            let handed = retarget_locals(retarget, c.locals_now(&mut self.now), &mut s.locals);
            debug_assert!(handed.is_ok(), "{handed:?}");
            s.root_offset = retarget.root_offset(c.root_offset).as_vec3();
            s.position = c.position.as_vec3();
            s.heading = c.heading() as f32;
            c.wears_into(&mut s.wears);
            let m = &c.base.motion;
            reuse(&mut s.label);
            let _ = write!(
                s.label,
                "{}\n{}: {} -> {} {}/{}",
                c.name,
                world.state_name(i, content),
                m.from,
                m.to,
                m.step.min(m.divisor),
                m.divisor
            );
            if let (Some(u), Some(name)) = (&c.upper, world.upper_state_name(i, content)) {
                let m = &u.motion;
                let _ = write!(
                    s.label,
                    "\nupper {name}: {} -> {} {}/{}",
                    m.from,
                    m.to,
                    m.step.min(m.divisor),
                    m.divisor
                );
            }
            s.player = i == 0;
            s.flash = c.struck.and_then(|st| {
                let age = world.tick.saturating_sub(st.tick + 1);
                (age < FLASH_TICKS).then(|| {
                    let kind = match st.blow {
                        Blow::Landed => Flash::Hit,
                        Blow::Blocked => Flash::Block,
                    };
                    (kind, 1.0 - age as f32 / FLASH_TICKS as f32)
                })
            });
            if let Some(st) = c
                .struck
                .filter(|st| st.tick + 1 == world.tick && (i == 0 || st.by == 0))
            {
                let jolt = match (st.blow, i == 0) {
                    (Blow::Landed, true) => 1.0,
                    (Blow::Landed, false) => 0.6,
                    (Blow::Blocked, _) => 0.3,
                };
                self.jolt = Some(self.jolt.map_or(jolt, |j: f32| j.max(jolt)));
            }
            let locks = c.feet.iter().flat_map(|f| [&f.ankle, &f.toe]);
            for (slot, lock) in s.contacts.iter_mut().zip(locks) {
                *slot = (lock.weight > 0.5).then(|| lock.point.as_vec3());
            }
        }
    }
}

/// Empties `s` for the next tick's text, keeping (or making once) room for [`LABEL_ROOM`] bytes.
///
/// Writing it then allocates nothing.
fn reuse(s: &mut String) {
    s.clear();
    s.reserve(LABEL_ROOM);
}

/// The HUD's line for the player's bout `b`, into `out` (its storage reused).
///
/// The score, the number that wins, and the winner once there is one.
fn bout_line(out: &mut String, world: &World, b: &Bout) {
    let name = |i: usize| {
        if i == 0 {
            "you"
        } else {
            world.characters[i].name.as_str()
        }
    };
    let (me, them) = if b.sides[0] == 0 { (0, 1) } else { (1, 0) };
    let other = name(b.sides[them]);
    let (mine, theirs) = (b.score[me], b.score[them]);
    reuse(out);
    let _ = match b.won {
        Some((0, _)) => write!(out, "You won the bout against the {other}, {mine} - {theirs}!"),
        Some(_) => write!(out, "The {other} won the bout, {mine} - {theirs}"),
        None => {
            let _ = write!(out, "Bout with the {other}: you {mine} - {theirs} {other}, ");
            let _ = match mine.cmp(&theirs) {
                std::cmp::Ordering::Greater => write!(out, "you lead"),
                std::cmp::Ordering::Less => write!(out, "the {other} leads"),
                std::cmp::Ordering::Equal => write!(out, "level"),
            };
            write!(out, "; first to {}", b.to)
        }
    };
}
