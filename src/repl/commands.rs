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
    /// Other names that run the same command (`:q` for `:quit`).
    pub aliases: &'static [&'static str],
    /// An example line, shown by `:help NAME`.
    pub example: &'static str,
}

/// Every command, in the order `:help` lists them.
pub const COMMANDS: &[CommandInfo] = &[
    CommandInfo {
        name: ":help",
        args: "[COMMAND]",
        help: "list the commands, or show one with an example",
        aliases: &[":h", ":?"],
        example: ":help ik",
    },
    CommandInfo {
        name: ":load",
        args: "FILE",
        help: "evaluate a .kin script and make it the session",
        aliases: &[],
        example: ":load scripts/arm.kin",
    },
    CommandInfo {
        name: ":reload",
        args: "",
        help: "load the last script again (keeps the statements typed since)",
        aliases: &[],
        example: ":reload",
    },
    CommandInfo {
        name: ":joints",
        args: "",
        help: "the joint tree of the current skeleton: types, DOF, limits",
        aliases: &[],
        example: ":joints",
    },
    CommandInfo {
        name: ":coords",
        args: "",
        help: "the generalized coordinates q: layout and current values",
        aliases: &[],
        example: ":coords",
    },
    CommandInfo {
        name: ":set",
        args: "JOINT = VALUE",
        help: "set one joint, checked as in a pose block (`elbow = -45deg`)",
        aliases: &[],
        example: ":set elbow = -45deg",
    },
    CommandInfo {
        name: ":pose",
        args: "NAME",
        help: "make a named pose (or `rest`) the current pose",
        aliases: &[],
        example: ":pose reach",
    },
    CommandInfo {
        name: ":fk",
        args: "[JOINT]",
        help: "world positions and rotations (w, x, y, z) of all joints or one",
        aliases: &[],
        example: ":fk hand",
    },
    CommandInfo {
        name: ":ik",
        args: "EFFECTOR -> (x, y, z) [OPTIONS]",
        help: "solve IK as `ik` in a `solve` block does (using, chain, orient, weight, tolerance, priority), apply it; several goals separated by `;` (`; ik B -> ..`, `; balance over A, B`)",
        aliases: &[],
        example: ":ik hand -> (0.3, 1.2, 0.3) using dls(damping: 0.1) chain shoulder",
    },
    CommandInfo {
        name: ":compare",
        args: "EFFECTOR -> (x, y, z) [OPTIONS]",
        help: "every IK method on the same goal: converged, iterations, error, time",
        aliases: &[],
        example: ":compare hand -> (0.3, 1.2, 0.3)",
    },
    CommandInfo {
        name: ":com",
        args: "[POINT, ...]",
        help: "the centre of mass (from the script's `mass`), and its distance to the support polygon of the points",
        aliases: &[],
        example: ":com l_sole, r_sole, l_toe_tip, r_toe_tip",
    },
    CommandInfo {
        name: ":anim",
        args: "[NAME]",
        help: "choose the animation that :key records into (default `take`)",
        aliases: &[],
        example: ":anim wave",
    },
    CommandInfo {
        name: ":key",
        args: "TIME",
        help: "record the current pose as a keyframe of the current animation",
        aliases: &[],
        example: ":key 0.5s",
    },
    CommandInfo {
        name: ":balance",
        args: "[over POINT, ... [tolerance T] during T0..T1 [blend T] | clear]",
        help: "keep the centre of mass over the points' support polygon along time in the current animation (`balance over .. during` of an `animation`), and say how it held; alone: list them",
        aliases: &[],
        example: ":balance over l_sole, r_sole, l_toe_tip, r_toe_tip during 0s..1s",
    },
    CommandInfo {
        name: ":undo",
        args: "",
        help: "undo the last change to the session",
        aliases: &[],
        example: ":undo",
    },
    CommandInfo {
        name: ":redo",
        args: "",
        help: "redo the last undone change",
        aliases: &[],
        example: ":redo",
    },
    CommandInfo {
        name: ":save",
        args: "FILE",
        help: "write the session as a formatted .kin script that reproduces it",
        aliases: &[],
        example: ":save session.kin",
    },
    CommandInfo {
        name: ":export",
        args: "FILE [--anim A] [--pose P] [--bake FPS]",
        help: "write the session's model as .glb, .gltf (+ .bin) or .bvh, as `kinema run -o` does",
        aliases: &[],
        example: ":export arm.glb --bake 30",
    },
    CommandInfo {
        name: ":show",
        args: "[FILE]",
        help: "draw the current pose as SVG (front, side, top views)",
        aliases: &[],
        example: ":show arm.svg",
    },
    CommandInfo {
        name: ":rhai",
        args: "EXPR",
        help: "evaluate a Rhai expression (joint values in scope as `q`)",
        aliases: &[],
        example: ":rhai q.len()",
    },
    CommandInfo {
        name: ":quit",
        args: "",
        help: "leave the session (Ctrl-D does the same)",
        aliases: &[":q", ":exit"],
        example: ":quit",
    },
];

/// The command called `name` or one of its aliases (with or without its colon).
#[must_use]
pub fn find(name: &str) -> Option<&'static CommandInfo> {
    let name = name.strip_prefix(':').unwrap_or(name);
    COMMANDS
        .iter()
        .find(|c| c.name[1..] == *name || c.aliases.iter().any(|a| a.get(1..) == Some(name)))
}

/// Commands whose name starts with `typed` (a prefix of a command is the likeliest slip:
/// `:s` means `:set`, `:save` or `:show`), in table order.
#[must_use]
pub fn with_prefix(typed: &str) -> Vec<&'static str> {
    if typed.len() < 2 {
        return Vec::new();
    }
    COMMANDS
        .iter()
        .filter(|c| c.name.starts_with(typed))
        .map(|c| c.name)
        .collect()
}

/// The `:help NAME` text: the command's syntax, what it does, its aliases and an example.
#[must_use]
pub fn help_for(c: &CommandInfo) -> String {
    let mut out = if c.args.is_empty() {
        format!("{}\n  {}\n", c.name, c.help)
    } else {
        format!("{} {}\n  {}\n", c.name, c.args, c.help)
    };
    if !c.aliases.is_empty() {
        out.push_str(&format!("  also: {}\n", c.aliases.join(", ")));
    }
    out.push_str(&format!("  example: {}\n", c.example));
    out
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
    out.push_str("`:help COMMAND` shows one with an example; `:q` leaves; a bare `JOINT = VALUE` is `:set`\n");
    out.push_str("keys: Tab completes, Ctrl-C cancels the line (or stops a running command), Ctrl-D leaves; an open `{` continues on the next line\n");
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
        assert_eq!(find(":q").map(|c| c.name), Some(":quit"));
        assert_eq!(find("ik").map(|c| c.name), Some(":ik"));
        assert_eq!(with_prefix(":s"), [":set", ":save", ":show"]);
        for c in COMMANDS {
            assert!(c.example.starts_with(c.name), "{}", c.name);
            assert!(help_for(c).contains("example: "));
        }
    }
}
