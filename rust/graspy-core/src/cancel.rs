//! Cooperative cancellation of long core calls (Ctrl-C).
//!
//! One process-wide flag rather than a token passed down: a Ctrl-C is an event of the process,
//! not of one call (a `graspy bench` runs several core calls on its own threads, and the one
//! Python thread that receives the signal must stop them all), and the loops that check it sit
//! deep in code (rayon closures, ray casting, map rows) that a token would have to be threaded
//! through. Checking is one relaxed atomic load, cheap enough for every item of a parallel loop.
//!
//! A caller that can cancel (the Python binding) holds a [`Scope`] for the duration of each core
//! call. The flag and the count of open scopes share one atomic word, so that a request can
//! only ever cancel the calls in flight: [`request`] does nothing while no scope is open, and
//! the flag is cleared when the last open scope closes (and, for good measure, when the first
//! one opens). A call that starts while others are still stopping from a request is cancelled
//! too; the window is the few milliseconds the others take to return.
//!
//! Long entry points return [`Error::Cancelled`](crate::Error::Cancelled) once the flag is seen;
//! none returns a partial result as if it were whole.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Bit 0: cancellation requested; bits 1..: the number of open scopes.
static STATE: AtomicUsize = AtomicUsize::new(0);
const REQUESTED: usize = 1;
const ONE_SCOPE: usize = 2;

/// Whether a cancellation has been requested (one relaxed load: call it as often as needed).
#[inline]
pub fn requested() -> bool {
    STATE.load(Ordering::Relaxed) & REQUESTED != 0
}

/// `Err(Cancelled)` once a cancellation has been requested.
#[inline]
pub fn check() -> crate::Result<()> {
    if requested() {
        Err(crate::Error::Cancelled)
    } else {
        Ok(())
    }
}

/// Asks every core call running inside a [`Scope`] to stop. Does nothing while no scope is
/// open, so that a stale request (a Ctrl-C between two calls) never cancels a later call.
pub fn request() {
    let _ = STATE.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |s| if s >= ONE_SCOPE { Some(s | REQUESTED) } else { None });
}

/// An open cancellable call: while any scope is open, [`request`] sets the flag; when the last
/// one closes, the flag is cleared.
#[derive(Debug)]
#[must_use = "the scope ends when this value is dropped"]
pub struct Scope(());

impl Scope {
    /// Opens a scope (the first open scope starts with the flag cleared).
    pub fn enter() -> Scope {
        let _ = STATE.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |s| {
            let s = if s < ONE_SCOPE { 0 } else { s };
            Some(s + ONE_SCOPE)
        });
        Scope(())
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        let _ = STATE.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |s| {
            let s = s - ONE_SCOPE;
            Some(if s < ONE_SCOPE { 0 } else { s })
        });
    }
}
