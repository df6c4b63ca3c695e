//! `:ik` and `:compare`.
//!
//! INTERIM (until `src/ik` lands on main): both report that IK is not in this build.

use super::diag::ReplError;
use super::state::{CmdResult, ReplState};

impl ReplState {
    pub(super) fn ik_cmd(&mut self, entry: &str, args: &str, args_at: usize, cmd: miette::SourceSpan) -> CmdResult {
        let _ = (entry, args, args_at);
        Err(ReplError::Failed { message: "IK is not in this build yet".into(), span: cmd, label: "here".into() }.into())
    }

    pub(super) fn compare_cmd(&mut self, entry: &str, args: &str, args_at: usize, cmd: miette::SourceSpan) -> CmdResult {
        self.ik_cmd(entry, args, args_at, cmd)
    }

    pub(super) fn export_cmd(&mut self, args: &str, args_at: usize, cmd: miette::SourceSpan) -> CmdResult {
        let _ = (args, args_at);
        Err(ReplError::Failed { message: "export is not in this build yet".into(), span: cmd, label: "here".into() }.into())
    }
}
