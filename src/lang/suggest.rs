//! "did you mean `elbow`?" by edit distance.

pub use crate::skeleton::edit_distance;

/// The closest candidate within a third of the name's length (at least 1, at most 3
/// edits, by [`edit_distance`]: transpositions and case count as rustc counts them), ties
/// broken by the first candidate.
#[must_use]
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).clamp(1, 3);
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        // Cheap length filter first: the distance is at least the length difference.
        if c.chars().count().abs_diff(name.chars().count()) > limit {
            continue;
        }
        let d = edit_distance(name, c);
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// `Some("did you mean `x`?")` when a candidate is close.
#[must_use]
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    closest(name, candidates).map(|c| format!("did you mean `{c}`?"))
}

/// Names listed when nothing is close.
const LISTED: usize = 12;

/// "did you mean `x`?" when a candidate is close; otherwise the list of what is there,
/// `what` first: "joints of `quad`: hips, l_paw, r_paw, ... (25 in all)".
#[must_use]
pub fn did_you_mean_or_list<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str> + Clone,
    what: &str,
) -> Option<String> {
    if let Some(close) = did_you_mean(name, candidates.clone()) {
        return Some(close);
    }
    let all: Vec<&str> = candidates.into_iter().collect();
    if all.is_empty() {
        return None;
    }
    let shown = all[..all.len().min(LISTED)].join(", ");
    Some(if all.len() > LISTED {
        format!("{what}: {shown}, ... ({} in all)", all.len())
    } else {
        format!("{what}: {shown}")
    })
}

/// `listing` ("the methods are: a, b"), after "did you mean `x`?" when a candidate is
/// close: the help of an unknown name that always shows what is accepted.
#[must_use]
pub fn did_you_mean_then<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    listing: String,
) -> String {
    match did_you_mean(name, candidates) {
        Some(close) => format!("{close} {listing}"),
        None => listing,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_what_is_there_when_nothing_is_close() {
        let paws = ["l_paw", "r_paw"];
        assert_eq!(
            did_you_mean_or_list("tail", paws, "effectors of `quad`").as_deref(),
            Some("effectors of `quad`: l_paw, r_paw")
        );
        assert_eq!(
            did_you_mean_or_list("l_pw", paws, "effectors of `quad`").as_deref(),
            Some("did you mean `l_paw`?")
        );
    }

    #[test]
    fn transpositions_and_case() {
        assert_eq!(closest("idel", ["walk", "idle"]), Some("idle"));
        assert_eq!(closest("r_hpi", ["l_hip", "r_hip"]), Some("r_hip"));
        assert_eq!(closest("CCD", ["fabrik", "ccd", "dls"]), Some("ccd"));
    }

    #[test]
    fn suggestions() {
        let names = ["shoulder", "elbow", "wrist"];
        assert_eq!(closest("elbo", names), Some("elbow"));
        assert_eq!(closest("sholder", names), Some("shoulder"));
        assert_eq!(closest("knee", names), None);
    }
}
