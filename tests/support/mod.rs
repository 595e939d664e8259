//! Helpers the test modules share.

pub mod database;
pub mod openapi;
pub mod server;
