//! The report of a cleanup as `kinema cleanup` prints it ([`Cleaned::report`]), and one
//! foot's contacts as a line ([`FootContacts::intervals_text`], also in `--metrics`).

use super::{Cleaned, ContactParams, FootContacts};

impl FootContacts {
    /// The intervals as `A..B s (N frames), ...` (times to 0.1 ms), or `none`.
    #[must_use]
    pub fn intervals_text(&self) -> String {
        if self.intervals.is_empty() {
            return "none".to_owned();
        }
        self.intervals
            .iter()
            .map(|c| format!("{:.4}..{:.4} s ({} frames)", c.start, c.end, c.frames()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl Cleaned {
    /// What was found and measured, as printed: the contacts per foot, each foot's skate
    /// before and after (Kovar, Schreiner and Gleicher 2002), the largest frame-to-frame step
    /// before and after (a pop shows as a larger one after).
    #[must_use]
    pub fn report(&self, params: &ContactParams, fps: f64) -> String {
        let mut out = format!(
            "contacts (height <= {} m above each foot's lowest point, horizontal speed <= {} m/s, \
             frames at {} fps):\n",
            params.height,
            params.speed,
            (fps * 1e6).round() / 1e6
        );
        for foot in &self.contacts {
            out.push_str(&format!(
                "  {}: {}\n",
                foot.effector_name,
                foot.intervals_text()
            ));
        }
        out.push_str(
            "foot skate (horizontal distance while in contact per second of contact; Kovar, \
             Schreiner, Gleicher 2002):\n",
        );
        for ((foot, before), after) in self
            .contacts
            .iter()
            .zip(&self.skate_before)
            .zip(&self.skate_after)
        {
            out.push_str(&format!(
                "  {}: before {:.4e} m/s, after {:.4e} m/s, over {:.4} s of contact ({} frames)\n",
                foot.effector_name,
                before.per_second(),
                after.per_second(),
                before.contact_time,
                before.frames
            ));
        }
        out.push_str(&format!(
            "largest frame-to-frame step of any joint: before {:.6} m, after {:.6} m",
            self.step_before, self.step_after
        ));
        out
    }
}
