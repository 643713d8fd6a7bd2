//! No character through another, as the window shows them.
//!
//! The window steps the same world as `ossos play --headless` and draws each
//! frame between the last two ticks (positions lerped, rotations slerped:
//! [`Presenter::update`]). Over seeds 1 to 7 and a minute of the autopilot
//! each, every frame half-way between two ticks is posed as the window poses
//! it, and the bodies' capsules (`body.toml`, on the posed joints) of every
//! two characters are measured: their torsos and heads never meet deeper than
//! 3 cm, and their limbs (arms, legs) never lie deeper than 8 cm in another's
//! torso.

use std::path::Path;

use game::app::{Loaded, Presenter, Snapshot};
use glam::Vec3;
use sim::autopilot::Autopilot;
use sim::world::contact::segment_distance;

/// Torso and head capsules: the bone ending at these joints.
const CORE: [&str; 3] = ["ltorso", "utorso", "head"];

#[test]
fn no_body_passes_through_another_between_two_ticks() {
    let loaded = Loaded::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")).unwrap();
    let content = &loaded.content;
    // Per body: its capsules as (parent, joint, radius, core).
    let capsules: Vec<Vec<(usize, usize, f64, bool)>> = content
        .bodies
        .iter()
        .map(|b| {
            b.capsules
                .iter()
                .map(|c| {
                    let core = CORE.iter().any(|n| b.own.find(n) == Some(c.joint));
                    (c.parent, c.joint, c.radius, core)
                })
                .collect()
        })
        .collect();
    let (mut core_deepest, mut limb_deepest) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut frames = 0;
    for seed in 1..=7 {
        let mut world = loaded.world(seed).unwrap();
        let mut pilot = Autopilot::default();
        let (mut prev, mut cur) = (Snapshot::default(), Snapshot::default());
        cur.capture(&world, content);
        let mut presenter = Presenter::new(&loaded.bodies, &cur);
        for _ in 0..3_600 {
            let input = pilot.input(&world, content);
            std::mem::swap(&mut prev, &mut cur);
            world.step(content, input);
            cur.capture(&world, content);
            presenter.update(&loaded.bodies, &prev, &cur, 0.5, false);
            frames += 1;
            let n = world.characters.len();
            for i in 0..n {
                for j in i + 1..n {
                    let (a, b) = (&world.characters[i], &world.characters[j]);
                    if (a.position - b.position).length() > 4.0 {
                        continue;
                    }
                    let (ja, jb) = (presenter.joints_of(i), presenter.joints_of(j));
                    let v = |p: Vec3| p.as_dvec3();
                    for &(pa, qa, ra, ca) in &capsules[a.body] {
                        for &(pb, qb, rb, cb) in &capsules[b.body] {
                            if !ca && !cb {
                                continue;
                            }
                            let d = ra + rb - segment_distance(v(ja[pa]), v(ja[qa]), v(jb[pb]), v(jb[qb]));
                            if ca && cb {
                                core_deepest = core_deepest.max(d);
                            } else {
                                limb_deepest = limb_deepest.max(d);
                            }
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "over {frames} frames: torsos and heads at most {core_deepest:.3} m into each other, a limb at most {limb_deepest:.3} m into a torso"
    );
    assert!(
        core_deepest < 0.03,
        "two torsos or heads {core_deepest} m into each other"
    );
    assert!(limb_deepest < 0.08, "a limb {limb_deepest} m into a torso");
}
