//! Helper threads started once and kept for the per-character passes.
//!
//! [`Pool::run`] hands one job to every helper and runs its own share on
//! the calling thread, then waits for them all: the job may borrow what
//! the caller holds. A tick on several threads thus starts no thread and
//! allocates nothing (a pool is started at the first tick that asks for
//! its count of threads).
//!
//! A tick's passes come some tens to hundreds of microseconds apart, and a
//! sleeping thread took some 11 us to wake (a 2-core AMD EPYC): between
//! rounds a helper watches for the next for up to [`SPIN_START`] before it
//! sleeps, and the caller watches for the helpers to finish for up to
//! [`SPIN_DONE`]. The helpers so stay busy through a tick's serial parts
//! and up to 0.3 ms past its last pass: at 60 ticks a second, that much
//! more of each core. Spinning takes its core, so more threads than the
//! machine's cores take time from those at work (as they would anyway).

use std::ops::Range;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The characters a share takes at a time from [`Chunks`]: enough that
/// taking them costs little, few enough that the threads end together.
pub(super) const CHUNK: usize = 32;

/// Runs of [`CHUNK`] neighbouring indices of `start..end`, handed out in
/// order to whichever share asks next: a share whose runs cost less takes
/// more of them. Each run is handed out once.
pub(super) struct Chunks {
    next: AtomicUsize,
    end: usize,
}

impl Chunks {
    /// The runs of `range`.
    pub(super) fn new(range: Range<usize>) -> Chunks {
        Chunks {
            next: AtomicUsize::new(range.start),
            end: range.end,
        }
    }

    /// The next run, if any is left.
    pub(super) fn take(&self) -> Option<Range<usize>> {
        let start = self.next.fetch_add(CHUNK, Ordering::Relaxed);
        (start < self.end).then(|| start..(start + CHUNK).min(self.end))
    }
}

/// An address the shares of one job share, each reaching only its own run
/// of what it points to (as [`Chunks`] hand them out).
pub(super) struct Runs<T>(*mut T);

// SAFETY: the shares reach disjoint runs, and [`Pool::run`] returns only
// once every share is done.
unsafe impl<T> Sync for Runs<T> {}

impl<T> Runs<T> {
    /// The address of `slice`, for the shares of a job.
    pub(super) fn new(slice: &mut [T]) -> Runs<T> {
        Runs(slice.as_mut_ptr())
    }

    /// The run `range` of what it points to.
    ///
    /// # Safety
    /// `range` lies in the slice it was made from, which outlives the
    /// result, and no other share reaches that run while the result lives.
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn run(&self, range: Range<usize>) -> &mut [T] {
        // SAFETY: as the caller promises.
        unsafe { std::slice::from_raw_parts_mut(self.0.add(range.start), range.len()) }
    }
}

/// Scratch of each share of a job: the caller's own for share 0, the
/// helpers' `k - 1` for share `k`.
pub(super) struct PerShare<T> {
    mine: *mut T,
    helpers: Runs<T>,
    count: usize,
}

// SAFETY: each share reaches its own element alone.
unsafe impl<T: Send> Sync for PerShare<T> {}

impl<T> PerShare<T> {
    /// The caller's scratch `mine` and the helpers' `helpers`.
    pub(super) fn new(mine: &mut T, helpers: &mut [T]) -> PerShare<T> {
        PerShare {
            mine: std::ptr::from_mut(mine),
            count: helpers.len(),
            helpers: Runs::new(helpers),
        }
    }

    /// Share `share`'s scratch.
    ///
    /// # Safety
    /// Called by share `share` alone, while what it was made from lives.
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn get(&self, share: usize) -> &mut T {
        assert!(share <= self.count, "share {share} of {} helpers", self.count);
        // SAFETY: in bounds; as the caller promises.
        unsafe {
            if share == 0 {
                &mut *self.mine
            } else {
                &mut self.helpers.run(share - 1..share)[0]
            }
        }
    }
}

/// A job: called once with each share's index, 0 on the calling thread.
pub(super) type Job<'a> = dyn Fn(usize) + Sync + 'a;

/// A job's address with its borrow's lifetime erased ([`Pool::run`] keeps
/// it alive while any helper can call it).
#[derive(Clone, Copy)]
struct Erased(*const Job<'static>);

// SAFETY: the job it points to is `Sync`, and `run` outlives every call.
unsafe impl Send for Erased {}

/// What the helpers and the caller share under the lock.
struct State {
    /// Bumped for each job; a helper runs a job once.
    round: u64,
    job: Option<Erased>,
    /// Helpers still running the current job.
    running: usize,
    /// A helper's share panicked in this round.
    panicked: bool,
    quit: bool,
    /// Helpers asleep, waiting for a round: only then is one woken.
    asleep: usize,
    /// Whether the caller sleeps, waiting for the helpers to finish.
    waiting: bool,
}

struct Shared {
    state: Mutex<State>,
    /// The round, as `state` has it, for the helpers to watch without the
    /// lock while they spin.
    published: AtomicU64,
    /// Helpers still running the current job, as `state` has it, for the
    /// caller to watch without the lock while it spins.
    unfinished: AtomicUsize,
    /// A new round (or quit).
    start: Condvar,
    /// The last helper finished its share.
    done: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Helper threads, kept until the pool is dropped.
pub(super) struct Pool {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
}

impl Pool {
    /// A pool of `helpers` threads beside the caller's.
    pub(super) fn new(helpers: usize) -> Pool {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                round: 0,
                job: None,
                running: 0,
                panicked: false,
                quit: false,
                asleep: 0,
                waiting: false,
            }),
            published: AtomicU64::new(0),
            unfinished: AtomicUsize::new(0),
            start: Condvar::new(),
            done: Condvar::new(),
        });
        let helpers = (1..=helpers)
            .map(|share| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("sim helper {share}"))
                    .spawn(move || help(&shared, share))
                    .expect("a helper thread starts")
            })
            .collect();
        Pool { shared, helpers }
    }

    /// Its number of helper threads.
    pub(super) fn helpers(&self) -> usize {
        self.helpers.len()
    }

    /// Calls `job(0)` here and `job(1)` to `job(helpers)` on the helpers;
    /// returns when every share has. A share that panicked panics here,
    /// after all have finished.
    pub(super) fn run(&self, job: &Job<'_>) {
        // SAFETY: only the lifetime changes; the helpers call the job only
        // in this round, which ends (below) before `job`'s borrow does.
        let erased = Erased(unsafe { std::mem::transmute::<*const Job<'_>, *const Job<'static>>(job) });
        let wake = {
            let mut s = self.shared.lock();
            s.round += 1;
            s.job = Some(erased);
            s.running = self.helpers.len();
            s.panicked = false;
            self.shared
                .unfinished
                .store(self.helpers.len(), Ordering::Relaxed);
            self.shared.published.store(s.round, Ordering::Release);
            s.asleep > 0
        };
        if wake {
            self.shared.start.notify_all();
        }
        // Waits for the helpers even when this share panics.
        struct Wait<'p>(&'p Shared);
        impl Drop for Wait<'_> {
            fn drop(&mut self) {
                spin_while(SPIN_DONE, || self.0.unfinished.load(Ordering::Acquire) > 0);
                let mut s = self.0.lock();
                while s.running > 0 {
                    s.waiting = true;
                    s = self.0.done.wait(s).unwrap_or_else(PoisonError::into_inner);
                }
                s.waiting = false;
                s.job = None;
            }
        }
        let wait = Wait(&self.shared);
        job(0);
        drop(wait);
        assert!(!self.shared.lock().panicked, "a helper thread's share panicked");
    }
}

/// How long a helper watches for the next round before it sleeps: the
/// serial parts of a tick between its passes.
const SPIN_START: Duration = Duration::from_micros(300);
/// How long the caller watches for the helpers to finish before it sleeps.
const SPIN_DONE: Duration = Duration::from_micros(100);

/// Spins while `busy` holds, for at most `most`.
fn spin_while(most: Duration, busy: impl Fn() -> bool) {
    let start = Instant::now();
    while busy() {
        for _ in 0..64 {
            std::hint::spin_loop();
        }
        if start.elapsed() > most {
            return;
        }
    }
}

/// A helper's loop: each round, its share of the job.
fn help(shared: &Shared, share: usize) {
    let mut seen = 0;
    loop {
        spin_while(SPIN_START, || shared.published.load(Ordering::Acquire) == seen);
        let job = {
            let mut s = shared.lock();
            while s.round == seen && !s.quit {
                s.asleep += 1;
                s = shared.start.wait(s).unwrap_or_else(PoisonError::into_inner);
                s.asleep -= 1;
            }
            if s.quit {
                return;
            }
            seen = s.round;
            s.job
        };
        // SAFETY: the job lives until every helper has finished this round.
        let ok = job.is_none_or(|j| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*j.0)(share) })).is_ok()
        });
        let mut s = shared.lock();
        s.panicked |= !ok;
        s.running -= 1;
        shared.unfinished.store(s.running, Ordering::Release);
        if s.running == 0 && s.waiting {
            shared.done.notify_one();
        }
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.shared.lock().quit = true;
        // A helper watching for the next round sees this one at once.
        self.shared.published.store(u64::MAX, Ordering::Release);
        self.shared.start.notify_all();
        for h in self.helpers.drain(..) {
            // A helper that panicked outside a job has nothing left to say.
            let _ = h.join();
        }
    }
}

/// The pool a world keeps: none until a tick asks for helpers, then one of
/// the count asked (a new one when the count changes). Not state: a clone
/// starts without one.
#[derive(Default)]
pub(super) struct Helpers(Option<Pool>);

impl Helpers {
    /// A pool of `helpers` threads, started now if there is none of that count.
    pub(super) fn get(&mut self, helpers: usize) -> &Pool {
        if self.0.as_ref().is_none_or(|p| p.helpers() != helpers) {
            self.0 = None;
            self.0 = Some(Pool::new(helpers));
        }
        self.0.as_ref().expect("just started")
    }
}

impl Clone for Helpers {
    fn clone(&self) -> Helpers {
        Helpers(None)
    }
}

impl std::fmt::Debug for Helpers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Helpers({})", self.0.as_ref().map_or(0, Pool::helpers))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_share_runs_once_a_round_and_the_pool_is_kept() {
        let pool = Pool::new(3);
        let calls: Vec<AtomicUsize> = (0..4).map(|_| AtomicUsize::new(0)).collect();
        for _ in 0..100 {
            pool.run(&|k| {
                calls[k].fetch_add(1, Ordering::Relaxed);
            });
        }
        assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == 100));
        let mut helpers = Helpers::default();
        let first: *const Pool = helpers.get(2);
        assert!(std::ptr::eq(first, helpers.get(2)), "kept");
        assert_eq!(helpers.get(1).helpers(), 1);
        assert_eq!(format!("{:?}", helpers.clone()), "Helpers(0)");
    }

    /// Every way a round meets the threads: helpers asleep (waited for
    /// until they are) or watching for it, and a caller that finds the
    /// helpers done or sleeps until the last wakes it (one share slower
    /// than its watch). A lost wake-up would hang here.
    #[test]
    fn rounds_run_whether_the_helpers_and_the_caller_sleep_or_watch() {
        let pool = Pool::new(2);
        let calls: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
        for round in 0..24 {
            if round % 2 == 0 {
                while pool.shared.lock().asleep < 2 {
                    std::thread::sleep(SPIN_START);
                }
            }
            pool.run(&|k| {
                if round % 3 == 0 && k == 1 {
                    std::thread::sleep(SPIN_DONE * 3);
                }
                calls[k].fetch_add(1, Ordering::Relaxed);
            });
            assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == round + 1));
        }
    }

    #[test]
    fn a_share_that_panics_panics_the_caller_after_all_are_done() {
        let pool = Pool::new(2);
        let finished = AtomicUsize::new(0);
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.run(&|k| {
                assert!(k != 2, "share 2 fails");
                finished.fetch_add(1, Ordering::Relaxed);
            });
        }));
        assert!(run.is_err());
        assert_eq!(finished.load(Ordering::Relaxed), 2);
        // The pool still works.
        pool.run(&|_| {
            finished.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(finished.load(Ordering::Relaxed), 5);
    }
}
