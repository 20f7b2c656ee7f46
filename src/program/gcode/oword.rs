//! O-word control flow (LinuxCNC semantics): `sub`/`endsub`/`call` with arguments, `return`,
//! `while`/`endwhile`, `do`/`while`, `repeat`/`endrepeat`, `if`/`elseif`/`else`/`endif`,
//! `break`, `continue`. Structures are matched by their O-name, as LinuxCNC does.
//!
//! Each O-line maps to the next line to run. Forward searches for a matching line (the end of
//! a loop, the next branch, a subroutine defined later) are cached per (line, target kinds), so
//! a loop costs O(1) per iteration after its first and interpreting is linear in the executed
//! blocks. An iteration is one run of a loop's body, counted as it starts, the same way for
//! `while`, `do` and `repeat`. A loop that runs more than `max_loop_iterations` times, loops
//! that run more than that many in all (nested or one after another: 10⁴ × 10⁴ is no endless
//! loop but as good as one), and a call deeper than [`MAX_CALL_DEPTH`], are errors located at
//! the loop's O-word.

use super::interp::Interp;
use super::lines::Lines;
use super::params::MAX_CALL_DEPTH;
use super::syntax::{OKind, OName, OWord};
use crate::diag::Diagnostic;
use std::collections::HashMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LoopKind {
    While,
    Do,
    Repeat,
}

#[derive(Debug, Clone)]
enum Frame {
    Loop {
        name: OName,
        kind: LoopKind,
        /// Line index of the `while`, `do` or `repeat`.
        start: usize,
        iterations: u64,
        /// Repeat: iterations left.
        remaining: i64,
    },
    Call {
        return_to: usize,
    },
}

#[derive(Default)]
pub(super) struct Flow {
    frames: Vec<Frame>,
    subs: HashMap<OName, usize>,
    /// Subroutines found by searching ahead from a call (their definition must not be run
    /// into later: LinuxCNC's "found in illegal location").
    searched: std::collections::HashSet<OName>,
    found: HashMap<(usize, u16), Option<usize>>,
    /// Iterations of all loops so far: nested loops are bounded together, not only each.
    total_iterations: u64,
}

type Next = Result<usize, Diagnostic>;

fn mask(kinds: &[OKind]) -> u16 {
    kinds.iter().fold(0, |m, k| m | (1 << *k as u16))
}

impl Flow {
    /// The first line after `from` with O-name `name` and one of `kinds`.
    fn find(
        &mut self,
        lines: &mut Lines,
        from: usize,
        name: &OName,
        kinds: &[OKind],
    ) -> Result<Option<usize>, Diagnostic> {
        let key = (from, mask(kinds));
        if let Some(hit) = self.found.get(&key) {
            return Ok(*hit);
        }
        let mut hit = None;
        for i in from + 1..lines.len() {
            if let Some((n, k)) = lines.o_word(i)?
                && &n == name
                && kinds.contains(&k)
            {
                hit = Some(i);
                break;
            }
        }
        self.found.insert(key, hit);
        Ok(hit)
    }

    fn require(
        &mut self,
        lines: &mut Lines,
        from: usize,
        o: &OWord,
        kinds: &[OKind],
        interp: &Interp,
    ) -> Next {
        self.find(lines, from, &o.name, kinds)?.ok_or_else(|| {
            let want: Vec<&str> = kinds.iter().map(|k| k.keyword()).collect();
            interp.error_at(
                o.text,
                format!(
                    "{} {} without a matching {} {}",
                    o.name,
                    o.kind.keyword(),
                    o.name,
                    want.join(" or ")
                ),
                "unclosed O-word structure",
            )
        })
    }

    fn condition(&self, o: &OWord, interp: &Interp) -> Result<f64, Diagnostic> {
        match o.args.as_slice() {
            [c] => interp.eval(c),
            _ => Err(interp.error_at(
                o.text,
                format!("{} {} needs one `[expression]`", o.name, o.kind.keyword()),
                "expected `[…]` after the keyword",
            )),
        }
    }

    /// Counts one run of the innermost loop's body (every loop kind counts here, as its body
    /// starts): more than the cap in this loop, or in all loops of the program, is an error.
    fn count_iteration(&mut self, lines: &mut Lines, interp: &Interp) -> Result<(), Diagnostic> {
        let cap = interp.opts.max_loop_iterations;
        self.total_iterations += 1;
        let around: u64 = self.frames[..self.frames.len().saturating_sub(1)]
            .iter()
            .map(|f| match f {
                Frame::Loop { iterations, .. } => *iterations,
                Frame::Call { .. } => 0,
            })
            .sum();
        let total = self.total_iterations;
        if let Some(Frame::Loop {
            iterations, start, ..
        }) = self.frames.last_mut()
        {
            *iterations += 1;
            let message = if *iterations > cap {
                format!("loop ran more than {cap} iterations (an endless loop?)")
            } else if total > cap {
                format!(
                    "the program's loops ran more than {cap} iterations in all (the cap bounds \
                     all loops together): {} in this run of this loop, {around} in loops around \
                     it, {} in loops that ran before",
                    *iterations,
                    total - *iterations - around
                )
            } else {
                return Ok(());
            };
            let line = lines.get(*start)?;
            let text = match &line.body {
                super::syntax::LineBody::OWord(o) => o.text,
                _ => "",
            };
            return Err(interp.error_at(text, message, "this loop"));
        }
        Ok(())
    }

    /// Index of the innermost loop frame named `name` inside the current call.
    fn loop_frame(&self, name: &OName) -> Option<usize> {
        for (i, f) in self.frames.iter().enumerate().rev() {
            match f {
                Frame::Call { .. } => return None,
                Frame::Loop { name: n, .. } if n == name => return Some(i),
                Frame::Loop { .. } => {}
            }
        }
        None
    }

    fn loop_end(&mut self, lines: &mut Lines, i: usize, o: &OWord, interp: &Interp) -> Next {
        let Frame::Loop { kind, start, .. } = self.frames[i].clone() else {
            unreachable!("loop_frame returns loops")
        };
        let closer = match kind {
            LoopKind::While => OKind::EndWhile,
            LoopKind::Do => OKind::While,
            LoopKind::Repeat => OKind::EndRepeat,
        };
        self.require(lines, start, o, &[closer], interp)
    }

    /// Runs the O-line at `pc`; returns the next line to run.
    pub(super) fn step(
        &mut self,
        o: &OWord,
        pc: usize,
        lines: &mut Lines,
        interp: &mut Interp,
    ) -> Next {
        use OKind::*;
        match o.kind {
            Sub => {
                if self.searched.contains(&o.name) {
                    return Err(interp.error_at(
                        o.text,
                        format!(
                            "{} sub reached after it was called ahead of its definition \
                             (LinuxCNC: \"found in illegal location\"); define subroutines \
                             before their calls or after M2",
                            o.name
                        ),
                        "definition reached by the program flow",
                    ));
                }
                self.subs.insert(o.name.clone(), pc);
                Ok(self.require(lines, pc, o, &[EndSub], interp)? + 1)
            }
            Call => self.call(o, pc, lines, interp),
            EndSub | Return => self.leave(o, interp),
            Do => {
                self.frames.push(Frame::Loop {
                    name: o.name.clone(),
                    kind: LoopKind::Do,
                    start: pc,
                    iterations: 0,
                    remaining: 0,
                });
                self.count_iteration(lines, interp)?;
                Ok(pc + 1)
            }
            While => self.while_line(o, pc, lines, interp),
            EndWhile => match self.frames.last() {
                Some(Frame::Loop {
                    name,
                    kind: LoopKind::While,
                    start,
                    ..
                }) if name == &o.name => Ok(*start),
                _ => Err(interp.error_at(
                    o.text,
                    format!("{} endwhile without a while", o.name),
                    "no loop",
                )),
            },
            Repeat => {
                let n = self.condition(o, interp)?.round();
                if n < 1.0 {
                    return Ok(self.require(lines, pc, o, &[EndRepeat], interp)? + 1);
                }
                self.frames.push(Frame::Loop {
                    name: o.name.clone(),
                    kind: LoopKind::Repeat,
                    start: pc,
                    iterations: 0,
                    remaining: n.min(i64::MAX as f64) as i64,
                });
                self.count_iteration(lines, interp)?;
                Ok(pc + 1)
            }
            EndRepeat => {
                let Some(Frame::Loop {
                    name,
                    kind: LoopKind::Repeat,
                    start,
                    remaining,
                    ..
                }) = self.frames.last_mut()
                else {
                    return Err(interp.error_at(
                        o.text,
                        format!("{} endrepeat without a repeat", o.name),
                        "no loop",
                    ));
                };
                if name != &o.name {
                    return Err(interp.error_at(
                        o.text,
                        format!("{} endrepeat without a repeat", o.name),
                        "no loop",
                    ));
                }
                *remaining -= 1;
                let (start, left) = (*start, *remaining);
                if left > 0 {
                    self.count_iteration(lines, interp)?;
                    Ok(start + 1)
                } else {
                    self.frames.pop();
                    Ok(pc + 1)
                }
            }
            If => self.branch(o, pc, lines, interp),
            ElseIf | Else => Ok(self.require(lines, pc, o, &[EndIf], interp)? + 1),
            EndIf => Ok(pc + 1),
            Break | Continue => {
                let Some(i) = self.loop_frame(&o.name) else {
                    return Err(interp.error_at(
                        o.text,
                        format!(
                            "{} {} outside a loop named {}",
                            o.name,
                            o.kind.keyword(),
                            o.name
                        ),
                        "no enclosing loop",
                    ));
                };
                let end = self.loop_end(lines, i, o, interp)?;
                self.frames.truncate(i + 1);
                if o.kind == Break {
                    self.frames.pop();
                    return Ok(end + 1);
                }
                match &self.frames[i] {
                    Frame::Loop {
                        kind: LoopKind::While,
                        start,
                        ..
                    } => Ok(*start),
                    _ => Ok(end),
                }
            }
        }
    }

    fn while_line(&mut self, o: &OWord, pc: usize, lines: &mut Lines, interp: &mut Interp) -> Next {
        let cond = self.condition(o, interp)? != 0.0;
        match self.frames.last() {
            Some(Frame::Loop {
                name,
                kind: LoopKind::Do,
                start,
                ..
            }) if name == &o.name => {
                let start = *start;
                if cond {
                    self.count_iteration(lines, interp)?;
                    Ok(start + 1)
                } else {
                    self.frames.pop();
                    Ok(pc + 1)
                }
            }
            top => {
                let again = matches!(top, Some(Frame::Loop { kind: LoopKind::While, start, .. }) if *start == pc);
                if !again {
                    self.frames.push(Frame::Loop {
                        name: o.name.clone(),
                        kind: LoopKind::While,
                        start: pc,
                        iterations: 0,
                        remaining: 0,
                    });
                }
                if cond {
                    self.count_iteration(lines, interp)?;
                    Ok(pc + 1)
                } else {
                    let end = self.require(lines, pc, o, &[OKind::EndWhile], interp)?;
                    self.frames.pop();
                    Ok(end + 1)
                }
            }
        }
    }

    fn branch(&mut self, o: &OWord, pc: usize, lines: &mut Lines, interp: &mut Interp) -> Next {
        use OKind::*;
        if self.condition(o, interp)? != 0.0 {
            return Ok(pc + 1);
        }
        let mut at = pc;
        loop {
            let next = self.require(lines, at, o, &[ElseIf, Else, EndIf], interp)?;
            let line = lines.get(next)?;
            let super::syntax::LineBody::OWord(branch) = &line.body else {
                unreachable!("find returns O-lines")
            };
            match branch.kind {
                ElseIf if self.condition(branch, interp)? == 0.0 => at = next,
                _ => return Ok(next + 1),
            }
        }
    }

    fn call(&mut self, o: &OWord, pc: usize, lines: &mut Lines, interp: &mut Interp) -> Next {
        let def = match self.subs.get(&o.name) {
            Some(&d) => d,
            None => {
                let found = match self.find(lines, pc, &o.name, &[OKind::Sub])? {
                    Some(d) => Some(d),
                    None => self.find_from_start(lines, &o.name)?,
                };
                let Some(d) = found else {
                    return Err(interp.error_at(
                        o.text,
                        format!("call of unknown subroutine {}", o.name),
                        "no `sub` with this name in the program",
                    ));
                };
                self.subs.insert(o.name.clone(), d);
                self.searched.insert(o.name.clone());
                d
            }
        };
        if interp.params.call_level() >= MAX_CALL_DEPTH {
            return Err(interp.error_at(
                o.text,
                format!("subroutine calls nested more than {MAX_CALL_DEPTH} deep (LinuxCNC's limit): endless recursion?"),
                "this call",
            ));
        }
        let args = o
            .args
            .iter()
            .map(|a| interp.eval(a))
            .collect::<Result<Vec<f64>, _>>()?;
        self.frames.push(Frame::Call { return_to: pc + 1 });
        interp.params.push_call(&args);
        interp.params.set_named("_value_returned", 0.0);
        Ok(def + 1)
    }

    fn find_from_start(
        &mut self,
        lines: &mut Lines,
        name: &OName,
    ) -> Result<Option<usize>, Diagnostic> {
        if lines.len() == 0 {
            return Ok(None);
        }
        if let Some((n, OKind::Sub)) = lines.o_word(0)?
            && &n == name
        {
            return Ok(Some(0));
        }
        self.find(lines, 0, name, &[OKind::Sub])
    }

    fn leave(&mut self, o: &OWord, interp: &mut Interp) -> Next {
        let value = match o.args.first() {
            Some(v) => Some(interp.eval(v)?),
            None => None,
        };
        while let Some(f) = self.frames.pop() {
            if let Frame::Call { return_to } = f {
                interp.params.pop_call();
                interp.params.set_named("_value", value.unwrap_or(0.0));
                interp
                    .params
                    .set_named("_value_returned", f64::from(u8::from(value.is_some())));
                return Ok(return_to);
            }
        }
        Err(interp.error_at(
            o.text,
            format!("{} {} outside a subroutine call", o.name, o.kind.keyword()),
            "not in a subroutine",
        ))
    }
}
