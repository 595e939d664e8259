//! Quantitative Bipolar Argumentation Frameworks (paper Sec. 2.2): validated graphs, gradual semantics
//! and the solvers that compute strengths.

pub mod graph;
mod ids;
pub mod incremental;
pub mod interrupt;
mod pages;
mod reach;
pub mod semantics;
pub mod solve;

pub use graph::{ArgumentId, BaseScore, Qbaf, QbafBuilder, QbafError, Relation, RelationKind};
pub use semantics::SemanticsKind;
pub use solve::{Solution, SolverOptions, Topology};
