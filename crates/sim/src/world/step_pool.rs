//! A fixed set of worker threads for stepping a `VecEnv` over and over: each call hands one
//! task to every thread (the caller takes the first), and between calls the workers spin for
//! a short while before they park.
//!
//! Why not rayon here: rayon's idle workers go to sleep within tens of microseconds, so a
//! batch stepped in a tight loop wakes its second thread through the kernel on every step.
//! On the 2-core development machine that cost about 9 % of a two-thread run in the
//! scheduler and held two threads to 1.6-1.7x of one, while two threads that spin between
//! steps reached 2x (README, "Speed"). Workers that find no work within `SPIN` park on a
//! condition variable, so an idle pool costs nothing.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle worker spins before it parks.
const SPIN: Duration = Duration::from_micros(200);

/// Most threads in one pool.
pub const MAX_THREADS: usize = 256;

/// A job as the workers see it: a monomorphised trampoline and its two pointers.
struct Job {
    call: unsafe fn(*const (), *mut (), usize),
    f: *const (),
    tasks: *mut (),
}

struct Shared {
    /// Incremented by the caller to publish a job (and to stop the workers).
    epoch: AtomicU64,
    /// The current job; valid while a `run` is in progress.
    job: AtomicPtr<Job>,
    /// Workers that have not finished the current job.
    remaining: AtomicUsize,
    /// Workers parked (or about to park) on `wake`.
    sleeping: AtomicUsize,
    stop: AtomicBool,
    panicked: AtomicBool,
    lock: Mutex<()>,
    wake: Condvar,
}

/// `threads` threads, the caller's own included, that run one task each per `run`.
pub struct StepPool {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    /// Held for the whole of a `run`: the pool is `Sync`, and two callers at once would
    /// overwrite each other's job.
    running: Mutex<()>,
}

impl std::fmt::Debug for StepPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepPool")
            .field("threads", &self.threads())
            .finish()
    }
}

impl StepPool {
    /// A pool of `threads` threads in all (1 to `MAX_THREADS`; 1 runs everything on the
    /// caller). Spawning a thread can fail; that is an error naming the count.
    pub fn new(threads: usize) -> Result<Self, String> {
        if !(1..=MAX_THREADS).contains(&threads) {
            return Err(format!(
                "a step pool needs 1..={MAX_THREADS} threads, got {threads}"
            ));
        }
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            job: AtomicPtr::new(std::ptr::null_mut()),
            remaining: AtomicUsize::new(0),
            sleeping: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let mut pool = StepPool {
            shared,
            workers: Vec::with_capacity(threads - 1),
            running: Mutex::new(()),
        };
        for k in 1..threads {
            let shared = Arc::clone(&pool.shared);
            let handle = std::thread::Builder::new()
                .name(format!("pursuit-step-{k}"))
                .spawn(move || worker(&shared, k))
                .map_err(|e| format!("cannot start step thread {k} of {threads}: {e}"))?;
            pool.workers.push(handle);
        }
        Ok(pool)
    }

    /// Threads in all, the caller's included.
    pub fn threads(&self) -> usize {
        self.workers.len() + 1
    }

    /// Runs `f` on every task, task k on thread k (task 0 on the caller), and returns when
    /// all are done. `tasks` must hold exactly `threads()` tasks. A panic in any task is
    /// raised again here, after every thread has finished. Calls from several threads at
    /// once take turns.
    pub fn run<T: Send, F: Fn(&mut T) + Sync>(&self, tasks: &mut [T], f: &F) {
        assert_eq!(tasks.len(), self.threads(), "one task per thread");
        if self.workers.is_empty() {
            f(&mut tasks[0]);
            return;
        }
        /// # Safety
        /// `f` points to an `F` and `tasks` to at least `k + 1` `T`s, all alive until the
        /// job is finished, and no one else touches task k meanwhile.
        unsafe fn trampoline<T, F: Fn(&mut T)>(f: *const (), tasks: *mut (), k: usize) {
            let f = unsafe { &*(f as *const F) };
            let task = unsafe { &mut *(tasks as *mut T).add(k) };
            f(task);
        }
        // Every task, the caller's own included, is reached through this one pointer, so
        // no reference to the slice is taken while the workers hold it.
        let base = tasks.as_mut_ptr();
        let mut job = Job {
            call: trampoline::<T, F>,
            f: f as *const F as *const (),
            tasks: base as *mut (),
        };
        let _running = self.running.lock().unwrap_or_else(|e| e.into_inner());
        let shared = &*self.shared;
        shared.panicked.store(false, Ordering::Relaxed);
        shared.remaining.store(self.workers.len(), Ordering::Relaxed);
        shared.job.store(&mut job, Ordering::Relaxed);
        shared.epoch.fetch_add(1, Ordering::SeqCst);
        if shared.sleeping.load(Ordering::SeqCst) > 0 {
            let _guard = shared.lock.lock().unwrap_or_else(|e| e.into_inner());
            shared.wake.notify_all();
        }
        // Task 0 on this thread. The workers hold pointers into this frame, so it must not
        // be left, by a panic either, before they are done.
        // SAFETY: task 0 is the caller's alone; the workers take tasks 1.. only.
        let own = catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *base })));
        while shared.remaining.load(Ordering::Acquire) > 0 {
            std::hint::spin_loop();
        }
        shared.job.store(std::ptr::null_mut(), Ordering::Relaxed);
        if let Err(payload) = own {
            resume_unwind(payload);
        }
        if shared.panicked.load(Ordering::Acquire) {
            panic!("a step thread panicked");
        }
    }
}

impl Drop for StepPool {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        self.shared.epoch.fetch_add(1, Ordering::SeqCst);
        {
            let _guard = self.shared.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.shared.wake.notify_all();
        }
        for handle in self.workers.drain(..) {
            let _ = handle.join();
        }
    }
}

/// Worker k: waits for each new epoch (spinning, then parked), runs task k, reports done.
fn worker(shared: &Shared, k: usize) {
    let mut seen = 0;
    loop {
        let spin_until = Instant::now() + SPIN;
        let mut spins = 0u32;
        while shared.epoch.load(Ordering::Acquire) == seen {
            std::hint::spin_loop();
            spins = spins.wrapping_add(1);
            if spins % 256 == 0 && Instant::now() >= spin_until {
                let mut guard = shared.lock.lock().unwrap_or_else(|e| e.into_inner());
                shared.sleeping.fetch_add(1, Ordering::SeqCst);
                while shared.epoch.load(Ordering::SeqCst) == seen {
                    guard = shared.wake.wait(guard).unwrap_or_else(|e| e.into_inner());
                }
                shared.sleeping.fetch_sub(1, Ordering::SeqCst);
                break;
            }
        }
        seen = shared.epoch.load(Ordering::Acquire);
        if shared.stop.load(Ordering::SeqCst) {
            return;
        }
        let job = shared.job.load(Ordering::Relaxed);
        // SAFETY: a new epoch with `stop` unset is only published by `run`, which set `job`
        // first (ordered by the epoch's SeqCst increment and this Acquire load) and keeps it
        // and its pointers alive until `remaining` reaches 0, which happens only below.
        let outcome = catch_unwind(AssertUnwindSafe(|| unsafe {
            let job = &*job;
            (job.call)(job.f, job.tasks, k)
        }));
        if outcome.is_err() {
            shared.panicked.store(true, Ordering::Release);
        }
        shared.remaining.fetch_sub(1, Ordering::AcqRel);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_task_runs_once_per_call_on_its_own_thread() {
        for threads in [1, 2, 3] {
            let pool = StepPool::new(threads).unwrap();
            let mut tasks: Vec<(usize, Vec<std::thread::ThreadId>)> =
                (0..threads).map(|k| (k, Vec::new())).collect();
            for _ in 0..1000 {
                pool.run(&mut tasks, &|t: &mut (usize, Vec<std::thread::ThreadId>)| {
                    t.1.push(std::thread::current().id())
                });
            }
            let ids: Vec<_> = tasks.iter().map(|t| t.1[0]).collect();
            for (k, t) in tasks.iter().enumerate() {
                assert_eq!(t.1.len(), 1000, "task {k}");
                assert!(t.1.iter().all(|id| *id == ids[k]), "task {k} moved threads");
            }
            assert_eq!(ids[0], std::thread::current().id());
            let mut distinct = ids.clone();
            distinct.sort_by_key(|id| format!("{id:?}"));
            distinct.dedup();
            assert_eq!(distinct.len(), threads);
        }
    }

    #[test]
    fn callers_on_several_threads_take_turns() {
        let pool = StepPool::new(2).unwrap();
        std::thread::scope(|s| {
            for caller in 0..3u64 {
                let pool = &pool;
                s.spawn(move || {
                    for _ in 0..200 {
                        let mut tasks = vec![caller, caller + 10];
                        pool.run(&mut tasks, &|t: &mut u64| *t *= 3);
                        assert_eq!(tasks, vec![caller * 3, (caller + 10) * 3]);
                    }
                });
            }
        });
    }

    #[test]
    fn parked_workers_wake_for_the_next_call() {
        let pool = StepPool::new(2).unwrap();
        let mut tasks = vec![0u64; 2];
        for round in 1..=3 {
            // Longer than SPIN: the worker has parked before each call.
            std::thread::sleep(Duration::from_millis(5));
            pool.run(&mut tasks, &|t: &mut u64| *t += 1);
            assert_eq!(tasks, vec![round; 2]);
        }
    }

    #[test]
    fn a_panic_in_a_worker_reaches_the_caller_and_the_pool_goes_on() {
        let pool = StepPool::new(2).unwrap();
        let mut tasks = vec![0usize, 1];
        let caught = catch_unwind(AssertUnwindSafe(|| {
            pool.run(&mut tasks, &|t: &mut usize| {
                if *t == 1 {
                    panic!("task 1 fails");
                }
            })
        }));
        assert!(caught.is_err());
        let mut tasks = vec![5usize, 6];
        pool.run(&mut tasks, &|t: &mut usize| *t *= 2);
        assert_eq!(tasks, vec![10, 12]);
        assert!(StepPool::new(0).is_err() && StepPool::new(MAX_THREADS + 1).is_err());
    }
}
