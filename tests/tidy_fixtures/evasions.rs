// A file that pretends to live at `src/ik/evasions.rs` (layer `ik`) and names higher layers
// in every way Rust allows. `tests/tidy.rs` must flag each line marked EVASION, and no other.
use crate::lang::ast::File; // EVASION plain use
use crate::{fk::world, lang::Diagnostic}; // EVASION grouped use
use crate::{
    math,
    repl::{ReplState, // EVASION nested group over lines
    },
};
use super::super::repl; // EVASION super::super out of the crate root
use super::goal::IkGoal; // a sibling in the same layer: allowed
use self::inner::Thing; // an inline module: allowed
use crate as k; // EVASION aliasing the crate root

fn inline_paths() {
    let d = crate::lang::Diagnostic::default(); // EVASION inline path in an expression
    let s = "crate::lang::in_a_string"; // strings are not paths
    // crate::lang::in_a_comment is not a path either
    let c = '{'; // a brace in a char literal keeps the block count right
    let r = r#"crate::script::raw"#; // nor raw strings
    crate :: export :: write(); // EVASION spaced separators
}

mod inner {
    use super::super::super::cli::run; // EVASION super from an inline module
    pub struct Thing;
}

#[derive(miette::Diagnostic)] // EVASION a forbidden crate in a core layer
struct E;
use rhai; // EVASION the forbidden crate itself
