//! Formatting: takes the syntax tree and the comments of a file and hands on its
//! canonical text.
//!
//! The formatter: canonical source from the AST, keeping comments.
//!
//! Two-space indentation (at most [`MAX_INDENT`] levels: deeper lines stay at that
//! column), one statement per line, one blank line between items (none
//! between consecutive `import`s or `let`s). Comments are re-attached by position: a
//! comment on its own line is printed on its own line before the next statement, a
//! comment after code stays at the end of that line.
//!
//! # Invariants
//! `parse(format(parse(x)))` equals `parse(x)` up to spans, and formatting is
//! idempotent (tested on every script in `scripts/` and `tests/`).

mod expr;

/// Deepest indentation written, in levels of two spaces: a joint chain deeper than this
/// keeps its lines at this column (the braces still nest), so its text is linear in length.
pub const MAX_INDENT: usize = 32;
use crate::lang::ast::*;
use crate::lang::fmt::expr::{axis, expr};
use crate::lang::syntax::comments::{Comment, scan};

/// Formats a parsed file; `src` is the text it was parsed from (for its comments).
#[must_use]
pub fn format_file(file: &File, src: &str) -> String {
    let comments = scan(src);
    let mut p = Printer {
        out: String::new(),
        comments: &comments,
        next: 0,
        indent: 0,
        line_has_code: false,
    };
    let mut prev: Option<&Item> = None;
    for item in &file.items {
        if let Some(prev) = prev {
            let together = matches!(
                (prev, item),
                (Item::Let(_), Item::Let(_)) | (Item::Import(_), Item::Import(_))
            );
            p.flush_trailing(item.span().start);
            if !together {
                p.blank_line();
            }
        }
        p.item(item);
        prev = Some(item);
    }
    p.flush_before(usize::MAX);
    if !p.out.ends_with('\n') && !p.out.is_empty() {
        p.out.push('\n');
    }
    p.out
}

struct Printer<'c> {
    out: String,
    comments: &'c [Comment],
    next: usize,
    indent: usize,
    /// Whether the last line holds code (a trailing comment may join it).
    line_has_code: bool,
}

impl Printer<'_> {
    /// Prints the comments that start before `offset`.
    fn flush_before(&mut self, offset: usize) {
        while let Some(c) = self.comments.get(self.next) {
            if c.span.start >= offset {
                break;
            }
            self.next += 1;
            if !c.own_line && self.line_has_code && self.out.ends_with('\n') {
                self.out.pop();
                self.out.push(' ');
                self.out.push_str(&c.text);
                self.out.push('\n');
            } else {
                self.pad();
                self.out.push_str(&c.text);
                self.out.push('\n');
            }
            // A line comment ends its line; another trailing comment cannot join it.
            self.line_has_code = false;
        }
    }

    /// Attaches the comments that end the previous line (before `offset`).
    fn flush_trailing(&mut self, offset: usize) {
        while let Some(c) = self.comments.get(self.next) {
            if c.span.start >= offset || c.own_line || !self.line_has_code {
                break;
            }
            self.flush_before(c.span.end);
        }
    }

    fn pad(&mut self) {
        // Indentation stops growing at MAX_INDENT levels, so that the text of a chain of
        // thousands of joints grows linearly with its length, not quadratically.
        for _ in 0..self.indent.min(MAX_INDENT) {
            self.out.push_str("  ");
        }
    }

    fn blank_line(&mut self) {
        if !self.out.is_empty() && !self.out.ends_with("\n\n") {
            self.out.push('\n');
        }
    }

    /// Starts a line for a node that begins at `start`.
    fn begin(&mut self, start: usize) {
        self.flush_before(start);
        self.pad();
    }

    fn end_line(&mut self) {
        self.out.push('\n');
        self.line_has_code = true;
    }

    /// Closes a block whose `}` is at `close` (the end of `span` minus one).
    fn close(&mut self, span: Span) {
        self.indent += 1;
        self.flush_before(span.end.saturating_sub(1));
        self.indent -= 1;
        self.pad();
        self.out.push('}');
    }

    fn e(&mut self, e: &Expr) {
        expr(e, &mut self.out);
    }

    /// A keyword (with its separator) and an expression: `weight 0.5`, `swing: 30deg`.
    fn word_expr(&mut self, word: &str, e: &Expr) {
        self.out.push_str(word);
        self.e(e);
    }

    fn item(&mut self, item: &Item) {
        self.begin(item.span().start);
        match item {
            Item::Import(i) => {
                self.out.push_str("import \"");
                self.out.push_str(&i.path);
                self.out.push('"');
                self.end_line();
            }
            Item::Let(l) => {
                self.out.push_str("let ");
                self.out.push_str(&l.name.name);
                self.out.push_str(" = ");
                self.e(&l.value);
                self.end_line();
            }
            Item::Skeleton(s) => {
                self.out.push_str("skeleton ");
                self.out.push_str(&s.name.name);
                self.out.push_str(" {");
                self.end_line();
                self.indent += 1;
                self.joint(&s.root);
                self.indent -= 1;
                self.close(s.span);
                self.end_line();
            }
            Item::Generate(g) => {
                self.out.push_str("skeleton ");
                self.out.push_str(&g.name.name);
                self.out.push_str(" = generate \"");
                self.out.push_str(&g.path);
                self.out.push('"');
                if g.has_parens || !g.args.is_empty() {
                    self.out.push(' ');
                    self.params(&g.args);
                }
                self.end_line();
            }
            Item::Pose(p) => {
                self.out
                    .push_str(&format!("pose {} on {}", p.name.name, p.skeleton.name));
                match &p.base {
                    Some(PoseBase::Rest(_)) => self.out.push_str(" from rest"),
                    Some(PoseBase::Pose(id)) => {
                        self.out.push_str(" from ");
                        self.out.push_str(&id.name);
                    }
                    None => {}
                }
                self.out.push(' ');
                self.body(&p.body, false);
                self.end_line();
            }
            Item::Solve(s) => self.solve(s),
            Item::Animation(a) => self.animation(a),
        }
    }

    /// Prints a joint and its subtree. Recursion is as deep as the joint tree (bounded by
    /// the parser); the API runs the formatter on a big stack.
    fn joint(&mut self, j: &Joint) {
        self.begin(j.span.start);
        match &j.kind {
            JointKind::Root => self.out.push_str("root "),
            JointKind::Effector => self.out.push_str("effector "),
            JointKind::Joint(_) => self.out.push_str("joint "),
        }
        self.out.push_str(&j.name.name);
        if let JointKind::Joint(t) = &j.kind {
            self.out.push_str(": ");
            self.joint_type(&t.kind);
        }
        if let Some(o) = &j.offset {
            self.out.push_str(" at ");
            self.e(o);
        }
        if let Some(r) = &j.rest {
            self.out.push_str(" rest ");
            self.e(r);
        }
        if let Some(l) = &j.limits {
            self.out.push_str(" limits(");
            for (i, item) in l.items.iter().enumerate() {
                if i > 0 {
                    self.out.push_str(", ");
                }
                match item {
                    LimitItem::Range(r) => self.range(r),
                    LimitItem::Swing(e, _) => self.word_expr("swing: ", e),
                    LimitItem::Twist(r, _) => {
                        self.out.push_str("twist: ");
                        self.range(r);
                    }
                }
            }
            self.out.push(')');
        }
        if let Some(m) = &j.mass {
            self.word_expr(" mass ", &m.value);
            if let Some(c) = &m.com {
                self.word_expr(" com at ", c);
            }
        }
        if j.has_body {
            if j.children.is_empty() && !self.comment_within(j.span) {
                self.out.push_str(" {}");
            } else {
                self.out.push_str(" {");
                self.end_line();
                self.indent += 1;
                for c in &j.children {
                    self.joint(c);
                }
                self.indent -= 1;
                self.close(j.span);
            }
        }
        self.end_line();
    }

    fn comment_within(&self, span: Span) -> bool {
        self.comments
            .get(self.next)
            .is_some_and(|c| c.span.start < span.end)
    }

    fn joint_type(&mut self, t: &JointTypeKind) {
        self.out.push_str(t.keyword());
        match t {
            JointTypeKind::Hinge(a) => self.axes(std::slice::from_ref(a)),
            JointTypeKind::Universal(a, b) => self.axes(&[a.clone(), b.clone()]),
            JointTypeKind::Gimbal(o, _) => {
                self.out.push('(');
                self.out.push_str(&o.name());
                self.out.push(')');
            }
            JointTypeKind::Free => {}
            JointTypeKind::Translational(axes) => self.axes(axes),
        }
    }

    fn axes(&mut self, axes: &[Axis]) {
        self.out.push('(');
        for (i, a) in axes.iter().enumerate() {
            if i > 0 {
                self.out.push_str(", ");
            }
            axis(a, &mut self.out);
        }
        self.out.push(')');
    }

    fn range(&mut self, r: &Range) {
        self.e(&r.lo);
        self.out.push_str("..");
        self.e(&r.hi);
    }

    /// `{ a = 1 }` inline (one assignment, no comments) or one assignment per line.
    fn body(&mut self, b: &PoseBody, inline_ok: bool) {
        if b.assignments.is_empty() && !self.comment_within(b.span) {
            self.out.push_str("{}");
            return;
        }
        if inline_ok && b.assignments.len() == 1 && !self.comment_within(b.span) {
            self.out.push_str("{ ");
            self.assignment(&b.assignments[0]);
            self.out.push_str(" }");
            return;
        }
        self.block(&b.assignments, b.span, |a| a.span.start, Self::assignment);
    }

    /// `{`, one line per item (`start` gives its offset, for the comments before it), `}`
    /// at `span`'s end.
    fn block<T>(
        &mut self,
        items: &[T],
        span: Span,
        start: impl Fn(&T) -> usize,
        mut line: impl FnMut(&mut Self, &T),
    ) {
        self.out.push('{');
        self.end_line();
        self.indent += 1;
        for x in items {
            self.begin(start(x));
            line(self, x);
            self.end_line();
        }
        self.indent -= 1;
        self.close(span);
    }

    fn assignment(&mut self, a: &Assignment) {
        self.out.push_str(&a.joint.name);
        if let Some(f) = &a.field {
            self.out.push('.');
            self.out.push_str(&f.name);
        }
        self.out.push_str(" = ");
        self.e(&a.value);
    }

    fn using(&mut self, u: &Using) {
        self.out.push_str("using ");
        self.out.push_str(&u.method.name);
        if u.has_parens || !u.params.is_empty() {
            self.params(&u.params);
        }
    }

    /// `(name: value, ...)`.
    fn params(&mut self, params: &[(Ident, Expr)]) {
        self.out.push('(');
        for (i, (n, v)) in params.iter().enumerate() {
            if i > 0 {
                self.out.push_str(", ");
            }
            self.out.push_str(&n.name);
            self.out.push_str(": ");
            self.e(v);
        }
        self.out.push(')');
    }

    /// ` = retarget "FILE" (name: value, ...)`.
    fn retarget(&mut self, r: &Retarget) {
        self.out.push_str(" = retarget \"");
        self.out.push_str(&r.path);
        self.out.push('"');
        if r.has_parens || !r.options.is_empty() {
            self.out.push_str(" (");
            for (i, (n, v)) in r.options.iter().enumerate() {
                if i > 0 {
                    self.out.push_str(", ");
                }
                self.out.push_str(&n.name);
                self.out.push_str(": ");
                match v {
                    RetargetValue::Text(t, _) => {
                        self.out.push('"');
                        self.out.push_str(t);
                        self.out.push('"');
                    }
                    RetargetValue::Expr(e) => self.e(e),
                }
            }
            self.out.push(')');
        }
    }

    fn goal(&mut self, g: &Goal) {
        self.out.push_str("ik ");
        self.out.push_str(&g.effector.name);
        self.out.push_str(" -> ");
        match &g.target {
            Target::Point(e) => self.e(e),
            Target::Path(p) => {
                self.out.push_str("path ");
                if let Some((m, _)) = p.mode {
                    self.out.push_str(m.as_str());
                    self.out.push(' ');
                }
                self.out.push('{');
                self.end_line();
                self.indent += 1;
                for (t, v) in &p.keys {
                    self.begin(t.span.start);
                    self.e(t);
                    self.out.push_str(": ");
                    self.e(v);
                    self.end_line();
                }
                self.indent -= 1;
                self.close(p.span);
            }
        }
        self.goal_options(&g.options);
    }

    /// ` orient ..`, ` weight ..`, ...: each option after a space.
    fn goal_options(&mut self, options: &[GoalOption]) {
        for o in options {
            self.out.push(' ');
            match o {
                GoalOption::Orient(e, _) => self.word_expr("orient ", e),
                GoalOption::Weight(e, _) => self.word_expr("weight ", e),
                GoalOption::Tolerance(e, _) => self.word_expr("tolerance ", e),
                GoalOption::Chain(id, _) => {
                    self.out.push_str("chain ");
                    self.out.push_str(&id.name);
                }
                GoalOption::Using(u) => self.using(u),
                GoalOption::Priority(e, _) => self.word_expr("priority ", e),
            }
        }
    }

    /// `balance over A, B [options]` or `balance over (x, y, z) [options]`.
    fn balance(&mut self, b: &Balance) {
        self.out.push_str("balance over ");
        match &b.support {
            BalanceSupport::Points(names) => {
                let names: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
                self.out.push_str(&names.join(", "));
            }
            BalanceSupport::Point(e) => self.e(e),
        }
        // The grammar's `balance_opt` takes `weight`, `tolerance` and `priority` only.
        self.goal_options(&b.options);
    }

    fn during(&mut self, during: &Range, blend: Option<&Expr>) {
        self.out.push_str(" during ");
        self.range(during);
        if let Some(b) = blend {
            self.out.push_str(" blend ");
            self.e(b);
        }
    }

    fn animation(&mut self, a: &Animation) {
        self.out
            .push_str(&format!("animation {} on {}", a.name.name, a.skeleton.name));
        if let Some(r) = &a.source {
            self.retarget(r);
            if a.stmts.is_empty() {
                self.end_line();
                return;
            }
        }
        self.out.push_str(" {");
        self.end_line();
        self.indent += 1;
        for st in &a.stmts {
            match st {
                AnimStmt::Fps(e, s) => {
                    self.begin(s.start);
                    self.out.push_str("fps ");
                    self.e(e);
                }
                AnimStmt::Loop(s) => {
                    self.begin(s.start);
                    self.out.push_str("loop");
                }
                AnimStmt::Clamp(s) => {
                    self.begin(s.start);
                    self.out.push_str("clamp");
                }
                AnimStmt::Interpolate {
                    joint, mode, span, ..
                } => {
                    self.begin(span.start);
                    self.out.push_str("interpolate ");
                    self.out
                        .push_str(joint.as_ref().map_or("*", |j| j.name.as_str()));
                    self.out.push(' ');
                    self.out.push_str(mode.as_str());
                }
                AnimStmt::Key(k) => self.key(k),
                AnimStmt::Track(t) => {
                    self.begin(t.span.start);
                    match &t.what {
                        Held::Ik(goal) => self.goal(goal),
                        Held::Pin(effector) => {
                            self.out.push_str("pin ");
                            self.out.push_str(&effector.name);
                        }
                        Held::Balance(balance) => self.balance(balance),
                    }
                    self.during(&t.during, t.blend.as_ref());
                }
                AnimStmt::PinAuto {
                    effectors,
                    params,
                    span,
                } => {
                    self.begin(span.start);
                    self.out.push_str("pin ");
                    for (i, e) in effectors.iter().enumerate() {
                        if i > 0 {
                            self.out.push_str(", ");
                        }
                        self.out.push_str(&e.name);
                    }
                    self.out.push_str(" auto");
                    if !params.is_empty() {
                        self.params(params);
                    }
                }
            }
            self.end_line();
        }
        self.indent -= 1;
        self.close(a.span);
        self.end_line();
    }

    /// `TIME: POSE` or `TIME: { .. }`, then its `ease` and `interpolate` options.
    fn key(&mut self, k: &Key) {
        self.begin(k.span.start);
        self.e(&k.time);
        self.out.push_str(": ");
        match &k.value {
            KeyValue::Pose(id) => self.out.push_str(&id.name),
            KeyValue::Partial(b) => self.body(b, true),
        }
        if let Some((e, _)) = &k.ease {
            self.out.push_str(" ease ");
            match e {
                Easing::In => self.out.push_str("in"),
                Easing::Out => self.out.push_str("out"),
                Easing::InOut => self.out.push_str("in-out"),
                Easing::CubicBezier(args) => {
                    self.out.push_str("cubic-bezier(");
                    for (i, x) in args.iter().enumerate() {
                        if i > 0 {
                            self.out.push_str(", ");
                        }
                        self.e(x);
                    }
                    self.out.push(')');
                }
            }
        }
        if let Some((m, _)) = k.interp {
            self.out.push_str(" interpolate ");
            self.out.push_str(m.as_str());
        }
    }

    /// `solve NAME from POSE [on SKELETON] [using ..] { goals }`.
    fn solve(&mut self, s: &Solve) {
        self.out
            .push_str(&format!("solve {} from {}", s.name.name, s.from.name));
        if let Some(sk) = &s.skeleton {
            self.out.push_str(" on ");
            self.out.push_str(&sk.name);
        }
        if let Some(u) = &s.using {
            self.out.push(' ');
            self.using(u);
        }
        self.out.push(' ');
        // Goals and `balance` statements in source order.
        let mut stmts: Vec<SolveStmt<'_>> = s.goals.iter().map(SolveStmt::Goal).collect();
        stmts.extend(s.balance.iter().map(SolveStmt::Balance));
        stmts.sort_by_key(SolveStmt::start);
        self.block(&stmts, s.span, SolveStmt::start, |f, st| match st {
            SolveStmt::Goal(g) => f.goal(g),
            SolveStmt::Balance(b) => f.balance(b),
        });
        self.end_line();
    }
}

/// A line of a solve body.
enum SolveStmt<'a> {
    Goal(&'a Goal),
    Balance(&'a Balance),
}

impl SolveStmt<'_> {
    fn start(&self) -> usize {
        match self {
            SolveStmt::Goal(g) => g.span.start,
            SolveStmt::Balance(b) => b.span.start,
        }
    }
}
