//! `kinema ik-bench CASES.json`: runs IK solvers on the case format of
//! `shared/bench/README.md` (`ik-cases/1`) and scores them by the README's criterion.
//!
//! Each chain of the file becomes a Kinema skeleton (root fixed at the origin, outside the
//! movable set; a revolute is a hinge, a prismatic a one-axis translational joint; an effector
//! at `effector_offset`). Success is judged from the returned joint values with a separate,
//! plain FK written from the README's formula (Rodrigues), so the judge never trusts the
//! solver's own report.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use glam::{DMat3, DQuat, DVec3};
use serde::Deserialize;
use serde_json::{Value, json};

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::ik::{IkGoal, IkProblem, Method};
use crate::math::quat_from_wxyz;
use crate::pose::Pose;
use crate::skeleton::{
    JointDef, JointId, JointKind, Limit, PointId, Skeleton, SkeletonBuilder, validate_name,
};

/// Arguments of `kinema ik-bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct IkBenchArgs {
    /// The cases file (format `ik-cases/1`, see `shared/bench/README.md`).
    pub cases: PathBuf,
    /// Comma-separated methods to run (default: all). One of: dls, dls-fixed, jt, pinv,
    /// wpinv, ccd, fabrik, two-bone.
    #[arg(long, value_delimiter = ',')]
    pub methods: Option<Vec<String>>,
    /// Print the results as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the per-case results file (bench README) for the `--method` solver.
    #[arg(long)]
    pub raw: Option<PathBuf>,
    /// The method whose per-case results `--raw` writes (default: dls).
    #[arg(long)]
    pub method: Option<String>,
    /// Solve every case this many times (from the same start; the solvers are
    /// deterministic) and record the median time, to filter out a loaded machine's noise.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
}

// ---------------------------------------------------------------- file format

#[derive(Debug, Deserialize)]
struct CasesFile {
    format: String,
    chains: BTreeMap<String, ChainSpec>,
    sets: Vec<SetSpec>,
    #[serde(default)]
    success: Option<Criterion>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
struct Criterion {
    position_tolerance: f64,
    orientation_tolerance: f64,
    max_iterations: usize,
    limit_slack: f64,
}

impl Default for Criterion {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            max_iterations: 200,
            limit_slack: 1e-9,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
struct ChainSpec {
    joints: Vec<JointSpec>,
    effector_offset: [f64; 3],
}

#[derive(Debug, Clone, Deserialize)]
struct JointSpec {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    offset: [f64; 3],
    axis: [f64; 3],
    limits: [f64; 2],
}

#[derive(Debug, Clone, Deserialize)]
struct SetSpec {
    name: String,
    chain: String,
    goal: String,
    cases: Vec<CaseSpec>,
}

#[derive(Debug, Clone, Deserialize)]
struct CaseSpec {
    id: String,
    reachable: bool,
    target: TargetSpec,
    q0: Vec<f64>,
    #[serde(default)]
    min_position_error: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
struct TargetSpec {
    position: [f64; 3],
    #[serde(default)]
    orientation: Option<[f64; 4]>,
}

// ---------------------------------------------------------------- chains as skeletons

/// A chain of the file built as a Kinema skeleton.
struct BuiltChain {
    skeleton: Skeleton,
    first: JointId,
    tip: PointId,
    /// Pose coordinate of each file joint, in file order.
    coord: Vec<usize>,
}

fn build_chain(name: &str, spec: &ChainSpec) -> Result<BuiltChain, String> {
    if spec.joints.is_empty() {
        return Err(format!("chain `{name}` has no joints"));
    }
    let mut b = SkeletonBuilder::new(if validate_name(name).is_ok() {
        name
    } else {
        "chain"
    });
    let mut used = std::collections::HashSet::new();
    let mut unique = |wanted: &str, fallback: String| {
        let n = if validate_name(wanted).is_ok() && !used.contains(wanted) {
            wanted.to_string()
        } else {
            fallback
        };
        used.insert(n.clone());
        n
    };
    let root_name = unique("ik_bench_root", "ik_bench_root_".into());
    let root = b
        .add_root(root_name, DVec3::ZERO)
        .map_err(|e| e.to_string())?;
    let mut parent = root;
    let mut names = Vec::new();
    for (i, j) in spec.joints.iter().enumerate() {
        let axis = DVec3::from_array(j.axis);
        let kind = match j.kind.as_str() {
            "revolute" => JointKind::Hinge { axis },
            "prismatic" => JointKind::translational(&[axis]),
            other => {
                return Err(format!(
                    "chain `{name}`, joint {i} (`{}`): unknown type `{other}` (expected \"revolute\" or \"prismatic\")",
                    j.name
                ));
            }
        };
        let jname = unique(&j.name, format!("ik_bench_j{i}"));
        let def = JointDef::new(jname.clone(), kind, DVec3::from_array(j.offset))
            .with_limits(vec![Some(Limit::new(j.limits[0], j.limits[1]))]);
        parent = b
            .add_joint(parent, def)
            .map_err(|e| format!("chain `{name}`, joint {i} (`{}`): {e}", j.name))?;
        names.push(jname);
    }
    let tip_name = unique("ik_bench_tip", "ik_bench_tip_".into());
    b.add_effector(
        parent,
        tip_name.clone(),
        DVec3::from_array(spec.effector_offset),
    )
    .map_err(|e| format!("chain `{name}`: {e}"))?;
    let skeleton = b.build().map_err(|e| format!("chain `{name}`: {e}"))?;
    let ids: Vec<JointId> = names
        .iter()
        .map(|n| skeleton.find(n))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let coord = ids
        .iter()
        .map(|&id| skeleton.joint(id).coord_range().start)
        .collect();
    let tip = skeleton.find_point(&tip_name).map_err(|e| e.to_string())?;
    Ok(BuiltChain {
        first: ids[0],
        skeleton,
        tip,
        coord,
    })
}

/// One case of a [`PreparedSet`].
#[derive(Debug, Clone)]
pub struct PreparedCase {
    /// The case id.
    pub id: String,
    /// Whether the file marks it reachable.
    pub reachable: bool,
    /// Target position, world space.
    pub target_world: DVec3,
    /// Target orientation (pose goals).
    pub orientation_world: Option<DQuat>,
    /// Start joint values, in the file's joint order.
    pub q0: Vec<f64>,
    /// Unreachable cases: the file's lower bound of the position error any pose can reach.
    pub min_position_error: Option<f64>,
}

/// A set of an `ik-cases/1` file built for solving (used by `benches/ik.rs`): the chain as a
/// skeleton, the goal compiled into an [`IkProblem`], and the cases.
pub struct PreparedSet {
    /// The set's name.
    pub name: String,
    /// The chain as a Kinema skeleton.
    pub skeleton: Skeleton,
    /// The compiled problem (target of the first case).
    pub problem: IkProblem,
    /// The cases.
    pub cases: Vec<PreparedCase>,
    coord: Vec<usize>,
}

impl PreparedSet {
    /// Points the problem at `case` and resets `pose` to its `q0` (both outside the timing).
    ///
    /// # Errors
    /// As [`IkProblem::set_target`].
    pub fn prepare(&mut self, case: usize, pose: &mut Pose) -> Result<(), crate::ik::IkError> {
        let Some(c) = self.cases.get(case) else {
            return Ok(());
        };
        self.problem
            .set_target(0, c.target_world, c.orientation_world)?;
        *pose = Pose::rest(&self.skeleton);
        for (&k, &v) in self.coord.iter().zip(&c.q0) {
            if let Some(slot) = pose.coords_all_mut().get_mut(k) {
                *slot = v;
            }
        }
        Ok(())
    }
}

/// Reads an `ik-cases/1` file and prepares every set.
///
/// # Errors
/// A message for an unreadable or malformed file.
pub fn prepare_sets(path: &Path) -> Result<Vec<PreparedSet>, String> {
    let file = load(path).map_err(|e| e.1)?;
    let mut out = Vec::new();
    for set in &file.sets {
        let spec = file.chains.get(&set.chain).ok_or("unknown chain")?;
        let chain = build_chain(&set.chain, spec)?;
        let cases: Vec<PreparedCase> = set
            .cases
            .iter()
            .map(|c| PreparedCase {
                id: c.id.clone(),
                reachable: c.reachable,
                target_world: DVec3::from_array(c.target.position),
                orientation_world: match (set.goal.as_str(), c.target.orientation) {
                    ("pose", Some([w, x, y, z])) => Some(quat_from_wxyz(w, x, y, z)),
                    _ => None,
                },
                q0: c.q0.clone(),
                min_position_error: c.min_position_error,
            })
            .collect();
        let Some(first) = cases.first() else { continue };
        let goal = match first.orientation_world {
            Some(o) => IkGoal::pose(chain.tip, first.target_world, o),
            None => IkGoal::position(chain.tip, first.target_world),
        }
        .from_joint(chain.first);
        let problem = IkProblem::new(&chain.skeleton, &[goal]).map_err(|e| e.to_string())?;
        out.push(PreparedSet {
            name: set.name.clone(),
            skeleton: chain.skeleton,
            problem,
            cases,
            coord: chain.coord,
        });
    }
    Ok(out)
}

// ---------------------------------------------------------------- the judge

/// The README's FK, written independently of the library's: position and rotation of
/// `T = Tr(o1) M1(q1) ... Tr(on) Mn(qn) Tr(effector_offset)`.
fn judge_fk(spec: &ChainSpec, q: &[f64]) -> (DVec3, DMat3) {
    let mut r = DMat3::IDENTITY;
    let mut p = DVec3::ZERO;
    for (j, &v) in spec.joints.iter().zip(q) {
        p += r * DVec3::from_array(j.offset);
        let a = DVec3::from_array(j.axis);
        if j.kind == "prismatic" {
            p += r * (a * v);
        } else {
            // Rodrigues: R = I + sin q [a]x + (1 - cos q) [a]x².
            let k = DMat3::from_cols(
                DVec3::new(0.0, a.z, -a.y),
                DVec3::new(-a.z, 0.0, a.x),
                DVec3::new(a.y, -a.x, 0.0),
            );
            let rot = DMat3::IDENTITY + k * v.sin() + (k * k) * (1.0 - v.cos());
            r *= rot;
        }
    }
    p += r * DVec3::from_array(spec.effector_offset);
    (p, r)
}

/// The angle of `R_target^T R` (radians), from both its sine and cosine (stable near 0).
fn rotation_angle(target: DMat3, r: DMat3) -> f64 {
    let d = target.transpose() * r;
    let cos = 0.5 * (d.x_axis.x + d.y_axis.y + d.z_axis.z - 1.0);
    let v = DVec3::new(
        d.y_axis.z - d.z_axis.y,
        d.z_axis.x - d.x_axis.z,
        d.x_axis.y - d.y_axis.x,
    );
    (0.5 * v.length()).atan2(cos)
}

/// One case's outcome.
#[derive(Debug, Clone)]
struct Outcome {
    id: String,
    reachable: bool,
    q: Vec<f64>,
    us: f64,
    iters: usize,
    claimed: bool,
    error: Option<String>,
    pos_err: f64,
    rot_err: Option<f64>,
    success: bool,
    nan: bool,
    min_err: Option<f64>,
}

/// Results of one method on one set.
struct SetResult {
    set: String,
    method: String,
    skipped: Option<String>,
    outcomes: Vec<Outcome>,
}

fn run_set(
    set: &SetSpec,
    spec: &ChainSpec,
    chain: &BuiltChain,
    method: &str,
    crit: &Criterion,
    repeat: usize,
) -> SetResult {
    let skipped = |why: String| SetResult {
        set: set.name.clone(),
        method: method.into(),
        skipped: Some(why),
        outcomes: Vec::new(),
    };
    let Some(method_kind) = Method::from_name(method) else {
        return skipped(format!("unknown method `{method}`"));
    };
    let solver = method_kind.solver(crit.max_iterations);
    let pose_goal = set.goal == "pose";
    let Some(first) = set.cases.first() else {
        return skipped("no cases".into());
    };
    let goal_of = |c: &CaseSpec| {
        let p = DVec3::from_array(c.target.position);
        let g = match (pose_goal, c.target.orientation) {
            (true, Some([w, x, y, z])) => IkGoal::pose(chain.tip, p, quat_from_wxyz(w, x, y, z)),
            _ => IkGoal::position(chain.tip, p),
        };
        g.from_joint(chain.first)
    };
    let mut problem = match IkProblem::new(&chain.skeleton, &[goal_of(first)]) {
        Ok(p) => p,
        Err(e) => return skipped(e.to_string()),
    };
    let mut outcomes = Vec::with_capacity(set.cases.len());
    for case in &set.cases {
        let goal = goal_of(case);
        let mut out = Outcome {
            id: case.id.clone(),
            reachable: case.reachable,
            q: Vec::new(),
            us: 0.0,
            iters: 0,
            claimed: false,
            error: None,
            pos_err: f64::NAN,
            rot_err: None,
            success: false,
            nan: false,
            min_err: case.min_position_error,
        };
        if let Err(e) = problem.set_target(0, goal.target_world, goal.orientation_world) {
            out.error = Some(e.to_string());
            outcomes.push(out);
            continue;
        }
        let mut pose = Pose::rest(&chain.skeleton);
        let mut times = Vec::with_capacity(repeat.max(1));
        let mut result = Err(crate::ik::IkError::NoGoals);
        for _ in 0..repeat.max(1) {
            pose = Pose::rest(&chain.skeleton);
            for (&c, &v) in chain.coord.iter().zip(&case.q0) {
                if let Some(slot) = pose.coords_all_mut().get_mut(c) {
                    *slot = v;
                }
            }
            let t0 = Instant::now();
            result = solver.solve_problem(&mut problem, &mut pose);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
        }
        times.sort_by(f64::total_cmp);
        out.us = times[times.len() / 2];
        match result {
            Ok(report) => {
                out.iters = report.iterations;
                out.claimed = report.converged;
            }
            Err(e) => {
                if matches!(e, crate::ik::IkError::Unsupported { .. }) {
                    return skipped(e.to_string());
                }
                out.error = Some(e.to_string());
            }
        }
        out.q = chain
            .coord
            .iter()
            .map(|&c| pose.coords_all().get(c).copied().unwrap_or(f64::NAN))
            .collect();
        judge(&mut out, spec, case, pose_goal, crit);
        outcomes.push(out);
    }
    SetResult {
        set: set.name.clone(),
        method: method.into(),
        skipped: None,
        outcomes,
    }
}

fn judge(out: &mut Outcome, spec: &ChainSpec, case: &CaseSpec, pose_goal: bool, crit: &Criterion) {
    out.nan = out.q.iter().any(|v| !v.is_finite());
    if out.nan || out.error.is_some() {
        return;
    }
    let (p, r) = judge_fk(spec, &out.q);
    out.pos_err = (p - DVec3::from_array(case.target.position)).length();
    let mut ok = out.pos_err < crit.position_tolerance;
    if pose_goal && let Some([w, x, y, z]) = case.target.orientation {
        let t = DMat3::from_quat(DQuat::from_xyzw(x, y, z, w).normalize());
        let e = rotation_angle(t, r);
        out.rot_err = Some(e);
        ok &= e < crit.orientation_tolerance;
    }
    let inside =
        spec.joints.iter().zip(&out.q).all(|(j, &v)| {
            v >= j.limits[0] - crit.limit_slack && v <= j.limits[1] + crit.limit_slack
        });
    ok &= inside && out.iters <= crit.max_iterations;
    out.success = ok && case.reachable;
}

// ---------------------------------------------------------------- statistics

struct Stats {
    cases: usize,
    success_rate: f64,
    median_us: f64,
    p95_us: f64,
    mean_iters: f64,
    nan: usize,
    claimed: usize,
    error_ratio: Option<f64>,
    error_ratio_max: Option<f64>,
    unreachable: usize,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    let t = rank - lo as f64;
    sorted[lo] * (1.0 - t) + sorted[hi.min(sorted.len() - 1)] * t
}

fn stats(r: &SetResult) -> Stats {
    let reach: Vec<&Outcome> = r.outcomes.iter().filter(|o| o.reachable).collect();
    let unreach: Vec<&Outcome> = r.outcomes.iter().filter(|o| !o.reachable).collect();
    let mut times: Vec<f64> = reach.iter().map(|o| o.us).collect();
    times.sort_by(f64::total_cmp);
    let ok = reach.iter().filter(|o| o.success).count();
    let ratios: Vec<f64> = unreach
        .iter()
        .filter_map(|o| o.min_err.filter(|m| *m > 0.0).map(|m| o.pos_err / m))
        .collect();
    Stats {
        cases: r.outcomes.len(),
        success_rate: if reach.is_empty() {
            f64::NAN
        } else {
            ok as f64 / reach.len() as f64
        },
        median_us: percentile(&times, 0.5),
        p95_us: percentile(&times, 0.95),
        mean_iters: if r.outcomes.is_empty() {
            f64::NAN
        } else {
            reach.iter().map(|o| o.iters as f64).sum::<f64>() / reach.len().max(1) as f64
        },
        nan: unreach
            .iter()
            .filter(|o| o.nan || !o.pos_err.is_finite())
            .count(),
        claimed: unreach.iter().filter(|o| o.claimed || o.success).count(),
        error_ratio: (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
        error_ratio_max: ratios.iter().copied().reduce(f64::max),
        unreachable: unreach.len(),
    }
}

fn num(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

// ---------------------------------------------------------------- the command

fn load(path: &Path) -> Result<CasesFile, (u8, String)> {
    let text = crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES)
        .and_then(crate::files::utf8)
        .map_err(|e| (EXIT_USAGE, format!("cannot read `{}`: {e}", path.display())))?;
    let file: CasesFile = serde_json::from_str(&text).map_err(|e| {
        (
            EXIT_SCRIPT_ERROR,
            format!("`{}` is not a valid ik-cases file: {e}", path.display()),
        )
    })?;
    if file.format != "ik-cases/1" {
        return Err((
            EXIT_SCRIPT_ERROR,
            format!(
                "`{}`: unsupported format `{}` (expected `ik-cases/1`)",
                path.display(),
                file.format
            ),
        ));
    }
    for set in &file.sets {
        let chain = file.chains.get(&set.chain).ok_or_else(|| {
            (
                EXIT_SCRIPT_ERROR,
                format!("set `{}` names the unknown chain `{}`", set.name, set.chain),
            )
        })?;
        if set.goal != "position" && set.goal != "pose" {
            return Err((
                EXIT_SCRIPT_ERROR,
                format!(
                    "set `{}`: unknown goal `{}` (expected \"position\" or \"pose\")",
                    set.name, set.goal
                ),
            ));
        }
        for c in &set.cases {
            if c.q0.len() != chain.joints.len() {
                return Err((
                    EXIT_SCRIPT_ERROR,
                    format!(
                        "case `{}`: q0 has {} values for {} joints",
                        c.id,
                        c.q0.len(),
                        chain.joints.len()
                    ),
                ));
            }
            if set.goal == "pose" && c.target.orientation.is_none() {
                return Err((
                    EXIT_SCRIPT_ERROR,
                    format!("case `{}`: a pose goal without an orientation", c.id),
                ));
            }
        }
    }
    Ok(file)
}

/// Runs `kinema ik-bench`.
#[must_use]
pub fn run(args: &IkBenchArgs) -> ExitCode {
    match run_inner(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(code)
        }
    }
}

fn run_inner(args: &IkBenchArgs) -> Result<(), (u8, String)> {
    let methods: Vec<String> = match &args.methods {
        Some(list) => list
            .iter()
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect(),
        None => Method::ALL.iter().map(|m| m.name().to_string()).collect(),
    };
    let raw_method = args.method.clone().unwrap_or_else(|| "dls".into());
    for m in methods.iter().chain(std::iter::once(&raw_method)) {
        if Method::from_name(m).is_none() {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
            return Err((
                EXIT_USAGE,
                format!("unknown method `{m}`; expected one of {}", names.join(", ")),
            ));
        }
    }
    let file = load(&args.cases)?;
    if let Some(raw) = &args.raw {
        let inputs = crate::files::Inputs::new();
        inputs.record_path(&args.cases);
        inputs
            .check_writable(raw)
            .map_err(|e| (EXIT_USAGE, format!("cannot write `{}`: {e}", raw.display())))?;
    }
    let crit = file.success.unwrap_or_default();
    let mut chains = BTreeMap::new();
    for (name, spec) in &file.chains {
        let built = build_chain(name, spec).map_err(|e| (EXIT_SCRIPT_ERROR, e))?;
        chains.insert(name.clone(), built);
    }
    let mut run_methods = methods.clone();
    if args.raw.is_some() && !run_methods.contains(&raw_method) {
        run_methods.push(raw_method.clone());
    }
    let mut results = Vec::new();
    for set in &file.sets {
        let (Some(spec), Some(chain)) = (file.chains.get(&set.chain), chains.get(&set.chain))
        else {
            continue;
        };
        for m in &run_methods {
            results.push(run_set(set, spec, chain, m, &crit, args.repeat));
        }
    }
    let shown: Vec<&SetResult> = results
        .iter()
        .filter(|r| methods.contains(&r.method))
        .collect();
    if args.json {
        let rows: Vec<Value> = shown
            .iter()
            .map(|r| {
                let s = stats(r);
                let mut row = json!({
                    "set": r.set, "method": r.method, "cases": s.cases,
                    "success_rate": num(s.success_rate), "median_us": num(s.median_us),
                    "p95_us": num(s.p95_us), "mean_iters": num(s.mean_iters),
                    "unreachable": {"nan": s.nan, "claimed_success": s.claimed,
                                    "error_ratio": s.error_ratio.map_or(Value::Null, num),
                                    "error_ratio_max": s.error_ratio_max.map_or(Value::Null, num)},
                });
                if let Some(why) = &r.skipped {
                    row["skipped"] = json!(why);
                }
                row
            })
            .collect();
        let text = serde_json::to_string_pretty(&json!({"results": rows}))
            .map_err(|e| (EXIT_USAGE, e.to_string()))?;
        outln!("{text}");
    } else {
        print_table(&shown, &crit, args.repeat);
    }
    if let Some(path) = &args.raw {
        write_raw(path, &results, &raw_method, &crit)?;
    }
    Ok(())
}

fn print_table(rows: &[&SetResult], crit: &Criterion, repeat: usize) {
    outln!(
        "budget: {} iterations per case; success: position < {:e}, orientation < {:e} rad, limits +-{:e}; time: median of {} solve(s) per case",
        crit.max_iterations,
        crit.position_tolerance,
        crit.orientation_tolerance,
        crit.limit_slack,
        repeat.max(1)
    );
    outln!(
        "unreachable cases: nan = NaN results, claimed = claimed success, err_ratio = mean (and max) of final error / the file's min_position_error (a lower bound; for planar3 the exact closest reach)"
    );
    outln!(
        "{:<12} {:<10} {:>5} {:>9} {:>10} {:>10} {:>8} | {:>6} {:>4} {:>7} {:>9} {:>9}",
        "set",
        "method",
        "cases",
        "success%",
        "median_us",
        "p95_us",
        "iters",
        "unreach",
        "nan",
        "claimed",
        "err_ratio",
        "max_ratio"
    );
    for r in rows {
        if let Some(why) = &r.skipped {
            outln!("{:<12} {:<10} skipped: {why}", r.set, r.method);
            continue;
        }
        let s = stats(r);
        outln!(
            "{:<12} {:<10} {:>5} {:>9.2} {:>10.2} {:>10.2} {:>8.1} | {:>6} {:>4} {:>7} {:>9} {:>9}",
            r.set,
            r.method,
            s.cases,
            100.0 * s.success_rate,
            s.median_us,
            s.p95_us,
            s.mean_iters,
            s.unreachable,
            s.nan,
            s.claimed,
            s.error_ratio.map_or("-".into(), |v| format!("{v:.4}")),
            s.error_ratio_max.map_or("-".into(), |v| format!("{v:.4}")),
        );
    }
}

fn write_raw(
    path: &Path,
    results: &[SetResult],
    method: &str,
    crit: &Criterion,
) -> Result<(), (u8, String)> {
    let mut sets = serde_json::Map::new();
    for r in results.iter().filter(|r| r.method == method) {
        let v = match &r.skipped {
            Some(why) => json!({"status": "skipped", "reason": why}),
            None => json!({"status": "ok", "cases": r.outcomes.iter().map(|o| json!({
                "id": o.id, "q": o.q.iter().map(|v| num(*v)).collect::<Vec<_>>(), "us": o.us,
                "iters": o.iters, "claimed_success": o.claimed, "error": o.error,
            })).collect::<Vec<_>>()}),
        };
        sets.insert(r.set.clone(), v);
    }
    let doc = json!({
        "peer": "kinema", "version": env!("CARGO_PKG_VERSION"),
        "budget": format!("iterations: {}", crit.max_iterations),
        "config": {"method": method, "settings": Method::from_name(method).map(|m| m.describe(crit.max_iterations))},
        "sets": sets,
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| (EXIT_USAGE, e.to_string()))?;
    crate::export::write_atomic(path, text.as_bytes()).map_err(|e| {
        let why = match e {
            crate::export::ExportError::Io { source, .. } => source.to_string(),
            other => other.to_string(),
        };
        (
            EXIT_USAGE,
            format!("cannot write `{}`: {why}", path.display()),
        )
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn judge_fk_matches_library_fk() {
        let spec: ChainSpec = serde_json::from_str(
            r#"{"joints": [
                {"name": "a", "type": "revolute", "offset": [0, 0, 0.1], "axis": [0, 0, 1], "limits": [-3, 3]},
                {"name": "b", "type": "prismatic", "offset": [0.2, 0, 0], "axis": [0, 1, 0], "limits": [0, 1]},
                {"name": "c", "type": "revolute", "offset": [0, 0.3, 0], "axis": [0.6, 0, 0.8], "limits": [-3, 3]}],
                "effector_offset": [0.1, 0.2, 0.3]}"#,
        )
        .unwrap();
        let chain = build_chain("t", &spec).unwrap();
        let q = [0.7, 0.4, -1.1];
        let mut pose = Pose::rest(&chain.skeleton);
        for (&c, &v) in chain.coord.iter().zip(&q) {
            pose.coords_all_mut()[c] = v;
        }
        let w = crate::fk::WorldTransforms::compute(&chain.skeleton, &pose);
        let (p, r) = judge_fk(&spec, &q);
        assert!((w.position(chain.tip) - p).length() < 1e-12);
        assert!(rotation_angle(r, w.point(chain.tip).matrix3) < 1e-7);
    }

    #[test]
    fn rotation_angle_is_exact_small_and_large() {
        for a in [1e-6, 1e-3, 0.5, 3.0] {
            let r = DMat3::from_rotation_y(a);
            assert!((rotation_angle(DMat3::IDENTITY, r) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        for (text, code) in [
            ("{", EXIT_SCRIPT_ERROR),
            (
                r#"{"format": "other", "chains": {}, "sets": []}"#,
                EXIT_SCRIPT_ERROR,
            ),
            (
                r#"{"format": "ik-cases/1", "chains": {}, "sets": [{"name": "s", "chain": "x", "goal": "position", "cases": []}]}"#,
                EXIT_SCRIPT_ERROR,
            ),
        ] {
            let p = dir.path().join("f.json");
            std::fs::write(&p, text).unwrap();
            assert_eq!(load(&p).err().map(|e| e.0), Some(code));
        }
        assert_eq!(
            load(&dir.path().join("missing.json")).err().map(|e| e.0),
            Some(EXIT_USAGE)
        );
    }
}
