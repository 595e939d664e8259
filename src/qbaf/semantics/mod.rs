//! Gradual semantics in Potyka's modular form: an aggregation E(a) of the strengths of a's attackers and
//! supporters, and an influence function σ(a) = f(τ(a), E(a)). The solvers are shared; adding a semantics
//! is one small file implementing [`Semantics`].

mod df_quad;
mod euler_based;
mod euler_based_top;
mod mlp_based;
mod quadratic_energy;
mod squared_df_quad;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use df_quad::DfQuad;
pub use euler_based::EulerBased;
pub use euler_based_top::EulerBasedTop;
pub use mlp_based::MlpBased;
pub use quadratic_energy::QuadraticEnergy;
pub use squared_df_quad::SquaredDfQuad;

/// A modular gradual semantics (aggregation + influence).
pub trait Semantics {
    /// The name used in requests and responses.
    const NAME: &'static str;
    /// E(a) from the strengths of a's attackers and supporters.
    fn energy(attackers: impl Iterator<Item = f64>, supporters: impl Iterator<Item = f64>) -> f64;
    /// σ(a) from the base score w = τ(a) and the aggregate e = E(a).
    fn influence(w: f64, e: f64) -> f64;
}

/// Σ_sup σ − Σ_att σ (quadratic energy, Euler-based, MLP-based).
#[inline]
pub fn sum_energy(att: impl Iterator<Item = f64>, sup: impl Iterator<Item = f64>) -> f64 {
    sup.sum::<f64>() - att.sum::<f64>()
}

/// Π_att(1−σ) − Π_sup(1−σ), i.e. v_sup − v_att with v = 1 − Π(1−σ) (DF-QuAD family).
#[inline]
pub fn product_energy(att: impl Iterator<Item = f64>, sup: impl Iterator<Item = f64>) -> f64 {
    att.map(|s| 1.0 - s).product::<f64>() - sup.map(|s| 1.0 - s).product::<f64>()
}

/// max_sup σ − max_att σ, with 0 for an empty side (Euler-based top).
#[inline]
pub fn top_energy(att: impl Iterator<Item = f64>, sup: impl Iterator<Item = f64>) -> f64 {
    sup.fold(0.0, f64::max) - att.fold(0.0, f64::max)
}

/// The semantics a request can name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SemanticsKind {
    /// Potyka 2018, paper Eq. (1)-(2): sum aggregation, E²/(1+E²) influence.
    #[default]
    QuadraticEnergy,
    /// Rago et al. 2016: product aggregation, linear influence.
    DfQuad,
    /// Amgoud & Ben-Naim 2018: sum aggregation, 1 − (1−w²)/(1 + w·e^E).
    EulerBased,
    /// Potyka 2021: sum aggregation, logistic influence.
    MlpBased,
    /// Product aggregation with the 1-Max(1) influence E/(1+E) (QBAF-Py's `SquaredDFQuAD_model`).
    SquaredDfQuad,
    /// Max aggregation with the Euler-based influence.
    EulerBasedTop,
}

impl SemanticsKind {
    pub const ALL: [SemanticsKind; 6] = [
        SemanticsKind::QuadraticEnergy,
        SemanticsKind::DfQuad,
        SemanticsKind::EulerBased,
        SemanticsKind::MlpBased,
        SemanticsKind::SquaredDfQuad,
        SemanticsKind::EulerBasedTop,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SemanticsKind::QuadraticEnergy => QuadraticEnergy::NAME,
            SemanticsKind::DfQuad => DfQuad::NAME,
            SemanticsKind::EulerBased => EulerBased::NAME,
            SemanticsKind::MlpBased => MlpBased::NAME,
            SemanticsKind::SquaredDfQuad => SquaredDfQuad::NAME,
            SemanticsKind::EulerBasedTop => EulerBasedTop::NAME,
        }
    }

    /// σ(a) for one argument, dispatching at run time (used by slow paths and tests).
    pub fn strength(self, w: f64, attackers: &[f64], supporters: &[f64]) -> f64 {
        fn go<S: Semantics>(w: f64, a: &[f64], s: &[f64]) -> f64 {
            S::influence(w, S::energy(a.iter().copied(), s.iter().copied()))
        }
        match self {
            SemanticsKind::QuadraticEnergy => go::<QuadraticEnergy>(w, attackers, supporters),
            SemanticsKind::DfQuad => go::<DfQuad>(w, attackers, supporters),
            SemanticsKind::EulerBased => go::<EulerBased>(w, attackers, supporters),
            SemanticsKind::MlpBased => go::<MlpBased>(w, attackers, supporters),
            SemanticsKind::SquaredDfQuad => go::<SquaredDfQuad>(w, attackers, supporters),
            SemanticsKind::EulerBasedTop => go::<EulerBasedTop>(w, attackers, supporters),
        }
    }
}

/// Calls `$body` with the type `$S` bound to the semantics chosen at run time, so hot loops stay
/// monomorphised.
#[macro_export]
macro_rules! with_semantics {
    ($kind:expr, $S:ident => $body:expr) => {{
        use $crate::qbaf::semantics::*;
        match $kind {
            SemanticsKind::QuadraticEnergy => {
                type $S = QuadraticEnergy;
                $body
            }
            SemanticsKind::DfQuad => {
                type $S = DfQuad;
                $body
            }
            SemanticsKind::EulerBased => {
                type $S = EulerBased;
                $body
            }
            SemanticsKind::MlpBased => {
                type $S = MlpBased;
                $body
            }
            SemanticsKind::SquaredDfQuad => {
                type $S = SquaredDfQuad;
                $body
            }
            SemanticsKind::EulerBasedTop => {
                type $S = EulerBasedTop;
                $body
            }
        }
    }};
}

impl fmt::Display for SemanticsKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown semantics name; lists the known ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown semantics {0:?}; known: quadratic_energy, df_quad, euler_based, mlp_based, squared_df_quad, euler_based_top"
)]
pub struct UnknownSemantics(pub String);

impl FromStr for SemanticsKind {
    type Err = UnknownSemantics;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SemanticsKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownSemantics(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in SemanticsKind::ALL {
            assert_eq!(k.name().parse::<SemanticsKind>(), Ok(k));
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{}\"", k.name()));
        }
        assert!("qe".parse::<SemanticsKind>().is_err());
    }

    #[test]
    fn aggregations_by_hand() {
        let att = [0.2, 0.5];
        let sup = [0.4];
        assert!((sum_energy(att.into_iter(), sup.into_iter()) - (0.4 - 0.7)).abs() < 1e-15);
        // Π_att(1−σ) − Π_sup(1−σ) = 0.8·0.5 − 0.6 = −0.2
        assert!((product_energy(att.into_iter(), sup.into_iter()) + 0.2).abs() < 1e-15);
        assert!((top_energy(att.into_iter(), sup.into_iter()) + 0.1).abs() < 1e-15);
        assert_eq!(top_energy(std::iter::empty(), std::iter::empty()), 0.0);
        assert_eq!(product_energy(std::iter::empty(), std::iter::empty()), 0.0);
    }
}
