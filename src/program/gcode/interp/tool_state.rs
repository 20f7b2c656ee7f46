//! The state the tool events ([`super::tool_events`]) keep between blocks, apart from the
//! interpreter's state so that the two modules do not import each other.

/// What the tool events have set so far.
#[derive(Debug, Clone, Default)]
pub(crate) struct ToolEvents {
    /// The tool state last set (`None` before the first switch).
    pub(super) on: Option<bool>,
    /// M3 (`Some(false)`) or M4 (`Some(true)`, dynamic) in force; `None` after M5.
    pub(super) beam: Option<bool>,
    /// S as last written.
    pub(super) s: f64,
    /// The power event last written (level, dynamic).
    pub(super) power: Option<(f64, bool)>,
    /// Digital outputs that are on (bit n).
    pub(super) digital: u64,
    /// Analog outputs as last set.
    pub(super) analog: Vec<(u8, f64)>,
}
