//! The presenter: poses every character of a snapshot on the engine's fast path.
//!
//! The fast path is the one animation path of what is drawn: local rotations
//! slerped between the last two ticks, [`LocalToModel`] through
//! [`BodyState::update_palette`], the matrix palette placed in the world, worn
//! parts shown or hidden. It allocates nothing per frame but the labels. Given
//! the frame's [`Sight`], it poses only the characters the camera or the light
//! may show (and the player always).
//!
//! [`LocalToModel`]: engine::animate::LocalToModel

use engine::animate::{Body, BodyState, NO_PARENT, Slerp};
use engine::render::{
    Bounds, Camera, DrawCharacter, FrameDesc, Label, Look, ScreenText, Sight, SkeletonLines,
};
use glam::{Affine3A, Quat, Vec3};
use sim::world::{ARMOURS, WEAPONS};

use super::snapshot::{CharacterShot, Snapshot};

/// Per-character drawing state: figures, world palettes, overlay lines.
pub struct Presenter {
    figures: Vec<BodyState>,
    palettes: Vec<Vec<Affine3A>>,
    joints: Vec<Vec<Vec3>>,
    parents: Vec<Vec<u16>>,
    labels: Vec<Label>,
    /// Each body's bounding sphere (what culling tests).
    bounds: Vec<Bounds>,
    /// Whether each character was posed for this frame (in sight).
    shown: Vec<bool>,
    /// Per body, the renderer's bodies drawn for it far from the camera,
    /// coarser and coarser.
    far: Vec<Vec<usize>>,
    /// The terrain's body index ([`super::Loaded::models`] puts it last).
    terrain: usize,
    /// The overlay's marks of held feet (D10): a small cross per held
    /// point, as lines from its centre.
    contacts: Vec<Vec3>,
    contact_parents: Vec<u16>,
}

/// Half the span of a held foot's cross, metres.
const CROSS: f32 = 0.06;

/// The share of the view's height below which a character is drawn with a far-away model.
///
/// Below this (288 pixels of 720, the body some 200 pixels tall: its limbs'
/// eighth side and its head's sixteenth segment under half a pixel deep) it
/// takes its body's first far-away model (the mid one), below half this the
/// next, and so on.
pub const FAR: f32 = 0.4;

/// The far-away model of `tiers` for a body whose sphere spans `share` of the view's height.
///
/// `tiers` go coarser and coarser: the `k`-th below `FAR / 2^k`, the coarsest
/// below all; `None` at [`FAR`] or more (or NaN).
fn tier(tiers: &[usize], share: f32) -> Option<usize> {
    let mut below = FAR;
    let mut chosen = None;
    for &t in tiers {
        if share.is_nan() || share >= below {
            break;
        }
        chosen = Some(t);
        below *= 0.5;
    }
    chosen
}

/// The sunlight's direction.
const LIGHT: Vec3 = Vec3::new(-0.45, -1.0, -0.35);

/// The light's box: centred a little ahead of the player, 18 m each way.
fn shadow_focus(cur: &Snapshot) -> (Vec3, f32) {
    let focus = cur.characters.first().map_or(Vec3::ZERO, |c| c.position);
    (focus + Vec3::Z * 2.0, 18.0)
}

/// The terrain's palette: its one joint never moves.
const STILL: [Affine3A; 1] = [Affine3A::IDENTITY];
/// The terrain's parts all show.
const SHOWN: [bool; super::terrain::PARTS] = [true; super::terrain::PARTS];

impl Presenter {
    /// Buffers for the characters of `snapshot`.
    #[must_use]
    pub fn new(bodies: &[Body], snapshot: &Snapshot) -> Presenter {
        let figures: Vec<BodyState> = snapshot
            .characters
            .iter()
            .map(|c| BodyState::new(&bodies[c.body]))
            .collect();
        Presenter {
            palettes: figures.iter().map(|f| f.matrices.clone()).collect(),
            joints: figures.iter().map(|f| f.positions.clone()).collect(),
            parents: snapshot
                .characters
                .iter()
                .map(|c| bodies[c.body].rig.parents().to_vec())
                .collect(),
            labels: Vec::new(),
            bounds: bodies.iter().map(|b| Bounds::of(&b.model)).collect(),
            shown: vec![true; snapshot.characters.len()],
            far: Vec::new(),
            terrain: bodies.len(),
            contacts: Vec::new(),
            contact_parents: Vec::new(),
            figures,
        }
    }

    /// Poses every character between two snapshots, `alpha` of the way from `prev` to `cur`.
    ///
    /// [`update_player`](Self::update_player), then [`update_others`](Self::update_others)
    /// with no sight (all of them).
    pub fn update(&mut self, bodies: &[Body], prev: &Snapshot, cur: &Snapshot, alpha: f32, labels: bool) {
        self.update_player(bodies, prev, cur, alpha, labels);
        self.update_others(bodies, prev, cur, alpha, labels, None);
    }

    /// Starts a frame's posing: clears the labels and marks, and poses the player (character 0).
    ///
    /// The player is posed whatever the camera sees, so that a camera following
    /// it ([`player_feet`](Self::player_feet)) can be placed before the others
    /// are posed in its sight.
    pub fn update_player(
        &mut self,
        bodies: &[Body],
        prev: &Snapshot,
        cur: &Snapshot,
        alpha: f32,
        labels: bool,
    ) {
        self.labels.clear();
        self.contacts.clear();
        self.contact_parents.clear();
        if labels {
            for point in cur.characters.iter().flat_map(|c| c.contacts.iter().flatten()) {
                let centre = *point + Vec3::Y * 0.005;
                let base = self.contacts.len() as u16;
                self.contacts.push(centre);
                self.contact_parents.push(NO_PARENT);
                for arm in [Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::NEG_Z] {
                    self.contacts.push(centre + arm * CROSS);
                    self.contact_parents.push(base);
                }
            }
        }
        if let (Some(a), Some(b)) = (prev.characters.first(), cur.characters.first()) {
            self.pose(0, bodies, (a, b), alpha, labels, None);
        }
    }

    /// Poses the characters but the player: those `sight` may show, or every one without a sight.
    ///
    /// Those whose bounding spheres are in the camera's frustum or the light's
    /// box ([`Presenter::sight`]). The others keep their last pose and are left
    /// out of the [`frame`](Self::frame) until they come into sight again.
    pub fn update_others(
        &mut self,
        bodies: &[Body],
        prev: &Snapshot,
        cur: &Snapshot,
        alpha: f32,
        labels: bool,
        sight: Option<&Sight>,
    ) {
        for (i, pair) in prev.characters.iter().zip(&cur.characters).enumerate().skip(1) {
            self.pose(i, bodies, pair, alpha, labels, sight);
        }
    }

    /// Draws body `b`'s far-away models for its characters that look small.
    ///
    /// The models are the renderer's bodies `far[b]` ([`super::Loaded::far_bodies`]);
    /// a character whose bounding sphere looks smaller than `FAR` (0.4) of the
    /// view's height takes the `k`-th below `FAR / 2^k`. None is set at first.
    pub fn set_far(&mut self, far: Vec<Vec<usize>>) {
        self.far = far;
    }

    /// How many characters were posed for this frame (in sight).
    #[must_use]
    pub fn posed(&self) -> usize {
        self.shown.iter().filter(|&&s| s).count()
    }

    /// The frame's sight for a camera `camera` drawn at `aspect`: its
    /// frustum and the light's box of [`frame`](Self::frame).
    #[must_use]
    pub fn sight(cur: &Snapshot, camera: Camera, aspect: f32) -> Sight {
        Sight::looking(camera, aspect, LIGHT, shadow_focus(cur))
    }

    /// Poses character `i` `alpha` of the way from its shot `a` to `b`, if
    /// `sight` (when given) may show it.
    fn pose(
        &mut self,
        i: usize,
        bodies: &[Body],
        (a, b): (&CharacterShot, &CharacterShot),
        alpha: f32,
        labels: bool,
        sight: Option<&Sight>,
    ) {
        let body = &bodies[b.body];
        let position = a.position.lerp(b.position, alpha);
        let turn = super::camera::turn_between(a.heading, b.heading);
        let place =
            Affine3A::from_rotation_translation(Quat::from_rotation_y(a.heading + turn * alpha), position);
        let root = a.root_offset.lerp(b.root_offset, alpha);
        // The root joint stands at its rest plus the root offset, before
        // any joint turns: the centre of the body's sphere.
        let bounds = &self.bounds[b.body];
        let centre = place.transform_point3(bounds.root_rest + root);
        self.shown[i] = sight.is_none_or(|s| s.sees(centre, bounds.reach));
        if !self.shown[i] {
            return;
        }
        let f = &mut self.figures[i];
        let slerp = Slerp::new(alpha);
        for ((l, qa), qb) in f.locals.iter_mut().zip(&a.locals).zip(&b.locals) {
            *l = slerp.between(*qa, *qb);
        }
        // Bodies come from the content; sizes always match.
        let posed = f.update_palette(body, root);
        debug_assert!(posed.is_ok(), "{posed:?}");
        for label in WEAPONS.iter().chain(&ARMOURS).chain(&["shield", "helmet"]) {
            f.wear(body, label, b.wears.contains(label));
        }
        for (w, m) in self.palettes[i].iter_mut().zip(&f.matrices) {
            *w = place * *m;
        }
        for (w, p) in self.joints[i].iter_mut().zip(&f.positions) {
            *w = place.transform_point3(*p);
        }
        let head = body
            .model
            .skeleton
            .find("head")
            .map_or(Vec3::Y * 2.0, |h| self.joints[i][h]);
        if let Some(name) = b.callout {
            // A swap named over the head, above the overlay's label.
            self.labels.push(Label {
                world: head + Vec3::Y * if labels { 0.75 } else { 0.35 },
                text: name.to_owned(),
                color: [1.0, 0.9, 0.45, 1.0],
            });
        }
        if labels {
            self.labels.push(Label {
                world: head + Vec3::Y * 0.35,
                text: b.label.clone(),
                color: if b.player {
                    [1.0, 0.9, 0.4, 1.0]
                } else {
                    [1.0, 1.0, 1.0, 1.0]
                },
            });
        }
    }

    /// Where character `i`'s body joints stand in the world as last posed (its
    /// body's skeleton's order); empty for one not posed yet.
    #[must_use]
    pub fn joints_of(&self, i: usize) -> &[Vec3] {
        self.joints.get(i).map_or(&[], Vec::as_slice)
    }

    /// Where the player's feet are as last posed: under its hip, on the
    /// terrain (what the window's camera orbits).
    #[must_use]
    pub fn player_feet(&self) -> Vec3 {
        let hip = self
            .joints
            .first()
            .and_then(|j| j.first())
            .copied()
            .unwrap_or(Vec3::ZERO);
        Vec3::new(hip.x, super::camera::ground(hip.x, hip.z), hip.z)
    }

    /// The frame: characters, overlay, texts.
    #[must_use]
    pub fn frame<'a>(
        &'a self,
        cur: &Snapshot,
        camera: Camera,
        overlay: bool,
        texts: &'a [ScreenText],
        draws: &'a mut Vec<DrawCharacter<'a>>,
        skeletons: &'a mut Vec<SkeletonLines<'a>>,
    ) -> FrameDesc<'a> {
        draws.clear();
        skeletons.clear();
        let player = cur
            .characters
            .first()
            .filter(|c| c.player)
            .map(|_| &self.joints[0]);
        // A sphere of radius r at distance d spans r / (d tan(fov / 2)) of
        // the view's height.
        let tan = (camera.fov_y * 0.5).tan();
        for (i, c) in cur.characters.iter().enumerate() {
            if !self.shown[i] {
                continue;
            }
            let b = &self.bounds[c.body];
            let share = b.reach / (camera.eye.distance(self.joints[i][b.root]) * tan);
            let body = tier(self.far.get(c.body).map_or(&[][..], Vec::as_slice), share).unwrap_or(c.body);
            let faded = match player {
                Some(p) if i > 0 => occludes(camera.eye, p, &self.joints[i]),
                _ => false,
            };
            draws.push(DrawCharacter {
                body,
                palette: &self.palettes[i],
                visible: &self.figures[i].visible,
                look: Look {
                    highlight: c.player,
                    faded,
                    flash: c.flash,
                },
                cpu_skinned: None,
            });
            if overlay {
                skeletons.push(SkeletonLines {
                    positions: &self.joints[i],
                    parents: &self.parents[i],
                    ghost: false,
                });
            }
        }
        if overlay && !self.contacts.is_empty() {
            skeletons.push(SkeletonLines {
                positions: &self.contacts,
                parents: &self.contact_parents,
                ghost: false,
            });
        }
        // The terrain after the characters.
        draws.push(DrawCharacter {
            body: self.terrain,
            palette: &STILL,
            visible: &SHOWN,
            look: Look::default(),
            cpu_skinned: None,
        });
        FrameDesc {
            camera,
            light_dir: LIGHT,
            shadow_focus: shadow_focus(cur),
            characters: draws,
            meshes: true,
            skeletons,
            labels: &self.labels,
            texts,
            marker: cur
                .characters
                .first()
                .filter(|c| c.player)
                .map(|c| ring_at(c.position)),
        }
    }
}

/// How near to the line of sight a joint may come, metres, before its
/// character counts as in the way.
const SIGHT_CLEARANCE: f32 = 0.3;

/// Where the ring around the player's feet at `feet` is drawn: its flat
/// square raised to the highest terrain under its band (the ramp's or a
/// step's), so that no piece of the terrain buries part of it.
fn ring_at(feet: Vec3) -> Vec3 {
    let highest = (0..16)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 16.0;
            super::camera::ground(feet.x + RING_RADIUS * a.cos(), feet.z + RING_RADIUS * a.sin())
        })
        .fold(super::camera::ground(feet.x, feet.z), f32::max);
    Vec3::new(feet.x, highest.max(feet.y), feet.z)
}

/// The radius of the ring's band's outer edge, metres (the renderer's ring).
const RING_RADIUS: f32 = 0.7;

/// Whether a character with these `joints` stands between `eye` and the player (joints `player`).
///
/// One of its joints within [`SIGHT_CLEARANCE`] of the line from the eye to the
/// player's hip (the first joint) or to the player's highest joint, short of
/// the player. Such a character is drawn faded, so the player shows through it.
#[must_use]
pub fn occludes(eye: Vec3, player: &[Vec3], joints: &[Vec3]) -> bool {
    let Some(&hip) = player.first() else {
        return false;
    };
    let top = player
        .iter()
        .copied()
        .fold(hip, |a, b| if b.y > a.y { b } else { a });
    [hip, top].iter().any(|&target| {
        let line = target - eye;
        let len2 = line.length_squared();
        len2 > 1e-6
            && joints.iter().any(|&j| {
                let t = (j - eye).dot(line) / len2;
                (0.0..0.95).contains(&t)
                    && (eye + line * t).distance_squared(j) < SIGHT_CLEARANCE * SIGHT_CLEARANCE
            })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::Loaded;
    use crate::app::loading::tests::loaded;
    use crate::app::snapshot::Snapshot;

    /// A crowd of `n` after `ticks` ticks, its snapshot and a presenter
    /// for it.
    fn crowd(loaded: &Loaded, n: usize, ticks: u32) -> (Snapshot, Presenter) {
        let mut world = sim::World::crowd(&loaded.content, 1, n).unwrap();
        for _ in 0..ticks {
            world.step(&loaded.content, sim::input::TickInput::default());
        }
        let mut shot = Snapshot::default();
        shot.capture(&world, &loaded.content);
        let p = Presenter::new(&loaded.bodies, &shot);
        (shot, p)
    }

    /// A hundred characters' labels at 720p from the window's start: none overlap, all on screen.
    ///
    /// As the overlay lays them out.
    #[test]
    fn a_crowds_labels_are_disjoint_and_on_screen() {
        let loaded = loaded();
        let (shot, mut p) = crowd(&loaded, 100, 30);
        p.update(&loaded.bodies, &shot, &shot, 1.0, true);
        assert_eq!(p.labels.len(), 100);
        let camera =
            super::super::camera::Orbit::default().camera(p.player_feet(), 0.0, super::super::camera::ground);
        let (w, h) = (1280.0, 720.0);
        let mut boxes = Vec::new();
        engine::render::place_labels(&p.labels, camera.view_proj(w / h), (w, h), &mut boxes);
        assert!(boxes.len() >= 10, "{} labels shown", boxes.len());
        assert_eq!(boxes[0].index, 0, "the player's is shown");
        for (k, a) in boxes.iter().enumerate() {
            assert!(
                a.min.0 >= 0.0 && a.min.1 >= 0.0 && a.max.0 <= w && a.max.1 <= h,
                "{a:?} off screen"
            );
            for b in &boxes[k + 1..] {
                let apart =
                    a.max.0 <= b.min.0 || b.max.0 <= a.min.0 || a.max.1 <= b.min.1 || b.max.1 <= a.min.1;
                assert!(apart, "{a:?} and {b:?} overlap");
            }
        }
    }

    #[test]
    fn a_character_on_the_line_of_sight_is_in_the_way_and_one_beside_it_is_not() {
        let eye = Vec3::new(0.0, 3.0, -6.0);
        let player = [Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.8, 0.0)];
        let between = [Vec3::new(0.1, 1.9, -3.0)];
        let beside = [Vec3::new(1.5, 1.9, -3.0)];
        let behind = [Vec3::new(0.0, 0.8, 2.0)];
        assert!(occludes(eye, &player, &between));
        assert!(!occludes(eye, &player, &beside));
        assert!(
            !occludes(eye, &player, &behind),
            "behind the player is not in the way"
        );
    }

    /// Only the characters the camera or the light may show are posed and drawn, the player always.
    ///
    /// In a crowd seen from behind the player; a culled one is posed again once
    /// in sight. The sphere's centre is where posing puts the root joint.
    #[test]
    fn only_characters_in_sight_are_posed() {
        let loaded = loaded();
        let (shot, mut p) = crowd(&loaded, 400, 30);
        p.update(&loaded.bodies, &shot, &shot, 1.0, false);
        assert_eq!(p.posed(), 400);
        for (i, c) in shot.characters.iter().enumerate() {
            let b = &p.bounds[c.body];
            let place = Affine3A::from_rotation_translation(Quat::from_rotation_y(c.heading), c.position);
            let centre = place.transform_point3(b.root_rest + c.root_offset);
            assert!(centre.distance(p.joints[i][b.root]) < 1e-4, "character {i}");
        }
        // Looking away from the crowd's middle, at its edge.
        let camera = Camera {
            eye: Vec3::new(0.0, 2.0, -40.0),
            target: Vec3::new(0.0, 1.0, -80.0),
            fov_y: 1.0,
        };
        let sight = Presenter::sight(&shot, camera, 16.0 / 9.0);
        p.update_player(&loaded.bodies, &shot, &shot, 1.0, false);
        p.update_others(&loaded.bodies, &shot, &shot, 1.0, false, Some(&sight));
        let posed = p.posed();
        assert!(posed > 1 && posed < 400, "{posed} posed");
        assert!(p.shown[0], "the player is always posed");
        for (i, c) in shot.characters.iter().enumerate() {
            let b = &p.bounds[c.body];
            let centre = p.joints[i][b.root];
            assert_eq!(p.shown[i], i == 0 || sight.sees(centre, b.reach), "character {i}");
        }
        let (mut draws, mut skeletons) = (Vec::new(), Vec::new());
        let frame = p.frame(&shot, camera, true, &[], &mut draws, &mut skeletons);
        assert_eq!(frame.characters.len(), posed + 1, "the posed, and the terrain");
        assert_eq!(frame.skeletons.len(), posed);
        p.update(&loaded.bodies, &shot, &shot, 1.0, false);
        assert_eq!(p.posed(), 400);
    }

    /// With far models set, a character is drawn with the model its apparent size picks.
    ///
    /// Below [`FAR`] of the view's height its body's mid model, below half that
    /// its far one, below a quarter its distant one; one nearer, its own.
    #[test]
    fn far_characters_are_drawn_with_the_far_models() {
        let loaded = loaded();
        let (shot, mut p) = crowd(&loaded, 100, 1);
        let far = loaded.far_bodies();
        assert!(far.iter().all(|tiers| tiers.len() == 3));
        p.set_far(far.clone());
        p.update(&loaded.bodies, &shot, &shot, 1.0, false);
        let (mut near, mut mid, mut farther, mut distant) = (0, 0, 0, 0);
        // From near the crowd, then from farther away.
        for eye in [Vec3::new(0.0, 3.0, -16.0), Vec3::new(0.0, 3.0, -40.0)] {
            let camera = Camera {
                eye,
                target: Vec3::ZERO,
                fov_y: 1.0,
            };
            let (mut draws, mut skeletons) = (Vec::new(), Vec::new());
            let frame = p.frame(&shot, camera, false, &[], &mut draws, &mut skeletons);
            for (c, d) in shot.characters.iter().zip(frame.characters.iter()) {
                let b = &p.bounds[c.body];
                let looks = b.reach / (camera.eye.distance(c.position) * (camera.fov_y * 0.5).tan());
                // Away from the thresholds, where the sphere's centre and
                // the character's position would disagree.
                if looks > FAR * 1.2 {
                    assert_eq!(d.body, c.body);
                    near += 1;
                } else if looks < FAR * 0.8 && looks > FAR * 0.6 {
                    assert_eq!(d.body, far[c.body][0]);
                    mid += 1;
                } else if looks < FAR * 0.4 && looks > FAR * 0.3 {
                    assert_eq!(d.body, far[c.body][1]);
                    farther += 1;
                } else if looks < FAR * 0.2 {
                    assert_eq!(d.body, far[c.body][2]);
                    distant += 1;
                }
            }
        }
        assert!(
            near > 0 && mid > 3 && farther > 3 && distant > 3,
            "{near} near, {mid} mid, {farther} far, {distant} distant"
        );
        assert_eq!(tier(&[7, 8], FAR), None);
        assert_eq!(tier(&[7, 8], FAR * 0.9), Some(7));
        assert_eq!(tier(&[7, 8], FAR * 0.4), Some(8));
        assert_eq!(tier(&[7, 8], f32::NAN), None);
        assert_eq!(tier(&[6, 7, 8], FAR * 0.6), Some(6));
        assert_eq!(tier(&[6, 7, 8], FAR * 0.3), Some(7));
        assert_eq!(tier(&[6, 7, 8], FAR * 0.15), Some(8));
        assert_eq!(tier(&[], 0.0), None);
    }
}
