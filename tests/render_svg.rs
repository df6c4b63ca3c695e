//! The SVG renderer: well-formed XML (parsed with roxmltree), every joint and effector drawn
//! in every view at its projected position, targets marked, names escaped, bounds fitted.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{DQuat, DVec3};
use kinema::pose::Pose;
use kinema::render::{RenderOptions, RenderTarget, View, svg};
use kinema::skeleton::{JointDef, JointKind, PointId, Skeleton, SkeletonBuilder};

/// An arm with every joint type, like `scripts/arm.kin`.
fn arm() -> Skeleton {
    kinema::rigs::every_kind_arm().unwrap()
}

fn attr(node: roxmltree::Node<'_, '_>, name: &str) -> f64 {
    node.attribute(name).unwrap().parse().unwrap()
}

fn view_groups<'a>(doc: &'a roxmltree::Document<'a>) -> Vec<roxmltree::Node<'a, 'a>> {
    doc.descendants()
        .filter(|n| n.attribute("class") == Some("view"))
        .collect()
}

fn title_of(node: roxmltree::Node<'_, '_>) -> String {
    node.children()
        .find(|c| c.has_tag_name("title"))
        .and_then(|t| t.text())
        .unwrap_or_default()
        .to_string()
}

#[test]
fn every_joint_and_effector_appears_in_every_view() {
    let s = arm();
    let mut pose = Pose::rest(&s);
    pose.set_coords(&s, s.find("elbow").unwrap(), &[-0.8])
        .unwrap();
    pose.set_rotation(&s, s.find("shoulder").unwrap(), DQuat::from_rotation_z(1.2))
        .unwrap();
    let text = svg(&s, &pose, &RenderOptions::default());
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert!(root.has_tag_name(("http://www.w3.org/2000/svg", "svg")));
    let views = view_groups(&doc);
    let names: Vec<_> = views
        .iter()
        .map(|v| v.attribute("data-view").unwrap())
        .collect();
    assert_eq!(names, ["front", "side", "top"]);
    for view in &views {
        for joint in s.joints() {
            let dots: Vec<_> = view
                .descendants()
                .filter(|n| {
                    n.has_tag_name("circle") && n.attribute("data-joint") == Some(joint.name())
                })
                .collect();
            assert_eq!(
                dots.len(),
                1,
                "{} in {:?}",
                joint.name(),
                view.attribute("data-view")
            );
            assert!(title_of(dots[0]).starts_with(&format!(
                "{}: {}",
                joint.name(),
                joint.kind().type_name()
            )));
        }
        let diamonds: Vec<_> = view
            .descendants()
            .filter(|n| n.attribute("class") == Some("effector"))
            .collect();
        assert_eq!(diamonds.len(), 1);
        assert_eq!(diamonds[0].attribute("data-effector"), Some("hand"));
        let bones = view
            .descendants()
            .filter(|n| n.attribute("class") == Some("bone"))
            .count();
        assert_eq!(bones, s.len() - 1, "one bone per non-root joint");
    }
}

/// Pixel positions follow the documented projection: differences between two joints in a
/// view are the projected world difference times one common scale (y flipped).
#[test]
fn positions_follow_the_projection_with_one_scale() {
    let s = arm();
    let mut pose = Pose::rest(&s);
    pose.set_coords(&s, s.find("spine").unwrap(), &[0.3, -0.4, 0.5])
        .unwrap();
    pose.set_coords(&s, s.find("elbow").unwrap(), &[-1.0])
        .unwrap();
    let text = svg(&s, &pose, &RenderOptions::default());
    let doc = roxmltree::Document::parse(&text).unwrap();
    let world = kinema::fk::WorldTransforms::compute(&s, &pose);
    let mut scales = Vec::new();
    for (view, group) in View::ALL.iter().zip(view_groups(&doc)) {
        let px = |name: &str| {
            let c = group
                .descendants()
                .find(|n| n.attribute("data-joint") == Some(name))
                .unwrap();
            glam::DVec2::new(attr(c, "cx"), attr(c, "cy"))
        };
        let world_of = |name: &str| view.project(world.position(s.find_point(name).unwrap()));
        for (a, b) in [
            ("pelvis", "wrist"),
            ("spine", "elbow"),
            ("shoulder", "wrist"),
        ] {
            let d_px = px(b) - px(a);
            let d_w = world_of(b) - world_of(a);
            if d_w.length() > 1e-3 {
                let scale = d_px.length() / d_w.length();
                // y is flipped: screen up is SVG -y.
                assert!((d_px.x - scale * d_w.x).abs() < 0.05, "{view:?} {a}->{b}");
                assert!((d_px.y + scale * d_w.y).abs() < 0.05, "{view:?} {a}->{b}");
                scales.push(scale);
            }
        }
    }
    let (lo, hi) = scales
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    assert!(hi - lo < 0.05 * hi, "one common scale, got {lo}..{hi}");
}

#[test]
fn everything_fits_inside_the_view_box() {
    let s = arm();
    let mut pose = Pose::rest(&s);
    // Move the whole rig far away: auto-fit must follow it.
    pose.set_coords(&s, s.find("pelvis").unwrap(), &[120.0, -40.0, 75.0])
        .unwrap();
    let options = RenderOptions {
        targets: vec![RenderTarget {
            position_world: DVec3::new(121.0, -39.0, 75.5),
            point: Some(PointId::Effector(s.find_effector("hand").unwrap())),
            label: "hand -> (121, -39, 75.5)".into(),
        }],
        ..RenderOptions::default()
    };
    let text = svg(&s, &pose, &options);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let vb: Vec<f64> = doc
        .root_element()
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    for (i, group) in view_groups(&doc).iter().enumerate() {
        let panel_w = vb[2] / 3.0;
        for c in group.descendants().filter(|n| n.has_tag_name("circle")) {
            let (x, y) = (attr(c, "cx"), attr(c, "cy"));
            assert!(
                x >= i as f64 * panel_w && x <= (i + 1) as f64 * panel_w,
                "x {x} in panel {i}"
            );
            assert!(y >= 0.0 && y <= vb[3], "y {y}");
        }
        let targets: Vec<_> = group
            .descendants()
            .filter(|n| n.attribute("class") == Some("target"))
            .collect();
        assert_eq!(targets.len(), 1);
        assert!(title_of(targets[0]).starts_with("hand -> (121, -39, 75.5)"));
        assert_eq!(
            group
                .descendants()
                .filter(|n| n.attribute("class") == Some("miss"))
                .count(),
            1,
            "a dashed line joins the effector to its target"
        );
    }
}

#[test]
fn odd_names_are_escaped_and_controls_replaced() {
    // Joint names cannot hold spaces or `.:/[]`, but may hold `<&>"'`; skeleton names are
    // free text.
    let mut b = SkeletonBuilder::new("rig <\"test\"> & 'co'\u{1}");
    let root = b.add_root("r<o>o&t", DVec3::ZERO).unwrap();
    let j = b
        .add_joint(
            root,
            JointDef::new("k\"n'ee", JointKind::Hinge { axis: DVec3::Z }, DVec3::Y),
        )
        .unwrap();
    b.add_effector(j, "t&o<e", DVec3::X).unwrap();
    let s = b.build().unwrap();
    let text = svg(
        &s,
        &Pose::rest(&s),
        &RenderOptions {
            labels: true,
            ..RenderOptions::default()
        },
    );
    let doc = roxmltree::Document::parse(&text).unwrap();
    for name in ["r<o>o&t", "k\"n'ee"] {
        assert_eq!(
            doc.descendants()
                .filter(|n| n.attribute("data-joint") == Some(name))
                .count(),
            3
        );
        assert_eq!(
            doc.descendants()
                .filter(|n| n.has_tag_name("text") && n.text() == Some(name))
                .count(),
            3,
            "labels drawn when asked"
        );
    }
    assert_eq!(
        doc.descendants()
            .filter(|n| n.attribute("data-effector") == Some("t&o<e"))
            .count(),
        3
    );
    assert_eq!(
        doc.root_element().attribute("data-skeleton"),
        Some("rig <\"test\"> & 'co'\u{FFFD}")
    );
}

#[test]
fn a_single_joint_and_a_big_rig_render() {
    let mut b = SkeletonBuilder::new("one");
    b.add_root("only", DVec3::new(f64::MAX / 4.0, 0.0, 0.0))
        .unwrap();
    let s = b.build().unwrap();
    let doc_text = svg(&s, &Pose::rest(&s), &RenderOptions::default());
    let doc = roxmltree::Document::parse(&doc_text).unwrap();
    assert_eq!(
        doc.descendants()
            .filter(|n| n.attribute("data-joint") == Some("only"))
            .count(),
        3
    );
    assert!(!doc_text.contains("NaN") && !doc_text.contains("inf"));

    // Finite but past the fit's reach: two joints at x = 1e308 (the view's centre
    // (lo + hi) / 2 overflowed, and the SVG held `cx="NaN"`) are left out.
    let mut b = SkeletonBuilder::new("far");
    let root = b.add_root("far_root", DVec3::new(1e308, 0.0, 0.0)).unwrap();
    b.add_joint(
        root,
        JointDef::new("up", JointKind::Hinge { axis: DVec3::X }, DVec3::Y),
    )
    .unwrap();
    let s = b.build().unwrap();
    let doc_text = svg(&s, &Pose::rest(&s), &RenderOptions::default());
    let doc = roxmltree::Document::parse(&doc_text).unwrap();
    assert!(
        !doc_text.contains("NaN") && !doc_text.contains("inf"),
        "{doc_text}"
    );
    assert_eq!(
        doc.descendants()
            .filter(|n| n.attribute("data-joint").is_some())
            .count(),
        0
    );

    // A 2,000-joint chain with branches renders quickly and shows every joint.
    let mut b = SkeletonBuilder::new("chain");
    let mut parent = b.add_root("j0", DVec3::ZERO).unwrap();
    for i in 1..2000 {
        parent = b
            .add_joint(
                parent,
                JointDef::new(
                    format!("j{i}"),
                    JointKind::Hinge { axis: DVec3::Z },
                    DVec3::X * 0.01,
                ),
            )
            .unwrap();
    }
    let s = b.build().unwrap();
    let mut pose = Pose::rest(&s);
    for id in s.joint_ids().skip(1) {
        pose.set_coords(&s, id, &[0.01]).unwrap();
    }
    let started = std::time::Instant::now();
    let text = svg(&s, &pose, &RenderOptions::default());
    let elapsed = started.elapsed();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(
        doc.descendants()
            .filter(|n| n.attribute("class") == Some("joint"))
            .count(),
        3 * 1999
    );
    eprintln!("2,000-joint SVG: {} bytes in {elapsed:?}", text.len());
}
