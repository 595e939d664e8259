//! Sensitivity analysis of a MUP-QBAF session (paper Sec. 5.4; SPEC §7): exact enumeration of the
//! activation patterns of a set of free arguments ([`combinations`]) and the same repeated over a grid
//! of one argument's base score ([`sweep`]). Pure computation: no HTTP, no I/O.

pub mod combinations;
mod factored;
pub mod plot;
pub mod sweep;
pub mod unknown;

pub use combinations::{
    Enumeration, Method, Outcome, Tally, enumerate, enumerate_with, per_pattern, split_free,
};
pub use sweep::{GridError, grid};

/// Observes a long enumeration (the CLI draws a progress bar). Calls may come from several threads.
pub trait Progress: Sync {
    /// The run will evaluate `total` patterns.
    fn start(&self, _total: u64) {}
    /// `done` more patterns were evaluated.
    fn advance(&self, _done: u64) {}
}

/// No progress reporting.
impl Progress for () {}
