//! The stage file's `[tool]` table (what the program's tool events do, see
//! [`crate::program::tool`]):
//! ```toml
//! [tool]
//! switch = "move"     # "move" (default): M-code switches on the move; "rest": a rest at each
//! z_switch = "rest"   # the Z rule of `--extra-axes tool`: "rest" (default) or "move"
//! s_max = 1000.0      # S of full power (power = S / s_max), > 0; default 1000
//! output = 1          # the digital output that is the tool (0 … 63); default: any output
//! [tool.map]          # M codes of other dialects → "on" | "off" | "ignore"
//! "M300 S30" = "on"
//! "M300 S50" = "off"
//! "M106" = "on"
//! ```
//! A mapped code must be one nanofeed does not otherwise read (M100–M199 or an unknown code);
//! mapping a code replaces its built-in mapping (the plotter `M300`).

use super::toml::{Ctx, StageError};
use crate::path::MAX_OUTPUTS;
use crate::program::gcode::codes::classify_m;
use crate::program::{MCodeMap, MapAction, SwitchMode, ToolOptions};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a tool table (switch, z_switch, s_max, output, [tool.map])"
)]
pub(super) struct RawTool {
    switch: Option<Spanned<String>>,
    z_switch: Option<Spanned<String>>,
    s_max: Option<Spanned<f64>>,
    output: Option<Spanned<i64>>,
    map: Option<Spanned<BTreeMap<String, Spanned<String>>>>,
}

fn switch_mode(ctx: &Ctx, key: &str, v: &Spanned<String>) -> Result<SwitchMode, StageError> {
    match v.get_ref().as_str() {
        "move" => Ok(SwitchMode::Move),
        "rest" => Ok(SwitchMode::Rest),
        other => Err(ctx.error(
            key,
            v.span(),
            format!("{key} must be \"move\" or \"rest\", got \"{other}\""),
            "unknown mode",
        )),
    }
}

impl RawTool {
    pub(super) fn parse(&self, ctx: &Ctx) -> Result<ToolOptions, StageError> {
        let mut t = ToolOptions::default();
        if let Some(v) = &self.switch {
            t.switch = switch_mode(ctx, "tool.switch", v)?;
        }
        if let Some(v) = &self.z_switch {
            t.z_switch = switch_mode(ctx, "tool.z_switch", v)?;
        }
        if let Some(v) = &self.s_max {
            t.s_max = ctx.positive("tool.s_max", v)?;
        }
        if let Some(v) = &self.output {
            let n = *v.get_ref();
            if !(0..i64::from(MAX_OUTPUTS)).contains(&n) {
                return Err(ctx.error(
                    "tool.output",
                    v.span(),
                    format!("tool.output must be from 0 to {}, got {n}", MAX_OUTPUTS - 1),
                    "expected a digital output number",
                ));
            }
            t.tool_output = Some(n as u8);
        }
        let mut maps = Vec::new();
        if let Some(map) = &self.map {
            for (key, action) in map.get_ref() {
                maps.push(map_entry(ctx, map.span(), key, action)?);
            }
        }
        t.with_maps(&maps).map_err(|m| {
            let span = self.map.as_ref().map_or(0..0, Spanned::span);
            ctx.error("tool.map", span, m, "too many entries")
        })
    }
}

fn map_entry(
    ctx: &Ctx,
    table: std::ops::Range<usize>,
    key: &str,
    action: &Spanned<String>,
) -> Result<MCodeMap, StageError> {
    let dotted = format!("tool.map.\"{key}\"");
    let Some(on) = MapAction::from_name(action.get_ref()) else {
        return Err(ctx.error(
            &dotted,
            action.span(),
            format!(
                "a mapped M code is \"on\", \"off\" or \"ignore\", not \"{}\"",
                action.get_ref()
            ),
            "unknown action",
        ));
    };
    let map = MCodeMap::parse(key, on).map_err(|m| ctx.error(&dotted, table.clone(), m, "here"))?;
    if let Ok(info) = classify_m(map.code)
        && info.group != 10
    {
        return Err(ctx.error(
            &dotted,
            table,
            format!(
                "M{} already has a meaning; only user-defined (M100–M199) or unknown M codes \
                 can be mapped",
                map.code
            ),
            "here",
        ));
    }
    Ok(map)
}
