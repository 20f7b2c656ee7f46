//! Located diagnostics: `file:line:col: error: message`, then the source line and a caret.
//!
//! Library code returns [`Diagnostic`]s (typed, no rendering); the CLI renders them.

use annotate_snippets::{AnnotationKind, Level, Renderer, Snippet};
use std::fmt;

/// A 1-based position in a source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub col: usize,
}

/// An error or warning tied to a place in a named source.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Name of the source (`<stdin>` for standard input).
    pub file: String,
    /// Where the highlighted span starts.
    pub location: Location,
    /// What went wrong, e.g. "two words from modal group 1 on one line".
    pub message: String,
    /// Short label under the caret, e.g. "expected a number after `X`".
    pub label: String,
    /// The whole offending source line (without its line terminator).
    pub source_line: String,
    /// Width of the highlighted span in characters (at least 1).
    pub span_chars: usize,
}

impl Diagnostic {
    /// Builds a diagnostic from a byte offset into `source`.
    pub fn at_offset(
        file: &str,
        source: &str,
        offset: usize,
        span_bytes: usize,
        message: impl Into<String>,
        label: impl Into<String>,
    ) -> Self {
        let offset = floor_char_boundary(source, offset.min(source.len()));
        let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[offset..]
            .find('\n')
            .map_or(source.len(), |i| offset + i);
        let line = source[..line_start].matches('\n').count() + 1;
        let col = source[line_start..offset].chars().count() + 1;
        let source_line = source[line_start..line_end]
            .trim_end_matches('\r')
            .to_string();
        let span_end = floor_char_boundary(source, (offset + span_bytes).min(line_end));
        let span_chars = source[offset..span_end].chars().count().max(1);
        Diagnostic {
            file: file.to_string(),
            location: Location { line, col },
            message: message.into(),
            label: label.into(),
            source_line,
            span_chars,
        }
    }

    /// Renders as `file:line:col: <severity>: message` followed by the annotated source line.
    pub fn render(&self, severity: Severity) -> String {
        let Location { line, col } = self.location;
        let header = format!(
            "{}:{}:{}: {}: {}",
            self.file,
            line,
            col,
            severity.word(),
            self.message
        );
        let start = char_to_byte(&self.source_line, col - 1);
        let end = char_to_byte(&self.source_line, col - 1 + self.span_chars);
        // An annotation on an empty line still needs a span; point just past the end.
        let span = if start == end && start == self.source_line.len() {
            start..start
        } else {
            start
                ..end
                    .max(start + 1)
                    .min(self.source_line.len().max(start + 1))
        };
        let padded;
        let text = if span.end > self.source_line.len() {
            padded = format!("{} ", self.source_line);
            padded.as_str()
        } else {
            self.source_line.as_str()
        };
        let report = &[severity.level().primary_title("").element(
            Snippet::source(text)
                .line_start(line)
                .annotation(AnnotationKind::Primary.span(span).label(&self.label)),
        )];
        let snippet = Renderer::plain().render(report);
        // The snippet renderer prints its own (empty) title line first; keep only the snippet.
        let body: Vec<&str> = snippet.lines().skip(1).collect();
        format!("{header}\n{}", body.join("\n"))
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.render(Severity::Error))
    }
}

impl std::error::Error for Diagnostic {}

/// How a diagnostic is rendered: `error:` or `warning:`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The job cannot go on.
    Error,
    /// The job goes on; something was ignored or changed.
    Warning,
}

impl Severity {
    fn word(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
    fn level(self) -> Level<'static> {
        match self {
            Severity::Error => Level::ERROR,
            Severity::Warning => Level::WARNING,
        }
    }
}

fn char_to_byte(s: &str, chars: usize) -> usize {
    s.char_indices().nth(chars).map_or(s.len(), |(i, _)| i)
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_line_and_column() {
        let src = "G0 X1\r\nG1 X2 X3\n";
        let off = src.find("X3").unwrap();
        let d = Diagnostic::at_offset("a.ngc", src, off, 2, "letter `X` repeated", "second `X`");
        assert_eq!(d.location, Location { line: 2, col: 7 });
        assert_eq!(d.source_line, "G1 X2 X3");
        let text = d.render(Severity::Error);
        assert!(
            text.starts_with("a.ngc:2:7: error: letter `X` repeated\n"),
            "{text}"
        );
        assert!(text.contains("G1 X2 X3"), "{text}");
        assert!(text.contains("^^ second `X`"), "{text}");
    }

    #[test]
    fn end_of_input_points_past_last_character() {
        let src = "G1 X";
        let d = Diagnostic::at_offset("-", src, src.len(), 0, "number expected", "here");
        assert_eq!(d.location, Location { line: 1, col: 5 });
        let text = d.render(Severity::Error);
        assert!(text.contains("^ here"), "{text}");
    }
}
