//! SIGINT and SIGTERM: the outputs in progress (temporary files, encoders) that an interrupt
//! removes, the hold that keeps a report on standard output whole, and the cooperative stop of
//! a long job that finishes its runs in progress first.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The temporary files being written and the encoders (ffmpeg) writing them, for
/// [`abandon_and_exit`]. Every change happens under the lock, so an interrupt sees each output
/// either as a temporary (removed) or as a finished file (kept).
pub(crate) struct Pending {
    pub(crate) files: Vec<PathBuf>,
    pub(crate) children: Vec<u32>,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    files: Vec::new(),
    children: Vec::new(),
});

pub(crate) fn pending() -> MutexGuard<'static, Pending> {
    PENDING.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Holds off [`abandon_and_exit`] while alive: what is written meanwhile (a report on standard
/// output) is written whole or, if the interrupt came first, not at all.
pub struct HoldInterrupts(#[allow(dead_code)] MutexGuard<'static, Pending>);

pub fn hold_interrupts() -> HoldInterrupts {
    HoldInterrupts(pending())
}

/// Ends the process after SIGINT or SIGTERM with `status`: kills the encoders, removes every
/// temporary file and keeps every finished one. The lock is held to the end, so no temporary is
/// created or renamed meanwhile; `_exit` skips the atexit handlers that other threads (the GPU
/// driver's) may still be using.
pub fn abandon_and_exit(status: i32) -> ! {
    let held = pending();
    for &pid in &held.children {
        // Sound: plain system calls on a child of ours that is not yet reaped.
        unsafe {
            libc::kill(pid as libc::pid_t, libc::SIGKILL);
            libc::waitpid(pid as libc::pid_t, std::ptr::null_mut(), 0);
        }
    }
    for f in &held.files {
        let _ = std::fs::remove_file(f);
    }
    // Sound: ends the process; nothing after it runs.
    unsafe { libc::_exit(status) }
}

/// Forgets a reaped encoder, so an interrupt does not signal its (reusable) id.
pub(crate) fn forget_child(id: u32) {
    pending().children.retain(|&c| c != id);
}

/// Jobs that hold a [`CooperativeStop`], the stop they were asked for and the signal that asked.
static COOPERATIVE: AtomicUsize = AtomicUsize::new(0);

static STOP: AtomicBool = AtomicBool::new(false);

static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);

/// While alive, SIGINT and SIGTERM ask the job to stop (its workers poll [`Self::flag`] between
/// units of work) instead of ending the process: the job then writes what it finished. A second
/// signal ends the process at once, as without the guard.
pub struct CooperativeStop(());

pub fn cooperative_stop() -> CooperativeStop {
    COOPERATIVE.fetch_add(1, Ordering::SeqCst);
    CooperativeStop(())
}

impl CooperativeStop {
    /// Set once a signal asked the job to stop.
    pub fn flag(&self) -> &'static AtomicBool {
        &STOP
    }

    /// The signal that asked, if one did.
    pub fn signal(&self) -> Option<i32> {
        let s = STOP_SIGNAL.load(Ordering::SeqCst);
        (s != 0).then_some(s)
    }
}

impl Drop for CooperativeStop {
    fn drop(&mut self) {
        COOPERATIVE.fetch_sub(1, Ordering::SeqCst);
    }
}

/// For the signal handler: true if a job holding a [`CooperativeStop`] will stop by itself (the
/// first signal only); false if the process should end now ([`abandon_and_exit`]).
pub fn request_stop(signal: i32) -> bool {
    if COOPERATIVE.load(Ordering::SeqCst) == 0 {
        return false;
    }
    if STOP_SIGNAL
        .compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst)
        .is_err()
    {
        return false;
    }
    STOP.store(true, Ordering::SeqCst);
    true
}
