//! The SVG writer: three views side by side, bones as lines, joints as dots, effectors as
//! diamonds, IK targets as crossed rings, names in `<title>` elements (shown on hover).

use std::fmt::Write;

use glam::{DVec2, DVec3};

use super::bounds::{Bounds2, common_scale};
use super::options::RenderOptions;
use super::view::View;
use super::xml::escape;
use crate::fk::WorldTransforms;
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

/// Height of the caption strip above each view (SVG pixels).
const CAPTION: f64 = 18.0;

const STYLE: &str = "\
.frame{fill:#fbfbfd;stroke:#c8c8d0;stroke-width:1}\
.caption{font:12px sans-serif;fill:#444}\
.bone{stroke:#3a4a6b;stroke-width:2.5;stroke-linecap:round}\
.link{stroke:#8a6bbd;stroke-width:1.5;stroke-dasharray:3 2}\
.joint{fill:#2f6fde;stroke:#fff;stroke-width:1}\
.root{fill:#d9480f}\
.effector{fill:#f59f00;stroke:#5c3d00;stroke-width:1}\
.target{fill:none;stroke:#c92a2a;stroke-width:1.5}\
.miss{stroke:#c92a2a;stroke-width:1;stroke-dasharray:2 2}\
.name{font:10px sans-serif;fill:#222}\
.support{fill:#2b8a3e22;stroke:#2b8a3e;stroke-width:1.5}\
.com{fill:#2b8a3e;stroke:#fff;stroke-width:1}\
.plumb{stroke:#2b8a3e;stroke-width:1;stroke-dasharray:4 2}";

/// Maps one view's screen coordinates (metres) to SVG pixels inside its panel.
struct Panel {
    view: View,
    bounds: Bounds2,
    origin_px: DVec2,
    scale: f64,
}

impl Panel {
    fn px(&self, p_world: DVec3) -> DVec2 {
        let s = self.view.project(p_world);
        DVec2::new(
            self.origin_px.x + (s.x - self.bounds.min.x) * self.scale,
            self.origin_px.y + (self.bounds.max.y - s.y) * self.scale,
        )
    }
}

/// The farthest a drawn point may be from the origin on any axis (metres). A finite point
/// beyond it (a root at `(1e308, 0, 0)`) overflowed the fit: its view's centre
/// `(lo + hi) / 2` was infinite and the SVG held `cx="NaN"`. Within it every sum and
/// difference of the fit is at most `f64::MAX / 2`, so its extents, scale and pixels are
/// finite.
const MAX_DRAWN: f64 = f64::MAX / 4.0;

/// Whether a world point is drawn: finite and within [`MAX_DRAWN`] of the origin on each
/// axis. Points that are not are left out, like points that are not finite.
fn drawable(p: DVec3) -> bool {
    p.is_finite() && p.abs().max_element() <= MAX_DRAWN
}

/// Pixels, two decimals.
fn n(v: f64) -> String {
    format!("{v:.2}")
}

/// Metres, compact, for hover text.
fn m(v: DVec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z)
}

/// Draws `skeleton` in `pose` as a standalone SVG document (see the module docs of
/// [`render`](super) for the views). Every joint appears in every view as a `<circle>` with
/// class `joint` and attribute `data-joint` holding its name; effectors are `<polygon
/// class="effector">` with `data-effector`; targets are `<g class="target">`. Points that are
/// not finite, or farther than `f64::MAX / 4` metres out on an axis, are left out, so the
/// output is always well-formed XML with finite numbers.
#[must_use]
pub fn svg(skeleton: &Skeleton, pose: &Pose, options: &RenderOptions) -> String {
    let world = WorldTransforms::compute(skeleton, pose);
    let joints: Vec<DVec3> = world.joints().iter().map(|w| w.translation).collect();
    let effectors: Vec<DVec3> = world.effectors().iter().map(|w| w.translation).collect();
    let targets: Vec<DVec3> = options.targets.iter().map(|t| t.position_world).collect();
    let all = || joints.iter().chain(&effectors).chain(&targets).copied();

    let size = if options.view_size.is_finite() {
        options.view_size.max(16.0)
    } else {
        16.0
    };
    let margin = if options.margin.is_finite() {
        options.margin.clamp(0.0, 1e4)
    } else {
        0.0
    };
    let fallback = Bounds2 {
        min: DVec2::splat(-0.5),
        max: DVec2::splat(0.5),
    };
    let bounds: Vec<Bounds2> = View::ALL
        .iter()
        .map(|v| {
            Bounds2::around(all().filter(|p| drawable(*p)).map(|p| v.project(p)))
                .unwrap_or(fallback)
        })
        .collect();
    let scale = common_scale(&bounds, size);
    let panel_w = size + 2.0 * margin;
    let panel_h = size + 2.0 * margin + CAPTION;
    let panels: Vec<Panel> = View::ALL
        .iter()
        .zip(&bounds)
        .enumerate()
        .map(|(i, (&view, &b))| {
            let e = b.extent() * scale;
            Panel {
                view,
                bounds: b,
                origin_px: DVec2::new(
                    i as f64 * panel_w + margin + 0.5 * (size - e.x),
                    CAPTION + margin + 0.5 * (size - e.y),
                ),
                scale,
            }
        })
        .collect();

    let title = options.title.as_deref().unwrap_or(skeleton.name());
    let width = panel_w * panels.len() as f64;
    let mut out = String::with_capacity(512 + 400 * (joints.len() + effectors.len()) * 3);
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         viewBox=\"0 0 {w} {h}\" data-skeleton=\"{name}\">\n<title>{title}</title>\n\
         <style>{STYLE}</style>\n",
        w = n(width),
        h = n(panel_h),
        name = escape(skeleton.name()),
        title = escape(title),
    );
    for (i, panel) in panels.iter().enumerate() {
        write_panel(
            &mut out,
            skeleton,
            panel,
            i as f64 * panel_w,
            (panel_w, panel_h),
            &joints,
            &effectors,
            options,
        );
    }
    out.push_str("</svg>\n");
    out
}

#[allow(clippy::too_many_arguments)]
fn write_panel(
    out: &mut String,
    skeleton: &Skeleton,
    panel: &Panel,
    x0: f64,
    (panel_w, panel_h): (f64, f64),
    joints: &[DVec3],
    effectors: &[DVec3],
    options: &RenderOptions,
) {
    let name = panel.view.name();
    let _ = writeln!(
        out,
        "<g class=\"view\" id=\"view-{name}\" data-view=\"{name}\">\n\
         <rect class=\"frame\" x=\"{x}\" y=\"0\" width=\"{w}\" height=\"{h}\"/>\n\
         <text class=\"caption\" x=\"{tx}\" y=\"13\">{caption}</text>",
        x = n(x0 + 0.5),
        w = n(panel_w - 1.0),
        h = n(panel_h - 1.0),
        tx = n(x0 + 6.0),
        caption = panel.view.caption(),
    );
    let w = PanelWriter {
        skeleton,
        panel,
        joints,
        effectors,
    };
    // Back to front: bones, effector links, joints, effectors, targets.
    w.bones(out);
    w.links(out);
    w.joint_marks(out, options.labels);
    w.effector_marks(out, options.labels);
    w.targets(out, options);
    if let Some(b) = &options.balance {
        w.balance(out, b);
    }
    out.push_str("</g>\n");
}

/// One panel's drawing: the skeleton and its world positions (metres) projected by `panel`.
struct PanelWriter<'a> {
    skeleton: &'a Skeleton,
    panel: &'a Panel,
    joints: &'a [DVec3],
    effectors: &'a [DVec3],
}

impl PanelWriter<'_> {
    /// A `<line>` of `class` from world point `from` to `to`, with an optional `<title>`.
    fn line(&self, out: &mut String, class: &str, from: DVec3, to: DVec3, title: Option<&str>) {
        let (a, b) = (self.panel.px(from), self.panel.px(to));
        let _ = write!(
            out,
            "<line class=\"{class}\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"",
            n(a.x),
            n(a.y),
            n(b.x),
            n(b.y),
        );
        match title {
            Some(t) => {
                let _ = writeln!(out, "><title>{t}</title></line>");
            }
            None => out.push_str("/>\n"),
        }
    }

    /// Bones: parent origin -> child origin.
    fn bones(&self, out: &mut String) {
        let (skeleton, joints) = (self.skeleton, self.joints);
        for (i, joint) in skeleton.joints().iter().enumerate() {
            let (Some(parent), Some(&to)) = (joint.parent(), joints.get(i)) else {
                continue;
            };
            let Some(&from) = joints.get(parent.index()) else {
                continue;
            };
            if drawable(from) && drawable(to) {
                let title = format!(
                    "{} \u{2192} {}",
                    escape(skeleton.joint(parent).name()),
                    escape(joint.name()),
                );
                self.line(out, "bone", from, to, Some(&title));
            }
        }
    }

    /// Effector links: joint origin -> effector point.
    fn links(&self, out: &mut String) {
        for (e, &p) in self.skeleton.effectors().iter().zip(self.effectors) {
            let Some(&from) = self.joints.get(e.joint().index()) else {
                continue;
            };
            if drawable(from) && drawable(p) {
                self.line(out, "link", from, p, None);
            }
        }
    }

    /// A circle per joint (larger for the root), titled with its type, DOF and position.
    fn joint_marks(&self, out: &mut String, labels: bool) {
        for (i, joint) in self.skeleton.joints().iter().enumerate() {
            let Some(&p) = self.joints.get(i).filter(|p| drawable(**p)) else {
                continue;
            };
            let c = self.panel.px(p);
            let class = if joint.parent().is_none() {
                "joint root"
            } else {
                "joint"
            };
            let joint_name = escape(joint.name());
            let _ = writeln!(
                out,
                "<circle class=\"{class}\" cx=\"{}\" cy=\"{}\" r=\"{}\" data-joint=\"{joint_name}\">\
                 <title>{joint_name}: {} ({} DOF) at {} m</title></circle>",
                n(c.x),
                n(c.y),
                if joint.parent().is_none() { 5 } else { 4 },
                joint.kind().type_name(),
                joint.dof(),
                m(p),
            );
            if labels {
                name_text(out, c, &joint_name);
            }
        }
    }

    /// A diamond per effector, titled with its joint and position.
    fn effector_marks(&self, out: &mut String, labels: bool) {
        for (e, &p) in self.skeleton.effectors().iter().zip(self.effectors) {
            if !drawable(p) {
                continue;
            }
            let c = self.panel.px(p);
            let r = 5.0;
            let effector_name = escape(e.name());
            let _ = writeln!(
                out,
                "<polygon class=\"effector\" points=\"{},{} {},{} {},{} {},{}\" data-effector=\"{effector_name}\">\
                 <title>{effector_name}: effector on {} at {} m</title></polygon>",
                n(c.x),
                n(c.y - r),
                n(c.x + r),
                n(c.y),
                n(c.x),
                n(c.y + r),
                n(c.x - r),
                n(c.y),
                escape(self.skeleton.joint(e.joint()).name()),
                m(p),
            );
            if labels {
                name_text(out, c, &effector_name);
            }
        }
    }

    /// A crosshair per IK target, and a `miss` line from its point to it.
    fn targets(&self, out: &mut String, options: &RenderOptions) {
        for target in &options.targets {
            let p = target.position_world;
            if !drawable(p) {
                continue;
            }
            if let Some(point) = target.point
                && let Some(from) =
                    point_position(self.skeleton, self.joints, self.effectors, point)
            {
                self.line(out, "miss", from, p, None);
            }
            let c = self.panel.px(p);
            let r = 6.0;
            let _ = writeln!(
                out,
                "<g class=\"target\"><title>{}: target at {} m</title>\
                 <circle cx=\"{}\" cy=\"{}\" r=\"{r}\"/>\
                 <line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"/>\
                 <line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"/></g>",
                escape(&target.label),
                m(p),
                n(c.x),
                n(c.y),
                n(c.x - r - 3.0),
                n(c.y),
                n(c.x + r + 3.0),
                n(c.y),
                n(c.x),
                n(c.y - r - 3.0),
                n(c.x),
                n(c.y + r + 3.0),
            );
        }
    }
}

impl PanelWriter<'_> {
    /// The support polygon (`<polygon class="support">`, the hull of the support points'
    /// ground projections at their mean height), the plumb line from the CoM down to that
    /// height and the CoM (`<circle class="com">`).
    fn balance(&self, out: &mut String, b: &super::RenderBalance) {
        use crate::ik::balance::support;
        let c = b.com_world;
        if !drawable(c) {
            return;
        }
        let pts: Vec<DVec3> = b
            .support_world
            .iter()
            .copied()
            .filter(|p| drawable(*p))
            .collect();
        let floor = if pts.is_empty() {
            c.y
        } else {
            pts.iter().map(|p| p.y).sum::<f64>() / pts.len() as f64
        };
        let ground: Vec<_> = pts.iter().map(|&p| support::ground(p)).collect();
        let hull = support::convex_hull(&ground);
        if !hull.is_empty() {
            let corners: Vec<String> = hull
                .iter()
                .map(|g| {
                    let px = self.panel.px(DVec3::new(g.x, floor, g.y));
                    format!("{},{}", n(px.x), n(px.y))
                })
                .collect();
            let d = support::distance(&hull, support::ground(c));
            let _ = writeln!(
                out,
                "<polygon class=\"support\" points=\"{}\"><title>support polygon; the CoM's \
                 ground projection is {} m from it</title></polygon>",
                corners.join(" "),
                n(d)
            );
        }
        let foot = DVec3::new(c.x, floor, c.z);
        self.line(out, "plumb", c, foot, None);
        let px = self.panel.px(c);
        let _ = writeln!(
            out,
            "<circle class=\"com\" cx=\"{}\" cy=\"{}\" r=\"5\"><title>centre of mass at {} m</title></circle>",
            n(px.x),
            n(px.y),
            m(c)
        );
    }
}

fn point_position(
    skeleton: &Skeleton,
    joints: &[DVec3],
    effectors: &[DVec3],
    point: PointId,
) -> Option<DVec3> {
    let p = match point {
        PointId::Joint(j) => joints.get(j.index()),
        PointId::Effector(e) if e.index() < skeleton.effectors().len() => effectors.get(e.index()),
        PointId::Effector(_) => None,
    };
    p.copied().filter(|p| drawable(*p))
}

fn name_text(out: &mut String, at: DVec2, escaped_name: &str) {
    let _ = writeln!(
        out,
        "<text class=\"name\" x=\"{}\" y=\"{}\">{escaped_name}</text>",
        n(at.x + 6.0),
        n(at.y - 4.0)
    );
}
