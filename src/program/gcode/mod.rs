//! RS274/NGC G-code (LinuxCNC semantics) → toolpath.
//!
//! Stages, one file each: `number`, `grammar` and `grammar_expr` (nom rules of
//! `grammars/gcode.ebnf`, sharing the error type and the blank rule of `grammar_base`) →
//! `syntax` lines, parsed once each by `lines`; `oword` (control flow: subroutines, loops,
//! conditionals); `params` (the parameter store); `modal` (a line's evaluated words checked as a
//! block against the modal groups in `codes`, with code numbers read and written by
//! `code_number`; `unsupported` names features that are not implemented); `interp/` (modal state
//! machine → [`crate::path::ToolpathBuilder`]) and the geometry in `arc` and `bezier`.
//!
//! The interpreter, `interp/`: `state` (the `Interp` state every part reads, with the offsets
//! and canned-cycle settings), `mod.rs` (block execution in LinuxCNC's order), `values`
//! (expressions and parameter access), `coordinates` (a block's target point, G92, G54–G59.3,
//! G10, G28/G30), `straight` (straight moves, axes the stage lacks and the tool split), `curves`
//! (arcs G2/G3 and splines G5/G5.1), `cycles` and `cycle_strokes` (G73, G81–G89: the block
//! checks and levels, then the strokes of each hole). Every part depends on `state` and none on
//! `mod.rs`, so the files form no import cycle (`tests/module_cycles.rs`).
//!
//! Program structure: a first `%` line (before any word) opens the program and the next `%`
//! closes it; a `%` after words ends it. Lines starting with `/` (block delete) run, as in
//! LinuxCNC with its block-delete switch off (its default), with one warning. M2 / M30 end the
//! program: later lines are not read.

pub(crate) mod arc;
pub(crate) mod bezier;
pub(crate) mod code_number;
pub(crate) mod codes;
pub(crate) mod grammar;
pub(crate) mod grammar_base;
pub(crate) mod grammar_expr;
pub(crate) mod interp;
mod lines;
pub(crate) mod modal;
pub(crate) mod number;
mod oword;
pub(crate) mod params;
pub(crate) mod syntax;
pub(crate) mod unsupported;

use crate::diag::Diagnostic;
use crate::path::builder::CornerVariant;
use crate::program::{ParseOptions, ParsedProgram, ProgramKind};
use syntax::{Item, Line, LineBody, Word};

/// Parses a G-code program into its toolpath. `name` labels diagnostics (`<stdin>` for stdin).
pub fn parse(
    name: &str,
    source: &str,
    options: &ParseOptions,
) -> Result<ParsedProgram, Diagnostic> {
    parse_variant(name, source, options, CornerVariant::default())
}

/// [`parse`], building `variant` of the blended toolpath (corners stopped or blended tighter).
pub(crate) fn parse_variant(
    name: &str,
    source: &str,
    options: &ParseOptions,
    variant: CornerVariant,
) -> Result<ParsedProgram, Diagnostic> {
    if !(options.arc_tolerance > 0.0 && options.arc_tolerance.is_finite()) {
        return Err(Diagnostic::at_offset(
            name,
            source,
            0,
            0,
            format!(
                "arc tolerance must be a positive number, not {}",
                options.arc_tolerance
            ),
            "before the program",
        ));
    }
    let mut interp = interp::Interp::new(name, source, options);
    interp.builder.set_variant(variant);
    let mut lines = lines::Lines::new(name, source);
    let mut flow = oword::Flow::default();
    let mut before_content = true;
    let mut pc = 0;
    while pc < lines.len() {
        let line = lines.get(pc)?;
        for &(c, offset) in &line.controls {
            if c != '\u{feff}' {
                interp.control_character(c, offset);
            }
        }
        match &line.body {
            LineBody::Percent => {
                if !before_content {
                    break;
                }
                before_content = false;
            }
            LineBody::OWord(o) => {
                before_content = false;
                pc = flow.step(o, pc, &mut lines, &mut interp)?;
                continue;
            }
            LineBody::Block(items) if items.is_empty() => {}
            LineBody::Block(items) => {
                before_content = false;
                if line.block_delete {
                    interp.block_delete(&line);
                }
                let words = evaluate_line(&mut interp, &line, items)?;
                let block = modal::block(name, source, line.number, &words, options)?;
                interp.execute(&block)?;
                if interp.ended {
                    break;
                }
            }
        }
        pc += 1;
    }
    interp.end_of_program()?;
    let (toolpath, warnings, blocks) = interp.finish();
    Ok(ParsedProgram {
        toolpath,
        warnings,
        blocks,
        kind: ProgramKind::GCode,
    })
}

/// The line's words with their values, after its parameter settings: every value on the
/// line is read with the parameters as they were before it, then the settings apply.
fn evaluate_line(
    interp: &mut interp::Interp,
    line: &Line,
    items: &[Item],
) -> Result<Vec<Word>, Diagnostic> {
    let mut words = Vec::with_capacity(items.len());
    let mut settings = Vec::new();
    for item in items {
        match item {
            Item::Word(w) => words.push(Word {
                letter: w.letter,
                value: interp.eval(&w.value)?,
                offset: grammar::offset_in(interp.source, w.text),
                len: w.text.len(),
            }),
            Item::Assign { param, value, text } => {
                let v = interp.eval(value)?;
                settings.push((interp.param_target(param, text)?, v, *text));
            }
        }
    }
    for (target, v, text) in settings {
        interp.set_param(&target, v, text)?;
    }
    let _ = line;
    Ok(words)
}
