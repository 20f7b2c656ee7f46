//! What the program's tool events do (the stage file's `[tool]` table): where a switch
//! happens (on the move or at a rest), the S of full power, which digital output is the tool,
//! and M codes of other dialects mapped to "on" / "off".
//!
//! Defaults (no stage file): M3/M4 switch on, M5 off, power S / 1000 (grbl's `$30`
//! default); M62–M65 P n switch digital output n and the tool follows any digital output;
//! switches happen on the move; the Z rule of `--extra-axes tool` rests at every switch; a pen
//! plotter's `M300 S…` (Inkscape unicorn) is on for S ≤ 40 (pen down, S30) and off for
//! S ≥ 50 (pen up S50, servo off S255), any S between is an error; the plotter's stepper
//! enables M17/M18 are ignored with a warning. A mapped code is accepted, any other unknown
//! M code stays an error (as in LinuxCNC).

/// The most `[tool] map` entries.
pub const MAX_TOOL_MAPS: usize = 16;

/// Where a tool switch happens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchMode {
    /// At the programmed position while the stage passes it.
    #[default]
    Move,
    /// At a rest point (the motion stops at every switch).
    Rest,
}

impl SwitchMode {
    /// The name in stage files.
    pub fn name(self) -> &'static str {
        match self {
            SwitchMode::Move => "move",
            SwitchMode::Rest => "rest",
        }
    }
}

/// What a mapped M code does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapAction {
    /// Switches the tool on.
    On,
    /// Switches the tool off.
    Off,
    /// Accepted and ignored, with one warning (a stepper enable such as M17/M18).
    Ignore,
}

impl MapAction {
    /// The name in stage files (`on`, `off`, `ignore`).
    pub fn name(self) -> &'static str {
        match self {
            MapAction::On => "on",
            MapAction::Off => "off",
            MapAction::Ignore => "ignore",
        }
    }

    /// The action named `name`.
    pub fn from_name(name: &str) -> Option<MapAction> {
        [MapAction::On, MapAction::Off, MapAction::Ignore]
            .into_iter()
            .find(|a| a.name() == name)
    }
}

/// One mapped M code: `M<code>` with S in `s_range` (inclusive; any S or none when `None`)
/// does `action`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MCodeMap {
    /// The M number.
    pub code: i64,
    /// The S values it matches, inclusive (`None`: any block with this M code).
    pub s_range: Option<(f64, f64)>,
    /// What it does.
    pub action: MapAction,
}

impl MCodeMap {
    /// Reads a `[tool] map` key: `M<n>` or `M<n> S<v>` (spaces optional, case-insensitive).
    pub fn parse(key: &str, action: MapAction) -> Result<MCodeMap, String> {
        let bad = || format!("expected `M<number>` or `M<number> S<value>`, not `{key}`");
        let compact: String = key.chars().filter(|c| !c.is_whitespace()).collect();
        let compact = compact.to_ascii_uppercase();
        let rest = compact.strip_prefix('M').ok_or_else(bad)?;
        let (code, s) = match rest.split_once('S') {
            Some((c, s)) => (c, Some(s)),
            None => (rest, None),
        };
        let code: i64 = code.parse().map_err(|_| bad())?;
        let s_range = match s {
            Some(s) => {
                let v: f64 = s.parse().map_err(|_| bad())?;
                if !v.is_finite() {
                    return Err(bad());
                }
                Some((v, v))
            }
            None => None,
        };
        Ok(MCodeMap {
            code,
            s_range,
            action,
        })
    }

    /// True when a block with this M code and `s` matches.
    pub fn matches(&self, code: i64, s: Option<f64>) -> bool {
        code == self.code
            && match (self.s_range, s) {
                (None, _) => true,
                (Some((lo, hi)), Some(s)) => lo <= s && s <= hi,
                (Some(_), None) => false,
            }
    }

    /// How it is written (`M300 S30`, `M300 S≤40`).
    pub fn describe(&self) -> String {
        match self.s_range {
            None => format!("M{}", self.code),
            Some((lo, hi)) if lo == hi => format!("M{} S{lo}", self.code),
            Some((lo, hi)) if hi.is_infinite() => format!("M{} S≥{lo}", self.code),
            Some((lo, hi)) => format!("M{} S{lo}…{hi}", self.code),
        }
    }
}

/// The `[tool]` settings the reader uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolOptions {
    /// Where M-code switches (M3/M4/M5, M62–M65, mapped codes) happen.
    pub switch: SwitchMode,
    /// Where switches of the Z rule (`--extra-axes tool`) happen (a rest by default).
    pub z_switch: SwitchMode,
    /// The S of full power (power = S / s_max).
    pub s_max: f64,
    /// The digital output that is the tool; `None`: the tool is on while any is on.
    pub tool_output: Option<u8>,
    /// Mapped M codes (the first match wins).
    pub maps: [Option<MCodeMap>; MAX_TOOL_MAPS],
}

/// The built-in pen-plotter dialect: `M300`, and the stepper enables M17/M18 ignored (see
/// the module doc).
pub const PLOTTER_M300: [MCodeMap; 4] = [
    MCodeMap {
        code: 300,
        s_range: Some((f64::NEG_INFINITY, 40.0)),
        action: MapAction::On,
    },
    MCodeMap {
        code: 300,
        s_range: Some((50.0, f64::INFINITY)),
        action: MapAction::Off,
    },
    MCodeMap {
        code: 17,
        s_range: None,
        action: MapAction::Ignore,
    },
    MCodeMap {
        code: 18,
        s_range: None,
        action: MapAction::Ignore,
    },
];

/// grbl's default `$30` (S of full spindle speed or laser power).
pub const DEFAULT_S_MAX: f64 = 1000.0;

impl Default for ToolOptions {
    fn default() -> Self {
        let mut maps = [None; MAX_TOOL_MAPS];
        for (slot, m) in maps.iter_mut().zip(PLOTTER_M300) {
            *slot = Some(m);
        }
        ToolOptions {
            switch: SwitchMode::Move,
            z_switch: SwitchMode::Rest,
            s_max: DEFAULT_S_MAX,
            tool_output: None,
            maps,
        }
    }
}

impl ToolOptions {
    /// These options with the user's `maps` (in order): a code the user maps loses its
    /// built-in mapping. Error when there are more than [`MAX_TOOL_MAPS`].
    pub fn with_maps(mut self, user: &[MCodeMap]) -> Result<Self, String> {
        let builtin: Vec<MCodeMap> = self
            .maps
            .iter()
            .flatten()
            .filter(|b| user.iter().all(|u| u.code != b.code))
            .copied()
            .collect();
        let all: Vec<MCodeMap> = user.iter().copied().chain(builtin).collect();
        if all.len() > MAX_TOOL_MAPS {
            return Err(format!(
                "at most {MAX_TOOL_MAPS} mapped M codes, not {}",
                all.len()
            ));
        }
        self.maps = [None; MAX_TOOL_MAPS];
        for (slot, m) in self.maps.iter_mut().zip(all) {
            *slot = Some(m);
        }
        Ok(self)
    }

    /// True when some mapping names M `code`.
    pub fn maps_code(&self, code: i64) -> bool {
        self.maps.iter().flatten().any(|m| m.code == code)
    }

    /// The mapping for M `code` with S `s`, if any.
    pub fn lookup(&self, code: i64, s: Option<f64>) -> Option<MCodeMap> {
        self.maps
            .iter()
            .flatten()
            .find(|m| m.matches(code, s))
            .copied()
    }

    /// The mappings of M `code`, described (for an error message).
    pub fn describe_code(&self, code: i64) -> String {
        let all: Vec<String> = self
            .maps
            .iter()
            .flatten()
            .filter(|m| m.code == code)
            .map(|m| format!("{} = \"{}\"", m.describe(), m.action.name()))
            .collect();
        all.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_keys_parse_and_match() {
        let m = MCodeMap::parse("m300 s30", MapAction::On).unwrap();
        assert_eq!(m.s_range, Some((30.0, 30.0)));
        assert!(m.matches(300, Some(30.0)) && !m.matches(300, Some(31.0)));
        assert!(!m.matches(300, None) && !m.matches(301, Some(30.0)));
        let any = MCodeMap::parse("M106", MapAction::On).unwrap();
        assert!(any.matches(106, None) && any.matches(106, Some(255.0)));
        for bad in ["G1", "M", "M1x", "M300 S", "M300 Sinf", "300"] {
            assert!(MCodeMap::parse(bad, MapAction::On).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_plotter_default_and_user_maps_replace_it() {
        let d = ToolOptions::default();
        let table = [
            (30.0, MapAction::On),
            (50.0, MapAction::Off),
            (255.0, MapAction::Off),
        ];
        for (s, action) in table {
            assert_eq!(
                d.lookup(300, Some(s)).map(|m| m.action),
                Some(action),
                "S{s}"
            );
        }
        assert_eq!(
            d.lookup(18, None).map(|m| m.action),
            Some(MapAction::Ignore)
        );
        assert_eq!(d.lookup(300, Some(45.0)), None);
        let user = [MCodeMap::parse("M300 S45", MapAction::On).unwrap()];
        let u = d.with_maps(&user).unwrap();
        assert_eq!(
            u.lookup(300, Some(45.0)).map(|m| m.action),
            Some(MapAction::On)
        );
        assert_eq!(u.lookup(300, Some(30.0)), None, "the built-in M300 is gone");
    }
}
