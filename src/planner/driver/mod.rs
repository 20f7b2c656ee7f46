//! The drivers: the whole program (`program`), one section (`section`), a warm start from a
//! similar section (`neighbour`) and stitching the sections into one plan (`assemble`).

pub(crate) mod assemble;
pub(crate) mod neighbour;
pub(crate) mod program;
pub(crate) mod section;
