//! The table of `:commands`: name, argument syntax and one line of help each. `:help`, the
//! completer and the hinter all read this one table.

/// One REPL command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommandInfo {
    /// The command with its colon, e.g. `":ik"`.
    pub name: &'static str,
    /// Argument syntax after the name (empty when it takes none).
    pub args: &'static str,
    /// One line of help.
    pub help: &'static str,
}

/// Every command, in the order `:help` lists them.
pub const COMMANDS: &[CommandInfo] = &[
    CommandInfo {
        name: ":help",
        args: "",
        help: "list the commands",
    },
    CommandInfo {
        name: ":load",
        args: "FILE",
        help: "evaluate a .kin script and make it the session",
    },
    CommandInfo {
        name: ":reload",
        args: "",
        help: "load the last script again (keeps the statements typed since)",
    },
    CommandInfo {
        name: ":joints",
        args: "",
        help: "the joint tree of the current skeleton: types, DOF, limits",
    },
    CommandInfo {
        name: ":q",
        args: "",
        help: "the generalized coordinates q: layout and current values",
    },
    CommandInfo {
        name: ":set",
        args: "JOINT = VALUE",
        help: "set one joint, checked as in a pose block (`elbow = -45deg`)",
    },
    CommandInfo {
        name: ":pose",
        args: "NAME",
        help: "make a named pose (or `rest`) the current pose",
    },
    CommandInfo {
        name: ":fk",
        args: "[JOINT]",
        help: "world positions and rotations (w, x, y, z) of all joints or one",
    },
    CommandInfo {
        name: ":ik",
        args: "EFFECTOR -> (x, y, z) [using METHOD(k: v, ..)]",
        help: "solve IK, apply the result, print the solver report",
    },
    CommandInfo {
        name: ":compare",
        args: "EFFECTOR -> (x, y, z)",
        help: "every IK method on the same goal: converged, iterations, error, time",
    },
    CommandInfo {
        name: ":anim",
        args: "[NAME]",
        help: "choose the animation that :key records into (default `take`)",
    },
    CommandInfo {
        name: ":key",
        args: "TIME",
        help: "record the current pose as a keyframe of the current animation",
    },
    CommandInfo {
        name: ":undo",
        args: "",
        help: "undo the last change to the session",
    },
    CommandInfo {
        name: ":redo",
        args: "",
        help: "redo the last undone change",
    },
    CommandInfo {
        name: ":save",
        args: "FILE",
        help: "write the session as a formatted .kin script that reproduces it",
    },
    CommandInfo {
        name: ":export",
        args: "FILE",
        help: "export the session's model (.gltf, .glb or .bvh)",
    },
    CommandInfo {
        name: ":show",
        args: "[FILE]",
        help: "draw the current pose as SVG (front, side, top views)",
    },
    CommandInfo {
        name: ":rhai",
        args: "EXPR",
        help: "evaluate a Rhai expression (joint values in scope as `q`)",
    },
    CommandInfo {
        name: ":quit",
        args: "",
        help: "leave the session (Ctrl-D does the same)",
    },
];

/// The command called `name` (with its colon).
#[must_use]
pub fn find(name: &str) -> Option<&'static CommandInfo> {
    COMMANDS.iter().find(|c| c.name == name)
}

/// The `:help` text: one line per command, arguments aligned.
#[must_use]
pub fn help_text() -> String {
    let width = COMMANDS
        .iter()
        .map(|c| c.name.len() + 1 + c.args.len())
        .max()
        .unwrap_or(0);
    let mut out = String::from("commands (anything else is a Kinema statement):\n");
    for c in COMMANDS {
        let usage = if c.args.is_empty() {
            c.name.to_string()
        } else {
            format!("{} {}", c.name, c.args)
        };
        out.push_str(&format!("  {usage:<width$}  {}\n", c.help));
    }
    out.push_str("keys: Tab completes, Ctrl-C cancels the line, Ctrl-D leaves; an open `{` continues on the next line\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_command_has_one_help_line() {
        let text = help_text();
        for c in COMMANDS {
            assert_eq!(
                text.lines()
                    .filter(|l| l.trim_start().starts_with(&format!("{} ", c.name))
                        || l.trim() == c.name)
                    .count(),
                1,
                "{}",
                c.name
            );
            assert!(!c.help.contains('\n'));
        }
        assert!(find(":ik").is_some() && find(":nope").is_none());
    }
}
