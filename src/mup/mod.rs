//! Multi-User Preference QBAFs (paper Sec. 4.2): options, users and preferences, the structure rules,
//! activation, conflict classification and the MUPCR decision algorithm (Alg. 1).

pub mod activation;
pub mod conflict;
pub mod extraction;
pub mod framework;
pub mod preferences;
pub mod select;
pub mod structure;

pub use activation::Activation;
pub use conflict::{Case, Classification, classify};
pub use extraction::{Extraction, OrderError, PreferenceOrder};
pub use framework::{ArgumentInfo, Evaluation, MupFramework, State};
pub use preferences::{Profile, Sign};
pub use select::{
    Decision, DecisionStatus, Selection, TiePolicy, UnknownPreferredOption, Warning, mupcr,
};
pub use structure::StructureError;
