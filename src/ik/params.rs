//! The one table of IK methods and their parameters ([`METHODS`]): name, unit, range and
//! default of every parameter. The language's checker and evaluator, the REPL's `:ik`, Rhai's
//! `solve()`, completion, the README and the error messages all read it, so a parameter is
//! accepted everywhere or nowhere, and an accepted parameter always reaches the solver
//! ([`MethodConfig::solver`]).

use glam::DVec3;

use super::method::Configured;
use super::{
    Ccd, Damping, Dls, Fabrik, IkGoal, IkSolver, JacobianTranspose, Method, PseudoInverse, TwoBone,
    WeightedPseudoInverse,
};

/// What a parameter measures, and so how it is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamUnit {
    /// A whole number (iterations).
    Count,
    /// Metres.
    Length,
    /// Radians.
    Angle,
    /// A bare number without a unit (a fraction, a factor).
    Ratio,
    /// A per-coordinate step: radians for a rotation, metres for a slide (a bare number).
    Coordinate,
    /// A per-coordinate step: radians for a rotation, reach lengths for a slide (a bare
    /// number; the solvers that measure a slide's column in reaches, see
    /// `IkProblem::slide_columns_in_reach_units`).
    ReachStep,
    /// A direction in world space, `(x, y, z)`.
    Direction,
}

impl ParamUnit {
    /// The unit as the docs and messages write it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Count => "count",
            Self::Length => "m",
            Self::Angle => "rad",
            Self::Ratio => "ratio",
            Self::Coordinate => "rad or m",
            Self::ReachStep => "rad or reach lengths",
            Self::Direction => "direction",
        }
    }
}

/// A parameter's value: a number in SI units, or a direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    /// A number (SI units: metres, radians).
    Number(f64),
    /// A world-space direction.
    Direction(DVec3),
}

/// One parameter of one method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// The name as written: `max_iters`.
    pub name: &'static str,
    /// What it measures.
    pub unit: ParamUnit,
    /// Smallest accepted value (a number's; ignored for a direction).
    pub min: f64,
    /// Whether `min` itself is refused (`> min` rather than `>= min`).
    pub min_exclusive: bool,
    /// Largest accepted value (inclusive).
    pub max: f64,
    /// The default as the docs write it (`200`, `adaptive`, `none`).
    pub default: &'static str,
    /// A value the docs show, far enough from the default to change a solve (the table's
    /// test sets every parameter to it and checks that the result changed).
    pub example: ParamValue,
    /// What it does, one line.
    pub doc: &'static str,
}

impl ParamSpec {
    /// The accepted range as text: `1 to 10000`, `> 0 and <= 1`.
    #[must_use]
    pub fn range_text(&self) -> String {
        let num = |v: f64| {
            if v == f64::INFINITY {
                "inf".to_owned()
            } else {
                format!("{v}")
            }
        };
        match (self.unit, self.min_exclusive) {
            (ParamUnit::Direction, _) => "any non-zero (x, y, z)".to_owned(),
            (_, true) => format!("> {} and <= {}", num(self.min), num(self.max)),
            (_, false) => format!("{} to {}", num(self.min), num(self.max)),
        }
    }

    /// `value` when it is of this parameter's kind and in its range.
    ///
    /// # Errors
    /// A sentence saying what is accepted.
    pub fn check(&self, value: ParamValue) -> Result<ParamValue, String> {
        match (self.unit, value) {
            (ParamUnit::Direction, ParamValue::Direction(d)) => {
                if d.is_finite() && d.length() > 1e-12 {
                    Ok(value)
                } else {
                    Err(format!("`{}` must be a non-zero direction", self.name))
                }
            }
            (ParamUnit::Direction, ParamValue::Number(_)) => {
                Err(format!("`{}` takes a direction (x, y, z)", self.name))
            }
            (_, ParamValue::Direction(_)) => Err(format!(
                "`{}` takes a number ({}), not a direction",
                self.name,
                self.unit.name()
            )),
            (unit, ParamValue::Number(v)) => {
                let whole = unit != ParamUnit::Count || v.fract() == 0.0;
                let low = if self.min_exclusive {
                    v > self.min
                } else {
                    v >= self.min
                };
                if v.is_finite() && whole && low && v <= self.max {
                    Ok(value)
                } else {
                    let what = if unit == ParamUnit::Count {
                        "a whole number from"
                    } else {
                        "a number"
                    };
                    let range = if unit == ParamUnit::Count {
                        self.range_text()
                    } else {
                        format!("({}) {}", unit.name(), self.range_text())
                    };
                    Err(format!("`{}` must be {what} {range}, found {v}", self.name))
                }
            }
        }
    }
}

/// One method: its names, its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodSpec {
    /// The method.
    pub method: Method,
    /// The name the language, the REPL and Rhai write: `dls`, `two_bone`.
    pub name: &'static str,
    /// Other accepted spellings (the IK bench's ids: `jt`, `two-bone`).
    pub aliases: &'static [&'static str],
    /// What it is, one line.
    pub doc: &'static str,
    /// Its parameters.
    pub params: &'static [ParamSpec],
    /// Pairs of parameters that cannot be given together (one overrides the other).
    pub conflicts: &'static [(&'static str, &'static str)],
}

impl MethodSpec {
    /// The parameter named `name`.
    #[must_use]
    pub fn param(&self, name: &str) -> Option<&'static ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }

    /// The parameter names, comma-separated (for messages).
    #[must_use]
    pub fn param_list(&self) -> String {
        if self.params.is_empty() {
            return "no parameters".to_owned();
        }
        let names: Vec<&str> = self.params.iter().map(|p| p.name).collect();
        names.join(", ")
    }
}

/// Most iterations one solve may be given (a native solve is not interrupted, so the
/// budget is bounded here, for scripts, REPL lines and Rhai alike).
pub const MAX_ITERATIONS: usize = 10_000;

/// Iterations of a solve when `max_iters` is not given.
pub const DEFAULT_ITERATIONS: usize = 200;

const MAX_ITERS: ParamSpec = ParamSpec {
    name: "max_iters",
    unit: ParamUnit::Count,
    min: 1.0,
    min_exclusive: false,
    max: MAX_ITERATIONS as f64,
    default: "200",
    example: ParamValue::Number(1.0),
    doc: "iteration budget, restarts included",
};

const TOLERANCE: ParamSpec = ParamSpec {
    name: "tolerance",
    unit: ParamUnit::Length,
    min: 0.0,
    min_exclusive: true,
    max: 1.0,
    default: "1e-5",
    example: ParamValue::Number(0.05),
    doc: "position tolerance of every goal that does not give its own",
};

/// `max_step` of the solvers that step in the chain's reach lengths (dls, pinv): a slide's
/// step is a fraction of the reach, so the same number suits a rig of any size.
const fn max_step(default: &'static str) -> ParamSpec {
    ParamSpec {
        name: "max_step",
        unit: ParamUnit::ReachStep,
        min: 0.0,
        min_exclusive: true,
        max: 10.0,
        default,
        example: ParamValue::Number(0.01),
        doc: "largest change of any angle in one iteration, and of a slide in reach lengths",
    }
}

/// `max_step` of the Jacobian transpose, whose slide steps are in metres.
const MAX_STEP_METRES: ParamSpec = ParamSpec {
    unit: ParamUnit::Coordinate,
    doc: "largest change of any angle (rad) or slide (m) in one iteration",
    ..max_step("0.2")
};

const DAMPING_FIXED: ParamSpec = ParamSpec {
    name: "damping",
    unit: ParamUnit::Ratio,
    min: 0.0,
    min_exclusive: false,
    max: 10.0,
    default: "adaptive",
    example: ParamValue::Number(0.5),
    doc: "a fixed damping λ as a fraction of the chain's reach (λ = damping × reach; competes with the Jacobian's singular values)",
};

const CUTOFF: ParamSpec = ParamSpec {
    name: "cutoff",
    unit: ParamUnit::Ratio,
    min: 0.0,
    min_exclusive: false,
    max: 0.999,
    default: "1e-3",
    example: ParamValue::Number(0.9),
    doc: "singular values below cutoff x the largest count as zero",
};

/// Every IK method with its parameters, the default ([`Method::Dls`]) first.
pub const METHODS: [MethodSpec; 8] = [
    MethodSpec {
        method: Method::Dls,
        name: "dls",
        aliases: &[],
        doc: "damped least squares, adaptive damping unless `damping` is given (the default)",
        params: &[
            MAX_ITERS,
            TOLERANCE,
            DAMPING_FIXED,
            ParamSpec {
                name: "bias",
                unit: ParamUnit::Ratio,
                min: 0.0,
                min_exclusive: false,
                max: 1.0,
                default: "1e-6",
                example: ParamValue::Number(0.5),
                doc: "constant part of the adaptive damping, relative to the squared reach",
            },
            max_step("0.8"),
        ],
        conflicts: &[("damping", "bias")],
    },
    MethodSpec {
        method: Method::DlsFixed,
        name: "dls_fixed",
        aliases: &["dls-fixed"],
        doc: "damped least squares with a fixed damping, a fraction of the chain's reach",
        params: &[
            MAX_ITERS,
            TOLERANCE,
            ParamSpec {
                default: "0.02",
                ..DAMPING_FIXED
            },
            max_step("0.8"),
        ],
        conflicts: &[],
    },
    MethodSpec {
        method: Method::JacobianTranspose,
        name: "transpose",
        aliases: &["jt"],
        doc: "Jacobian transpose (steepest descent with Buss's step)",
        params: &[MAX_ITERS, TOLERANCE, MAX_STEP_METRES],
        conflicts: &[],
    },
    MethodSpec {
        method: Method::PseudoInverse,
        name: "pinv",
        aliases: &[],
        doc: "pseudo-inverse (SVD with a cut-off)",
        params: &[MAX_ITERS, TOLERANCE, CUTOFF, max_step("0.2")],
        conflicts: &[],
    },
    MethodSpec {
        method: Method::WeightedPseudoInverse,
        name: "wpinv",
        aliases: &[],
        doc: "weighted pseudo-inverse (unit weights)",
        params: &[MAX_ITERS, TOLERANCE, CUTOFF, max_step("0.2")],
        conflicts: &[],
    },
    MethodSpec {
        method: Method::Ccd,
        name: "ccd",
        aliases: &[],
        doc: "cyclic coordinate descent",
        params: &[
            MAX_ITERS,
            TOLERANCE,
            ParamSpec {
                name: "damping",
                unit: ParamUnit::Ratio,
                min: 0.0,
                min_exclusive: true,
                max: 1.0,
                default: "1",
                example: ParamValue::Number(0.2),
                doc: "fraction of each joint's optimal angle applied",
            },
            ParamSpec {
                name: "max_angle",
                unit: ParamUnit::Angle,
                min: 0.0,
                min_exclusive: true,
                max: std::f64::consts::PI,
                default: "pi",
                example: ParamValue::Number(0.02),
                doc: "largest turn of one joint axis in one update",
            },
        ],
        conflicts: &[],
    },
    MethodSpec {
        method: Method::Fabrik,
        name: "fabrik",
        aliases: &[],
        doc: "FABRIK (position goals; chains of ball joints, or planar ones)",
        params: &[MAX_ITERS, TOLERANCE],
        conflicts: &[],
    },
    MethodSpec {
        method: Method::TwoBone,
        name: "two_bone",
        aliases: &["two-bone"],
        doc: "analytic two-bone (law of cosines), one goal",
        params: &[
            ParamSpec {
                name: "pole",
                unit: ParamUnit::Direction,
                min: 0.0,
                min_exclusive: false,
                max: 0.0,
                default: "none (keeps the bend plane)",
                example: ParamValue::Direction(DVec3::new(1.0, 0.0, 0.0)),
                doc: "world direction the middle joint bends toward",
            },
            ParamSpec {
                name: "weight",
                unit: ParamUnit::Ratio,
                min: 0.0,
                min_exclusive: false,
                max: 1.0,
                default: "1",
                example: ParamValue::Number(0.5),
                doc: "blend from the start pose (0) to the solution (1)",
            },
        ],
        conflicts: &[],
    },
];

/// The method named `name` (its name or an alias).
#[must_use]
pub fn find_method(name: &str) -> Option<&'static MethodSpec> {
    METHODS
        .iter()
        .find(|m| m.name == name || m.aliases.contains(&name))
}

/// The method whose language name is `name` (`dls`, `two_bone`): scripts, the REPL and Rhai
/// write one spelling each; the aliases are the IK bench's ids only.
#[must_use]
pub fn find_language_method(name: &str) -> Option<&'static MethodSpec> {
    METHODS.iter().find(|m| m.name == name)
}

/// The methods' names, comma-separated (for messages).
#[must_use]
pub fn method_list() -> String {
    let names: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
    names.join(", ")
}

/// Most parameters one method has.
const MAX_PARAMS: usize = 6;

/// A method with some of its parameters set, validated against [`METHODS`].
///
/// # Invariants
/// Every set value passed [`ParamSpec::check`] and no two conflicting parameters are set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodConfig {
    /// The method.
    pub method: Method,
    values: [Option<ParamValue>; MAX_PARAMS],
}

impl MethodConfig {
    /// `method` with every parameter at its default.
    #[must_use]
    pub fn new(method: Method) -> Self {
        Self {
            method,
            values: [None; MAX_PARAMS],
        }
    }

    /// The method's row of [`METHODS`].
    #[must_use]
    pub fn spec(&self) -> &'static MethodSpec {
        self.method.spec()
    }

    /// Sets parameter `name` to `value`.
    ///
    /// # Errors
    /// A sentence when the method has no such parameter, the value is of the wrong kind or
    /// out of range, or a conflicting parameter is already set.
    pub fn set(&mut self, name: &str, value: ParamValue) -> Result<(), String> {
        let spec = self.spec();
        let Some(i) = spec.params.iter().position(|p| p.name == name) else {
            return Err(format!(
                "`{}` has no parameter `{name}`; it takes: {}",
                spec.name,
                spec.param_list()
            ));
        };
        let value = spec.params[i].check(value)?;
        for (a, b) in spec.conflicts {
            let other = if *a == name {
                b
            } else if *b == name {
                a
            } else {
                continue;
            };
            if self.get(other).is_some() {
                return Err(format!(
                    "`{name}` and `{other}` of `{}` cannot be given together: one overrides the other",
                    spec.name
                ));
            }
        }
        self.values[i] = Some(value);
        Ok(())
    }

    /// The value of parameter `name` when set.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        let i = self.spec().params.iter().position(|p| p.name == name)?;
        self.values[i]
    }

    /// The number of parameter `name` when set.
    #[must_use]
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.get(name)? {
            ParamValue::Number(v) => Some(v),
            ParamValue::Direction(_) => None,
        }
    }

    /// The set parameters, in the table's order.
    pub fn values(&self) -> impl Iterator<Item = (&'static ParamSpec, ParamValue)> + '_ {
        self.spec()
            .params
            .iter()
            .zip(self.values)
            .filter_map(|(p, v)| Some((p, v?)))
    }

    /// The position tolerance for goals that give none (`tolerance`, metres).
    #[must_use]
    pub fn tolerance(&self) -> Option<f64> {
        self.number("tolerance")
    }

    /// The iteration budget (`max_iters`, default [`DEFAULT_ITERATIONS`]).
    #[must_use]
    pub fn max_iterations(&self) -> usize {
        self.number("max_iters")
            .map_or(DEFAULT_ITERATIONS, |v| v as usize)
    }

    /// Applies `tolerance` to the goals that keep the default one (`explicit[i]` says goal
    /// `i` gave its own).
    pub fn apply_tolerance(&self, goals: &mut [IkGoal], explicit: &[bool]) {
        if let Some(t) = self.tolerance() {
            for (i, g) in goals.iter_mut().enumerate() {
                if !explicit.get(i).copied().unwrap_or(false) {
                    g.terms.position_tolerance = t;
                }
            }
        }
    }

    /// The solver with these settings (every set parameter is read here).
    #[must_use]
    pub fn solver(&self) -> Box<dyn IkSolver + Send + Sync> {
        self.configured(self.max_iterations())
    }

    /// The solver with these settings and `max_iterations` iterations (at least one), its
    /// settings printable: the one place a method's solver is built, for
    /// [`Self::solver`] and [`Method::solver`].
    pub(super) fn configured(&self, max_iterations: usize) -> Box<dyn Configured> {
        let it = max_iterations.max(1);
        let n = |name: &str| self.number(name);
        // A parameter that is set overrides the method's default.
        let set = |field: &mut f64, name: &str| {
            if let Some(v) = n(name) {
                *field = v;
            }
        };
        match self.method {
            Method::Dls | Method::DlsFixed => {
                let mut s = if self.method == Method::DlsFixed {
                    Dls::fixed(Method::FIXED_DAMPING)
                } else {
                    Dls::default()
                };
                s.iterations.max_iterations = it;
                if let Some(k) = n("damping") {
                    s.damping = Damping::Fixed(k);
                } else if let Some(bias) = n("bias") {
                    s.damping = Damping::Adaptive { bias };
                }
                set(&mut s.max_step, "max_step");
                Box::new(s)
            }
            Method::JacobianTranspose => {
                let mut s = JacobianTranspose::default();
                s.iterations.max_iterations = it;
                set(&mut s.max_step, "max_step");
                Box::new(s)
            }
            Method::PseudoInverse | Method::WeightedPseudoInverse => {
                let mut s = PseudoInverse::default();
                s.iterations.max_iterations = it;
                set(&mut s.cutoff, "cutoff");
                set(&mut s.max_step, "max_step");
                if self.method == Method::PseudoInverse {
                    Box::new(s)
                } else {
                    Box::new(WeightedPseudoInverse {
                        weights: Vec::new(),
                        base: s,
                    })
                }
            }
            Method::Ccd => {
                let mut s = Ccd::default();
                s.iterations.max_iterations = it;
                set(&mut s.damping, "damping");
                set(&mut s.max_angle, "max_angle");
                Box::new(s)
            }
            Method::Fabrik => {
                let mut s = Fabrik::default();
                s.iterations.max_iterations = it;
                Box::new(s)
            }
            Method::TwoBone => {
                let mut s = TwoBone::default();
                if let Some(ParamValue::Direction(d)) = self.get("pole") {
                    s.pole_world = Some(d);
                }
                set(&mut s.weight, "weight");
                Box::new(s)
            }
        }
    }

    /// The settings of the solver [`Self::solver`] builds with `max_iterations`, as text
    /// (its `Debug` form), for result files: what solves is what is written. The weighted
    /// pseudo-inverse is written as its base, [`Method::PseudoInverse`] with the same
    /// parameters (its weights are unit).
    #[must_use]
    pub fn describe(&self, max_iterations: usize) -> String {
        let shown = match self.method {
            // The two rows list the same parameters in the same order (a test holds it).
            Method::WeightedPseudoInverse => Self {
                method: Method::PseudoInverse,
                values: self.values,
            },
            _ => *self,
        };
        format!("{:?}", shown.configured(max_iterations))
    }

    /// `name(k: v, ..)` as a script writes it (SI units), for messages and summaries.
    #[must_use]
    pub fn to_source(&self) -> String {
        let params: Vec<String> = self
            .values()
            .map(|(p, v)| match v {
                ParamValue::Number(x) => format!("{}: {x}", p.name),
                ParamValue::Direction(d) => format!("{}: ({}, {}, {})", p.name, d.x, d.y, d.z),
            })
            .collect();
        if params.is_empty() {
            self.spec().name.to_owned()
        } else {
            format!("{}({})", self.spec().name, params.join(", "))
        }
    }
}

/// The README's table of methods and parameters (Markdown), generated from [`METHODS`]; a
/// test keeps the README's copy equal to it.
#[must_use]
pub fn markdown_table() -> String {
    let mut out = String::from(
        "| method | parameter | unit | range | default | what it does |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for m in &METHODS {
        if m.params.is_empty() {
            out.push_str(&format!("| `{}` | | | | | {} |\n", m.name, m.doc));
        }
        for (i, p) in m.params.iter().enumerate() {
            let method = if i == 0 {
                format!("`{}`", m.name)
            } else {
                String::new()
            };
            out.push_str(&format!(
                "| {method} | `{}` | {} | {} | {} | {} |\n",
                p.name,
                p.unit.name(),
                p.range_text(),
                p.default,
                p.doc
            ));
        }
    }
    out
}

impl Method {
    /// The method's row of [`METHODS`].
    #[must_use]
    pub fn spec(self) -> &'static MethodSpec {
        // Every method has a row (a test holds it); Dls is the first row.
        METHODS
            .iter()
            .find(|m| m.method == self)
            .unwrap_or(&METHODS[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_has_one_row_and_unique_names() {
        for m in Method::ALL {
            assert_eq!(METHODS.iter().filter(|r| r.method == m).count(), 1, "{m:?}");
            assert!(
                find_method(m.name()).is_some(),
                "bench id {} resolves",
                m.name()
            );
        }
        for r in &METHODS {
            assert!(r.params.len() <= MAX_PARAMS);
            for p in r.params {
                assert!(p.check(p.example).is_ok(), "{}.{} example", r.name, p.name);
            }
        }
    }

    /// The table's default of `dls_fixed`'s damping is the one the solver is built with.
    #[test]
    fn the_fixed_damping_default_is_the_solvers() {
        let row = Method::DlsFixed.spec();
        let damping = row.param("damping").unwrap();
        assert_eq!(damping.default.parse::<f64>(), Ok(Method::FIXED_DAMPING));
        assert_eq!(damping.unit, ParamUnit::Ratio);
        let built = format!("{:?}", MethodConfig::new(Method::DlsFixed).configured(1));
        assert!(
            built.contains(&format!("Fixed({:?})", Method::FIXED_DAMPING)),
            "{built}"
        );
    }

    /// [`MethodConfig::describe`] writes `wpinv` as `pinv` with the same values: the two
    /// rows must list the same parameters.
    #[test]
    fn describe_prints_the_parameters_set() {
        assert_eq!(
            Method::WeightedPseudoInverse.spec().params,
            Method::PseudoInverse.spec().params
        );
        let mut c = MethodConfig::new(Method::WeightedPseudoInverse);
        c.set("max_step", ParamValue::Number(0.05)).unwrap();
        let mut pinv = PseudoInverse::default();
        pinv.iterations.max_iterations = 9;
        pinv.max_step = 0.05;
        assert_eq!(c.describe(9), format!("{pinv:?}"));
        let mut c = MethodConfig::new(Method::Dls);
        c.set("damping", ParamValue::Number(0.25)).unwrap();
        assert!(c.describe(9).contains("Fixed(0.25)"), "{}", c.describe(9));
    }

    #[test]
    fn out_of_range_values_are_refused_with_the_range() {
        let mut c = MethodConfig::new(Method::Dls);
        let e = c.set("max_iters", ParamValue::Number(0.5)).unwrap_err();
        assert!(e.contains("1 to 10000"), "{e}");
        assert!(c.set("nope", ParamValue::Number(1.0)).is_err());
        c.set("damping", ParamValue::Number(0.1)).unwrap();
        assert!(c.set("bias", ParamValue::Number(0.1)).is_err());
    }
}
