//! `kinema cleanup IN -o OUT [--feet A,B] [--height H] [--speed S]`: imports a motion (`.bvh`,
//! `.glb`, `.gltf`, or a `.kin` script's animation), finds each foot's contacts, pins them,
//! solves and writes the cleaned motion ([`crate::anim::clean_up`]), printing the contacts and
//! the foot skate before and after.
//!
//! The output's format follows its extension: `.glb`, `.gltf`, `.bvh` through the exporters,
//! `.kin` through the writer `kinema import` uses ([`super::import::imported_kin_text`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::import::imported_kin_text;
use super::motion_in::{MotionIn, load_motion, output_kind};
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::anim::{CONTACT_PARAMS, Cleaned, ContactParams, clean_up, find_feet, frame_clip};
use crate::export::{Imported, ImportedAnimation};
use crate::model::{BakedAnimation, Model, PinMetric, SkeletonIndex};
use crate::skeleton::{PointId, Skeleton};

/// Arguments of `kinema cleanup`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Example: kinema cleanup take.bvh -o clean.bvh --feet l_ankle_end,r_ankle_end --speed 0.4"
)]
pub struct CleanupArgs {
    /// The motion to clean: `.bvh`, `.glb`, `.gltf`, or a `.kin` script (its first animation,
    /// or `--anim`).
    pub file: PathBuf,
    /// Where to write the cleaned motion: `.glb`, `.gltf`, `.bvh` or `.kin`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The feet (joints or effectors), comma-separated; default: found from the names
    /// (a sole effector, else the lowest End Site of an ankle such as `LeftFoot`).
    #[arg(long, value_delimiter = ',', value_name = "A,B")]
    pub feet: Vec<String>,
    /// Contact: at most this far above the foot's lowest height, metres (default 0.02).
    #[arg(long, value_name = "M")]
    pub height: Option<f64>,
    /// Contact: horizontal speed at most this, metres per second (default 0.3).
    #[arg(long, value_name = "M/S")]
    pub speed: Option<f64>,
    /// Ramp of each pin in and out, seconds (default 0.1).
    #[arg(long, value_name = "S")]
    pub blend: Option<f64>,
    /// Contacts and gaps inside one shorter than this are noise, seconds (default 0.04).
    #[arg(long, value_name = "S")]
    pub min_duration: Option<f64>,
    /// The animation to clean (default: the first).
    #[arg(long)]
    pub anim: Option<String>,
    /// How the input is read (BVH scale and axes; folders a script may read).
    #[command(flatten)]
    pub input: super::motion_in::MotionInArgs,
}

impl CleanupArgs {
    /// The flag's value for each row of [`CONTACT_PARAMS`].
    fn param(&self, name: &str) -> Option<f64> {
        match name {
            "height" => self.height,
            "speed" => self.speed,
            "blend" => self.blend,
            "min_duration" => self.min_duration,
            _ => None,
        }
    }

    /// The contact parameters: the table's defaults, then each flag given, checked against
    /// the table's range.
    fn params(&self) -> Result<ContactParams, String> {
        let mut params = ContactParams::default();
        for spec in CONTACT_PARAMS {
            if let Some(v) = self.param(spec.name) {
                params
                    .set(spec.name, v)
                    .map_err(|e| format!("--{}: {e}", spec.name.replace('_', "-")))?;
            }
        }
        Ok(params)
    }
}

/// The feet named by `names`, or found from the skeleton's names.
///
/// # Errors
/// A message with a hint.
pub fn resolve_feet(skeleton: &Skeleton, names: &[String]) -> Result<Vec<PointId>, String> {
    if names.is_empty() {
        return find_feet(skeleton).map_err(|e| {
            format!("{e}\n  help: name the feet: `--feet LEFT,RIGHT` (joints or effectors)")
        });
    }
    names
        .iter()
        .map(|n| {
            skeleton.find_point(n).map_err(|_| {
                let all = skeleton
                    .joints()
                    .iter()
                    .map(|j| j.name().to_owned())
                    .chain(skeleton.effectors().iter().map(|e| e.name().to_owned()))
                    .collect::<Vec<_>>();
                let near = crate::skeleton::closest_names(n, all.iter().map(String::as_str));
                let hint = if near.is_empty() {
                    String::new()
                } else {
                    format!("\n  help: did you mean `{}`?", near.join("`, `"))
                };
                format!(
                    "skeleton `{}` has no joint or effector `{n}`{hint}",
                    skeleton.name()
                )
            })
        })
        .collect()
}

/// `kinema cleanup`.
#[must_use]
pub fn cleanup(args: &CleanupArgs) -> ExitCode {
    let params = match args.params() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let kind = match output_kind(&args.output) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let motion = match load_motion(&args.file, "cleanup", args.anim.as_deref(), &args.input) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let MotionIn {
        skeleton,
        animation,
        inputs,
        ..
    } = &motion;
    let feet = match resolve_feet(skeleton, &args.feet) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_SCRIPT_ERROR);
        }
    };
    let cleaned = frame_clip(
        skeleton,
        &animation.name,
        &animation.times,
        &animation.frames,
    )
    .and_then(|clip| clean_up(skeleton, &clip, animation.fps, &feet, &params));
    let cleaned = match cleaned {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: cannot clean `{}`: {e}", args.file.display());
            return ExitCode::from(EXIT_SCRIPT_ERROR);
        }
    };
    outln!("{}", report(&cleaned, &params, animation.fps));
    if let Err(e) = inputs.check_writable(&args.output) {
        eprintln!("error: cannot write `{}`: {e}", args.output.display());
        return ExitCode::from(EXIT_USAGE);
    }
    write_motion(
        &args.output,
        kind,
        skeleton,
        &animation.name,
        &cleaned.baked,
        &args.file,
    )
}

/// What was found and measured, as printed.
#[must_use]
pub fn report(cleaned: &Cleaned, params: &ContactParams, fps: f64) -> String {
    let mut out = format!(
        "contacts (height <= {} m above each foot's lowest point, horizontal speed <= {} m/s, \
         frames at {} fps):\n",
        params.height,
        params.speed,
        (fps * 1e6).round() / 1e6
    );
    for foot in &cleaned.contacts {
        let list: Vec<String> = foot
            .intervals
            .iter()
            .map(|c| format!("{:.4}..{:.4} s ({} frames)", c.start, c.end, c.frames()))
            .collect();
        let list = if list.is_empty() {
            "none".to_owned()
        } else {
            list.join(", ")
        };
        out.push_str(&format!("  {}: {list}\n", foot.effector_name));
    }
    out.push_str(
        "foot skate (horizontal distance while in contact per second of contact; Kovar, \
         Schreiner, Gleicher 2002):\n",
    );
    for ((foot, before), after) in cleaned
        .contacts
        .iter()
        .zip(&cleaned.skate_before)
        .zip(&cleaned.skate_after)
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
        cleaned.step_before, cleaned.step_after
    ));
    out
}

/// Writes `baked` on `skeleton` to `output` in the format `kind` names.
pub(crate) fn write_motion(
    output: &Path,
    kind: super::motion_in::OutputKind,
    skeleton: &Skeleton,
    name: &str,
    baked: &crate::anim::Baked,
    source: &Path,
) -> ExitCode {
    use super::motion_in::OutputKind;
    let written = match kind {
        OutputKind::Kin => {
            let imported = Imported {
                skeletons: vec![skeleton.clone()],
                animations: vec![ImportedAnimation {
                    name: name.to_owned(),
                    skeleton: SkeletonIndex(0),
                    fps: baked.fps,
                    times: baked.times.clone(),
                    frames: baked.frames.clone(),
                    interpolation: crate::export::Interpolation::Linear,
                    joint_interpolation: Vec::new(),
                }],
                notes: Vec::new(),
                lossy: Vec::new(),
            };
            imported_kin_text(&imported, source, output).and_then(|text| {
                crate::export::write_atomic(output, text.as_bytes()).map_err(|e| e.to_string())
            })
        }
        OutputKind::Export => {
            let model = Model {
                skeletons: vec![skeleton.clone()],
                poses: Vec::new(),
                animations: vec![BakedAnimation {
                    name: name.to_owned(),
                    skeleton: SkeletonIndex(0),
                    fps: baked.fps,
                    times: baked.times.clone(),
                    frames: baked.frames.clone(),
                    pins: pin_metrics(name, baked),
                    goals: Vec::new(),
                }],
            };
            crate::export::write_model(&model, output, &crate::export::ExportOptions::default())
                .map_err(|e| e.to_string())
        }
    };
    match written {
        Ok(()) => {
            outln!("wrote {}", output.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write `{}`: {e}", output.display());
            ExitCode::from(EXIT_USAGE)
        }
    }
}

fn pin_metrics(name: &str, baked: &crate::anim::Baked) -> Vec<PinMetric> {
    baked
        .metrics
        .pins
        .iter()
        .map(|p| PinMetric {
            animation: name.to_owned(),
            effector: p.effector_name.clone(),
            range: p.range,
            blend: p.blend,
            frames: p.frames,
            drift_max: p.drift_max,
            drift_max_without: p.drift_max_without,
        })
        .collect()
}
