//! RS274/NGC G-code (LinuxCNC semantics) → toolpath.
//!
//! Stages, one file each: `number` and `grammar` (nom rules of `grammars/gcode.ebnf` →
//! `syntax` lines), `modal` (a line's words checked as a block against the modal groups in
//! `codes`; `unsupported` names features that are not implemented), `interp` (modal state
//! machine → [`crate::path::ToolpathBuilder`]), with the geometry in `arc` and `bezier`.
//!
//! Program structure: a first `%` line (before any word) opens the program and the next `%`
//! closes it; a `%` after words ends it. Lines starting with `/` (block delete) run, as in
//! LinuxCNC with its block-delete switch off (its default), with one warning. M2 / M30 end the program: later lines are not
//! read. Limits: no parameters, expressions, subroutines, canned cycles, offsets (see the
//! grammar's header for the full list).

pub(crate) mod arc;
pub(crate) mod bezier;
pub(crate) mod codes;
pub(crate) mod grammar;
pub(crate) mod interp;
pub(crate) mod modal;
mod motion;
pub(crate) mod number;
pub(crate) mod syntax;
pub(crate) mod unsupported;

use crate::diag::Diagnostic;
use crate::program::{ParseOptions, ParsedProgram, ProgramKind};
use syntax::LineBody;

/// Parses a G-code program into its toolpath. `name` labels diagnostics (`<stdin>` for stdin).
pub fn parse(
    name: &str,
    source: &str,
    options: &ParseOptions,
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
    let mut before_content = true;
    for line in grammar::program(name, source) {
        let line = line?;
        for &(c, offset) in &line.controls {
            if c != '\u{feff}' {
                interp.control_character(c, offset);
            }
        }
        if line.body == LineBody::Percent {
            if before_content {
                before_content = false;
                continue;
            }
            break;
        }
        if line.words().is_empty() {
            continue;
        }
        before_content = false;
        if line.block_delete {
            interp.block_delete(&line);
        }
        let block = modal::block(name, source, &line)?;
        interp.execute(&block)?;
        if interp.ended {
            break;
        }
    }
    let (toolpath, warnings, blocks) = interp.finish();
    Ok(ParsedProgram {
        toolpath,
        warnings,
        blocks,
        kind: ProgramKind::GCode,
    })
}
