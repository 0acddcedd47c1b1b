//! The reproduction study of the paper (issue 8): the fifteen statements and their rules, the
//! measures they are decided on, bisection for ballistic limits and the Lambert–Jonas fit.
//!
//! Pure functions on plain data, free of I/O, so each rule can be tested on synthetic results; the
//! `paper` and `ballistic-limit` commands read runs from disk and call these.

pub mod bisect;
pub mod field;
pub mod fit;
pub mod rules;
