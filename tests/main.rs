//! The integration tests, as one binary: each file beside this one is a module. One binary links
//! the whole stack once; one per file linked it ~30 times (about 3 GB of test executables on a
//! clean build, and most of the build's link time). `cargo test --test integration api::` runs one
//! file's tests.

mod support;

mod analysis;
mod api;
mod app;
mod at_size;
mod auth;
mod bounded;
mod change;
mod change_paths;
mod cli;
mod crash;
mod curl;
mod evaluate_paths;
mod examples;
mod explain;
mod history;
mod hostile;
mod impact;
mod interactions;
mod interchange;
mod layering;
mod limits;
mod migration;
mod paper;
mod picture_size;
mod pictures;
mod properties;
mod reference;
mod replay;
mod replicas;
mod retries;
mod revisions;
mod rules;
mod search;
mod session_unknowns;
mod stream;
mod suites;
mod ui;
mod unknowns;
mod upgrade;
mod words;
mod write_size;
