//! What "the walk looks right" means, measured on sampled world positions of named points
//! (from Kinema's own frames, from `kinema eval --json`, from three.js or from Blender):
//! every pin holds over its declared range, no point of a foot goes below the height its
//! sole is planted at, the swing foot clears that height at mid-swing, and nothing pops
//! where a pin starts or ends.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::DVec3;

/// Pins may drift at most this much over their declared range (m).
pub const DRIFT_MAX: f64 = 1e-4;
/// A foot point may go at most this much below its planted height (m).
pub const BELOW_TOLERANCE: f64 = 1e-3;
/// The swing foot's lowest point clears the planted height by at least this at mid-swing (m).
pub const CLEARANCE_MIN: f64 = 0.02;

/// The points of one foot, ankle to toe tip.
pub fn foot_points(side: char) -> Vec<String> {
    ["ankle", "sole", "toe", "toe_tip"]
        .iter()
        .map(|p| format!("{side}_{p}"))
        .collect()
}

/// Every foot point of both feet.
pub fn all_foot_points() -> Vec<String> {
    foot_points('l')
        .into_iter()
        .chain(foot_points('r'))
        .collect()
}

/// World positions of named points at sample times.
#[derive(Debug, Clone, Default)]
pub struct Samples {
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Per point name, one position per time (m, +Y up).
    pub points: HashMap<String, Vec<DVec3>>,
}

impl Samples {
    /// Reads `{"times": [...], "points": {"name": [[x, y, z], ...]}}`.
    pub fn from_json(v: &serde_json::Value) -> Self {
        let times = v["times"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_f64().unwrap())
            .collect();
        let points = v["points"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(name, list)| {
                let ps = list
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|p| {
                        let c: Vec<f64> = p
                            .as_array()
                            .unwrap()
                            .iter()
                            .map(|x| x.as_f64().unwrap())
                            .collect();
                        DVec3::new(c[0], c[1], c[2])
                    })
                    .collect();
                (name.clone(), ps)
            })
            .collect();
        Self { times, points }
    }

    /// Reads `kinema eval --json`'s frames of animation `anim`.
    pub fn from_eval_json(doc: &serde_json::Value, anim: &str) -> Self {
        let frames = doc["animations"][anim]["frames"].as_array().unwrap();
        let mut s = Self::default();
        for f in frames {
            s.times.push(f["t"].as_f64().unwrap());
            for (name, j) in f["joints"].as_object().unwrap() {
                let p: Vec<f64> = j["position"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                s.points
                    .entry(name.clone())
                    .or_default()
                    .push(DVec3::new(p[0], p[1], p[2]));
            }
        }
        s
    }

    fn at(&self, name: &str) -> &[DVec3] {
        self.points
            .get(name)
            .unwrap_or_else(|| panic!("no samples of `{name}`"))
    }

    /// Index of the sample nearest `t`.
    fn nearest(&self, t: f64) -> usize {
        (0..self.times.len())
            .min_by(|&a, &b| {
                (self.times[a] - t)
                    .abs()
                    .total_cmp(&(self.times[b] - t).abs())
            })
            .unwrap()
    }
}

/// A pin of the walk: effector name, declared range (s), blend (s).
#[derive(Debug, Clone)]
pub struct Pin {
    pub effector: String,
    pub range: [f64; 2],
    pub blend: f64,
}

/// The walk's pins, from its evaluated model.
pub fn walk_pins(model: &kinema::model::Model) -> Vec<Pin> {
    model.animations[0]
        .pins
        .iter()
        .map(|p| Pin {
            effector: p.held.measured.effector_name.clone(),
            range: p.held.measured.range,
            blend: p.held.measured.blend,
        })
        .collect()
}

pub fn walk_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin")
}

/// What [`check_walk`] measured.
#[derive(Debug, Clone)]
pub struct WalkReport {
    /// Per pin: effector, range, frames measured, drift (m).
    pub drift: Vec<(String, [f64; 2], usize, f64)>,
    /// Per foot: planted height (m), lowest point relative to it (m), its time and name.
    pub lowest: Vec<(char, f64, f64, f64, String)>,
    /// Per foot: mid-swing time (s) and clearance (m).
    pub clearance: Vec<(char, f64, f64)>,
    /// Largest step of any foot point inside a pin's ramps or at its edges, and elsewhere (m).
    pub edge_step: f64,
    pub other_step: f64,
}

/// Measures the walk on `s` and fails with the numbers when it does not look right.
pub fn check_walk(s: &Samples, pins: &[Pin]) -> WalkReport {
    let eps = 1e-6;
    let mut report = WalkReport {
        drift: Vec::new(),
        lowest: Vec::new(),
        clearance: Vec::new(),
        edge_step: 0.0,
        other_step: 0.0,
    };
    // 1. Drift over each declared range, from the samples themselves.
    for pin in pins {
        let ps = s.at(&pin.effector);
        let inside: Vec<usize> = (0..s.times.len())
            .filter(|&k| s.times[k] >= pin.range[0] - eps && s.times[k] <= pin.range[1] + eps)
            .collect();
        assert!(!inside.is_empty(), "no samples in {pin:?}");
        let origin = ps[inside[0]];
        let drift = inside
            .iter()
            .map(|&k| ps[k].distance(origin))
            .fold(0.0, f64::max);
        report
            .drift
            .push((pin.effector.clone(), pin.range, inside.len(), drift));
    }
    for side in ['l', 'r'] {
        let sole = format!("{side}_sole");
        let own: Vec<&Pin> = pins.iter().filter(|p| p.effector == sole).collect();
        assert!(!own.is_empty(), "the {side} sole is never pinned");
        // 2. Planted height: where the sole is at the start of its contacts.
        let planted = own
            .iter()
            .map(|p| s.at(&sole)[s.nearest(p.range[0])].y)
            .fold(f64::INFINITY, f64::min);
        let mut lowest = (f64::INFINITY, 0.0, String::new());
        for name in foot_points(side) {
            for (k, p) in s.at(&name).iter().enumerate() {
                if p.y - planted < lowest.0 {
                    lowest = (p.y - planted, s.times[k], name.clone());
                }
            }
        }
        report
            .lowest
            .push((side, planted, lowest.0, lowest.1, lowest.2));
        // 3. Mid-swing: the middle of the longest time without a sole pin.
        let mut ranges: Vec<[f64; 2]> = own.iter().map(|p| p.range).collect();
        ranges.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let (t0, t1) = (s.times[0], *s.times.last().unwrap());
        let mut gaps = Vec::new();
        let mut from = t0;
        for r in &ranges {
            gaps.push((from, r[0]));
            from = from.max(r[1]);
        }
        gaps.push((from, t1));
        let (a, b) = gaps
            .into_iter()
            .max_by(|x, y| (x.1 - x.0).total_cmp(&(y.1 - y.0)))
            .unwrap();
        let mid = 0.5 * (a + b);
        let k = s.nearest(mid);
        let clearance = foot_points(side)
            .iter()
            .map(|n| s.at(n)[k].y - planted)
            .fold(f64::INFINITY, f64::min);
        report.clearance.push((side, s.times[k], clearance));
    }
    // 4. Pops: steps of a foot's points within its pins' ramps (and one frame beyond)
    //    against its steps elsewhere.
    let dt = s.times.get(1).map_or(0.0, |t| t - s.times[0]);
    let near_edge = |side: char, t: f64| {
        pins.iter()
            .filter(|p| p.effector.starts_with(side))
            .any(|p| {
                let w = p.blend + dt + eps;
                (t >= p.range[0] - w && t <= p.range[0] + dt + eps)
                    || (t >= p.range[1] - dt - eps && t <= p.range[1] + w)
            })
    };
    for name in all_foot_points() {
        let ps = s.at(&name);
        let side = name.chars().next().unwrap_or('?');
        for k in 1..ps.len() {
            let step = ps[k].distance(ps[k - 1]);
            if near_edge(side, s.times[k]) {
                report.edge_step = report.edge_step.max(step);
            } else {
                report.other_step = report.other_step.max(step);
            }
        }
    }
    let failures: Vec<String> = report
        .drift
        .iter()
        .filter(|d| d.3 > DRIFT_MAX)
        .map(|d| {
            format!(
                "pin {} {:?} drifts {:.3e} m over {} samples",
                d.0, d.1, d.3, d.2
            )
        })
        .chain(
            report
                .lowest
                .iter()
                .filter(|l| l.2 < -BELOW_TOLERANCE)
                .map(|l| {
                    format!(
                        "{} is {:.4} m below the {} foot's planted height {:.4} m at {:.3} s",
                        l.4, -l.2, l.0, l.1, l.3
                    )
                }),
        )
        .chain(
            report
                .clearance
                .iter()
                .filter(|c| c.2 < CLEARANCE_MIN)
                .map(|c| format!("the {} foot clears only {:.4} m at {:.3} s", c.0, c.2, c.1)),
        )
        .chain((report.edge_step > report.other_step).then(|| {
            format!(
                "a foot point steps {:.4} m in one frame at a pin's edge, more than the {:.4} m \
                 it ever moves elsewhere",
                report.edge_step, report.other_step
            )
        }))
        .collect();
    assert!(failures.is_empty(), "{}\n{report:#?}", failures.join("\n"));
    report
}
