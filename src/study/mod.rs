//! The reproduction study of the paper (issues 8 and 20): the fifteen statements and their rules, the
//! evidence they are decided on (measured once, committed, rescored without runs), the three outcomes of a
//! run, bisection for ballistic limits and the Lambert–Jonas fit.
//!
//! Pure functions on plain data, free of I/O, so each rule can be tested on synthetic results; the
//! `paper` and `ballistic-limit` commands read runs from disk and call these.

pub mod bisect;
pub mod field;
pub mod fit;
pub mod json;
pub mod outcome;
pub mod rules;
