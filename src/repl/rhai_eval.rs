//! `:rhai EXPR`: a sandboxed Rhai expression with the session in scope.
//!
//! Scope: `q` (array of the current pose's generalized coordinates, see `:coords`) and
//! `joints` (array of the current skeleton's joint names). Limits: 100,000 operations,
//! expression depth 64, strings of 64 KiB, arrays of 100,000 items, no modules.

use super::diag::{ReplError, span};
use super::state::{CmdResult, ReplState};

fn engine() -> rhai::Engine {
    let mut e = rhai::Engine::new();
    e.set_max_operations(100_000);
    e.set_max_expr_depths(64, 32);
    e.set_max_string_size(64 * 1024);
    e.set_max_array_size(100_000);
    e.set_max_map_size(10_000);
    e.set_max_modules(0);
    e.set_max_call_levels(32);
    e
}

impl ReplState {
    pub(super) fn rhai_cmd(&mut self, args: &str, args_at: usize) -> CmdResult {
        let lead = args.len() - args.trim_start().len();
        let expr = args.trim();
        if expr.is_empty() {
            return Err(ReplError::usage(
                "`:rhai` needs an expression".into(),
                span(0, args_at),
                Some("e.g. `:rhai q.len()` or `:rhai joints[1]`".into()),
            )
            .into());
        }
        let mut scope = rhai::Scope::new();
        if let Some((_, skeleton, current)) = self.doc.current() {
            let q: rhai::Array = current
                .pose
                .to_q(skeleton)
                .into_iter()
                .map(rhai::Dynamic::from_float)
                .collect();
            let names: rhai::Array = skeleton
                .joints()
                .iter()
                .map(|j| rhai::Dynamic::from(j.name().to_string()))
                .collect();
            scope.push_constant("q", q);
            scope.push_constant("joints", names);
        }
        match engine().eval_expression_with_scope::<rhai::Dynamic>(&mut scope, expr) {
            Ok(v) => Ok(v.to_string()),
            Err(e) => {
                let pos = e.position();
                let at = pos.position().map_or(0, |c| c.saturating_sub(1));
                let start = args_at + lead + expr.char_indices().nth(at).map_or(0, |(i, _)| i);
                Err(ReplError::Failed {
                    message: format!("rhai: {e}"),
                    span: span(start, (start + 1).min(args_at + lead + expr.len())),
                    label: "here".into(),
                }
                .into())
            }
        }
    }
}
