//! The snapshot: what the renderer needs of the world at one tick, copied
//! out of the simulation and never written back. Rotations are already
//! retargeted to each body's joints (D6) and in f32, the fast path's form.

use engine::render::Flash;
use glam::{Quat, Vec3};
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
}

/// A snapshot of the simulation at one tick: copied out of the world, read
/// by the renderer, never written back.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    pub(super) tick: u64,
    pub(super) characters: Vec<CharacterShot>,
}

impl Snapshot {
    /// Copies what the renderer needs out of `world` (reusing buffers).
    pub fn capture(&mut self, world: &World, content: &Content) {
        self.tick = world.tick;
        self.characters
            .resize_with(world.characters.len(), CharacterShot::default);
        for (i, (s, c)) in self.characters.iter_mut().zip(&world.characters).enumerate() {
            let retarget = &content.bodies[c.body].retarget;
            s.body = c.body;
            s.locals.resize(retarget.map.len(), Quat::IDENTITY);
            // Sizes come from the content: the body's joints, the skeleton's.
            let _ = retarget.locals_f32(&c.locals, &mut s.locals);
            s.root_offset = retarget.root_offset(c.root_offset).as_vec3();
            s.position = c.position.as_vec3();
            s.heading = c.heading as f32;
            s.wears = c.wears();
            let m = &c.base.motion;
            s.label = format!(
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
                s.label.push_str(&format!(
                    "\nupper {name}: {} -> {} {}/{}",
                    m.from,
                    m.to,
                    m.step.min(m.divisor),
                    m.divisor
                ));
            }
            s.player = i == 0;
            let locks = c.feet.iter().flat_map(|f| [&f.ankle, &f.toe]);
            for (slot, lock) in s.contacts.iter_mut().zip(locks) {
                *slot = (lock.weight > 0.5).then(|| lock.point.as_vec3());
            }
        }
    }
}
