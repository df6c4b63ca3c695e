//! The one table of IK methods and parameters (`kinema::ik::params::METHODS`) is what runs:
//! every documented parameter of every method, set in a script, changes the solve; the pole
//! of `two_bone` places the knee; an animation goal's `using` and `chain` are honoured; the
//! README's table is the table.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec3;
use kinema::fk::WorldTransforms;
use kinema::ik::params::{METHODS, ParamUnit, ParamValue, markdown_table};
use kinema::lang::eval_source;
use kinema::model::{Model, NamedPose};

/// A leg: a ball hip above a knee hinge (every method can solve it, two-bone included).
const LEG: &str = "
skeleton leg {
  root hip at (0, 1, 0) {
    joint thigh: free at (0, 0, 0) {
      joint knee: hinge(x) at (0, -0.45, 0) {
        effector foot at (0, -0.45, 0)
      }
    }
  }
}
pose p0 on leg from rest { knee = 20deg }
";

/// The target: sideways and in front, reachable.
const TARGET: &str = "(0.25, 0.35, 0.3)";

fn model(src: &str) -> Model {
    match eval_source("test.kin", src) {
        Ok((m, _)) => m,
        Err(d) => panic!("{}\n{src}", kinema::lang::render_diagnostics(&d.items)),
    }
}

fn pose<'a>(m: &'a Model, name: &str) -> &'a NamedPose {
    m.poses
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no pose {name}"))
}

fn source_value(unit: ParamUnit, v: ParamValue) -> String {
    match (unit, v) {
        (_, ParamValue::Direction(d)) => format!("({}, {}, {})", d.x, d.y, d.z),
        (ParamUnit::Angle, ParamValue::Number(x)) => format!("{x}rad"),
        (_, ParamValue::Number(x)) => format!("{x}"),
    }
}

/// What a solve did: its coordinates, iterations and error.
fn outcome(m: &Model, p: &NamedPose) -> (Vec<f64>, usize, f64) {
    let s = p.solve.as_ref().expect("a solve");
    (p.pose.to_q(&m.skeletons[0]), s.iterations, s.position_error)
}

#[test]
fn every_parameter_of_every_method_changes_the_solve() {
    let mut checked = 0;
    for row in &METHODS {
        let base = format!(
            "{LEG}solve base from p0 on leg using {} {{ ik foot -> {TARGET} }}\n",
            row.name
        );
        let m = model(&base);
        let default = outcome(&m, pose(&m, "base"));
        for p in row.params {
            let src = format!(
                "{LEG}solve probe from p0 on leg using {}({}: {}) {{ ik foot -> {TARGET} }}\n",
                row.name,
                p.name,
                source_value(p.unit, p.example)
            );
            let m = model(&src);
            let probe = outcome(&m, pose(&m, "probe"));
            assert_ne!(
                probe, default,
                "`{}({}: ..)` changed nothing:\n{src}",
                row.name, p.name
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} parameters in the table");
}

#[test]
fn max_iters_is_the_iteration_budget() {
    for row in METHODS.iter().filter(|r| r.param("max_iters").is_some()) {
        let m = model(&format!(
            "{LEG}solve a from p0 on leg using {}(max_iters: 1) {{ ik foot -> {TARGET} }}\n",
            row.name
        ));
        let s = pose(&m, "a").solve.as_ref().expect("solve");
        assert!(
            s.iterations <= 1,
            "{}: {} iterations",
            row.name,
            s.iterations
        );
    }
}

#[test]
fn out_of_range_parameters_are_errors_naming_the_range() {
    let src =
        format!("{LEG}solve a from p0 on leg using ccd(damping: 2) {{ ik foot -> {TARGET} }}\n");
    let d = eval_source("t.kin", &src).expect_err("an error");
    let text = kinema::lang::render_diagnostics(&d.items);
    assert!(text.contains("> 0 and <= 1"), "{text}");
    let src = format!(
        "{LEG}solve a from p0 on leg using dls(damping: 0.1, bias: 0.1) {{ ik foot -> {TARGET} }}\n"
    );
    assert!(
        eval_source("t.kin", &src).is_err(),
        "damping and bias together"
    );
    // A fixed damping is a fraction of the reach, not a length.
    for method in ["dls", "dls_fixed"] {
        let src = format!(
            "{LEG}solve a from p0 on leg using {method}(damping: 5cm) {{ ik foot -> {TARGET} }}\n"
        );
        let d = eval_source("t.kin", &src).expect_err("a length is refused");
        let text = kinema::lang::render_diagnostics(&d.items);
        assert!(text.contains("found a length"), "{text}");
        assert!(text.contains("fraction of the chain's reach"), "{text}");
    }
}

#[test]
fn five_poles_give_five_knees_each_in_its_poles_plane() {
    let target = DVec3::new(0.3, 0.4, 0.1);
    let poles = [
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(-1.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::new(1.0, 0.0, 1.0),
    ];
    let mut src = LEG.to_string();
    for (i, p) in poles.iter().enumerate() {
        src.push_str(&format!(
            "solve s{i} from p0 on leg using two_bone(pole: ({}, {}, {})) {{ ik foot -> ({}, {}, {}) }}\n",
            p.x, p.y, p.z, target.x, target.y, target.z
        ));
    }
    let m = model(&src);
    let sk = &m.skeletons[0];
    let (hip, knee, foot) = (
        sk.find_point("thigh").unwrap(),
        sk.find_point("knee").unwrap(),
        sk.find_point("foot").unwrap(),
    );
    let mut knees: Vec<DVec3> = Vec::new();
    for (i, pole) in poles.iter().enumerate() {
        let w = WorldTransforms::compute(sk, &pose(&m, &format!("s{i}")).pose);
        let (h, k) = (w.position(hip), w.position(knee));
        assert!(
            (w.position(foot) - target).length() < 1e-6,
            "pole {pole}: foot off target"
        );
        let axis = (target - h).normalize();
        let normal = axis.cross(*pole).normalize();
        let off_plane = (k - h).dot(normal).abs();
        assert!(
            off_plane < 1e-6,
            "pole {pole}: knee {off_plane} m off the pole's plane"
        );
        let bend = (k - h) - axis * (k - h).dot(axis);
        let pole_perp = *pole - axis * pole.dot(axis);
        assert!(
            bend.dot(pole_perp) > 0.0,
            "pole {pole}: knee bends away from it"
        );
        for other in &knees {
            assert!(
                (*other - k).length() > 1e-3,
                "pole {pole}: the same knee as another pole"
            );
        }
        knees.push(k);
    }
}

/// A longer leg, so that `chain knee` (only the knee and below move) is a real restriction.
const LONG_LEG: &str = "
skeleton leg {
  root hip at (0, 1, 0) {
    joint thigh: free at (0, 0, 0) {
      joint knee: hinge(x) at (0, -0.45, 0) {
        joint ankle: universal(x, z) at (0, -0.45, 0) {
          effector foot at (0, -0.1, 0)
        }
      }
    }
  }
}
pose p0 on leg from rest { knee = 30deg ankle = (10deg, 5deg) }
";

#[test]
fn an_animation_goal_honours_using_and_chain_and_matches_a_solve() {
    let target = "(0.05, 0.25, 0.25)";
    let anim = |goal: &str| {
        format!(
            "{LONG_LEG}animation a on leg {{\n  fps 10\n  0s: p0\n  1s: p0\n  ik foot -> {target} {goal} during 0s..1s\n}}\n\
             solve s from p0 on leg {{ ik foot -> {target} using ccd chain knee }}\n"
        )
    };
    let plain = model(&anim(""));
    let own = model(&anim("using ccd chain knee"));
    let frame = |m: &Model| m.animations[0].frames[5].to_q(&m.skeletons[0]);
    assert_ne!(
        frame(&plain),
        frame(&own),
        "`using ccd chain knee` changed nothing"
    );
    // Only the knee and below moved: the thigh keeps p0's rotation.
    let sk = &own.skeletons[0];
    let thigh = sk.find("thigh").unwrap();
    let p0 = &pose(&own, "p0").pose;
    let f = &own.animations[0].frames[5];
    assert!(
        f.rotation(sk, thigh).angle_between(p0.rotation(sk, thigh)) < 1e-12,
        "the thigh moved outside `chain knee`"
    );
    // The frame is the standalone solve from the same start.
    let solved = &pose(&own, "s").pose;
    for (a, b) in f.to_q(sk).iter().zip(solved.to_q(sk)) {
        assert!((a - b).abs() < 1e-9, "frame {a} vs solve {b}");
    }
    let pole = model(&anim("using two_bone(pole: (1, 0, 0))"));
    assert_ne!(
        frame(&pole),
        frame(&plain),
        "an animation's two_bone pole changed nothing"
    );
}

#[test]
fn rest_is_a_pose_in_solves_and_keys() {
    let src = "
skeleton leg {
  root hip at (0, 1, 0) {
    joint thigh: free at (0, 0, 0) {
      joint knee: hinge(x) at (0, -0.45, 0) { effector foot at (0, -0.45, 0) }
    }
  }
}
solve s from rest on leg { ik foot -> (0.2, 0.5, 0.2) }
animation w on leg { 0s: rest  1s: { knee = 20deg } }
";
    let m = model(src);
    assert!(pose(&m, "s").solve.as_ref().unwrap().converged);
    let sk = &m.skeletons[0];
    let rest = kinema::pose::Pose::rest(sk);
    assert_eq!(m.animations[0].frames[0].to_q(sk), rest.to_q(sk));
    let redefine = "skeleton k { root r at (0, 0, 0) }\npose rest on k from rest { }\n";
    assert!(
        eval_source("t.kin", redefine).is_err(),
        "`pose rest` is reserved"
    );
}

#[test]
fn the_readme_table_is_the_table() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let begin = readme.find("<!-- ik-params:begin").expect("begin marker");
    let begin = begin + readme[begin..].find("-->\n").expect("marker end") + 4;
    let end = readme.find("<!-- ik-params:end -->").expect("end marker");
    let table = markdown_table();
    if std::env::var_os("KINEMA_BLESS").is_some() {
        let updated = format!("{}{table}{}", &readme[..begin], &readme[end..]);
        std::fs::write(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"), updated)
            .expect("write README.md");
        return;
    }
    assert_eq!(
        &readme[begin..end],
        table,
        "run with KINEMA_BLESS=1 to update README.md"
    );
}

#[test]
fn check_reports_what_run_would_refuse() {
    let dir = std::env::temp_dir().join(format!("kinema-ik-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lone_hinge = "
skeleton arm {
  root base at (0, 0, 0) {
    joint a: hinge(z) at (0, 0, 0) {
      joint b: hinge(x) at (0, 0.4, 0) { effector tip at (0, 0.4, 0) }
    }
  }
}
pose p on arm from rest { b = 10deg }
solve s from p on arm using fabrik { ik tip -> (0.2, 0.5, 0.1) }
";
    let file = dir.join("fabrik.kin");
    std::fs::write(&file, lone_hinge).unwrap();
    let bin = env!("CARGO_BIN_EXE_kinema");
    for cmd in ["check", "run"] {
        let out = std::process::Command::new(bin)
            .arg(cmd)
            .arg(&file)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{cmd}: {err}");
        assert!(err.contains("kinema::unsupported"), "{cmd}: {err}");
    }
    let ok = dir.join("ok.kin");
    std::fs::write(&ok, format!("{LEG}solve s from rest on leg using two_bone(pole: (0, 0, 1)) {{ ik foot -> {TARGET} }}\n")).unwrap();
    for cmd in ["check", "run"] {
        let out = std::process::Command::new(bin)
            .arg(cmd)
            .arg(&ok)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
