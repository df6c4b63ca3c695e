//! `kinema retarget IN --onto RIG.kin [--map MAP.toml] -o OUT`: moves a motion onto the
//! skeleton of a script ([`crate::retarget::retarget`]) and writes it (`.glb`, `.gltf`,
//! `.bvh`, `.kin`), printing the joints matched, the scale and the target's foot skate.

use std::path::PathBuf;
use std::process::ExitCode;

use super::cleanup::write_motion;
use super::motion_in::{MotionInArgs, load_motion, output_kind};
use super::script::load_model;
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::anim::ContactParams;
use crate::retarget::{JointMap, Retargeted, retarget};
use crate::skeleton::Skeleton;

/// Arguments of `kinema retarget`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "Example: kinema retarget take.bvh --onto scripts/humanoid.kin -o walk.glb")]
pub struct RetargetArgs {
    /// The motion: `.bvh`, `.glb`, `.gltf` (or a `.kin` script's animation).
    pub file: PathBuf,
    /// The `.kin` script whose skeleton takes the motion (its first, or `--skeleton`).
    #[arg(long, value_name = "RIG.kin")]
    pub onto: PathBuf,
    /// The skeleton of `--onto` to use (default: the first).
    #[arg(long)]
    pub skeleton: Option<String>,
    /// A map file: `target_joint = "source_joint"` lines (TOML); joints it does not name are
    /// matched by name.
    #[arg(long, value_name = "MAP.toml")]
    pub map: Option<PathBuf>,
    /// Where to write the motion: `.glb`, `.gltf`, `.bvh` or `.kin`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The animation to move (default: the first).
    #[arg(long)]
    pub anim: Option<String>,
    /// How the input is read.
    #[command(flatten)]
    pub input: MotionInArgs,
}

fn rig(args: &RetargetArgs) -> Result<Skeleton, ExitCode> {
    let loader = args.input.read.loader();
    let model =
        load_model(&args.onto, "retarget", None, &[], &loader).map_err(|e| e.exit_code())?;
    let found = match &args.skeleton {
        Some(name) => model.skeletons.iter().find(|s| s.name() == name),
        None => model.skeletons.first(),
    };
    found.cloned().ok_or_else(|| {
        let names: Vec<&str> = model.skeletons.iter().map(Skeleton::name).collect();
        eprintln!(
            "error: `{}` has no skeleton{} (it has: {})",
            args.onto.display(),
            args.skeleton
                .as_ref()
                .map_or(String::new(), |n| format!(" `{n}`")),
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        );
        ExitCode::from(EXIT_SCRIPT_ERROR)
    })
}

/// `kinema retarget`.
#[must_use]
pub fn retarget_cmd(args: &RetargetArgs) -> ExitCode {
    let kind = match output_kind(&args.output) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let motion = match load_motion(&args.file, "retarget", args.anim.as_deref(), &args.input) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let target = match rig(args) {
        Ok(t) => t,
        Err(code) => return code,
    };
    motion.inputs.record_path(&args.onto);
    let explicit = match &args.map {
        None => Vec::new(),
        Some(path) => {
            motion.inputs.record_path(path);
            let text = match crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES) {
                Ok(b) => String::from_utf8_lossy(&b).into_owned(),
                Err(e) => {
                    eprintln!("error: cannot read `{}`: {e}", path.display());
                    return ExitCode::from(EXIT_USAGE);
                }
            };
            match JointMap::parse_map(&text, &motion.skeleton, &target) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: `{}`: {e}", path.display());
                    return ExitCode::from(EXIT_SCRIPT_ERROR);
                }
            }
        }
    };
    let map = JointMap::by_names(&motion.skeleton, &target, &explicit);
    let anim = &motion.animation;
    let params = ContactParams::default();
    let done = retarget(
        &motion.skeleton,
        &anim.times,
        &anim.frames,
        anim.fps,
        &target,
        &map,
        &params,
    );
    let done = match done {
        Ok(d) => d,
        Err(e) => {
            eprintln!(
                "error: cannot retarget `{}` onto `{}`: {e}\n  help: name the feet `l_ankle`/`r_ankle` (or `LeftFoot`, `foot.L`), or map the joints with `--map`",
                args.file.display(),
                target.name()
            );
            return ExitCode::from(EXIT_SCRIPT_ERROR);
        }
    };
    outln!("{}", report(&done, &target));
    if let Err(e) = motion.inputs.check_writable(&args.output) {
        eprintln!("error: cannot write `{}`: {e}", args.output.display());
        return ExitCode::from(EXIT_USAGE);
    }
    write_motion(
        &args.output,
        kind,
        &target,
        &anim.name,
        &done.baked,
        &args.file,
    )
}

/// What was matched and measured, as printed.
#[must_use]
pub fn report(done: &Retargeted, target: &Skeleton) -> String {
    let mut out = format!(
        "matched {} of {} joints of `{}`; root motion scaled by {:.4} (leg lengths)\n",
        done.matched,
        target.len(),
        target.name(),
        done.scale
    );
    out.push_str("feet re-pinned at the source's contacts:\n");
    for (c, s) in done.contacts.iter().zip(&done.skate) {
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
