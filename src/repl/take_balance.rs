//! `:balance over POINT, .. [tolerance T] during T0..T1 [blend T]`: balance along time in the
//! current animation (the take `:anim` chose and `:key` records into). The text after the
//! colon is the language's own `balance over .. during` statement: it is read inside the
//! take's `animation` item by the language's parser, checker and evaluator (so every rule of
//! `src/lang/check/balance.rs` applies, with its diagnostics shown against the typed line),
//! kept with the take, and written by `:save` and re-baked with it on every `:key`. The
//! answer is how the balance held, the line `kinema run` prints for it. `:balance` lists
//! the take's balances; `:balance clear` removes them.

use super::args::split_word;
use super::diag::{ReplError, did_you_mean, span};
use super::state::{CmdLine, CmdResult, Fail, ReplState};
use crate::model::BakedAnimation;

/// What `:balance` help shows when nothing more specific applies.
const EXAMPLE: &str = "e.g. `:balance over l_sole, r_sole tolerance 1mm during 0s..2s blend 0.2s`";

/// The first word of the statement `:balance` takes (the language's `balance over ..`).
const OVER: &str = "over";

/// `:balance clear` removes the take's balances.
const CLEAR: &str = "clear";

/// How each balance of `baked` held, one line each (empty without a balance).
pub(super) fn held_lines(baked: &BakedAnimation) -> Vec<String> {
    baked
        .balance
        .iter()
        .map(|b| crate::report::balance_held_line(&b.held))
        .collect()
}

/// The usage error of `:balance` followed by anything but `over ..` (`word`, at `at`).
fn not_over(word: &str, args: &str, at: usize) -> Fail {
    // `clear` with more after it: quote all of it.
    let bad = if word == CLEAR { args.trim() } else { word };
    let hint = did_you_mean(word, [OVER, CLEAR]).map_or_else(String::new, |d| format!("{d} "));
    ReplError::usage(
        format!(
            "`:balance` takes `over POINT, .. during T0..T1`, `clear` or nothing, not \
             `{bad}`"
        ),
        span(at, at + bad.len()),
        Some(format!(
            "{hint}`:balance` alone lists the animation's balances, `:balance clear` \
             removes them; {EXAMPLE}"
        )),
    )
    .into()
}

impl ReplState {
    pub(super) fn balance_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        let name = self.doc.take.clone();
        match args.trim() {
            "" => return Ok(self.balance_list(&name)),
            CLEAR => {
                return self.change(entry, |this| {
                    let Some(take) = this.doc.takes.iter_mut().find(|t| t.name == name) else {
                        return Ok(format!("`{name}` has no balance"));
                    };
                    let n = std::mem::take(&mut take.balance).len();
                    this.bake_takes()?;
                    Ok(format!(
                        "removed {} from `{name}`",
                        crate::plural::count(n, "balance")
                    ))
                });
            }
            _ => {}
        }
        // Anything but `over ..` would reach the language's parser as `balance WORD`, whose
        // syntax error says nothing of `:balance`.
        let (word, lead, _) = split_word(args);
        if word != OVER {
            return Err(not_over(word, args, args_at + lead));
        }
        let Some(take) = self
            .doc
            .takes
            .iter()
            .find(|t| t.name == name && !t.keys.is_empty())
        else {
            return Err(ReplError::usage(
                format!("animation `{name}` has no keys to balance"),
                cmd,
                Some(format!(
                    "record keys first (`:key 0s`, ...); `:anim NAME` chooses the animation. {EXAMPLE}"
                )),
            )
            .into());
        };
        let Some(skeleton) = self.doc.model.skeleton_named(&take.skeleton) else {
            return Err(ReplError::NoSkeleton { span: cmd }.into());
        };
        // The statement is the entry from `balance` on (after the colon), so the
        // language's spans (`balance`, the points, the range) land on the typed line.
        let at = cmd.offset() + 1;
        let stmt = &entry[at..];
        let (head, tail) =
            super::save::animation_parts(&take.name, skeleton, take.fps, &take.keys, &take.balance)
                .map_err(|e| Fail::Rendered(format!("error: {e}\n")))?;
        let (_, warnings) =
            self.eval_embedded((&head, &tail), None, entry, (stmt, at), &*self.memo)?;
        let stmt = stmt.trim().to_string();
        self.change(entry, |this| {
            let Some(take) = this.doc.takes.iter_mut().find(|t| t.name == name) else {
                return Err(ReplError::NoSkeleton { span: cmd }.into());
            };
            take.balance.push(stmt.clone());
            this.bake_takes()?;
            let mut out = vec![format!("`{name}` now has `{stmt}`")];
            if let Some(baked) = this.doc.model.find_animation(&name) {
                out.extend(held_lines(baked).into_iter().map(|l| format!("  {l}")));
            }
            out.extend(warnings.iter().map(|w| w.trim_end().to_string()));
            Ok(out.join("\n"))
        })
    }

    /// `:balance` alone: the current take's balances and how they held.
    fn balance_list(&self, name: &str) -> String {
        let statements = self
            .doc
            .takes
            .iter()
            .find(|t| t.name == name)
            .map_or(&[][..], |t| t.balance.as_slice());
        if statements.is_empty() {
            return format!("`{name}` has no balance; {EXAMPLE}");
        }
        let mut out = format!("balances of `{name}`:\n");
        for s in statements {
            out.push_str(&format!("  {s}\n"));
        }
        if let Some(baked) = self.doc.model.find_animation(name) {
            for l in held_lines(baked) {
                out.push_str(&format!("  {l}\n"));
            }
        }
        out
    }
}
