//! Points over the ground filed into square cells, for finding neighbours.
//!
//! Cells are hashed into buckets by row, a row's cells in neighbouring
//! buckets, and the points sorted by bucket by counting (stable: each
//! bucket's points in increasing order). Nothing is allocated once the
//! storage has grown to the crowd.

use glam::DVec3;

/// The filed points of the last [`Grid::file`].
#[derive(Debug, Clone, Default)]
pub(super) struct Grid {
    /// Each point's cell.
    cells: Vec<(i64, i64)>,
    /// Where each bucket's points start in `order` (two more than buckets:
    /// bucket `b`'s run is `starts[b]..starts[b + 1]`, and the last entry,
    /// scratch of the filing, is the count).
    pub(super) starts: Vec<u32>,
    /// The points by bucket, each bucket's in increasing order.
    pub(super) order: Vec<u32>,
    /// The cell of each point of `order`, beside it (read in runs).
    pub(super) filed: Vec<(i64, i64)>,
    /// The cells' width.
    width: f64,
    /// The buckets less one (a power of two less one).
    pub(super) mask: usize,
}

impl Grid {
    /// Storage for `n` points.
    pub(super) fn with_capacity(n: usize) -> Grid {
        Grid {
            cells: Vec::with_capacity(n),
            starts: Vec::with_capacity(buckets(n) + 2),
            order: Vec::with_capacity(n),
            filed: Vec::with_capacity(n),
            width: 0.0,
            mask: 0,
        }
    }

    /// Files `points` (their x and z) into cells `width` wide. NaN and
    /// out-of-range coordinates saturate.
    pub(super) fn file(&mut self, width: f64, points: impl ExactSizeIterator<Item = DVec3>) {
        let n = points.len();
        self.width = width;
        let cell = |v: f64| floor_i64(v / width);
        self.cells.clear();
        self.cells.extend(points.map(|p| (cell(p.x), cell(p.z))));
        let mask = buckets(n) - 1;
        self.mask = mask;
        // A counting sort, each bucket counted two entries along: summed,
        // `starts[b + 1]` is where bucket `b` starts, and filing moves it on
        // to where the bucket ends, which is where `b + 1` starts.
        self.starts.clear();
        self.starts.resize(mask + 3, 0);
        // Every slot is written below: what they held is not cleared first.
        self.order.resize(n, 0);
        self.filed.resize(n, (0, 0));
        // Each its own slice, which the compiler knows apart: a slot is
        // read once, not again after each store into the others.
        let (cells, starts, order, filed) = (
            &self.cells[..],
            &mut self.starts[..],
            &mut self.order[..],
            &mut self.filed[..],
        );
        for &c in cells {
            starts[bucket_of(c, mask) + 2] += 1;
        }
        // Summed in a register: each entry's sum stored and loaded back
        // for the next would wait on the store, entry after entry.
        let mut sum = 0;
        for s in &mut starts[2..] {
            sum += *s;
            *s = sum;
        }
        for (i, &c) in cells.iter().enumerate() {
            let slot = &mut starts[bucket_of(c, mask) + 1];
            let at = *slot as usize;
            *slot += 1;
            order[at] = i as u32;
            filed[at] = c;
        }
    }

    /// The cells within `radius` of `at`'s cell, as many each way as a
    /// radius takes cells (at most 64): none where nothing is filed or where
    /// `at` or `radius` is not finite. They hold every point filed within
    /// `radius` of `at`, and those [`Grid::near`] looks in
    /// ([`Grid::search_window`]).
    pub(super) fn window(&self, at: DVec3, radius: f64) -> Option<Window> {
        if self.order.is_empty()
            || !(self.width > 0.0 && self.width.is_finite() && at.is_finite() && radius.is_finite())
        {
            return None;
        }
        let cell = |v: f64| floor_i64(v / self.width);
        // `(radius / width).ceil().min(64.0) as i64`, the ceiling as the
        // floor of the negation (no library call; a radius is at least 0).
        let k = floor_i64(-(radius / self.width)).saturating_neg().min(64);
        Some(Window::about((cell(at.x), cell(at.z)), k))
    }

    /// The cells [`Grid::near`] looks in for points within `radius` of
    /// `at`: those of [`Grid::window`] that the square about the disc
    /// overlaps (widened by some ulps of the radius and of `at`, so that
    /// rounding never leaves out a point on the disc's edge). Fewer, where
    /// the radius is less than a cell's width: a point filed in the others
    /// is farther than `radius` from `at`, as long as it stands where it
    /// was filed.
    pub(super) fn search_window(&self, at: DVec3, radius: f64) -> Option<Window> {
        Some(self.narrowed(&self.window(at, radius)?, at, radius))
    }

    /// [`Grid::search_window`] from the [`Grid::window`] `wide` of the same
    /// `at` and `radius`.
    pub(super) fn narrowed(&self, wide: &Window, at: DVec3, radius: f64) -> Window {
        let cell = |v: f64| floor_i64(v / self.width);
        let r = radius * (1.0 + 1e-9) + (at.x.abs() + at.z.abs()) * 1e-15;
        let clip = |wide: &std::ops::RangeInclusive<i64>, v: f64| {
            cell(v - r).max(*wide.start())..=cell(v + r).min(*wide.end())
        };
        Window {
            x: clip(&wide.x, at.x),
            z: clip(&wide.z, at.z),
        }
    }

    /// The cell point `i` is filed in.
    pub(super) fn cell(&self, i: usize) -> (i64, i64) {
        self.cells[i]
    }

    /// The bucket of cell `c`.
    pub(super) fn bucket(&self, c: (i64, i64)) -> usize {
        bucket_of(c, self.mask)
    }

    /// Calls `f` with every point filed within `radius` of `at` over the
    /// ground (those filed in the cells of [`Grid::search_window`]), each
    /// once, in the grid's order; others may come too (the caller
    /// measures).
    ///
    /// Nothing where nothing is filed or where `at` or `radius` is not finite.
    pub(super) fn near(&self, at: DVec3, radius: f64, f: impl FnMut(usize)) {
        if let Some(window) = self.search_window(at, radius) {
            self.filed_in(&window, f);
        }
    }

    /// Calls `f` with every point filed in the cells of `window`, each
    /// once, in the grid's order.
    pub(super) fn filed_in(&self, window: &Window, mut f: impl FnMut(usize)) {
        for z in window.z.clone() {
            for x in window.x.clone() {
                let b = self.bucket((x, z));
                let run = self.starts[b] as usize..self.starts[b + 1] as usize;
                for (&j, &c) in self.order[run.clone()].iter().zip(&self.filed[run]) {
                    if c == (x, z) {
                        f(j as usize);
                    }
                }
            }
        }
    }
}

/// The cells [`Grid::near`] looks in: those of columns `x` and rows `z`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Window {
    pub(super) x: std::ops::RangeInclusive<i64>,
    pub(super) z: std::ops::RangeInclusive<i64>,
}

impl Window {
    /// The cells within `k` of cell `(x, z)` each way (saturating at the
    /// edges of the cells' range).
    pub(super) fn about((x, z): (i64, i64), k: i64) -> Window {
        Window {
            x: x.saturating_sub(k)..=x.saturating_add(k),
            z: z.saturating_sub(k)..=z.saturating_add(k),
        }
    }

    /// Whether cell `c` is one of the window's.
    pub(super) fn holds(&self, c: (i64, i64)) -> bool {
        self.x.contains(&c.0) && self.z.contains(&c.1)
    }
}

/// `v.floor() as i64` (saturating; 0 for a NaN), without `floor`: on
/// x86-64 below SSE4.1 it is a library call, and the grid takes four a
/// search and two a point filed. Truncated toward zero (as `as` does,
/// saturating, a NaN 0), then one less where that is above `v`: the floor
/// wherever the truncation is exact, and where it saturates the floor
/// saturates the same way.
fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    if t as f64 > v { t.saturating_sub(1) } else { t }
}

/// Buckets for `n` points: a power of two, at least twice `n`, and at least 4.
///
/// At least 4 so that the three buckets of a row's cells about a point's are
/// distinct.
fn buckets(n: usize) -> usize {
    (2 * n).max(4).next_power_of_two()
}

/// The bucket of cell `(x, z)` among `mask + 1`: a row's hash plus the column,
/// so that neighbouring cells of a row are neighbouring buckets.
fn bucket_of((x, z): (i64, i64), mask: usize) -> usize {
    let row = ((z as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize;
    row.wrapping_add(x as usize) & mask
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Up to `most` points (at least one) and a point to search from, over a
    /// square `side` wide about the origin.
    fn scatter(rng: &mut ChaCha8Rng, most: usize, side: f64) -> (Vec<DVec3>, DVec3) {
        let n = 1 + rng.next_u32() as usize % most;
        let mut unit = || f64::from(rng.next_u32()) / f64::from(u32::MAX) - 0.5;
        let mut point = || DVec3::new(unit() * side, 0.0, unit() * side);
        let points = (0..n).map(|_| point()).collect();
        (points, point())
    }

    #[test]
    fn the_floor_is_the_library_s_everywhere() {
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            -1.0,
            1.0 - f64::EPSILON,
            -1.0 - f64::EPSILON,
            2f64.powi(52) + 0.5,
            -(2f64.powi(52)) - 1.0,
            2f64.powi(63),
            -(2f64.powi(63)),
            -(2f64.powi(63)) - 4096.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let random = (0..100_000).map(|k| {
            let unit = f64::from(rng.next_u32()) / f64::from(u32::MAX) - 0.5;
            unit * 10f64.powi(k % 24 - 4)
        });
        for v in special.into_iter().chain(random) {
            assert_eq!(floor_i64(v), v.floor() as i64, "{v:e}");
        }
    }

    #[test]
    fn near_meets_every_point_within_its_radius_once() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut grid = Grid::default();
        for round in 0..30 {
            let (points, at) = scatter(&mut rng, 200, 40.0);
            let n = points.len();
            grid.file(0.5 + f64::from(round) * 0.1, points.iter().copied());
            let radius = f64::from(round) * 0.3;
            let mut met = vec![0u32; n];
            grid.near(at, radius, |j| met[j] += 1);
            for (j, p) in points.iter().enumerate() {
                let d = DVec3::new(p.x - at.x, 0.0, p.z - at.z).length();
                assert!(met[j] <= 1, "round {round}: {j} met twice");
                if d <= radius {
                    assert_eq!(met[j], 1, "round {round}: {j} at {d} missed");
                }
            }
        }
        grid.file(1.0, std::iter::empty());
        grid.near(DVec3::ZERO, 5.0, |_| panic!("nothing filed"));
    }

    #[test]
    fn near_meets_exactly_the_points_filed_in_its_window() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut grid = Grid::default();
        for round in 0..40 {
            let (points, at) = scatter(&mut rng, 300, 30.0);
            let n = points.len();
            grid.file(1.0 + f64::from(round % 7) * 0.4, points.iter().copied());
            let radius = f64::from(round % 9) * 0.7;
            let window = grid.search_window(at, radius).expect("points filed, all finite");
            let wide = grid.window(at, radius).expect("points filed, all finite");
            let mut met = vec![false; n];
            grid.near(at, radius, |j| met[j] = true);
            for (j, &m) in met.iter().enumerate() {
                assert_eq!(m, window.holds(grid.cell(j)), "round {round}: point {j}");
                assert!(
                    !m || wide.holds(grid.cell(j)),
                    "round {round}: point {j} beyond the window"
                );
            }
        }
        // Far out, the search stays within the window's cells.
        grid.file(1.0, [DVec3::ZERO].into_iter());
        for far in [1e18, 1e35, -1e300] {
            let window = grid.search_window(DVec3::new(far, 0.0, far), 2.0).unwrap();
            let cells = |r: &std::ops::RangeInclusive<i64>| r.end().saturating_sub(*r.start());
            assert!(
                cells(&window.x) <= 4 && cells(&window.z) <= 4,
                "{far:e}: {window:?}"
            );
        }
        assert_eq!(grid.window(DVec3::NAN, 1.0), None);
        assert_eq!(grid.window(DVec3::ZERO, f64::INFINITY), None);
        grid.file(1.0, std::iter::empty());
        assert_eq!(grid.window(DVec3::ZERO, 1.0), None);
    }

    /// Each bucket's run holds its points, each once, in increasing
    /// order, beside their cells: filing after filing, more points and
    /// fewer (what the last filing left is never read).
    #[test]
    fn filing_puts_each_point_in_its_bucket_in_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let mut grid = Grid::default();
        for round in 0..60 {
            let (points, _) = scatter(&mut rng, if round % 3 == 0 { 5 } else { 400 }, 30.0);
            let n = points.len();
            grid.file(0.7, points.iter().copied());
            assert_eq!((grid.order.len(), grid.filed.len()), (n, n));
            assert_eq!(grid.starts.len(), grid.mask + 3);
            assert_eq!((grid.starts[0], grid.starts[grid.mask + 1]), (0, n as u32));
            let mut seen = vec![false; n];
            for b in 0..=grid.mask {
                let run = grid.starts[b] as usize..grid.starts[b + 1] as usize;
                let order = &grid.order[run.clone()];
                assert!(order.windows(2).all(|w| w[0] < w[1]), "round {round}: bucket {b}");
                for (&j, &c) in order.iter().zip(&grid.filed[run]) {
                    let j = j as usize;
                    assert_eq!(c, grid.cell(j));
                    assert_eq!(grid.bucket(c), b);
                    assert!(!seen[j], "round {round}: point {j} twice");
                    seen[j] = true;
                }
            }
            assert!(seen.iter().all(|&s| s), "round {round}: a point left out");
        }
    }
}
