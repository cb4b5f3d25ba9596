//! Rayon's threads in a process forked from one that had started them. `fork` copies only the
//! thread that calls it: in a child of a Python process whose pivot had flown a job (a
//! `ProcessPoolExecutor` with the "fork" start method, Linux's default before Python 3.14), the
//! global pool's threads are gone, and a job handed to them would wait forever. Such a child
//! runs its jobs on a pool of its own.

use std::sync::{Arc, Mutex, OnceLock};

use pyo3::prelude::*;

/// The process that loaded the module, whose global pool is its own.
static LOADED_IN: OnceLock<u32> = OnceLock::new();

/// A forked child's pool, with the child's process id (a child of a child builds its own).
static CHILD_POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);

/// Called once, when the module is loaded.
pub fn loaded() {
    LOADED_IN.get_or_init(std::process::id);
}

/// `Python::detach`, with the work on rayon threads that exist.
pub trait DetachInPool {
    fn detach_in_pool<T: Send, F: FnOnce() -> T + Send>(self, f: F) -> T;
}

impl DetachInPool for Python<'_> {
    fn detach_in_pool<T: Send, F: FnOnce() -> T + Send>(self, f: F) -> T {
        self.detach(|| match child_pool() {
            Some(pool) => pool.install(f),
            None => f(),
        })
    }
}

/// This process's own pool where it is not the one that loaded the module (None: the global
/// pool is this process's).
fn child_pool() -> Option<Arc<rayon::ThreadPool>> {
    let pid = std::process::id();
    if LOADED_IN.get().is_none_or(|&p| p == pid) {
        return None;
    }
    let mut slot = CHILD_POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((p, pool)) = slot.as_ref()
        && *p == pid
    {
        return Some(pool.clone());
    }
    // Where threads cannot be started, one thread (the pool's own) still flies the job.
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .or_else(|_| rayon::ThreadPoolBuilder::new().num_threads(1).build())
        .ok()?;
    let pool = Arc::new(pool);
    *slot = Some((pid, pool.clone()));
    Some(pool)
}
