//! Keeping characters apart: every pair closer than `0.45 · (sₐ + s_b)` is pushed apart.
//!
//! The distance is over the ground, `s` their bodies' root scales; each is
//! pushed along the line between them by half the overlap.
//!
//! The pushes are found from where everyone stands at the start of the
//! pass and applied together (a Jacobi pass), so that no character's push
//! depends on the order of the others'. Only pairs that can overlap are
//! looked at: the discs are filed into square cells a little wider than
//! the largest overlap distance (twice it where coordinates are huge;
//! [`cell_width`]), hashed into buckets by row, a row's cells in
//! neighbouring buckets, sorted by counting; and each disc, taken in the
//! buckets' order (neighbours after one another), meets the discs after it
//! in its own cell and those of the four cells after its own (the next in
//! its row and the three of the next row: so each pair of neighbouring
//! cells once), two runs of buckets (up to four where a row's buckets
//! wrap past the last). The pairs that push are kept and a disc's pushes
//! summed in the order of the pairs `(i, j)`, `i < j`, taken
//! lexicographically, as a loop over every pair would: the grid changes
//! the cost, never a bit ([`Apart::push`]'s tests hold it to that loop).
//! On several threads each takes a share of the discs in the grid's order
//! and keeps the pairs it finds; sorted together, they are the same.
//! Nothing is allocated once the scratch has grown to the crowd.

use glam::DVec3;

use std::ops::Range;

use super::grid::Grid;
use super::pool::{PerShare, Pool};

/// A character for the pass: where it stands and its body's root scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Disc {
    /// Position (only x and z are read).
    pub(super) at: DVec3,
    /// Root scale of its body.
    pub(super) scale: f64,
}

/// The pass's scratch and its result, kept between ticks.
#[derive(Debug, Clone, Default)]
pub(super) struct Apart {
    /// The discs, filled by the caller before [`Apart::push`].
    pub(super) discs: Vec<Disc>,
    /// Each disc's push, after [`Apart::push`]; `None` for a disc no pair
    /// pushed.
    pub(super) pushes: Vec<Option<DVec3>>,
    /// The discs filed into cells.
    grid: Grid,
    /// The pairs `(i, j)`, `i < j`, that push, and the push `j` takes.
    pairs: Vec<(u32, u32, DVec3)>,
    /// The pairs the helper threads find, each its own (on several threads).
    helpers_pairs: Vec<Vec<(u32, u32, DVec3)>>,
}

impl Apart {
    /// Scratch for a crowd of `n`.
    ///
    /// No pass over `n` discs or fewer allocates while they push in fewer than
    /// `4 n` pairs (and the pairs' storage, once grown, stays).
    pub(super) fn with_capacity(n: usize) -> Apart {
        Apart {
            discs: Vec::with_capacity(n),
            pushes: Vec::with_capacity(n),
            grid: Grid::with_capacity(n),
            pairs: Vec::with_capacity(4 * n),
            helpers_pairs: Vec::new(),
        }
    }

    /// Computes every disc's push into [`Apart::pushes`], finding the
    /// pairs on `pool`'s threads and this one where one is given (each a
    /// share of the discs in the grid's order: the same pairs, sorted into
    /// the same order, so the same bits).
    pub(super) fn push(&mut self, pool: Option<&Pool>) {
        let discs = &self.discs;
        let n = discs.len();
        self.pushes.clear();
        self.pushes.resize(n, None);
        let largest = discs.iter().map(|d| d.scale).fold(0.0, f64::max);
        let overlap = 0.45 * (largest + largest);
        let width = cell_width(discs, overlap);
        self.grid.file(width, discs.iter().map(|d| d.at));
        self.pairs.clear();
        match pool.filter(|p| p.helpers() > 0) {
            None => pairs_among(&self.grid, discs, 0..n, &mut self.pairs),
            Some(pool) => {
                let shares = pool.helpers() + 1;
                // Each helper's storage grown once to what one thread's
                // holds (the pairs of all: some 320 KB for a crowd of 2,000),
                // so no tick allocates.
                let most = self.pairs.capacity();
                while self.helpers_pairs.len() < shares - 1 {
                    self.helpers_pairs.push(Vec::with_capacity(most));
                }
                let grid = &self.grid;
                let helpers = &mut self.helpers_pairs[..shares - 1];
                let out = PerShare::new(&mut self.pairs, helpers);
                pool.run(&|share| {
                    // SAFETY: each share reaches its own list.
                    let out = unsafe { out.get(share) };
                    // (Share 0's is `pairs`, cleared above; a helper's holds
                    // the last tick's.)
                    out.clear();
                    pairs_among(grid, discs, share * n / shares..(share + 1) * n / shares, out);
                });
                for found in &self.helpers_pairs[..shares - 1] {
                    self.pairs.extend_from_slice(found);
                }
            }
        }
        // Each pair once, so the order is total.
        self.pairs.sort_unstable_by_key(|&(i, j, _)| (i, j));
        for &(i, j, push) in &self.pairs {
            add(&mut self.pushes[i as usize], -push);
            add(&mut self.pushes[j as usize], push);
        }
    }
}

/// The pairs of `discs` (filed in `grid`) that push, met from the discs of
/// `filed` (positions in the grid's order), into `out`.
///
/// The discs are met in the order they are filed (neighbours in the
/// ground after one another: their buckets are at hand), each meeting
/// the cells after its own (the next in its row, the three of the next
/// row: each pair of neighbouring cells once) and the discs of its own
/// cell after it; each pair that pushes kept, lower index first.
fn pairs_among(grid: &Grid, discs: &[Disc], filed: Range<usize>, out: &mut Vec<(u32, u32, DVec3)>) {
    let mask = grid.mask;
    let bucket = |c: (i64, i64)| grid.bucket(c);
    for (&i, &(cx, cz)) in grid.order[filed.clone()].iter().zip(&grid.filed[filed]) {
        for (dz, dx) in [(0, 0..=1), (1, -1..=1)] {
            let Some(z) = cz.checked_add(dz) else {
                continue;
            };
            // The buckets of cells (cx + dx, z): one run, or two where
            // they wrap.
            let first = bucket((cx.wrapping_add(*dx.start()), z));
            let last = (first + (dx.end() - dx.start()) as usize) & mask;
            let runs = if first <= last {
                [first..last + 1, 0..0]
            } else {
                [first..mask + 1, 0..last + 1]
            };
            for span in runs {
                let run = grid.starts[span.start] as usize..grid.starts[span.end] as usize;
                // Only these cells (a bucket may hold others), and of
                // its own cell only the discs after it.
                for (&j, &(x, cell_z)) in grid.order[run.clone()].iter().zip(&grid.filed[run]) {
                    let meets = cell_z == z
                        && x.checked_sub(cx)
                            .is_some_and(|d| dx.contains(&d) && (d != 0 || dz != 0 || j > i));
                    if !meets {
                        continue;
                    }
                    let (lo, hi) = (i.min(j), i.max(j));
                    if let Some(push) = pair_push(&discs[lo as usize], &discs[hi as usize]) {
                        out.push((lo, hi, push));
                    }
                }
            }
        }
    }
}

/// The cells' width for discs no pair of which overlaps farther apart than `overlap`.
///
/// Overlapping discs then lie in the same or neighbouring cells, however their
/// coordinates' quotients by it round: `overlap` and 1/256 more where every
/// finite coordinate is under 2⁴⁰ widths, else twice `overlap`. A non-finite
/// coordinate overlaps nothing. An infinite width puts everyone in one cell; a
/// zero one (no positive scale) leaves nothing to push.
fn cell_width(discs: &[Disc], overlap: f64) -> f64 {
    let narrow = overlap * (1.0 + 1.0 / 256.0);
    let within = |v: f64| !v.is_finite() || v.abs() < narrow * (1u64 << 40) as f64;
    if discs.iter().all(|d| within(d.at.x) && within(d.at.z)) {
        narrow
    } else {
        2.0 * overlap
    }
}

/// The push `b` takes from `a` (and `a` its opposite), or `None` when they do not overlap.
///
/// Also `None` when they stand on one point, where no direction is defined.
fn pair_push(a: &Disc, b: &Disc) -> Option<DVec3> {
    let min = 0.45 * (a.scale + b.scale);
    let d = DVec3::new(b.at.x - a.at.x, 0.0, b.at.z - a.at.z);
    let len = d.length();
    (len < min && len > 1e-9).then(|| d / len * ((min - len) * 0.5))
}

fn add(sum: &mut Option<DVec3>, push: DVec3) {
    *sum = Some(sum.map_or(push, |s| s + push));
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Every pair in order, the loop the grid stands in for.
    fn every_pair(discs: &[Disc]) -> Vec<Option<DVec3>> {
        let mut pushes = vec![None; discs.len()];
        for i in 0..discs.len() {
            for j in i + 1..discs.len() {
                if let Some(push) = pair_push(&discs[i], &discs[j]) {
                    add(&mut pushes[i], -push);
                    add(&mut pushes[j], push);
                }
            }
        }
        pushes
    }

    #[test]
    fn the_grid_gives_the_bits_of_every_pair() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut apart = Apart::default();
        // On one, two and three threads.
        let pools = [Pool::new(1), Pool::new(2)];
        for round in 0..40 {
            let n = rng.next_u32() as usize % 300;
            // Crowds from packed (most discs overlap several) to sparse.
            let spread = 0.5 + f64::from(round) * 0.4;
            let mut unit = || f64::from(rng.next_u32()) / f64::from(u32::MAX) - 0.5;
            apart.discs = (0..n)
                .map(|_| Disc {
                    at: DVec3::new(unit() * spread * 10.0, unit(), unit() * spread * 10.0),
                    // Every other round of one scale: pairs overlap up to
                    // the cells' width (the stream drawn from either way).
                    scale: {
                        let s = 0.6 + unit().abs();
                        if round % 2 == 1 { s } else { 1.0 }
                    },
                })
                .collect();
            apart.push(None);
            let pushes = every_pair(&apart.discs);
            assert_eq!(apart.pushes, pushes, "round {round}");
            for pool in &pools {
                apart.push(Some(pool));
                let threads = pool.helpers() + 1;
                assert_eq!(apart.pushes, pushes, "round {round}, {threads} threads");
            }
            if n > 10 && spread < 3.0 {
                assert!(
                    apart.pushes.iter().any(Option::is_some),
                    "round {round} pushes someone"
                );
            }
        }
    }

    /// Fewer discs than threads: the shares left without a disc find
    /// nothing, the others every pair.
    #[test]
    fn fewer_discs_than_threads_push_as_one_thread_does() {
        let pool = Pool::new(2);
        for n in 0..4 {
            let mut apart = Apart {
                discs: (0..n)
                    .map(|k| Disc {
                        at: DVec3::new(0.3 * k as f64, 0.0, 0.0),
                        scale: 1.0,
                    })
                    .collect(),
                ..Apart::default()
            };
            apart.push(Some(&pool));
            assert_eq!(apart.pushes, every_pair(&apart.discs), "{n} discs");
            assert_eq!(apart.pushes.iter().any(Option::is_some), n > 1, "{n} discs");
        }
    }

    #[test]
    fn cells_at_the_ends_of_the_range_and_wrapping_buckets_give_the_same_bits() {
        // Discs at huge coordinates (cells saturating at the ends of i64),
        // infinities and NaNs among a packed few, and crowds small enough
        // that a row's three buckets wrap past the last: the discs that push
        // stand about the origin, where the rows of cells -1 and 0 wrap (a
        // pair missed or met twice there changes the bits), the others
        // guard the saturated ends against panics and pairs met twice.
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut apart = Apart::default();
        let odd = [
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            0.0,
            0.4,
            -0.4,
        ];
        for round in 0..200 {
            let n = 2 + rng.next_u32() as usize % 12;
            apart.discs = (0..n)
                .map(|_| {
                    let mut pick = || odd[rng.next_u32() as usize % odd.len()];
                    Disc {
                        at: DVec3::new(pick(), 0.0, pick()),
                        scale: 1.0,
                    }
                })
                .collect();
            apart.push(None);
            assert_eq!(apart.pushes, every_pair(&apart.discs), "round {round}");
        }
    }

    #[test]
    fn a_pair_is_pushed_apart_by_half_the_overlap_each() {
        let mut apart = Apart {
            discs: vec![
                Disc {
                    at: DVec3::new(0.0, 0.0, 0.0),
                    scale: 1.0,
                },
                Disc {
                    at: DVec3::new(0.5, 3.0, 0.0),
                    scale: 1.0,
                },
                // Standing exactly on the first: no direction, no push.
                Disc {
                    at: DVec3::new(0.0, 0.0, 0.0),
                    scale: 1.0,
                },
                // Far off, and one with a NaN position.
                Disc {
                    at: DVec3::new(50.0, 0.0, 0.0),
                    scale: 1.0,
                },
                Disc {
                    at: DVec3::NAN,
                    scale: 1.0,
                },
            ],
            ..Apart::default()
        };
        apart.push(None);
        // Overlap 0.9 − 0.5 = 0.4 between the second and each of the first
        // and third, which stand on one point: 0.2 for each of those, 0.4
        // for the second.
        let p = apart.pushes.clone();
        assert!(
            (p[1].unwrap() - DVec3::new(0.4, 0.0, 0.0)).length() < 1e-12,
            "{p:?}"
        );
        assert!(
            (p[0].unwrap() + DVec3::new(0.2, 0.0, 0.0)).length() < 1e-12,
            "{p:?}"
        );
        assert_eq!(p[2], p[0]);
        assert_eq!(p[3], None);
        assert_eq!(p[4], None);
    }

    #[test]
    fn narrow_cells_meet_every_pair_and_give_way_to_wide_ones_where_coordinates_are_huge() {
        let narrow = 0.9 * (1.0 + 1.0 / 256.0);
        let mut apart = Apart::default();
        // Pairs a hair under the overlap distance apart, along x and along
        // z, from every place in a cell: each is met.
        for k in 0..1000 {
            let a = (f64::from(k) / 1000.0 - 7.0) * narrow;
            for (dx, dz) in [(0.9 - 1e-9, 0.0), (0.0, 0.9 - 1e-9), (-0.9 + 1e-9, 0.0)] {
                apart.discs = [(a, -a), (a + dx, -a + dz)]
                    .map(|(x, z)| Disc {
                        at: DVec3::new(x, 0.0, z),
                        scale: 1.0,
                    })
                    .to_vec();
                apart.push(None);
                assert!(apart.pushes[0].is_some(), "at {a}: {dx}, {dz}");
                assert_eq!(apart.pushes, every_pair(&apart.discs));
            }
        }
        // Packed crowds about 2⁴⁰ cell widths out, each side of the bound
        // (past it the quotients round by larger fractions of a cell, and
        // the cells are wide), and about the origin.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for round in 0..120 {
            let out = [0.0, 0.999_9, 1.000_1, 16.0][round % 4] * narrow * (1u64 << 40) as f64;
            let n = 12 + rng.next_u32() as usize % 40;
            let mut unit = || f64::from(rng.next_u32()) / f64::from(u32::MAX) - 0.5;
            apart.discs = (0..n)
                .map(|_| Disc {
                    at: DVec3::new(out + unit() * 3.0, 0.0, -out + unit() * 3.0),
                    scale: 1.0,
                })
                .collect();
            let wide = cell_width(&apart.discs, 0.9) == 1.8;
            assert_eq!(wide, round % 4 >= 2, "round {round}");
            apart.push(None);
            assert_eq!(apart.pushes, every_pair(&apart.discs), "round {round}");
            assert!(
                apart.pushes.iter().any(Option::is_some),
                "round {round} pushes someone"
            );
        }
    }
}
