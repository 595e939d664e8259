//! Every sentence template a person reads, rendered for the paper's examples (issue 23): the
//! decision summary, the because/despite summary and the spoken short form (`explain::text`), for
//! Example 1 before and after the robot observes the lost balance (T3), Example 2 (CG1 against
//! CR2), a three-way tie (the robot-speed framework with nobody's preference), and Example 1's
//! lost balance tried with what-if (the conditional). The event lines (`app::describe`) have their
//! own tests beside them and in tests/history.rs.

use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::explain::{ExplainOptions, Explanation, explain_decision};
use mupqbaf::mup::{MupFramework, Profile, Sign, State, TiePolicy};
use mupqbaf::qbaf::SemanticsKind;

fn framework(id: &str) -> MupFramework {
    builtin_frameworks()
        .into_iter()
        .find(|s| s.id == id)
        .unwrap()
        .compile()
        .unwrap()
}

/// `active` explicitly on, base scores 0.5 but for `scores`, each user's sign per option.
fn state(
    f: &MupFramework,
    active: &[&str],
    scores: &[(&str, f64)],
    signs: &[(&str, [Sign; 2])],
) -> State {
    let q = f.qbaf();
    let mut explicit = vec![false; q.len()];
    for id in active {
        explicit[q.index_of(id).unwrap()] = true;
    }
    let mut base = vec![0.5; q.len()];
    for (id, x) in scores {
        base[q.index_of(id).unwrap()] = *x;
    }
    let mut profile = Profile::new(f.users().to_vec(), f.options().len());
    for (user, row) in signs {
        let u = f.users().iter().position(|x| x == user).unwrap();
        for (k, s) in row.iter().enumerate() {
            profile.set(u, k, *s);
        }
    }
    State {
        explicit,
        base,
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    }
}

fn explain(f: &MupFramework, s: &State) -> Explanation {
    let ev = f.evaluate(s);
    explain_decision(f, s, &ev, f.options(), &ExplainOptions::default())
}

const REPEATS: [(&str, [Sign; 2]); 2] = [
    ("caregiver", [Sign::Plus, Sign::Minus]),
    ("care_recipient", [Sign::Minus, Sign::Plus]),
];
const DOES_NOT: [(&str, [Sign; 2]); 2] = [
    ("caregiver", [Sign::Minus, Sign::Plus]),
    ("care_recipient", [Sign::Plus, Sign::Minus]),
];

/// No id, no lower-cased label pasted into a sentence, at most 25 words spoken.
fn reads_for_people(e: &Explanation) {
    for text in [
        &e.summary,
        &e.summary_short,
        e.for_and_despite.as_ref().unwrap(),
    ] {
        for id in [
            "CG4",
            "CG5",
            "CR3",
            "T1",
            "T3",
            "CG1",
            "CR2",
            "not_r",
            "care_recipient",
        ] {
            assert!(!text.contains(id), "{id} in {text:?}");
        }
    }
    assert!(
        e.summary_short.split_whitespace().count() <= 25,
        "{}",
        e.summary_short
    );
}

#[test]
fn example_1_before_the_lost_balance() {
    let f = framework("frailty-repeat");
    let e = explain(&f, &state(&f, &["CG4", "CG5", "CR3"], &[], &REPEATS));
    reads_for_people(&e);
    assert!(
        e.summary
            .starts_with("The robot chose \"Repeat the test\" (strength "),
        "{}",
        e.summary
    );
    let because = e.for_and_despite.as_deref().unwrap();
    assert!(
        because.starts_with("For \"Repeat the test\": the caregiver's \""),
        "{because}"
    );
    assert!(
        because.contains(" Despite the care recipient's \""),
        "{because}"
    );
    assert!(
        e.summary_short
            .starts_with("Repeat the test, because the caregiver said \""),
        "{}",
        e.summary_short
    );
    // Both clauses would be over 25 words: the reason is said whole, the objection left out.
    assert!(
        !e.summary_short.contains("even though"),
        "{}",
        e.summary_short
    );
    assert!(e.summary_short.ends_with("\"."), "{}", e.summary_short);
}

#[test]
fn example_1_after_the_lost_balance() {
    let f = framework("frailty-repeat");
    let e = explain(&f, &state(&f, &["CG4", "CG5", "CR3", "T3"], &[], &REPEATS));
    reads_for_people(&e);
    // σ(r) = 50/101 against σ(not_r) = 51/101: three decimals tell them apart.
    assert!(
        e.summary
            .starts_with("The robot chose \"Do not repeat the test\" (strength 0.505 against 0.495 for \"Repeat the test\")."),
        "{}",
        e.summary
    );
    let because = e.for_and_despite.as_deref().unwrap();
    assert!(
        because.starts_with("For \"Do not repeat the test\": the robot's observation \""),
        "{because}"
    );
    assert!(because.contains("Despite the caregiver's \""), "{because}");
    // The observation is quoted as its label is written, not lower-cased into the sentence.
    assert!(
        e.summary_short
            .starts_with("Do not repeat the test, because I observed \""),
        "{}",
        e.summary_short
    );
    assert!(!e.summary_short.contains("Reason:"), "{}", e.summary_short);
}

#[test]
fn example_2_the_caregiver_against_the_care_recipient() {
    let f = framework("frailty-repeat");
    let e = explain(
        &f,
        &state(
            &f,
            &["CG1", "CR2"],
            &[("CG1", 0.9), ("CR2", 0.7)],
            &DOES_NOT,
        ),
    );
    reads_for_people(&e);
    assert!(
        e.summary
            .starts_with("The robot chose \"Do not repeat the test\""),
        "{}",
        e.summary
    );
    let because = e.for_and_despite.as_deref().unwrap();
    assert!(
        because.starts_with("For \"Do not repeat the test\": the caregiver's \""),
        "{because}"
    );
    assert!(
        because.contains("Despite the care recipient's \""),
        "{because}"
    );
    assert!(
        e.summary_short
            .starts_with("Do not repeat the test, because the caregiver said \""),
        "{}",
        e.summary_short
    );
}

#[test]
fn example_2_at_the_balance_point_is_a_tie() {
    let f = framework("frailty-repeat");
    let e = explain(
        &f,
        &state(
            &f,
            &["CG1", "CR2"],
            &[("CG1", 0.7), ("CR2", 0.7)],
            &DOES_NOT,
        ),
    );
    reads_for_people(&e);
    assert!(
        e.summary.starts_with(
            "\"Repeat the test\" and \"Do not repeat the test\" are tied at strength 0.50, so the \
             robot should ask the users for more arguments before deciding."
        ),
        "{}",
        e.summary
    );
    assert_eq!(
        e.summary_short,
        "\"Repeat the test\" and \"Do not repeat the test\" are tied; please give me more arguments."
    );
    assert_eq!(
        e.for_and_despite.as_deref(),
        Some("No option was chosen, so nothing spoke for a choice.")
    );
}

#[test]
fn a_three_way_tie_is_a_list_not_a_chain_of_ands() {
    let f = framework("robot-speed");
    assert_eq!(f.options().len(), 3);
    let e = explain(&f, &state(&f, &[], &[], &[]));
    let q = f.qbaf();
    let labels: Vec<String> = f
        .options()
        .iter()
        .map(|&o| {
            f.info(o)
                .label
                .clone()
                .unwrap_or_else(|| q.id(o).to_string())
        })
        .collect();
    let list = format!("\"{}\", \"{}\" and \"{}\"", labels[0], labels[1], labels[2]);
    assert!(
        e.summary
            .starts_with(&format!("{list} are tied at strength 0.50")),
        "{}",
        e.summary
    );
    assert_eq!(
        e.summary_short,
        format!("{list} are tied; please give me more arguments.")
    );
}

/// What-if of Example 1's lost balance on the session before it: the same change the event log
/// records as "The robot changed its mind because it observed …" (tests/history.rs), said in the
/// conditional because nothing happened.
#[test]
fn example_1_what_if_is_in_the_conditional() {
    use mupqbaf::api::change::what_if_view;
    use mupqbaf::api::session::{ChangeSet, resolve_patch};
    use mupqbaf::app::session::Session;

    let spec = builtin_frameworks()
        .into_iter()
        .find(|s| s.id == "frailty-repeat")
        .unwrap();
    let fresh = Session::new(&spec.template().unwrap());
    let set = |v: serde_json::Value| -> ChangeSet { serde_json::from_value(v).unwrap() };
    let before = resolve_patch(
        &fresh,
        &set(serde_json::json!({
            "activate": ["CG4", "CG5", "CR3"],
            "preferences": {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}},
        })),
    )
    .unwrap()
    .next;
    let after = resolve_patch(&before, &set(serde_json::json!({"activate": ["T3"]})))
        .unwrap()
        .next;
    let v = what_if_view(&before, &after, 2);
    assert_eq!(
        v.change.sentence,
        "The robot would change its mind and choose \"Do not repeat the test\" if \"Lost balance in the SPPB standing-balance test\" were observed, a sign of \"Risk of falling detected\"; without that it would still choose \"Repeat the test\"."
    );
    assert_eq!(
        v.change.counterfactual_sentences,
        vec![
            "Without this part of the change (if \"Lost balance in the SPPB standing-balance test\" were observed, a sign of \"Risk of falling detected\"), the options would keep their current order and the robot would choose \"Repeat the test\"."
        ]
    );
    assert!(
        v.explanation.summary.starts_with(
            "The robot would choose \"Do not repeat the test\" (strength 0.505 against 0.495"
        ),
        "{}",
        v.explanation.summary
    );
    assert!(
        v.explanation
            .summary_short
            .starts_with("Do not repeat the test, because I would observe \""),
        "{}",
        v.explanation.summary_short
    );
}
