//! Activation (SPEC §3): a framework lists every argument that may occur and a session activates a
//! subset. This module is the one home of the rule that turns a session's explicit choices into the
//! effective activation; evaluation, explanations, the combination analysis and the session layer
//! all call it (or, in the combination analysis' incremental hot loop, are tested against it).

use serde::{Deserialize, Serialize};

use super::framework::MupFramework;

/// How an argument becomes active in a session (SPEC §3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// Active only when activated explicitly.
    #[default]
    Explicit,
    /// Active when activated explicitly or when at least one of its supporters is active
    /// (the frailty template's T1 follows T2-T5).
    AnySupporter,
}

/// The effective activation closure, by argument index: options are always active; any other
/// argument is active when it is not `removed` and is explicitly activated, or is `any_supporter`
/// with at least one active supporter (transitively: chains of derived arguments follow their
/// supporters). `explicit` and `removed` are by argument index; missing entries are `false`.
///
/// `removed` takes arguments out of the framework with their relations before their dependants are
/// resolved, so a removed supporter activates nothing (the combination analysis' `remove`). It never
/// turns an option off: options are always active, and the service refuses to remove one.
pub fn closure(framework: &MupFramework, explicit: &[bool], removed: &[bool]) -> Vec<bool> {
    framework
        .topology()
        .to_arguments(&closure_positions(framework, explicit, removed))
}

/// [`closure`] by topological position of [`MupFramework::topology`] (what the acyclic pass takes),
/// without converting back to argument indices. This is where the rule is written: one sweep in
/// topological order, so every supporter is settled before the arguments it supports.
pub fn closure_positions(
    framework: &MupFramework,
    explicit: &[bool],
    removed: &[bool],
) -> Vec<bool> {
    let t = framework.topology();
    let flag = |v: &[bool], a: usize| v.get(a).copied().unwrap_or(false);
    let mut active = vec![false; t.len()];
    for p in 0..t.len() {
        let a = t.order()[p] as usize;
        active[p] = framework.is_option(a)
            || (!flag(removed, a)
                && (flag(explicit, a)
                    || (framework.is_derived(a)
                        && t.supporters(p).iter().any(|&q| active[q as usize]))));
    }
    active
}

/// The active supporters (argument indices, in the topology's supporter order) that keep the
/// `any_supporter` argument `a` active whatever its own flag says; empty when `a` is not derived or
/// none of its supporters is active. `active` is an effective activation by argument index (a
/// [`closure`]). While this is non-empty, deactivating `a` alone changes nothing: the session refuses
/// such a change and counterfactuals do not propose it (deactivating the supporters is the
/// actionable change).
pub fn kept_active_by(framework: &MupFramework, active: &[bool], a: usize) -> Vec<usize> {
    if !framework.is_derived(a) {
        return Vec::new();
    }
    let t = framework.topology();
    t.supporters(t.position(a))
        .iter()
        .map(|&q| t.order()[q as usize] as usize)
        .filter(|&b| active[b])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mup::ArgumentInfo;
    use crate::qbaf::Qbaf;
    use crate::qbaf::RelationKind::{Attack, Support};

    /// o ← d1 (derived) ← {x, y}; o ← d2 (derived) ← d1; o ← z.
    fn chain() -> MupFramework {
        let q = Qbaf::of(
            &["o", "x", "y", "d1", "d2", "z"],
            &[
                (Support, "x", "d1"),
                (Support, "y", "d1"),
                (Attack, "d1", "o"),
                (Support, "d1", "d2"),
                (Support, "d2", "o"),
                (Attack, "z", "o"),
            ],
        );
        let derived = ArgumentInfo {
            activation: Activation::AnySupporter,
            ..Default::default()
        };
        let mut info = vec![ArgumentInfo::default(); 6];
        info[3] = derived.clone();
        info[4] = derived;
        MupFramework::new(q, vec![0], info, Vec::new()).unwrap()
    }

    #[test]
    fn options_always_derived_follow_supporters_transitively() {
        let f = chain();
        //              o      x      y      d1     d2     z
        let none = [false; 6];
        assert_eq!(
            closure(&f, &none, &[]),
            [true, false, false, false, false, false]
        );
        // y alone activates d1, and d1 activates d2.
        let y = [false, false, true, false, false, false];
        assert_eq!(closure(&f, &y, &[]), [true, false, true, true, true, false]);
        // An explicit derived argument is active without supporters, and carries its dependants.
        let d1 = [false, false, false, true, false, false];
        assert_eq!(
            closure(&f, &d1, &[]),
            [true, false, false, true, true, false]
        );
        // Short `explicit` vectors read as false.
        assert_eq!(
            closure(&f, &[false, true], &[]),
            closure(&f, &[false, true, false, false, false, false], &[])
        );
    }

    #[test]
    fn removed_arguments_activate_nothing_and_options_stay() {
        let f = chain();
        let y = [false, false, true, false, false, false];
        // Removing the only active supporter of d1 turns the whole chain off.
        let removed = [false, false, true, false, false, false];
        assert_eq!(
            closure(&f, &y, &removed),
            [true, false, false, false, false, false]
        );
        // A removed derived argument stays off although its supporter is active.
        let removed = [false, false, false, true, false, false];
        assert_eq!(
            closure(&f, &y, &removed),
            [true, false, true, false, false, false]
        );
        // Options cannot be removed.
        assert!(closure(&f, &y, &[true])[0]);
        // By position, the same sets.
        let t = f.topology();
        assert_eq!(
            t.to_arguments(&closure_positions(&f, &y, &[])),
            closure(&f, &y, &[])
        );
    }

    #[test]
    fn kept_active_by_names_the_active_supporters() {
        let f = chain();
        let xy = [false, true, true, false, false, false];
        let active = closure(&f, &xy, &[]);
        assert_eq!(kept_active_by(&f, &active, 3), vec![1, 2]);
        assert_eq!(kept_active_by(&f, &active, 4), vec![3]);
        // Not derived: nothing keeps it.
        assert!(kept_active_by(&f, &active, 1).is_empty());
        // Derived but no supporter active.
        let active = closure(&f, &[false; 6], &[]);
        assert!(kept_active_by(&f, &active, 3).is_empty());
    }
}
