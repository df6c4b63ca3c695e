//! Building the [`Index`]: the program's definitions first (from the checker's lists),
//! then one walk over each file's syntax tree that resolves every name the grammar puts
//! there against them, each joint against the skeleton in scope.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::lang::ast::{
    AnimStmt, Axis, Balance, BalanceSupport, Easing, Expr, ExprKind, Goal, GoalOption, Held, Ident,
    Item, Joint, JointKind, KeyValue, LimitItem, PoseBase, PoseBody, RetargetValue, Span, Target,
    Unit,
};
use crate::lang::check::program::{JointKindDef, Origin, Program};
use crate::lang::index::{Index, JointTypeAt, NumberLit, Occurrence, Symbol, SymbolKind};
use crate::lang::source::resolve;

struct Builder<'p> {
    program: &'p Program,
    index: Index,
    skeletons: HashMap<String, usize>,
    poses: HashMap<String, usize>,
    animations: HashMap<String, usize>,
    constants: HashMap<String, usize>,
    /// `(skeleton, joint)` -> symbol.
    joints: HashMap<(usize, usize), usize>,
    /// Program skeleton -> symbol, likewise poses and animations.
    skeleton_sym: Vec<usize>,
    pose_sym: Vec<usize>,
    anim_sym: Vec<usize>,
    files: HashMap<PathBuf, usize>,
    /// The file being walked.
    file: usize,
    /// The `fps` of the animation being walked.
    fps: Option<f64>,
}

pub(super) fn build(program: &Program) -> Index {
    let mut b = Builder {
        program,
        index: Index::default(),
        skeletons: HashMap::new(),
        poses: HashMap::new(),
        animations: HashMap::new(),
        constants: HashMap::new(),
        joints: HashMap::new(),
        skeleton_sym: Vec::new(),
        pose_sym: Vec::new(),
        anim_sym: Vec::new(),
        files: HashMap::new(),
        file: 0,
        fps: None,
    };
    b.definitions();
    let files: Vec<Vec<Item>> = program
        .files
        .iter()
        .map(|sf| {
            let src = sf.inner();
            match crate::lang::syntax::parse(src) {
                Ok(ast) => ast.items,
                Err(_) => crate::lang::syntax::recover::recover(src).items,
            }
        })
        .collect();
    // Constants first: a file may name one its import (a later file here) declares.
    for (file, items) in files.iter().enumerate() {
        b.file = file;
        for item in items {
            if let Item::Let(l) = item {
                b.constant(&l.name);
            }
        }
    }
    for (file, items) in files.iter().enumerate() {
        b.file = file;
        for item in items {
            b.item(item);
        }
    }
    b.index.items = files;
    let mut index = b.index;
    index
        .occurrences
        .sort_by_key(|o| (o.file, o.span.start, o.span.end));
    index.occurrences.dedup();
    index.numbers.sort_by_key(|n| (n.file, n.span.start));
    index
}

impl Builder<'_> {
    fn symbol(&mut self, s: Symbol) -> usize {
        if let Some(o) = s.def {
            self.index.occurrences.push(Occurrence {
                symbol: self.index.symbols.len(),
                file: o.file,
                span: o.span,
                is_def: true,
            });
        }
        self.index.symbols.push(s);
        self.index.symbols.len() - 1
    }

    /// The symbol of the `i`-th skeleton, pose or animation of its kind, defined where the
    /// checker says it is declared.
    fn item_symbol(&mut self, kind: SymbolKind, name: &str, origin: Origin, i: usize) -> usize {
        self.symbol(Symbol {
            kind,
            name: name.to_owned(),
            def: Some(origin),
            target: Some((i, 0)),
            path: None,
        })
    }

    /// The checker's skeletons (with their joints), poses and animations; the first of a
    /// duplicated name is the one names resolve to, as in the checker.
    fn definitions(&mut self) {
        let p = self.program;
        for (i, s) in p.skeletons.iter().enumerate() {
            let sym = self.item_symbol(SymbolKind::Skeleton, &s.name, s.origin, i);
            self.skeleton_sym.push(sym);
            self.skeletons.entry(s.name.clone()).or_insert(i);
            for (j, joint) in s.joints.iter().enumerate() {
                let kind = if joint.kind == JointKindDef::Effector {
                    SymbolKind::Effector
                } else {
                    SymbolKind::Joint
                };
                // A generated joint's origin is its `generate` item: no name is written.
                let written = p.files.get(joint.origin.file).is_some_and(|f| {
                    f.inner()
                        .get(joint.origin.span.start..joint.origin.span.end)
                        .is_some_and(|t| t == joint.name)
                });
                let sym = self.symbol(Symbol {
                    kind,
                    name: joint.name.clone(),
                    def: written.then_some(joint.origin),
                    target: Some((i, j)),
                    path: None,
                });
                self.joints.insert((i, j), sym);
            }
        }
        for (i, pose) in p.poses.iter().enumerate() {
            let kind = if pose.solve.is_some() {
                SymbolKind::Solve
            } else {
                SymbolKind::Pose
            };
            let sym = self.item_symbol(kind, &pose.name, pose.origin, i);
            self.pose_sym.push(sym);
            self.poses.entry(pose.name.clone()).or_insert(i);
        }
        for (i, a) in p.animations.iter().enumerate() {
            let sym = self.item_symbol(SymbolKind::Animation, &a.name, a.origin, i);
            self.anim_sym.push(sym);
            self.animations.entry(a.name.clone()).or_insert(i);
        }
    }

    /// A `let`: the first of a name defines it; a second is a duplicate, still an
    /// occurrence of it.
    fn constant(&mut self, name: &Ident) {
        if let Some(&sym) = self.constants.get(&name.name) {
            self.occur(sym, name.span, false);
            return;
        }
        let s = self.symbol(Symbol {
            kind: SymbolKind::Constant,
            name: name.name.clone(),
            def: Some(Origin {
                file: self.file,
                span: name.span,
            }),
            target: None,
            path: None,
        });
        self.constants.insert(name.name.clone(), s);
    }

    fn occur(&mut self, symbol: usize, span: Span, is_def: bool) {
        self.index.occurrences.push(Occurrence {
            symbol,
            file: self.file,
            span,
            is_def,
        });
    }

    fn path(&self) -> PathBuf {
        PathBuf::from(self.program.files[self.file].name())
    }

    /// A file named at `span` by `import` or `generate`.
    fn file_ref(&mut self, rel: &str, span: Span) {
        let target = resolve(&self.path(), rel);
        let sym = match self.files.get(&target) {
            Some(&s) => s,
            None => {
                let file = self
                    .program
                    .files
                    .iter()
                    .position(|f| Path::new(f.name()) == target);
                let s = self.symbol(Symbol {
                    kind: SymbolKind::File,
                    name: rel.to_owned(),
                    def: file.map(|file| Origin {
                        file,
                        span: Span::new(0, 0),
                    }),
                    target: None,
                    path: Some(target.clone()),
                });
                self.files.insert(target, s);
                s
            }
        };
        self.occur(sym, span, false);
    }

    fn skeleton_ref(&mut self, id: &Ident) -> Option<usize> {
        let &i = self.skeletons.get(&id.name)?;
        let sym = self.skeleton_sym[i];
        self.occur(sym, id.span, false);
        Some(i)
    }

    fn pose_ref(&mut self, id: &Ident) -> Option<usize> {
        let &i = self.poses.get(&id.name)?;
        let sym = self.pose_sym[i];
        self.occur(sym, id.span, false);
        Some(i)
    }

    fn joint_ref(&mut self, skeleton: Option<usize>, id: &Ident) {
        let Some(s) = skeleton else { return };
        let Some(j) = self.program.skeletons[s].find(&id.name) else {
            return;
        };
        if let Some(&sym) = self.joints.get(&(s, j)) {
            self.occur(sym, id.span, false);
        }
    }

    /// The program skeleton declared by the item whose name is at `span` in this file.
    fn skeleton_declared_at(&self, span: Span) -> Option<usize> {
        let file = self.file;
        self.program
            .skeletons
            .iter()
            .position(|s| s.origin.file == file && s.origin.span.start == span.start)
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Import(i) => self.file_ref(&i.path, i.path_span),
            Item::Let(l) => self.expr(&l.value, None),
            Item::Skeleton(s) => {
                let skel = self.skeleton_declared_at(s.name.span);
                self.joint_tree(&s.root, skel);
            }
            Item::Generate(g) => {
                self.file_ref(&g.path, g.path_span);
                for (_, e) in &g.args {
                    self.expr(e, None);
                }
            }
            Item::Pose(p) => {
                let skel = self.skeleton_ref(&p.skeleton);
                if let Some(PoseBase::Pose(base)) = &p.base {
                    self.pose_ref(base);
                }
                self.pose_body(&p.body, skel);
            }
            Item::Solve(s) => {
                let from = self.pose_ref(&s.from);
                let skel = match &s.skeleton {
                    Some(id) => self.skeleton_ref(id),
                    None => from.and_then(|p| self.program.poses.get(p).map(|p| p.skeleton)),
                };
                if let Some(u) = &s.using {
                    self.using(&u.params);
                }
                for g in &s.goals {
                    self.goal(g, skel);
                }
                for b in &s.balance {
                    self.balance(b, skel);
                }
            }
            Item::Animation(a) => {
                let skel = self.skeleton_ref(&a.skeleton);
                self.fps = self
                    .animations
                    .get(&a.name.name)
                    .and_then(|&i| self.program.animations.get(i))
                    .and_then(|d| d.fps);
                if let Some(r) = &a.source {
                    self.file_ref(&r.path, r.path_span);
                    for (name, v) in &r.options {
                        match v {
                            // The map file is a file of the program, as the motion is.
                            RetargetValue::Text(text, span) if name.name == "map" => {
                                self.file_ref(text, *span);
                            }
                            RetargetValue::Text(..) => {}
                            RetargetValue::Expr(e) => self.expr(e, None),
                        }
                    }
                }
                for st in &a.stmts {
                    self.anim_stmt(st, skel);
                }
                self.fps = None;
            }
        }
    }

    /// A skeleton's joints (their names are definitions, made from the program) and
    /// their values; walked with a stack, as trees may be 120,000 deep.
    fn joint_tree(&mut self, root: &Joint, skel: Option<usize>) {
        let mut stack = vec![root];
        while let Some(j) = stack.pop() {
            if let (Some(s), JointKind::Joint(t)) = (skel, &j.kind)
                && let Some(k) = self.program.skeletons[s].find(&j.name.name)
            {
                self.index.joint_types.push(JointTypeAt {
                    file: self.file,
                    span: t.span,
                    joint: (s, k),
                });
            }
            for e in [&j.offset, &j.rest].into_iter().flatten() {
                self.expr(e, None);
            }
            if let Some(m) = &j.mass {
                for e in std::iter::once(&m.value).chain(&m.com) {
                    self.expr(e, None);
                }
            }
            if let Some(l) = &j.limits {
                for item in &l.items {
                    match item {
                        LimitItem::Range(r) | LimitItem::Twist(r, _) => {
                            self.expr(&r.lo, None);
                            self.expr(&r.hi, None);
                        }
                        LimitItem::Swing(e, _) => self.expr(e, None),
                    }
                }
            }
            stack.extend(j.children.iter().rev());
        }
    }

    fn pose_body(&mut self, body: &PoseBody, skel: Option<usize>) {
        for a in &body.assignments {
            self.joint_ref(skel, &a.joint);
            self.expr(&a.value, None);
        }
    }

    fn using(&mut self, params: &[(Ident, Expr)]) {
        for (_, e) in params {
            self.expr(e, None);
        }
    }

    fn goal(&mut self, g: &Goal, skel: Option<usize>) {
        self.joint_ref(skel, &g.effector);
        match &g.target {
            Target::Point(e) => self.expr(e, None),
            Target::Path(p) => {
                for (t, e) in &p.keys {
                    self.expr(t, self.fps);
                    self.expr(e, None);
                }
            }
        }
        for o in &g.options {
            match o {
                GoalOption::Orient(e, _) | GoalOption::Weight(e, _) => self.expr(e, None),
                GoalOption::Tolerance(e, _) | GoalOption::Priority(e, _) => self.expr(e, None),
                GoalOption::Chain(id, _) => self.joint_ref(skel, id),
                GoalOption::Using(u) => self.using(&u.params),
            }
        }
    }

    /// `balance over A, B | (x, y, z) [options]`: the support points are joint references.
    fn balance(&mut self, b: &Balance, skel: Option<usize>) {
        match &b.support {
            BalanceSupport::Points(names) => {
                for n in names {
                    self.joint_ref(skel, n);
                }
            }
            BalanceSupport::Point(e) => self.expr(e, None),
        }
        for o in &b.options {
            if let GoalOption::Weight(ref e, _)
            | GoalOption::Tolerance(ref e, _)
            | GoalOption::Priority(ref e, _) = *o
            {
                self.expr(e, None);
            }
        }
    }

    fn anim_stmt(&mut self, st: &AnimStmt, skel: Option<usize>) {
        let fps = self.fps;
        match st {
            AnimStmt::Fps(e, _) => self.expr(e, None),
            AnimStmt::Loop(_) | AnimStmt::Clamp(_) => {}
            AnimStmt::Interpolate { joint, .. } => {
                if let Some(id) = joint {
                    self.joint_ref(skel, id);
                }
            }
            AnimStmt::Key(k) => {
                self.expr(&k.time, fps);
                match &k.value {
                    KeyValue::Pose(id) => {
                        self.pose_ref(id);
                    }
                    KeyValue::Partial(body) => self.pose_body(body, skel),
                }
                if let Some((Easing::CubicBezier(xs), _)) = &k.ease {
                    for e in xs.iter() {
                        self.expr(e, None);
                    }
                }
            }
            AnimStmt::Track(t) => {
                match &t.what {
                    Held::Ik(goal) => self.goal(goal, skel),
                    Held::Pin(effector) => self.joint_ref(skel, effector),
                    Held::Balance(balance) => self.balance(balance, skel),
                }
                self.times(&t.during.lo, &t.during.hi, t.blend.as_ref());
            }
            AnimStmt::PinAuto {
                effectors, params, ..
            } => {
                for e in effectors {
                    self.joint_ref(skel, e);
                }
                let fps = self.fps;
                for (_, e) in params {
                    self.expr(e, fps);
                }
            }
        }
    }

    fn times(&mut self, lo: &Expr, hi: &Expr, blend: Option<&Expr>) {
        let fps = self.fps;
        for e in [Some(lo), Some(hi), blend].into_iter().flatten() {
            self.expr(e, fps);
        }
    }

    /// Constants named in `e`, and its number literals (`fps` for `f` units).
    fn expr(&mut self, e: &Expr, fps: Option<f64>) {
        match &e.kind {
            ExprKind::Number { value, unit } => self.index.numbers.push(NumberLit {
                file: self.file,
                span: e.span,
                value: *value,
                unit: *unit,
                fps: fps.filter(|_| *unit == Some(Unit::F)),
            }),
            ExprKind::Var(id) => {
                if let Some(&sym) = self.constants.get(&id.name) {
                    self.occur(sym, id.span, false);
                }
            }
            ExprKind::Neg(x) => self.expr(x, fps),
            ExprKind::Binary { lhs, rhs, .. } => {
                self.expr(lhs, fps);
                self.expr(rhs, fps);
            }
            ExprKind::Call { args, .. } | ExprKind::Tuple(args) => {
                for a in args {
                    self.expr(a, fps);
                }
            }
            ExprKind::Quat(xs) => {
                for a in xs.iter() {
                    self.expr(a, fps);
                }
            }
            ExprKind::Rot { axis, angle } => {
                if let Axis::Vector(v) = axis.as_ref() {
                    self.expr(v, fps);
                }
                self.expr(angle, fps);
            }
            ExprKind::Euler { angles, .. } => {
                for a in angles.iter() {
                    self.expr(a, fps);
                }
            }
        }
    }
}
