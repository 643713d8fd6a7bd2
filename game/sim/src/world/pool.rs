//! Helper threads started once and kept for the per-character passes.
//!
//! [`Pool::run`] hands one job to every helper and runs its own share on
//! the calling thread, then waits for the shares its helpers run: the job
//! may borrow what the caller holds. A tick on several threads thus starts no thread and
//! allocates nothing (a pool is started at the first tick that asks for
//! its count of threads).
//!
//! Each share of a round is taken once, by its helper or, where that
//! helper has not yet taken it when the caller's own share is done, by the
//! caller, which then runs it itself: a helper kept from its core (a
//! machine shared with others, more threads than cores) does not hold up
//! the round, while its work is still done once, with its share's index.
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

/// A job: called once with each share's index, 0 on the calling thread
/// (the others on the helpers, or on the calling thread where a helper has
/// not taken its share).
pub(super) type Job<'a> = dyn Fn(usize) + Sync + 'a;

/// A job's address with its borrow's lifetime erased ([`Pool::run`] keeps
/// it alive while any helper can call it).
#[derive(Clone, Copy)]
struct Erased(*const Job<'static>);

// SAFETY: the job it points to is `Sync`, and `run` outlives every call.
unsafe impl Send for Erased {}

/// What the helpers and the caller share under the lock.
struct State {
    /// Bumped for each job; a share of a job is run once.
    round: u64,
    job: Option<Erased>,
    /// A share panicked on a helper thread in this round.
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
    /// Per helper's share (share `k` at `k - 1`), who took it last and in
    /// which round ([`take`]).
    taken: Vec<AtomicU64>,
    /// Per helper's share, the last round its helper finished running it.
    finished: Vec<AtomicU64>,
    /// A new round (or quit).
    start: Condvar,
    /// A helper finished its share (while the caller sleeps).
    done: Condvar,
}

impl Shared {
    /// The shared state of a pool of `helpers`, before its first round.
    fn new(helpers: usize) -> Shared {
        Shared {
            state: Mutex::new(State {
                round: 0,
                job: None,
                panicked: false,
                quit: false,
                asleep: 0,
                waiting: false,
            }),
            published: AtomicU64::new(0),
            taken: (0..helpers).map(|_| AtomicU64::new(0)).collect(),
            finished: (0..helpers).map(|_| AtomicU64::new(0)).collect(),
            start: Condvar::new(),
            done: Condvar::new(),
        }
    }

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
        let shared = Arc::new(Shared::new(helpers));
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

    /// A pool of `helpers` helpers' shares whose threads never start (its
    /// [`Pool::helpers`] is 0): the caller runs every share, as it does
    /// those no helper has taken yet.
    #[cfg(test)]
    fn unstarted(helpers: usize) -> Pool {
        Pool {
            shared: Arc::new(Shared::new(helpers)),
            helpers: Vec::new(),
        }
    }

    /// Its number of helper threads.
    pub(super) fn helpers(&self) -> usize {
        self.helpers.len()
    }

    /// Calls `job(0)` to `job(helpers)`, each once: `job(0)` here, each
    /// other on its helper, or here after `job(0)` where its helper has not
    /// taken it by then; returns when every share has. A share that
    /// panicked on a helper panics here, after all have finished; one that
    /// panics here leaves undone the shares no helper had taken.
    pub(super) fn run(&self, job: &Job<'_>) {
        // SAFETY: only the lifetime changes; the helpers call the job only
        // in this round, which ends (below) before `job`'s borrow does.
        let erased = Erased(unsafe { std::mem::transmute::<*const Job<'_>, *const Job<'static>>(job) });
        let (round, wake) = {
            let mut s = self.shared.lock();
            s.round += 1;
            s.job = Some(erased);
            s.panicked = false;
            self.shared.published.store(s.round, Ordering::Release);
            (s.round, s.asleep > 0)
        };
        if wake {
            self.shared.start.notify_all();
        }
        // Ends the round even when a share panics here: every share no
        // helper has taken is taken here (so none starts later), and those
        // the helpers took are waited for.
        struct Wait<'p>(&'p Shared, u64);
        impl Drop for Wait<'_> {
            fn drop(&mut self) {
                let (shared, round) = (self.0, self.1);
                for taken in &shared.taken {
                    take(taken, round, CALLER);
                }
                let running = || {
                    shared.taken.iter().zip(&shared.finished).any(|(t, f)| {
                        t.load(Ordering::Acquire) == 2 * round + HELPER && f.load(Ordering::Acquire) != round
                    })
                };
                spin_while(SPIN_DONE, running);
                let mut s = shared.lock();
                while running() {
                    s.waiting = true;
                    s = shared.done.wait(s).unwrap_or_else(PoisonError::into_inner);
                }
                s.waiting = false;
                s.job = None;
            }
        }
        let wait = Wait(&self.shared, round);
        job(0);
        for (k, taken) in self.shared.taken.iter().enumerate() {
            if take(taken, round, CALLER) {
                job(k + 1);
            }
        }
        drop(wait);
        assert!(!self.shared.lock().panicked, "a helper thread's share panicked");
    }
}

/// Who takes a share: its helper ...
const HELPER: u64 = 0;
/// ... or the caller.
const CALLER: u64 = 1;

/// Takes a share of round `round` for `who` ([`HELPER`] or [`CALLER`]) from
/// its `taken` (`2 * round + who` once taken in that round), unless it is
/// taken already in that round or a later one; whether `who` took it.
fn take(taken: &AtomicU64, round: u64, who: u64) -> bool {
    let mut was = taken.load(Ordering::Acquire);
    while was < 2 * round {
        match taken.compare_exchange_weak(was, 2 * round + who, Ordering::AcqRel, Ordering::Acquire) {
            Ok(_) => return true,
            Err(now) => was = now,
        }
    }
    false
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
        // Taken by the caller already, it is not this helper's to run.
        if !take(&shared.taken[share - 1], seen, HELPER) {
            continue;
        }
        // SAFETY: the job lives until the caller has seen this share
        // finished (it waits for every share a helper took).
        let ok = job.is_none_or(|j| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*j.0)(share) })).is_ok()
        });
        if !ok {
            shared.lock().panicked = true;
        }
        shared.finished[share - 1].store(seen, Ordering::Release);
        // Under the lock: a caller that found this share running before
        // the store sleeps by now, and is woken.
        if shared.lock().waiting {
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

    /// Blocks share 0 (the caller's) until the `helpers` others have
    /// begun, so that each is run by its helper: `started` counts them.
    fn until_helpers_begin(k: usize, started: &AtomicUsize, helpers: usize) {
        if k == 0 {
            while started.load(Ordering::Acquire) < helpers {
                std::hint::spin_loop();
            }
        } else {
            started.fetch_add(1, Ordering::Release);
        }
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
            let started = AtomicUsize::new(0);
            pool.run(&|k| {
                until_helpers_begin(k, &started, 2);
                if round % 3 == 0 && k == 1 {
                    std::thread::sleep(SPIN_DONE * 3);
                }
                calls[k].fetch_add(1, Ordering::Relaxed);
            });
            assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == round + 1));
        }
    }

    /// A share is taken once a round, by whichever asks first; a helper
    /// late for a round the caller has taken its share of does not take it.
    #[test]
    fn a_share_is_taken_once_a_round() {
        let taken = AtomicU64::new(0);
        assert!(take(&taken, 1, HELPER));
        assert!(!take(&taken, 1, CALLER));
        assert!(!take(&taken, 1, HELPER));
        assert!(take(&taken, 2, CALLER));
        assert!(!take(&taken, 2, HELPER));
        assert_eq!(taken.load(Ordering::Relaxed), 2 * 2 + CALLER);
        // Round 3 is taken by its helper before a stale ask for round 2.
        assert!(take(&taken, 3, HELPER));
        assert!(!take(&taken, 2, HELPER));
        assert!(!take(&taken, 3, CALLER));
    }

    /// Shares whose helper has not taken them (here: never started) run on
    /// the caller's thread, each once, with its own index.
    #[test]
    fn the_caller_runs_the_shares_no_helper_has_taken() {
        let pool = Pool::unstarted(3);
        let calls: Vec<AtomicUsize> = (0..4).map(|_| AtomicUsize::new(0)).collect();
        for round in 1..=5 {
            pool.run(&|k| {
                calls[k].fetch_add(1, Ordering::Relaxed);
            });
            assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == round));
        }
    }

    /// Seven helpers (more than the cores of a small machine), each round
    /// a job of runs taken from [`Chunks`]: whoever runs which share, every
    /// share runs once and every run is done once.
    #[test]
    fn every_share_and_run_is_done_once_whoever_runs_it() {
        let pool = Pool::new(7);
        let n = 1_000;
        let done: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
        let shares: Vec<AtomicUsize> = (0..8).map(|_| AtomicUsize::new(0)).collect();
        for round in 1..=300 {
            let chunks = Chunks::new(0..n);
            pool.run(&|k| {
                shares[k].fetch_add(1, Ordering::Relaxed);
                while let Some(run) = chunks.take() {
                    for i in run {
                        done[i].fetch_add(1, Ordering::Relaxed);
                    }
                }
            });
            assert!(done.iter().all(|d| d.load(Ordering::Relaxed) == round));
            assert!(shares.iter().all(|s| s.load(Ordering::Relaxed) == round));
        }
    }

    #[test]
    fn a_share_that_panics_panics_the_caller_after_all_are_done() {
        let pool = Pool::new(2);
        let finished = AtomicUsize::new(0);
        let started = AtomicUsize::new(0);
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.run(&|k| {
                until_helpers_begin(k, &started, 2);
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

    /// A share that panics on the caller's thread leaves the shares no
    /// helper has taken undone, and the pool works on.
    #[test]
    fn a_share_that_panics_on_the_caller_leaves_the_untaken_undone() {
        let pool = Pool::unstarted(3);
        let ran: Vec<AtomicUsize> = (0..4).map(|_| AtomicUsize::new(0)).collect();
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.run(&|k| {
                ran[k].fetch_add(1, Ordering::Relaxed);
                assert!(k != 1, "share 1 fails");
            });
        }));
        assert!(run.is_err());
        let counts: Vec<usize> = ran.iter().map(|r| r.load(Ordering::Relaxed)).collect();
        assert_eq!(counts, [1, 1, 0, 0]);
        // Every share of the round is taken, so that a helper late for it
        // (one that read the round before it ended) finds none to run.
        for taken in &pool.shared.taken {
            assert_eq!(taken.load(Ordering::Relaxed), 2 + CALLER);
        }
        pool.run(&|k| {
            ran[k].fetch_add(1, Ordering::Relaxed);
        });
        let counts: Vec<usize> = ran.iter().map(|r| r.load(Ordering::Relaxed)).collect();
        assert_eq!(counts, [2, 2, 1, 1]);
    }
}
