//! The G28 / G30 positions a stage file may give (`g28_position`, `g30_position`): machine
//! coordinates in stage units, `[x, y, z]`, what LinuxCNC reads from its parameter file into
//! #5161–#5163 and #5181–#5183. Without them both are the machine origin (LinuxCNC with an
//! empty parameter file). Each number must be finite and, on an axis the stage has, inside
//! its travel (a home the stage cannot reach would only fail later, at the travel check).

use super::toml::{Ctx, StageError};
use super::{AXIS_NAMES, Axis};
use serde::Serialize;
use toml::Spanned;

/// The stored positions G28 and G30 return to.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Homes {
    /// G28's position (#5161–#5163), machine coordinates in stage units.
    pub g28: [f64; 3],
    /// G30's position (#5181–#5183).
    pub g30: [f64; 3],
}

impl Homes {
    pub(super) fn parse(
        ctx: &Ctx,
        g28: Option<&Spanned<Vec<f64>>>,
        g30: Option<&Spanned<Vec<f64>>>,
        axes: &[Option<Axis>; 3],
    ) -> Result<Homes, StageError> {
        Ok(Homes {
            g28: g28.map_or(Ok([0.0; 3]), |v| position(ctx, "g28_position", v, axes))?,
            g30: g30.map_or(Ok([0.0; 3]), |v| position(ctx, "g30_position", v, axes))?,
        })
    }
}

fn position(
    ctx: &Ctx,
    key: &str,
    v: &Spanned<Vec<f64>>,
    axes: &[Option<Axis>; 3],
) -> Result<[f64; 3], StageError> {
    let &[x, y, z] = v.get_ref().as_slice() else {
        return Err(ctx.error(
            key,
            v.span(),
            format!("{key} must be [x, y, z], got {} numbers", v.get_ref().len()),
            "expected three numbers",
        ));
    };
    let p = [x, y, z];
    for (k, value) in p.into_iter().enumerate() {
        let reachable = match &axes[k] {
            Some(axis) => (axis.travel[0]..=axis.travel[1]).contains(&value),
            None => value.is_finite(),
        };
        if !reachable {
            let name = AXIS_NAMES[k];
            let travel = axes[k]
                .as_ref()
                .map(|a| format!(" (travel of {name}: [{}, {}])", a.travel[0], a.travel[1]))
                .unwrap_or_default();
            return Err(ctx.error(
                key,
                v.span(),
                format!(
                    "{key}: {name} = {value} is not a finite position inside the travel{travel}"
                ),
                "outside the travel",
            ));
        }
    }
    Ok(p)
}
