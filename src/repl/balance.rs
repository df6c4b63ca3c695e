//! `:com [POINT, ...]`: the working pose's centre of mass, from the script's `mass`
//! attributes ([`crate::ik::balance::MassModel`]), and, given support points, the distance
//! of its ground projection from their support polygon ([`crate::ik::balance::support`]),
//! as `balance over POINT, ...` measures it.

use std::fmt::Write;

use super::diag::{ReplError, span};
use super::edit::find_point;
use super::state::{CmdLine, CmdResult, ReplState};
use crate::fk::WorldTransforms;
use crate::ik::balance::{MassModel, support};

impl ReplState {
    pub(super) fn com_cmd(&mut self, line: CmdLine<'_>) -> CmdResult {
        let (entry, args, args_at, cmd) = (line.entry, line.args, line.args_at, line.cmd);
        let (index, skeleton, current) = self.need_current(cmd)?;
        let Some(masses) = self.doc.model.masses_of(index) else {
            return Err(ReplError::usage(
                format!("no joint of `{}` has a mass", skeleton.name()),
                cmd,
                Some(
                    "write `mass 8kg` on the joints in the script (scripts/humanoid.kin has a \
                     table)"
                        .into(),
                ),
            )
            .into());
        };
        let mut points = Vec::new();
        let mut at = args_at;
        if !args.trim().is_empty() {
            for part in args.split(',') {
                let name = part.trim();
                let lead = part.len() - part.trim_start().len();
                if name.is_empty() || name.contains(char::is_whitespace) {
                    return Err(ReplError::usage(
                        "`:com` takes support points separated by commas".into(),
                        span(at, (at + part.len()).min(entry.trim_end().len())),
                        Some("e.g. `:com l_sole, r_sole`".into()),
                    )
                    .into());
                }
                points.push(find_point(
                    skeleton,
                    name,
                    at + lead,
                    "joint or effector",
                    false,
                )?);
                at += part.len() + 1;
            }
        }
        let model = MassModel::new(skeleton, &masses.segments)
            .map_err(|e| ReplError::usage(e.to_string(), cmd, None))?;
        let world = WorldTransforms::compute(skeleton, &current.pose);
        let com = model.com(&world);
        let mut out = format!(
            "CoM ({:.4}, {:.4}, {:.4}) m of {} kg ({} segments)",
            com.x,
            com.y,
            com.z,
            model.total(),
            model.segments().len()
        );
        if !points.is_empty() {
            let ground: Vec<_> = points
                .iter()
                .map(|&p| support::ground(world.position(p)))
                .collect();
            let hull = support::convex_hull(&ground);
            let d = support::distance(&hull, support::ground(com));
            let names: Vec<&str> = points.iter().map(|&p| skeleton.point_name(p)).collect();
            let _ = write!(
                out,
                "\nits ground projection is {d:.2e} m from the support polygon of {} ({})",
                names.join(", "),
                if d == 0.0 { "inside" } else { "outside" }
            );
        }
        Ok(out)
    }
}
