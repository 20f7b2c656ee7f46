//! Length units of programs and stages.

use serde::{Deserialize, Serialize};

/// A length unit. Stage files name theirs as `"nm" | "um" | "mm"`; programs may be in inches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Nanometre.
    Nm,
    /// Micrometre (the default).
    #[default]
    Um,
    /// Millimetre.
    Mm,
    /// Inch (25.4 mm; programs only).
    #[serde(rename = "in")]
    Inch,
}

impl LengthUnit {
    /// Size of one unit in micrometres.
    pub fn in_um(self) -> f64 {
        match self {
            LengthUnit::Nm => 1e-3,
            LengthUnit::Um => 1.0,
            LengthUnit::Mm => 1e3,
            LengthUnit::Inch => 25_400.0,
        }
    }

    /// Factor that converts a length in `self` into `target` units.
    pub fn factor_to(self, target: LengthUnit) -> f64 {
        self.in_um() / target.in_um()
    }

    /// The name used in stage files and reports: `nm`, `um`, `mm`, `in`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Nm => "nm",
            LengthUnit::Um => "um",
            LengthUnit::Mm => "mm",
            LengthUnit::Inch => "in",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn conversion_factors() {
        let table = [
            (LengthUnit::Mm, LengthUnit::Um, 1e3),
            (LengthUnit::Inch, LengthUnit::Mm, 25.4),
            (LengthUnit::Nm, LengthUnit::Um, 1e-3),
            (LengthUnit::Um, LengthUnit::Nm, 1e3),
        ];
        for (from, to, want) in table {
            assert_relative_eq!(from.factor_to(to), want, max_relative = 1e-15);
        }
    }
}
