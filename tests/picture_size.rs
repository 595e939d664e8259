//! Pictures that scale and read on a tablet (issues 21 and 23): the focused picture of the paper's
//! Example 1 fits an 800 px wide portrait tablet with every label at 11 CSS px or more, options
//! are named by label in the legend, a large chain is drawn in linear size, and the SVG cap is a
//! typed error.

use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::api::picture::framework_picture;
use mupqbaf::explain::{ExplainOptions, explain_decision};
use mupqbaf::mup::{MupFramework, Profile, Sign, State, TiePolicy};
use mupqbaf::picture::svg::{TooLarge, render, render_capped};
use mupqbaf::picture::{Contributions, Edge, FOCUS_NODES, Node, Picture};
use mupqbaf::qbaf::{RelationKind, SemanticsKind};

/// The frailty template with `active` explicitly active, scenario 2's preferences.
fn frailty(active: &[&str]) -> (MupFramework, State) {
    let f = builtin_frameworks()
        .into_iter()
        .find(|s| s.id == "frailty-repeat")
        .expect("built-in framework")
        .compile()
        .expect("valid template");
    let q = f.qbaf();
    let explicit = q
        .ids()
        .iter()
        .map(|id| active.contains(&id.as_str()))
        .collect();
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

fn picture_of(active: &[&str]) -> Picture {
    let (f, state) = frailty(active);
    let e = f.evaluate(&state);
    let ex = explain_decision(&f, &state, &e, f.options(), &ExplainOptions::default());
    framework_picture("Room 12 · Ms Rossi", &f, &state, &e, &e.decision, Ok(&ex))
}

/// The root element's `width` and `height`.
fn canvas(svg: &str) -> (f64, f64) {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    let root = doc.root_element();
    let n = |a: &str| root.attribute(a).and_then(|v| v.parse().ok()).expect(a);
    (n("width"), n("height"))
}

/// The smallest font size of any text: its own `font-size` or the root's.
fn smallest_font(svg: &str) -> f64 {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    let root: f64 = doc
        .root_element()
        .attribute("font-size")
        .and_then(|v| v.parse().ok())
        .expect("a root font size");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            n.attribute("font-size")
                .and_then(|v| v.parse().ok())
                .unwrap_or(root)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn example_1_focused_reads_on_a_portrait_tablet() {
    let whole = picture_of(&["CG4", "CG5", "CR3"]);
    assert_eq!(whole.nodes.len(), 23);
    let focused = whole.focused(FOCUS_NODES);
    // The options and the three active reasons; the 18 inactive ones are summarised.
    let mut ids: Vec<&str> = focused.nodes.iter().map(|n| n.id.as_str()).collect();
    ids.sort_unstable();
    assert_eq!(ids, ["CG4", "CG5", "CR3", "not_r", "r"]);
    assert_eq!(focused.edges.len(), 6);
    assert_eq!(
        focused.note.as_deref(),
        Some("18 inactive reasons are not drawn.")
    );
    let svg = render(&focused);
    assert!(svg.contains("18 inactive reasons are not drawn."));
    assert!(svg.contains("Room 12 · Ms Rossi"));
    // Fitted into 800 × 1280 CSS px (portrait), every label at 11 px or more.
    let (w, h) = canvas(&svg);
    let scale = (800.0 / w).min(1280.0 / h).min(1.0);
    let font = smallest_font(&svg);
    assert!(
        font * scale >= 11.0,
        "{w}x{h}: scale {scale:.3}, smallest font {font} → {:.2} px",
        font * scale
    );
    // The whole picture would not: that is why the focused one is the default.
    let (w, h) = canvas(&render(&whole));
    assert!(smallest_font(&render(&whole)) * (800.0 / w).min(1280.0 / h) < 11.0);
}

#[test]
fn the_legend_names_options_by_label() {
    let svg = render(&picture_of(&["CG4", "CG5", "CR3"]).focused(FOCUS_NODES));
    assert!(svg.contains("towards Repeat the test"), "{svg}");
    assert!(svg.contains("against Repeat the test"));
    assert!(!svg.contains("towards r<"));
}

/// A chain of `n` arguments, each supporting the one before and attacking the option.
fn chain(n: usize) -> Picture {
    let mut nodes = vec![Node {
        id: "r".into(),
        label: Some("Repeat the test".into()),
        base_score: 0.5,
        strength: Some(0.4),
        active: true,
        option: true,
    }];
    let mut edges = Vec::new();
    for i in 1..n {
        nodes.push(Node {
            id: format!("A{i}"),
            label: Some(format!("Argument {i}")),
            base_score: 0.5,
            strength: Some(0.5),
            active: true,
            option: false,
        });
        if i > 1 {
            edges.push(Edge {
                kind: RelationKind::Support,
                from: format!("A{i}"),
                to: format!("A{}", i - 1),
                contribution: Some(0.001),
            });
        }
        edges.push(Edge {
            kind: RelationKind::Attack,
            from: format!("A{i}"),
            to: "r".into(),
            contribution: Some(-0.001 * i as f64),
        });
    }
    Picture {
        title: "chain".into(),
        nodes,
        edges,
        selected: Some("r".into()),
        summary: String::new(),
        contributions: Contributions::Shown {
            topic: "r".into(),
            method: "test".into(),
        },
        note: None,
    }
}

#[test]
fn a_long_chain_grows_linearly_and_the_cap_is_an_error() {
    // Bytes per argument stay flat from 300 to 1,200 arguments (quadratic growth would quadruple
    // them); the slack allows for longer ids and numbers.
    let small = render(&chain(300)).len();
    let large = render(&chain(1_200)).len();
    assert!(
        (large as f64) < 4.0 * 1.25 * small as f64,
        "{small} → {large} bytes"
    );
    let err = render_capped(&chain(1_200), 100_000).expect_err("over the cap");
    assert_eq!(err.max, 100_000);
    assert!(err.bytes > 100_000);
    let TooLarge { .. } = err;
    // Focused, only the most influential relations are drawn (the largest contributions).
    let f = chain(1_200).focused(FOCUS_NODES);
    assert!(f.nodes.len() <= FOCUS_NODES);
    assert!(f.edges.iter().any(|e| e.from == "A1199" && e.to == "r"));
    assert!(
        f.note
            .as_deref()
            .is_some_and(|n| n.contains("most influential of 2397 relations")),
        "{:?}",
        f.note
    );
    assert!(render_capped(&f, 200_000).is_ok());
}
