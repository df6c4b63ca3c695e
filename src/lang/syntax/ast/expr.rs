//! Expressions of the Kinema AST: numbers with units, arithmetic, function calls,
//! tuples and rotation literals.

use crate::lang::syntax::span::{Ident, Span};

/// A unit suffix written right after a number (`30deg`, `250ms`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unit {
    /// Degrees (angle).
    Deg,
    /// Radians (angle).
    Rad,
    /// Seconds (time).
    S,
    /// Milliseconds (time).
    Ms,
    /// Frames at the animation's `fps` (time).
    F,
    /// Metres (length).
    M,
    /// Centimetres (length).
    Cm,
    /// Millimetres (length).
    Mm,
    /// Metres per second (speed): `0.3m/s`.
    MPerS,
    /// Centimetres per second (speed): `30cm/s`.
    CmPerS,
    /// Kilograms (mass): `8kg`.
    Kg,
    /// Grams (mass): `450g`.
    G,
}

impl Unit {
    /// Every unit, the one table the parser, the checker and the messages read.
    pub const ALL: [Unit; 12] = [
        Unit::Deg,
        Unit::Rad,
        Unit::S,
        Unit::Ms,
        Unit::F,
        Unit::M,
        Unit::Cm,
        Unit::Mm,
        Unit::MPerS,
        Unit::CmPerS,
        Unit::Kg,
        Unit::G,
    ];

    /// What the unit measures: "angle", "time", "length", "speed" or "mass".
    #[must_use]
    pub const fn quantity(self) -> &'static str {
        match self {
            Unit::Deg | Unit::Rad => "angle",
            Unit::S | Unit::Ms | Unit::F => "time",
            Unit::M | Unit::Cm | Unit::Mm => "length",
            Unit::MPerS | Unit::CmPerS => "speed",
            Unit::Kg | Unit::G => "mass",
        }
    }

    /// "deg, rad (angles), s, ms, f (times), m, cm, mm (lengths)", from [`Unit::ALL`].
    #[must_use]
    pub fn listing() -> String {
        let mut groups: Vec<(&str, Vec<&str>)> = Vec::new();
        for u in Self::ALL {
            match groups.last_mut() {
                Some((q, names)) if *q == u.quantity() => names.push(u.as_str()),
                _ => groups.push((u.quantity(), vec![u.as_str()])),
            }
        }
        groups
            .iter()
            .map(|(q, names)| format!("{} ({q}s)", names.join(", ")))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The unit a misspelt suffix most likely means: the closest by edit distance
    /// (`degs` -> `deg`), else the longest unit of two letters or more that starts it
    /// (`degrees` -> `deg`, `msec` -> `ms`).
    #[must_use]
    pub fn closest(word: &str) -> Option<Unit> {
        let names = Self::ALL.map(Unit::as_str);
        if let Some(c) = crate::lang::suggest::closest(word, names) {
            return Self::from_suffix(c);
        }
        Self::ALL
            .into_iter()
            .filter(|u| u.as_str().len() >= 2 && word.starts_with(u.as_str()))
            .max_by_key(|u| u.as_str().len())
    }

    /// The suffix as written.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Unit::Deg => "deg",
            Unit::Rad => "rad",
            Unit::S => "s",
            Unit::Ms => "ms",
            Unit::F => "f",
            Unit::M => "m",
            Unit::Cm => "cm",
            Unit::Mm => "mm",
            Unit::MPerS => "m/s",
            Unit::CmPerS => "cm/s",
            Unit::Kg => "kg",
            Unit::G => "g",
        }
    }

    /// Parses a suffix.
    #[must_use]
    pub fn from_suffix(s: &str) -> Option<Unit> {
        Self::ALL.into_iter().find(|u| u.as_str() == s)
    }
}

/// A binary arithmetic operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

impl BinOp {
    /// The operator as written.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }

    /// Binding power: 1 for `+ -`, 2 for `* /`.
    #[must_use]
    pub const fn precedence(self) -> u8 {
        match self {
            BinOp::Add | BinOp::Sub => 1,
            BinOp::Mul | BinOp::Div => 2,
        }
    }
}

/// An Euler rotation order: the axes in the order the rotations are applied, about the
/// parent's fixed axes (extrinsic). `XYZ` is `R = Rz(c) * Ry(b) * Rx(a)` (CONVENTIONS.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RotOrder {
    /// Axis indices (0 = X, 1 = Y, 2 = Z) in application order.
    pub axes: [u8; 3],
}

impl RotOrder {
    /// Every order the grammar accepts: the six Tait-Bryan orders, then the six proper ones.
    pub const NAMES: [&'static str; 12] = [
        "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ",
    ];

    /// Parses `XYZ`, `ZXY`, ..., the six Tait-Bryan and six proper orders.
    #[must_use]
    pub fn parse(s: &str) -> Option<RotOrder> {
        let b = s.as_bytes();
        if b.len() != 3 {
            return None;
        }
        let mut axes = [0u8; 3];
        for (slot, c) in axes.iter_mut().zip(b) {
            *slot = match c {
                b'X' => 0,
                b'Y' => 1,
                b'Z' => 2,
                _ => return None,
            };
        }
        let ok = axes[0] != axes[1] && axes[1] != axes[2];
        ok.then_some(RotOrder { axes })
    }

    /// True for the six Tait-Bryan orders (three distinct axes).
    #[must_use]
    pub const fn is_tait_bryan(self) -> bool {
        self.axes[0] != self.axes[2]
    }

    /// The order's name, e.g. `"ZXY"`.
    #[must_use]
    pub fn name(self) -> String {
        self.axes
            .iter()
            .map(|a| ['X', 'Y', 'Z'][usize::from(*a % 3)])
            .collect()
    }
}

/// The named axes, as written (the grammar's `axis_name`): the unit axes and their negatives.
pub const AXIS_NAMES: [&str; 6] = ["x", "y", "z", "-x", "-y", "-z"];

/// An axis: a named unit axis (`x`, `-z`) or a vector expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Axis {
    /// `x`, `y`, `z` (index 0..3), possibly negated.
    Named {
        /// 0 = X, 1 = Y, 2 = Z.
        index: u8,
        /// True for `-x` and friends.
        negative: bool,
        /// Where it is written.
        span: Span,
    },
    /// A vector expression such as `(1, 1, 0)` (normalised by the checker).
    Vector(Expr),
}

impl Axis {
    /// Where the axis is written.
    #[must_use]
    pub fn span(&self) -> Span {
        match self {
            Axis::Named { span, .. } => *span,
            Axis::Vector(e) => e.span,
        }
    }
}

/// An expression with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it is written.
    pub span: Span,
}

/// The kinds of expression.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A non-negative literal with an optional unit (`0.3`, `30deg`).
    Number {
        /// The number as written, before unit conversion.
        value: f64,
        /// The unit suffix, if any.
        unit: Option<Unit>,
    },
    /// A reference to a `let` constant (or `pi`).
    Var(Ident),
    /// Unary minus.
    Neg(Box<Expr>),
    /// A binary operation.
    Binary {
        /// The operator.
        op: BinOp,
        /// Left operand.
        lhs: Box<Expr>,
        /// Right operand.
        rhs: Box<Expr>,
    },
    /// A function call such as `sin(30deg)`.
    Call {
        /// The function name.
        name: Ident,
        /// The arguments.
        args: Vec<Expr>,
    },
    /// A tuple or vector of two or more elements: `(0, 1.2, 0)`, `(10deg, 0deg)`.
    Tuple(Vec<Expr>),
    /// `quat(w, x, y, z)`: a quaternion written scalar first.
    Quat(Box<[Expr; 4]>),
    /// `rot(axis, angle)`: a rotation by `angle` about `axis`.
    Rot {
        /// The rotation axis (normalised by the checker).
        axis: Box<Axis>,
        /// The angle.
        angle: Box<Expr>,
    },
    /// `euler(ORDER, a, b, c)`: extrinsic Euler angles, `a` about the first axis of ORDER.
    Euler {
        /// The order.
        order: RotOrder,
        /// Span of the order name.
        order_span: Span,
        /// The three angles.
        angles: Box<[Expr; 3]>,
    },
}
