//! Parameters (LinuxCNC semantics): numbered `#1`–`#5602`, named local `#<depth>` and named
//! global `#<_depth>`.
//!
//! - Numbered parameters start at 0. `#1`–`#30` are local to a subroutine call: a call saves
//!   them, sets `#1`… to its arguments (the rest to 0) and the return restores them.
//! - Named parameters come into existence when set; reading one that was never set is an
//!   error. Names starting with `_` are global; others belong to the call level that set them
//!   (the main program is level 0) and vanish when it returns.
//! - Parameters the interpreter owns (offsets #5161–#5390, the current position #5420–#5428,
//!   and predefined names like `#<_x>`) are computed by the interpreter and read-only here.
//!
//! Every operation is O(1) (hash maps and a fixed array), so interpreting is linear in the
//! executed blocks.

use std::collections::HashMap;

/// Highest numbered parameter (LinuxCNC's RS274NGC_MAX_PARAMETERS − 1).
pub(crate) const MAX_PARAMETER: usize = 5602;

/// Numbered parameters local to a call.
pub(crate) const LOCAL_PARAMETERS: usize = 30;

/// Deepest subroutine nesting (LinuxCNC's limit of 10 call levels).
pub(crate) const MAX_CALL_DEPTH: usize = 10;

#[derive(Debug, Clone)]
pub(crate) struct Params {
    numbered: Vec<f64>,
    globals: HashMap<String, f64>,
    /// One map of local named parameters per call level (index 0: the main program).
    locals: Vec<HashMap<String, f64>>,
    /// Saved `#1`–`#30` of the callers.
    saved: Vec<[f64; LOCAL_PARAMETERS]>,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            numbered: vec![0.0; MAX_PARAMETER + 1],
            globals: HashMap::new(),
            locals: vec![HashMap::new()],
            saved: Vec::new(),
        }
    }
}

impl Params {
    /// The current call level (0 in the main program).
    pub(crate) fn call_level(&self) -> usize {
        self.saved.len()
    }

    pub(crate) fn numbered(&self, n: usize) -> f64 {
        self.numbered[n]
    }

    pub(crate) fn set_numbered(&mut self, n: usize, v: f64) {
        self.numbered[n] = v;
    }

    /// A named parameter's value, if set (local names in the current level only).
    pub(crate) fn named(&self, name: &str) -> Option<f64> {
        if name.starts_with('_') {
            self.globals.get(name).copied()
        } else {
            self.locals.last().and_then(|m| m.get(name)).copied()
        }
    }

    pub(crate) fn set_named(&mut self, name: &str, v: f64) {
        let map = if name.starts_with('_') {
            &mut self.globals
        } else {
            self.locals.last_mut().expect("level 0 always exists")
        };
        match map.get_mut(name) {
            Some(slot) => *slot = v,
            None => {
                map.insert(name.to_string(), v);
            }
        }
    }

    /// Enters a subroutine: saves `#1`–`#30` and sets them to `args` (then zeros).
    pub(crate) fn push_call(&mut self, args: &[f64]) {
        let mut saved = [0.0; LOCAL_PARAMETERS];
        saved.copy_from_slice(&self.numbered[1..=LOCAL_PARAMETERS]);
        self.saved.push(saved);
        for k in 0..LOCAL_PARAMETERS {
            self.numbered[k + 1] = args.get(k).copied().unwrap_or(0.0);
        }
        self.locals.push(HashMap::new());
    }

    /// Leaves a subroutine: restores the caller's `#1`–`#30` and local names.
    pub(crate) fn pop_call(&mut self) {
        if let Some(saved) = self.saved.pop() {
            self.numbered[1..=LOCAL_PARAMETERS].copy_from_slice(&saved);
            self.locals.pop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calls_save_and_restore_locals() {
        let mut p = Params::default();
        p.set_numbered(1, 7.0);
        p.set_numbered(31, 9.0);
        p.set_named("depth", 1.0);
        p.set_named("_g", 2.0);
        p.push_call(&[3.0]);
        assert_eq!(
            (p.numbered(1), p.numbered(2), p.numbered(31)),
            (3.0, 0.0, 9.0)
        );
        assert_eq!(p.named("depth"), None);
        assert_eq!(p.named("_g"), Some(2.0));
        p.set_named("depth", 5.0);
        p.set_numbered(31, 4.0);
        p.pop_call();
        assert_eq!((p.numbered(1), p.numbered(31)), (7.0, 4.0));
        assert_eq!(p.named("depth"), Some(1.0));
        assert_eq!(p.call_level(), 0);
    }
}
