//! Who stands where at tick 0: the demo's arena, or a crowd for benchmarks.

use std::f64::consts::PI;
use std::num::NonZeroUsize;
use std::sync::Arc;

use engine::Transition;

use glam::{DQuat, DVec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::apart::Apart;
use super::character::Spare;
use super::layers::Velocities;
use super::locomotion::stride_speed;
use super::{ARMOURS, Character, Curve, MissingContent, Motion, Rotations, Track, WEAPONS, World};
use crate::content::{Content, TABLE};
use crate::input::TickInput;

/// The least and most ticks a character takes to read a partner's strike.
pub const REACTION: (u32, u32) = (9, 15);

/// Who stands where at the start: name, body, machine, position, heading,
/// partner.
type Spawn<'a> = (&'a str, &'a str, &'a str, [f64; 2], f64, Option<usize>);

/// The demo's arena: the player and nine others of all four bodies.
const ARENA: [Spawn<'static>; 10] = [
    ("player", "knight", "player", [0.0, 0.0], 0.0, None),
    ("giant", "giant", "sparring", [-6.0, 3.4], 0.0, Some(2)),
    ("robot", "robot", "sparring", [-6.0, 6.8], PI, Some(1)),
    ("dwarf", "dwarf", "sparring", [6.0, 4.0], 0.0, Some(4)),
    ("knight", "knight", "sparring", [6.0, 5.5], PI, Some(3)),
    ("robot patrol", "robot", "patrol", [0.0, 14.0], 0.0, None),
    ("dwarf patrol", "dwarf", "patrol", [-11.0, 1.0], 0.0, None),
    ("knight patrol", "knight", "patrol", [11.0, 1.0], 0.0, None),
    ("giant sentry", "giant", "sentry", [-3.5, 9.0], PI, None),
    ("dwarf sentry", "dwarf", "sentry", [3.0, 9.5], PI, None),
];

impl World {
    /// The arena at tick 0 for `seed`.
    pub fn new(content: &Content, seed: u64) -> Result<World, MissingContent> {
        World::spawn(content, seed, &ARENA, true)
    }

    /// A crowd of `n` characters (at least 1) on a grid, for benchmarks.
    ///
    /// The player, then sparring pairs, patrols and sentries of every body in
    /// turn, on open ground (no fence: a large crowd stands beyond it).
    pub fn crowd(content: &Content, seed: u64, n: usize) -> Result<World, MissingContent> {
        let bodies = ["knight", "giant", "dwarf", "robot"];
        let side = (n as f64).sqrt().ceil() as usize;
        let mut specs: Vec<Spawn<'_>> = vec![ARENA[0]];
        while specs.len() < n {
            let i = specs.len();
            let (gx, gz) = ((i % side) as f64, (i / side) as f64);
            let at = [
                (gx - side as f64 / 2.0) * 3.0,
                (gz - side as f64 / 2.0) * 3.0 + 1.5,
            ];
            let body = bodies[i % 4];
            match (i / 4) % 3 {
                0 if i + 1 < n => {
                    specs.push(("sparring", body, "sparring", at, 0.0, Some(i + 1)));
                    specs.push((
                        "sparring",
                        bodies[(i + 1) % 4],
                        "sparring",
                        [at[0], at[1] + 1.8],
                        PI,
                        Some(i),
                    ));
                }
                1 => specs.push(("patrol", body, "patrol", at, 0.0, None)),
                _ => specs.push(("sentry", body, "sentry", at, 0.0, None)),
            }
        }
        specs.truncate(n.max(1));
        World::spawn(content, seed, &specs, false)
    }

    fn spawn(
        content: &Content,
        seed: u64,
        specs: &[Spawn<'_>],
        fenced: bool,
    ) -> Result<World, MissingContent> {
        let speeds = (stride_speed(content, "walk")?, stride_speed(content, "run")?);
        let joints = content.skeleton.len();
        let rest: Arc<str> = Arc::from(content.table.rest.as_str());
        let mut characters = Vec::new();
        for (id, (name, body, kind, [x, z], heading, partner)) in specs.iter().enumerate() {
            let body_index = content
                .bodies
                .iter()
                .position(|b| b.name == *body)
                .ok_or_else(|| {
                    MissingContent::new(
                        content,
                        format!("bodies/{body}/body.toml"),
                        format!("the body '{body}'"),
                    )
                })?;
            let kind_index = content
                .machines
                .iter()
                .position(|m| m.name == *kind)
                .ok_or_else(|| {
                    MissingContent::new(
                        content,
                        format!("machines/{kind}.toml"),
                        format!("the machine '{kind}'"),
                    )
                })?;
            let machine = &content.machines[kind_index];
            let start = &machine.states[machine.start];
            let first = start.poses[0].clone();
            let row = content
                .table
                .index(&content.table.rest, &first)
                .ok_or_else(|| MissingContent::new(content, TABLE, format!("a row rest -> {first}")))?;
            let def = &content.bodies[body_index];
            let pick =
                |list: &[&str], default: usize| list.iter().position(|l| def.wears(l)).unwrap_or(default);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(id as u64);
            // How long it takes to read a partner's strike: a quarter to a
            // third of a second, its own.
            let reaction = rng.random_range(REACTION.0..=REACTION.1);
            characters.push(Character {
                name: (*name).to_owned(),
                body: body_index,
                kind: kind_index,
                swinging: None,
                position: DVec3::new(*x, 0.0, *z),
                heading: *heading,
                half_turn: super::character::half_turn(*heading),
                base: Track {
                    state: machine.start,
                    seq: 0,
                    motion: Motion {
                        from: rest.clone(),
                        to: first,
                        curve: Curve::Row(row),
                        step: 0,
                        divisor: content.table.rows[row].ticks.get(),
                        arrived: false,
                    },
                    locals: Rotations::identity(joints),
                    root_offset: DVec3::ZERO,
                    ticks: 0,
                    own: Transition::with_capacity(joints),
                },
                upper: None,
                fade: None,
                locals: vec![DQuat::IDENTITY; joints],
                alone: false,
                solved: None,
                root_offset: DVec3::ZERO,
                rng,
                weapon: pick(&WEAPONS, 0),
                armour: pick(&ARMOURS, 2),
                shield: def.wears("shield"),
                helmet: def.wears("helmet"),
                partner: *partner,
                home: DVec3::new(*x, 0.0, *z),
                waypoint: 0,
                since_hit: u32::MAX,
                pending: 0,
                feet: Default::default(),
                hip_drop: 0.0,
                knock: DVec3::ZERO,
                struck: None,
                blade: None,
                reaction,
                spare: Box::default(),
            });
            // The upper layer's storage: a clone keeps no spare capacity,
            // so its own transition's is reserved again.
            let c = characters.last_mut().expect("just pushed");
            let mut upper = c.base.clone();
            upper.own = Transition::with_capacity(joints);
            *c.spare = Spare {
                track: Some(Box::new(upper)),
                fade: Vec::with_capacity(joints),
            };
        }
        let bouts = super::combat::opening_bouts(&characters, content);
        Ok(World {
            seed,
            tick: 0,
            fenced,
            bouts,
            characters,
            input: TickInput::default(),
            smooth: true,
            plant: true,
            speeds,
            threads: NonZeroUsize::MIN,
            pool: super::pool::Helpers::default(),
            apart: Apart::with_capacity(specs.len()),
            velocities: Velocities::new(joints),
            moves: super::moves::Scratch::for_crowd(specs.len()),
            reactions: true,
            placer: super::Placer::new(content),
            contact: super::contact::Scratch::for_crowd(specs.len(), content),
        })
    }
}
