//! [`Method`]: the solvers by name, for users who pick one per limb (the language layer and
//! `kinema ik-bench`).

use super::{IkSolver, MethodConfig};

/// A solver whose settings print: what [`Method::configured`] builds.
pub(super) trait Configured: IkSolver + std::fmt::Debug + Send + Sync {}

impl<T: IkSolver + std::fmt::Debug + Send + Sync> Configured for T {}

/// Every IK method Kinema offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Damped least squares with adaptive damping (the default).
    Dls,
    /// Damped least squares with a fixed damping.
    DlsFixed,
    /// Jacobian transpose.
    JacobianTranspose,
    /// Pseudo-inverse (SVD with cut-off).
    PseudoInverse,
    /// Weighted pseudo-inverse (unit weights unless configured).
    WeightedPseudoInverse,
    /// Cyclic coordinate descent.
    Ccd,
    /// FABRIK (position goals).
    Fabrik,
    /// Analytic two-bone.
    TwoBone,
}

impl Method {
    /// All methods, the default first.
    pub const ALL: [Method; 8] = [
        Self::Dls,
        Self::DlsFixed,
        Self::JacobianTranspose,
        Self::PseudoInverse,
        Self::WeightedPseudoInverse,
        Self::Ccd,
        Self::Fabrik,
        Self::TwoBone,
    ];

    /// The method's name: `dls`, `dls-fixed`, `jt`, `pinv`, `wpinv`, `ccd`, `fabrik`,
    /// `two-bone`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Dls => "dls",
            Self::DlsFixed => "dls-fixed",
            Self::JacobianTranspose => "jt",
            Self::PseudoInverse => "pinv",
            Self::WeightedPseudoInverse => "wpinv",
            Self::Ccd => "ccd",
            Self::Fabrik => "fabrik",
            Self::TwoBone => "two-bone",
        }
    }

    /// The method named `name`: its id (see [`name`](Self::name)) or its name in
    /// [`super::params::METHODS`] (`transpose`, `two_bone`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        super::params::find_method(name).map(|m| m.method)
    }

    /// The method's solver with default settings and the given iteration budget.
    #[must_use]
    pub fn solver(self, max_iterations: usize) -> Box<dyn IkSolver + Send + Sync> {
        self.configured(max_iterations)
    }

    /// [`solver`](Self::solver) with its settings printable, so that what
    /// [`describe`](Self::describe) writes is what solves: the method's row of the
    /// parameter table with no parameter set ([`MethodConfig::configured`]).
    fn configured(self, max_iterations: usize) -> Box<dyn Configured> {
        MethodConfig::new(self).configured(max_iterations)
    }

    /// The fixed damping of [`Method::DlsFixed`], a fraction of the chain's reach `L`
    /// ([`Damping::Fixed`](super::Damping::Fixed): `λ = 0.02 L`). The metre-scale rigs of
    /// `benches/data/ik_cases.json` (reach 1.03 to 3 m) had 0.05 m before the damping was
    /// measured in reaches, 1.7 to 4.9 % of their reach; 0.02 is the largest of 0.01, 0.015,
    /// 0.02, 0.025, 0.03, 0.04, 0.05 with which no set of that file, nor 300 new targets per
    /// set on its chains, met fewer cases than before (0.05 met 3 fewer of `slider_arm`,
    /// whose reach is 2.5 m).
    pub const FIXED_DAMPING: f64 = 0.02;

    /// The default solver's settings as text (its `Debug` form), for result files: the
    /// method's row with no parameter set ([`MethodConfig::describe`], which writes the
    /// weighted pseudo-inverse as its base, [`Method::PseudoInverse`]).
    #[must_use]
    pub fn describe(self, max_iterations: usize) -> String {
        MethodConfig::new(self).describe(max_iterations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::{Dls, PseudoInverse, TwoBone};

    #[test]
    fn describe_prints_the_settings_the_solver_is_built_with() {
        let mut dls = Dls::fixed(Method::FIXED_DAMPING);
        dls.iterations.max_iterations = 7;
        assert_eq!(Method::DlsFixed.describe(7), format!("{dls:?}"));
        let mut pinv = PseudoInverse::default();
        pinv.iterations.max_iterations = 1;
        let pinv = format!("{pinv:?}");
        assert_eq!(Method::WeightedPseudoInverse.describe(0), pinv);
        assert_eq!(Method::PseudoInverse.describe(0), pinv);
        assert_eq!(
            Method::TwoBone.describe(9),
            format!("{:?}", TwoBone::default())
        );
    }
}
