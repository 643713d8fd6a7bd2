//! Swaps named: the weapon or armour a character has just changed to, shown over its head.
//!
//! Kept beside the world (not in it: nothing the simulation decides), from the
//! ticks the window steps; each callout shows for [`CALLOUT_TICKS`].

use sim::World;

/// Ticks a swap's name stays over the character.
pub const CALLOUT_TICKS: u64 = 90;

/// What each character wore at the last tick seen, and the name of its last swap.
#[derive(Debug, Clone, Default)]
pub struct Callouts {
    /// Per character: its weapon and armour at the last tick seen.
    seen: Vec<(&'static str, &'static str)>,
    /// Per character: the name of its last swap and the tick it came at.
    last: Vec<Option<(&'static str, u64)>>,
}

impl Callouts {
    /// Looks at `world` after a tick: a weapon or armour that changed is named.
    ///
    /// The first look only learns what everyone wears.
    pub fn update(&mut self, world: &World) {
        let now = world.characters.iter().map(|c| (c.weapon(), c.armour()));
        if self.seen.len() != world.characters.len() {
            self.seen = now.collect();
            self.last = vec![None; self.seen.len()];
            return;
        }
        for ((seen, last), (weapon, armour)) in self.seen.iter_mut().zip(&mut self.last).zip(now) {
            if weapon != seen.0 {
                *last = Some((weapon, world.tick));
            } else if armour != seen.1 {
                *last = Some((if armour == "none" { "no armour" } else { armour }, world.tick));
            }
            *seen = (weapon, armour);
        }
    }

    /// The swap to name over character `i` at `tick`, while it shows.
    #[must_use]
    pub fn shown(&self, i: usize, tick: u64) -> Option<&'static str> {
        self.last
            .get(i)
            .copied()
            .flatten()
            .filter(|&(_, at)| tick < at + CALLOUT_TICKS)
            .map(|(name, _)| name)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use sim::input::{TickInput, bits};

    #[test]
    fn a_swap_is_named_for_a_second_and_a_half() {
        let content = sim::Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")).unwrap();
        let mut world = World::new(&content, 1).unwrap();
        let mut callouts = Callouts::default();
        callouts.update(&world);
        assert_eq!(callouts.shown(0, 0), None, "nothing changed");
        let weapon = world.characters[0].weapon();
        world.step(
            &content,
            TickInput {
                buttons: bits::WEAPON,
                ..TickInput::default()
            },
        );
        callouts.update(&world);
        let mut named = None;
        for _ in 0..60 {
            world.step(&content, TickInput::default());
            callouts.update(&world);
            named = named.or(callouts.shown(0, world.tick).map(|n| (n, world.tick)));
        }
        let (name, at) = named.expect("the swap is named");
        assert_ne!(name, weapon);
        assert_eq!(name, world.characters[0].weapon());
        assert_eq!(callouts.shown(0, at + CALLOUT_TICKS - 1), Some(name));
        assert_eq!(callouts.shown(0, at + CALLOUT_TICKS), None, "then it goes");
    }
}
