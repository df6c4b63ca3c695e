//! The report of a retarget as `kinema retarget` prints it ([`Retargeted::report`]).

use super::Retargeted;
use crate::skeleton::Skeleton;

impl Retargeted {
    /// What was matched and measured: the joints matched, the root motion's scale, and per
    /// target foot its contacts and its skate after re-pinning.
    #[must_use]
    pub fn report(&self, target: &Skeleton) -> String {
        let mut out = format!(
            "matched {} of {} joints of `{}`; root motion scaled by {:.4} (leg lengths)\n",
            self.matched,
            target.len(),
            target.name(),
            self.scale
        );
        out.push_str("feet re-pinned at the source's contacts:\n");
        for (c, s) in self.contacts.iter().zip(&self.skate) {
            let list: Vec<String> = c
                .intervals
                .iter()
                .map(|iv| format!("{:.4}..{:.4} s", iv.start, iv.end))
                .collect();
            out.push_str(&format!(
                "  {}: {} contacts ({}), skate {:.4e} m/s over {:.4} s\n",
                c.effector_name,
                c.intervals.len(),
                list.join(", "),
                s.per_second(),
                s.contact_time
            ));
        }
        out.pop();
        out
    }
}
