//! Measuring a test's cost without timing it on the wall clock: a counting global allocator (live
//! and peak heap bytes, with an optional hard cap) and the calling thread's CPU time. Shared by the
//! validation-limit tests and the fuzzer; each test crate that uses it declares
//! `#[global_allocator] static ALLOC: heap_common::Counting = heap_common::Counting;`.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The counting allocator: the system allocator plus two counters (bytes live now, the largest
/// live count since the last `measure`).
pub struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static CAP: AtomicUsize = AtomicUsize::new(usize::MAX);
static OVER_CAP: AtomicBool = AtomicBool::new(false);
static ON_OVER_CAP: OnceLock<fn(usize)> = OnceLock::new();

/// Calls `stop` (once) when the live heap passes `bytes`. `stop` runs inside the allocator: it
/// must not allocate or unwind (the fuzzer writes to stderr and aborts). Set once per process.
pub fn set_hard_cap(bytes: usize, stop: fn(usize)) {
    CAP.store(bytes, Relaxed);
    let _ = ON_OVER_CAP.set(stop);
}

fn grew(n: usize) {
    let now = LIVE.fetch_add(n, Relaxed) + n;
    PEAK.fetch_max(now, Relaxed);
    if now > CAP.load(Relaxed) && !OVER_CAP.swap(true, Relaxed) {
        if let Some(stop) = ON_OVER_CAP.get() {
            stop(now);
        }
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            grew(l.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(l) };
        if !p.is_null() {
            grew(l.size());
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, l, new) };
        if !q.is_null() {
            if new >= l.size() {
                grew(new - l.size());
            } else {
                LIVE.fetch_sub(l.size() - new, Relaxed);
            }
        }
        q
    }
}

/// CPU time of the calling thread, from Linux's /proc/thread-self/schedstat (None elsewhere):
/// on a shared two-core machine wall time says more about the neighbours than about the code.
pub fn thread_cpu() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// What running a piece of code cost: the peak heap growth (bytes above the live heap at the
/// start), the calling thread's CPU time (None where Linux does not report it) and wall time.
pub struct Cost {
    pub peak: usize,
    pub cpu: Option<Duration>,
    pub wall: Duration,
}

/// Runs `f` and returns its result with its `Cost`. Precondition: no other thread allocates
/// meanwhile, or its allocations are counted too (the tests take a lock).
pub fn cost<T>(f: impl FnOnce() -> T) -> (T, Cost) {
    let cpu0 = thread_cpu();
    let base = LIVE.load(Relaxed);
    PEAK.store(base, Relaxed);
    let t0 = Instant::now();
    let out = f();
    let wall = t0.elapsed();
    let peak = PEAK.load(Relaxed).saturating_sub(base);
    let cpu = thread_cpu().zip(cpu0).map(|(b, a)| b.saturating_sub(a));
    (out, Cost { peak, cpu, wall })
}

/// `cost` as (result, peak heap growth, CPU time or wall time where CPU time is not reported).
pub fn measure<T>(f: impl FnOnce() -> T) -> (T, usize, Duration) {
    let (out, c) = cost(f);
    (out, c.peak, c.cpu.unwrap_or(c.wall))
}
