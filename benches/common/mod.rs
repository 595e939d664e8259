//! Setup shared by the benchmarks: the built-in frailty framework under the paper's scenario 2
//! preferences (caregiver for repeating, care recipient against), base scores 0.5, quadratic energy.

use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::mup::{MupFramework, Profile, Sign, State, TiePolicy};
use mupqbaf::qbaf::SemanticsKind;

/// The frailty template and a state with the arguments in `active` explicitly active.
pub fn frailty_scenario_2(active: impl Fn(&str) -> bool) -> (MupFramework, State) {
    let f = builtin_frameworks()
        .into_iter()
        .find(|s| s.id == "frailty-repeat")
        .expect("built-in framework")
        .compile()
        .expect("valid template");
    let q = f.qbaf();
    let explicit = q.ids().iter().map(|id| active(id.as_str())).collect();
    let mut profile = Profile::new(f.users().to_vec(), 2);
    profile.set(0, 0, Sign::Plus);
    profile.set(0, 1, Sign::Minus);
    profile.set(1, 0, Sign::Minus);
    profile.set(1, 1, Sign::Plus);
    let state = State {
        explicit,
        base: vec![0.5; q.len()],
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    };
    (f, state)
}
