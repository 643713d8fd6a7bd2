//! Sparring with consequences: strikes land or are blocked, and bouts count the clean hits.
//!
//! A strike that reaches an opponent lands (the opponent's hit reaction, a push
//! back, a red flash) unless it is blocked (a smaller push, a white flash).
//! Bouts count the clean hits between two characters, and the first to the
//! number their machine says (`bout = N`) wins and plays its victory. Sparring
//! pairs spar in bouts from the start; the player challenges the nearest
//! sparring character, who leaves its partner for the bout and goes back to it
//! after.

use glam::DVec3;

use super::{Blow, Character, NEAR, Struck, World};
use crate::content::Content;

/// A bout between two characters.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bout {
    /// The two, in the order of `score`.
    pub sides: [usize; 2],
    /// Clean hits each has landed on the other.
    pub score: [u32; 2],
    /// Clean hits that win.
    pub to: u32,
    /// The winner and the tick it won at, once it is won.
    pub won: Option<(usize, u64)>,
    /// For a challenge: the partner the challenged left, to go back to.
    pub left: Option<usize>,
}

impl Bout {
    /// Whether it is between `i` and `j` and won (and still shown).
    #[must_use]
    pub fn won_between(&self, i: usize, j: usize) -> bool {
        self.won.is_some() && self.sides.contains(&i) && self.sides.contains(&j)
    }
}

/// How fast a clean hit pushes back, metres a tick at skeleton scale.
///
/// It decays by the push's decay a tick (0.85 of it kept): about
/// 33 cm in all.
pub const KNOCK_LANDED: f64 = 0.05;
/// How fast a blocked blow pushes back (about 13 cm in all).
pub const KNOCK_BLOCKED: f64 = 0.005;
/// Ticks a won bout stays on show (the victory plays) before it ends.
///
/// Then a challenge gives the challenged back to its partner, and a sparring
/// pair starts again from nothing.
pub const BOUT_SHOWN: u64 = 150;

impl World {
    /// `i`'s blade has met `j` at `point`: the blow `blow` pushes `j` back along `i`'s facing.
    ///
    /// A landed one is `j`'s hit ([`World::hit`]) and counts in their bout.
    pub(super) fn blow(&mut self, i: usize, j: usize, blow: Blow, point: DVec3, content: &Content) {
        let me = &self.characters[i];
        let facing = DVec3::new(libm::sin(me.heading), 0.0, libm::cos(me.heading));
        let scale = content.bodies[me.body].retarget.root_scale;
        let push = match blow {
            Blow::Blocked => KNOCK_BLOCKED,
            Blow::Landed => KNOCK_LANDED,
        };
        let tick = self.tick;
        let t = &mut self.characters[j];
        t.knock += facing * push * scale;
        t.struck = Some(Struck {
            blow,
            tick,
            by: i,
            at: point,
        });
        if blow == Blow::Blocked {
            return;
        }
        self.hit(j, content);
        let Some(bout) = self
            .bouts
            .iter_mut()
            .find(|b| b.won.is_none() && b.sides.contains(&i) && b.sides.contains(&j))
        else {
            return;
        };
        let side = usize::from(bout.sides[1] == i);
        bout.score[side] += 1;
        if bout.score[side] >= bout.to {
            bout.won = Some((i, tick));
            self.characters[i].settle_solved();
            super::layers::interrupt(
                &mut self.characters[i],
                content,
                crate::machine::VICTORY,
                self.smooth,
                &mut self.velocities,
            );
        }
    }

    /// Who the player's challenge would take up now, and how far it stands.
    ///
    /// The nearest sparring character within [`NEAR`] (a machine that fights
    /// bouts, with a partner), over the ground; `None` while the player is in a
    /// bout or nobody is that near.
    #[must_use]
    pub fn challengeable(&self, content: &Content) -> Option<(usize, f64)> {
        if self.bouts.iter().any(|b| b.sides.contains(&0)) {
            return None;
        }
        let player = self.characters[0].position;
        (1..self.characters.len())
            .filter(|&j| {
                let c = &self.characters[j];
                content.machines[c.kind].bout.is_some() && c.partner.is_some()
            })
            .map(|j| {
                (
                    j,
                    super::locomotion::flat(self.characters[j].position - player).length(),
                )
            })
            .filter(|&(_, d)| d < NEAR)
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    }

    /// The player's challenge: [`World::challengeable`]'s character fights the player.
    ///
    /// It leaves its partner, who waits.
    pub(super) fn challenge(&mut self, content: &Content) {
        let Some((j, _)) = self.challengeable(content) else {
            return;
        };
        let left = self.characters[j].partner;
        self.bouts.retain(|b| !b.sides.contains(&j));
        if let Some(k) = left {
            self.characters[k].partner = None;
        }
        self.characters[j].partner = Some(0);
        self.characters[0].partner = Some(j);
        let to = content.machines[self.characters[j].kind].bout.unwrap_or(1);
        self.bouts.push(Bout {
            sides: [0, j],
            score: [0, 0],
            to,
            won: None,
            left,
        });
    }

    /// Bouts won [`BOUT_SHOWN`] ticks ago end.
    ///
    /// A challenge gives the challenged back to its partner (a new bout of
    /// theirs begins); a sparring pair's bout begins again.
    pub(super) fn settle_bouts(&mut self, content: &Content) {
        let tick = self.tick;
        let mut k = 0;
        while k < self.bouts.len() {
            let b = &mut self.bouts[k];
            match b.won {
                Some((_, at)) if tick >= at + BOUT_SHOWN => {}
                _ => {
                    k += 1;
                    continue;
                }
            }
            let Some(left) = b.left else {
                b.score = [0, 0];
                b.won = None;
                k += 1;
                continue;
            };
            let [a, j] = b.sides;
            self.bouts.remove(k);
            self.characters[a].partner = None;
            self.characters[j].partner = Some(left);
            self.characters[left].partner = Some(j);
            if let Some(to) = content.machines[self.characters[j].kind].bout {
                self.bouts.push(Bout {
                    sides: [j, left],
                    score: [0, 0],
                    to,
                    won: None,
                    left: None,
                });
            }
        }
    }

    /// Sets the player down for a bout with `j` (`ossos bout`): facing it,
    /// 2.5 m times its scale away (within the challenge's [`NEAR`]), on the
    /// side away from its partner.
    pub fn place_for_bout(&mut self, j: usize, content: &Content) {
        let flat = super::locomotion::flat;
        let them = self.characters[j].position;
        let from_partner = self.characters[j]
            .partner
            .map(|p| flat(them - self.characters[p].position))
            .filter(|v| v.length() > 1e-9);
        let dir = from_partner
            .unwrap_or_else(|| flat(self.characters[0].position - them))
            .normalize_or(DVec3::Z);
        let scale = content.bodies[self.characters[j].body].retarget.root_scale;
        let mut at = them + dir * (2.5 * scale).min(NEAR - 0.5);
        at.y = super::terrain::ground_height(at.x, at.z);
        let p = &mut self.characters[0];
        p.position = at;
        p.home = at;
        p.face(libm::atan2(-dir.x, -dir.z));
    }

    /// Character `j`'s reaction time, ticks (how long it takes to read a
    /// partner's strike).
    #[must_use]
    pub fn reaction_of(&self, j: usize) -> u32 {
        self.characters[j].reaction
    }

    /// Ticks character `i` has been winding up or swinging its strike, while it does.
    #[must_use]
    pub fn striking(&self, i: usize, content: &Content) -> Option<u32> {
        super::contact::winds_up(&self.characters[i], content).map(|t| t.ticks)
    }

    /// Whether character `i` is open to a blow: staggered, or recovering from its swing.
    #[must_use]
    pub fn is_open(&self, i: usize, content: &Content) -> bool {
        super::contact::open(&self.characters[i], content)
    }

    /// The bout character `i` fights, if any.
    #[must_use]
    pub fn bout_of(&self, i: usize) -> Option<&Bout> {
        self.bouts.iter().find(|b| b.sides.contains(&i))
    }
}

/// The bouts of sparring pairs at the start: one per pair whose machine
/// fights bouts, the lower index first.
pub(super) fn opening_bouts(characters: &[Character], content: &Content) -> Vec<Bout> {
    characters
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let p = c.partner.filter(|&p| p > i)?;
            let to = content.machines[c.kind].bout?;
            Some(Bout {
                sides: [i, p],
                score: [0, 0],
                to,
                won: None,
                left: None,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn content() -> Content {
        Content::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap()
    }

    /// The scripted bout ends in the player's win and victory, and the giant back with its partner.
    ///
    /// [`crate::bout::Duelist`] on the fixed seed: walk to the giant,
    /// character 1, challenge it, block what it reads and strike it open.
    #[test]
    fn a_scripted_bout_is_won_by_the_player_and_the_giant_goes_back_to_its_partner() {
        let content = content();
        let mut world = World::new(&content, 7).unwrap();
        assert_eq!(world.bouts.len(), 2, "two sparring pairs fight from the start");
        let giant = 1;
        let partner = world.characters[giant].partner;
        let mut challenged_at = None;
        let mut landed = 0;
        let mut blocked = 0;
        let mut victory_seen = false;
        // The player's bout as it stood at the tick before.
        let mut last: Option<Bout> = None;
        let mut duel = crate::bout::Duelist::new(giant);
        for t in 0..6000u64 {
            let input = duel.input(&world, &content);
            world.step(&content, input);
            let now = world.bout_of(0).cloned();
            if challenged_at.is_none() && world.bout_of(0).is_some() {
                challenged_at = Some(t);
                assert_eq!(world.characters[giant].partner, Some(0));
                assert_eq!(
                    world.characters[partner.unwrap()].partner,
                    None,
                    "the partner waits"
                );
            }
            let g = &world.characters[giant];
            if let Some(s) = g.struck.filter(|s| s.tick + 1 == world.tick && s.by == 0) {
                match s.blow {
                    Blow::Landed => landed += 1,
                    Blow::Blocked => blocked += 1,
                }
            }
            victory_seen |= world.state_name(0, &content) == "victory";
            // The bout has ended when it is gone.
            if let (Some(done), None) = (&last, &now) {
                assert_eq!(done.sides, [0, giant]);
                assert_eq!(done.won.map(|w| w.0), Some(0), "the player wins: {done:?}");
                assert_eq!(done.score, [3, done.score[1]]);
                assert!(done.score[1] < 3);
                assert_eq!(landed, 3, "three clean hits ({blocked} blocked)");
                assert!(victory_seen, "the winner played its victory");
                assert_eq!(world.characters[giant].partner, partner, "back with its partner");
                assert_eq!(world.characters[0].partner, None);
                assert!(
                    world
                        .bout_of(giant)
                        .is_some_and(|b| b.sides == [giant, partner.unwrap()])
                );
                return;
            }
            last = now;
        }
        panic!(
            "no bout ended in 6000 ticks: challenged at {challenged_at:?}, {landed} landed, {blocked} blocked, bouts {:?}",
            world.bouts
        );
    }

    #[test]
    fn a_clean_hit_pushes_back_and_a_blocked_one_less() {
        let content = content();
        let mut world = World::new(&content, 3).unwrap();
        let (a, b) = (3, 4);
        let before = world.characters[b].position;
        world.blow(a, b, Blow::Landed, DVec3::ZERO, &content);
        assert_eq!(world.characters[b].struck.map(|s| s.blow), Some(Blow::Landed));
        assert_eq!(world.state_name(b, &content), "hit");
        let mut c = world.characters[b].clone();
        for _ in 0..200 {
            super::super::locomotion::knock(&mut c);
        }
        let scale = content.bodies[world.characters[a].body].retarget.root_scale;
        let pushed = super::super::locomotion::flat(c.position - before).length();
        let all = KNOCK_LANDED * scale / (1.0 - super::super::locomotion::KNOCK_DECAY);
        assert!((pushed - all).abs() < 1e-3, "pushed {pushed} m of {all}");
        assert_eq!(c.knock, DVec3::ZERO, "the push dies away");
        assert_eq!(world.bout_of(a).map(|b| b.score), Some([1, 0]));
    }
}
