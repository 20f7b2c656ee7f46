//! The program's lines, parsed on first use and kept when the program has O-words (loops and
//! subroutines run lines again; each is parsed once). Without O-words every line runs at most
//! once, in order, and its parse is not kept: a 10⁶-line program held ~640 bytes a line of
//! parsed lines it never read again. Lines after the end of the program are never parsed.

use super::grammar::{read_line, source_lines};
use super::syntax::{Line, LineBody, OKind, OName};
use crate::diag::Diagnostic;
use std::rc::Rc;

pub(super) struct Lines<'s> {
    name: &'s str,
    source: &'s str,
    texts: Vec<&'s str>,
    /// Empty when no line can start with an O-word (nothing runs twice).
    parsed: Vec<Option<Rc<Line<'s>>>>,
}

impl<'s> Lines<'s> {
    pub(super) fn new(name: &'s str, source: &'s str) -> Self {
        let texts: Vec<&str> = source_lines(source).map(|(_, t)| t).collect();
        let control_flow = texts.iter().any(|t| may_start_with_o(t));
        let parsed = if control_flow {
            vec![None; texts.len()]
        } else {
            Vec::new()
        };
        Lines {
            name,
            source,
            texts,
            parsed,
        }
    }

    pub(super) fn len(&self) -> usize {
        self.texts.len()
    }

    /// Line `index` (0-based), parsed.
    pub(super) fn get(&mut self, index: usize) -> Result<Rc<Line<'s>>, Diagnostic> {
        if let Some(Some(line)) = self.parsed.get(index) {
            return Ok(Rc::clone(line));
        }
        let line = Rc::new(read_line(
            self.name,
            self.source,
            index + 1,
            self.texts[index],
        )?);
        if let Some(slot) = self.parsed.get_mut(index) {
            *slot = Some(Rc::clone(&line));
        }
        Ok(line)
    }

    /// The O-word of line `index`, if it has one. Lines that cannot start with an O-word are
    /// not parsed (skipped branches and subroutine bodies are only searched, not read).
    pub(super) fn o_word(&mut self, index: usize) -> Result<Option<(OName, OKind)>, Diagnostic> {
        if !may_start_with_o(self.texts[index]) {
            return Ok(None);
        }
        let line = self.get(index)?;
        Ok(match &line.body {
            LineBody::OWord(o) => Some((o.name.clone(), o.kind)),
            _ => None,
        })
    }
}

/// `[/] [N…] O…` at the start of the text (blanks allowed).
fn may_start_with_o(text: &str) -> bool {
    let t = text.trim_start_matches([' ', '\t']);
    let t = t
        .strip_prefix('/')
        .unwrap_or(t)
        .trim_start_matches([' ', '\t']);
    let t = match t.strip_prefix(['N', 'n']) {
        Some(r) => r.trim_start_matches(|c: char| c.is_ascii_digit() || " \t.".contains(c)),
        None => t,
    };
    t.starts_with(['O', 'o'])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_o_words_only_where_they_can_be() {
        let src = "G1 X1\nN10 o100 sub\n/ O<a> endsub\n(o1 while)";
        let mut lines = Lines::new("t", src);
        assert_eq!(lines.o_word(0).unwrap(), None);
        assert_eq!(
            lines.o_word(1).unwrap(),
            Some((OName::Number(100), OKind::Sub))
        );
        assert_eq!(
            lines.o_word(2).unwrap(),
            Some((OName::Named("a".into()), OKind::EndSub))
        );
        assert_eq!(lines.o_word(3).unwrap(), None);
    }
}
