//! A ball round a placed body's capsules: a blade clear of the ball is clear
//! of every capsule in it, so none of them need be tested.
//!
//! The argument is the same either way round: a ball round a strike's sweep
//! (its two blades, [`Ball::around`] them) that clears a body's capsule, or
//! a ball about the body's root as large as its extent, leaves that capsule
//! or body clear of every blade in the ball.
//!
//! Only whether a blade lies in or touches a body (its depth above zero,
//! or at least zero) is decided this way, never how deep: a blade the ball
//! clears has a depth below zero, and where the ball cannot tell, the
//! capsules are tested as before, so the contact passes find the same bits.

use glam::DVec3;

/// A ball holding every capsule of a placed body (each its ends and radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Ball {
    /// Its centre, in the world.
    centre: DVec3,
    /// Its radius, metres: no point of a capsule lies farther from the centre.
    radius: f64,
}

impl Default for Ball {
    /// The ball of no capsules: one that clears nothing (a NaN radius), so
    /// that a slot never filled is never trusted.
    fn default() -> Ball {
        Ball {
            centre: DVec3::ZERO,
            radius: f64::NAN,
        }
    }
}

/// How much farther than the ball's surface a blade must lie to be counted
/// clear, as a fraction of the coordinates' size: some ten million times
/// the rounding of the capsule tests, so that a blade counted clear is one
/// [`super::depth`] finds outside every capsule however it rounds.
const ROUNDING: f64 = 1e-9;

impl Ball {
    /// The ball round `capsules`: centred at the mean of their ends,
    /// reaching the farthest capsule's surface from there. Of no capsules,
    /// or of any with an end or a radius not finite, the [`Ball::default`],
    /// which clears nothing.
    pub(super) fn around(capsules: &[([DVec3; 2], f64)]) -> Ball {
        // The sum of every end and radius: not finite where one is not (or
        // where it overflows, for ends past 1e300 m: then none is trusted).
        let (ends, radii) = capsules
            .iter()
            .fold((DVec3::ZERO, 0.0), |(ends, radii), &([p, q], r)| {
                (ends + p + q, radii + r)
            });
        if capsules.is_empty() || !(ends.is_finite() && radii.is_finite()) {
            return Ball::default();
        }
        let centre = ends / (2 * capsules.len()) as f64;
        // Plain comparisons, not `f64::max`: there is no NaN to keep out.
        let larger = |a: f64, b: f64| if a > b { a } else { b };
        let radius = capsules.iter().fold(0.0, |most, &([p, q], r)| {
            larger(
                most,
                larger(p.distance_squared(centre), q.distance_squared(centre)).sqrt() + r,
            )
        });
        Ball { centre, radius }
    }

    /// Whether a blade segment `a b` of radius `radius` surely lies outside
    /// every capsule the ball holds ([`super::depth`] below zero), by the
    /// blade's distance from the centre: farther than the ball's radius and
    /// the blade's, with a margin for rounding. False where it cannot tell,
    /// and wherever a NaN is met (in the ball, the radius or either end of
    /// the blade: the distance is then NaN).
    ///
    /// A capsule in the ball has both ends within `R - r` of the centre (its
    /// radius `r`, the ball's `R`), so its whole bone does, and a blade at
    /// `d` from the centre is at least `d - (R - r)` from the bone: its depth
    /// `r + radius - distance` is at most `R + radius - d`, below zero here.
    pub(super) fn clears(self, a: DVec3, b: DVec3, radius: f64) -> bool {
        let ab = b - a;
        let along = ab.length_squared();
        let t = if along > 0.0 {
            ((self.centre - a).dot(ab) / along).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (a + ab * t).distance(self.centre);
        let size = 1.0 + self.centre.abs().max_element() + a.abs().max_element() + b.abs().max_element();
        d > self.radius + radius + ROUNDING * size
    }
}

#[cfg(test)]
mod tests {
    use super::super::depth;
    use super::super::tests::v;
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn the_ball_of_two_capsules_is_worked_by_hand() {
        // Ends (0,0,0), (0,2,0), (2,2,0) and (2,0,0): their mean (1,1,0).
        // The first capsule's farthest end √2 away, radius 0.5; the
        // second's √2 away too, radius 0.25.
        let capsules = [
            ([v(0.0, 0.0, 0.0), v(0.0, 2.0, 0.0)], 0.5),
            ([v(2.0, 2.0, 0.0), v(2.0, 0.0, 0.0)], 0.25),
        ];
        let ball = Ball::around(&capsules);
        assert_eq!(ball.centre, v(1.0, 1.0, 0.0));
        assert!(
            (ball.radius - (2f64.sqrt() + 0.5)).abs() < 1e-15,
            "{}",
            ball.radius
        );
        // A blade along z through (1, 1 + 3, *): 3 from the centre; the
        // ball's 1.914 and the blade's 1 leave it clear, 1.2 do not.
        let (a, b) = (v(1.0, 4.0, -5.0), v(1.0, 4.0, 5.0));
        assert!(ball.clears(a, b, 1.0));
        assert!(!ball.clears(a, b, 1.2));
        // Its end nearest: a blade from (5,1,0) outwards is 4 away.
        assert!(ball.clears(v(5.0, 1.0, 0.0), v(9.0, 1.0, 0.0), 2.0));
        assert!(!ball.clears(v(5.0, 1.0, 0.0), v(9.0, 1.0, 0.0), 2.1));
        // A point blade, 4 away.
        assert!(ball.clears(v(5.0, 1.0, 0.0), v(5.0, 1.0, 0.0), 2.0));
    }

    #[test]
    fn no_capsules_and_nans_clear_nothing() {
        let far = (v(1e3, 0.0, 0.0), v(1e3, 1.0, 0.0));
        assert!(!Ball::around(&[]).clears(far.0, far.1, 0.1));
        let ball = Ball::around(&[([v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0)], 0.1)]);
        assert!(ball.clears(far.0, far.1, 0.1));
        assert!(!ball.clears(v(f64::NAN, 0.0, 0.0), far.1, 0.1));
        assert!(!ball.clears(far.0, v(1e3, f64::NAN, 0.0), 0.1));
        assert!(!ball.clears(far.0, far.1, f64::NAN));
        let nan = Ball::around(&[([v(f64::NAN, 0.0, 0.0), v(0.0, 1.0, 0.0)], 0.1)]);
        assert!(!nan.clears(far.0, far.1, 0.1));
    }

    #[test]
    fn a_blade_the_ball_clears_lies_outside_every_capsule() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(32);
        let point = |rng: &mut rand_chacha::ChaCha8Rng, spread: f64| {
            v(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            )
        };
        let (mut cleared, mut near) = (0, 0);
        for _ in 0..20_000 {
            let at = point(&mut rng, 50.0);
            let count = rng.random_range(1..12);
            let capsules: Vec<([DVec3; 2], f64)> = (0..count)
                .map(|_| {
                    (
                        [at + point(&mut rng, 1.0), at + point(&mut rng, 1.0)],
                        rng.random_range(0.0..0.3),
                    )
                })
                .collect();
            let ball = Ball::around(&capsules);
            for &(p, q) in &capsules.iter().map(|(e, _)| (e[0], e[1])).collect::<Vec<_>>() {
                assert!(p.distance(ball.centre) <= ball.radius && q.distance(ball.centre) <= ball.radius);
            }
            let (a, b) = (at + point(&mut rng, 2.0), at + point(&mut rng, 2.0));
            let radius = rng.random_range(0.0..0.2);
            let d = depth(a, b, radius, &capsules);
            if ball.clears(a, b, radius) {
                cleared += 1;
                // Below zero: not even touching.
                assert!(d < 0.0, "{d}");
                // Some of them within 0.3 of touching.
                near += usize::from(d > -0.3);
            }
        }
        // The test means something: many blades cleared, some of them close.
        assert!(cleared > 1_000 && near > 100, "{cleared} {near}");
    }
}
