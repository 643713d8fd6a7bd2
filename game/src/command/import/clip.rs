//! A captured clip made ready for choosing keys on the game's ticks.
//!
//! The library plays at the game's 60 Hz ticks, so its keys stand on ticks:
//! the candidate key at tick `k` is the capture at time `k / 60 s`, a
//! captured frame where one falls on it, else the capture resampled there:
//! the smooth in-between (D9) of the four frames around that time, so that
//! the keys follow the capture's curve rather than its chords. Every candidate is a point file's
//! text and the pose read back from it (6 decimals), so that what is chosen
//! is what is written. Each captured frame is judged at its own time, tick
//! `60 f · frame time`, against the captured positions.

use std::num::NonZeroU32;

use engine::bvh::Bvh;
use engine::pose::joint_positions;
use engine::sequence::{End, Sequence};
use engine::{Pose, Skeleton};
use glam::{DQuat, DVec3};

use super::points_text;
use crate::output::Messages;

/// Ticks a second: the game's.
pub const TICK_HZ: f64 = sim::TICK_HZ as f64;

/// A clip on the tick grid.
pub struct Clip {
    /// The library's reference skeleton (its `rest.pts`, read back).
    pub rest: Skeleton,
    /// `rest.pts`'s text.
    pub rest_text: String,
    /// Seconds per captured frame (a rate within 0.01 Hz of a whole number
    /// taken as that number: CMU's 0.008333 is 1/120).
    pub frame_time: f64,
    /// The clip's first frame of motion: 1 where frame 0 is a reference
    /// pose (a T-pose an exporter wrote first), else 0. The clip's frames below are those
    /// from it on.
    pub first: usize,
    /// Each captured frame's tick (its time at 60 Hz), increasing.
    pub frame_ticks: Vec<f64>,
    /// Each captured frame's joint positions, in `rest`'s order.
    pub captured: Vec<Vec<DVec3>>,
    /// The candidate key at each tick, 0 to the clip's last.
    pub candidates: Vec<Candidate>,
}

/// The key a tick may hold.
pub struct Candidate {
    /// The captured frame at its time (fractional where resampled).
    pub frame: f64,
    /// Whether it is a captured frame (else resampled).
    pub captured: bool,
    /// Its point file's text.
    pub text: String,
    /// Its pose, read back from `text`.
    pub pose: Pose,
}

/// `ft` with a rate within 0.01 Hz of a whole number made exact.
fn snapped(ft: f64) -> f64 {
    let rate = 1.0 / ft;
    if (rate - rate.round()).abs() <= 0.01 && rate.round() >= 1.0 {
        1.0 / rate.round()
    } else {
        ft
    }
}

impl Clip {
    /// The clip of `bvh` (already scaled and turned). Fails on a clip of
    /// one frame (no motion) or a frame that is no pose of the rest.
    pub fn new(bvh: &Bvh) -> Result<Clip, Messages> {
        let path = bvh.path();
        if bvh.frames() < 2 {
            return Err(vec![format!("{path}:0: one frame is no motion to import")]);
        }
        let rest_text = points_text("the BVH's rest pose", bvh.rest());
        let rest = parse("rest.pts", &rest_text)?;
        let n = rest.len();
        let frame_time = snapped(bvh.frame_time());
        let frames = bvh.frames();
        let mut captured = Vec::with_capacity(frames);
        let mut poses = Vec::with_capacity(frames);
        let mut texts = Vec::with_capacity(frames);
        for f in 0..frames {
            let frame = bvh.frame(f);
            let text = points_text(&format!("captured frame {f}"), &frame);
            let read = parse(&format!("frame {f}"), &text)?;
            poses.push(Pose::from_skeleton(&rest, &read).map_err(|e| vec![e.to_string()])?);
            captured.push(frame.joints().iter().map(|j| j.rest).collect::<Vec<DVec3>>());
            texts.push(text);
        }
        let first = usize::from(reference_pose(&captured));
        if first == 1 {
            captured.remove(0);
            poses.remove(0);
            texts.remove(0);
        }
        let frames = frames - first;
        let frame_ticks: Vec<f64> = (0..frames).map(|f| f as f64 * frame_time * TICK_HZ).collect();
        // The last captured frame is the last key: at its tick, or the
        // next one (the library up to a tick longer than the clip).
        let last = (frame_ticks[frames - 1] - 1e-9).ceil().max(1.0) as usize;
        let (mut worlds, mut at) = (vec![DQuat::IDENTITY; n], vec![DVec3::ZERO; n]);
        let mut locals = vec![DQuat::IDENTITY; n];
        let mut candidates = Vec::with_capacity(last + 1);
        for k in 0..=last {
            let u = (k as f64 / (frame_time * TICK_HZ)).min((frames - 1) as f64);
            let nearest = u.round();
            let candidate = if (u - nearest).abs() < 1e-6 {
                Candidate {
                    frame: nearest + first as f64,
                    captured: true,
                    text: texts[nearest as usize].clone(),
                    pose: poses[nearest as usize].clone(),
                }
            } else {
                // The smooth in-between (D9) of the four frames around: the
                // capture's curve, not its chords.
                let (a, w) = (u.floor() as usize, u - u.floor());
                let lo = a.saturating_sub(1);
                let hi = (a + 2).min(frames - 1);
                let around: Vec<&Pose> = poses[lo..=hi].iter().collect();
                let ones = vec![NonZeroU32::MIN; around.len() - 1];
                let root = match Sequence::new(&around, &ones, false, End::Natural, End::Natural) {
                    Ok(seq) => seq.sample((a - lo) as f64 + w, &mut locals),
                    Err(e) => return Err(vec![e.to_string()]),
                };
                joint_positions(&rest, &locals, root, &mut worlds, &mut at);
                let name = format!(
                    "the capture resampled at tick {k} (frame {:.6})",
                    u + first as f64
                );
                let text = points_text(&name, &posed(&rest, &at, &name)?);
                let read = parse(&name, &text)?;
                Candidate {
                    frame: u + first as f64,
                    captured: false,
                    pose: Pose::from_skeleton(&rest, &read).map_err(|e| vec![e.to_string()])?,
                    text,
                }
            };
            candidates.push(candidate);
        }
        Ok(Clip {
            rest,
            rest_text,
            frame_time,
            first,
            frame_ticks,
            captured,
            candidates,
        })
    }

    /// The clip's last tick: its length at 60 Hz, less than a tick longer
    /// than its captured length (the last frame's candidate is that frame).
    #[must_use]
    pub fn last_tick(&self) -> usize {
        self.candidates.len() - 1
    }

    /// The frames whose ticks lie strictly between `a` and `b`.
    #[must_use]
    pub fn frames_between(&self, a: usize, b: usize) -> std::ops::Range<usize> {
        let (a, b) = (a as f64, b as f64);
        let first = self.frame_ticks.partition_point(|&t| t <= a);
        let end = self.frame_ticks.partition_point(|&t| t < b);
        first..end.max(first)
    }
}

/// Whether frame 0 is a reference pose rather than motion (a T-pose many
/// exporters write first): its largest joint step to frame 1 is more than 8
/// times the 99th percentile of the steps between the later frames, and
/// more than a centimetre.
fn reference_pose(captured: &[Vec<DVec3>]) -> bool {
    let step = |a: &[DVec3], b: &[DVec3]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max)
    };
    if captured.len() < 3 {
        return false;
    }
    let mut later: Vec<f64> = captured[1..].windows(2).map(|w| step(&w[0], &w[1])).collect();
    later.sort_by(f64::total_cmp);
    let p99 = later[(later.len() - 1) * 99 / 100];
    let first = step(&captured[0], &captured[1]);
    first > 8.0 * p99 && first > 0.01
}

/// `rest`'s joints at `positions`, as a skeleton.
fn posed(rest: &Skeleton, positions: &[DVec3], name: &str) -> Result<Skeleton, Messages> {
    let lines = rest
        .joints()
        .iter()
        .zip(positions)
        .map(|(j, &p)| engine::skeleton::PointLine {
            name: j.name.clone(),
            parent: j.parent.map(|q| rest.joints()[q].name.clone()),
            position: p,
            line: 0,
        })
        .collect();
    Skeleton::from_points(name, lines).map_err(|e| vec![e.to_string()])
}

fn parse(name: &str, text: &str) -> Result<Skeleton, Messages> {
    Skeleton::parse(name, text.as_bytes()).map_err(|e| vec![e.to_string()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_near_a_whole_number_are_that_number() {
        assert_eq!(snapped(0.008333), 1.0 / 120.0);
        assert_eq!(snapped(0.041667), 1.0 / 24.0);
        assert_eq!(snapped(0.04), 1.0 / 25.0);
        assert_eq!(snapped(1.0 / 29.97), 1.0 / 29.97, "29.97 Hz is not 30");
        assert_eq!(snapped(600.1), 600.1, "slower than 1 Hz");
    }
}
