//! Pictures of frameworks (issue 12): `graph.svg` / `graph.dot` of sessions and past decisions and
//! `POST /v1/evaluate` with an image `Accept`, against the real server on a random port with a real
//! SQLite file (tests/support/server.rs); every response checked against the committed
//! OpenAPI document. And the committed example pictures under docs/pictures/ are what the code
//! draws (`MUPQBAF_WRITE_PICTURES=1 cargo test --test integration pictures::` rewrites them).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mupqbaf::api::dto::{Preferences, parse_preferences};
use mupqbaf::api::framework::builtin_frameworks;
use mupqbaf::api::picture::{Format, framework_picture};
use mupqbaf::explain::{ExplainOptions, explain_decision};
use mupqbaf::http::Config;
use mupqbaf::mup::{State, TiePolicy};
use mupqbaf::qbaf::SemanticsKind;
use reqwest::{Method, StatusCode};
use serde_json::{Value, json};

use crate::support::server::{Reply, Server};

/// POST with an `Accept` header.
async fn post_accept(s: &Server, path: &str, body: &Value, accept: &str) -> Reply {
    Reply::send(
        s.request(Method::POST, path)
            .header("accept", accept)
            .json(body),
    )
    .await
}

fn temp_db() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mupqbaf.db");
    (dir, path)
}

/// Paper Example 1 (Sec. 5.3): caregiver for repeating, care recipient against.
fn example1_session() -> Value {
    json!({
        "framework": "frailty-repeat",
        "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                        "care_recipient": {"r": "-", "not_r": "+"}},
    })
}

/// A node's box: x, y, width, height.
type Rect = (f64, f64, f64, f64);

/// A node of a picture: id, active, base score and strength as drawn, and its box.
#[derive(Debug)]
struct DrawnNode {
    active: bool,
    base: String,
    strength: Option<String>,
    rect: Rect,
    selected: bool,
}

/// An edge of a picture, by (from, to): type, active, contribution as drawn.
#[derive(Debug)]
struct DrawnEdge {
    kind: String,
    active: bool,
    contribution: Option<String>,
}

struct Drawn {
    nodes: BTreeMap<String, DrawnNode>,
    edges: BTreeMap<(String, String), DrawnEdge>,
    title: String,
    desc: String,
}

/// Parses a picture as XML (it must be well-formed) and reads its nodes and edges back.
fn parse_svg(svg: &str) -> Drawn {
    let doc = roxmltree::Document::parse(svg).expect("the picture is well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("role"), Some("img"));
    let text_of = |name: &str| {
        root.children()
            .find(|n| n.has_tag_name(name))
            .and_then(|n| n.text())
            .unwrap_or_default()
            .to_string()
    };
    let mut nodes = BTreeMap::new();
    let mut edges = BTreeMap::new();
    for g in doc.descendants().filter(|n| n.has_tag_name("g")) {
        let class = g.attribute("class").unwrap_or("");
        if let Some(id) = g.attribute("data-id") {
            let rect = g.children().find(|n| n.has_tag_name("rect")).unwrap();
            let f = |a: &str| rect.attribute(a).unwrap().parse::<f64>().unwrap();
            assert!(
                g.children().any(|n| n.has_tag_name("title")),
                "{id} has a tooltip"
            );
            nodes.insert(
                id.to_string(),
                DrawnNode {
                    active: g.attribute("data-active") == Some("true"),
                    base: g.attribute("data-base-score").unwrap().to_string(),
                    strength: g.attribute("data-strength").map(str::to_string),
                    rect: (f("x"), f("y"), f("width"), f("height")),
                    selected: class.contains("selected"),
                },
            );
        } else if class.starts_with("edge ") {
            let key = (
                g.attribute("data-from").unwrap().to_string(),
                g.attribute("data-to").unwrap().to_string(),
            );
            edges.insert(
                key,
                DrawnEdge {
                    kind: g.attribute("data-type").unwrap().to_string(),
                    active: g.attribute("data-active") == Some("true"),
                    contribution: g.attribute("data-contribution").map(str::to_string),
                },
            );
        }
    }
    Drawn {
        nodes,
        edges,
        title: text_of("title"),
        desc: text_of("desc"),
    }
}

fn no_overlaps(d: &Drawn) {
    let boxes: Vec<(&String, &Rect)> = d.nodes.iter().map(|(id, n)| (id, &n.rect)).collect();
    for (i, (a, ra)) in boxes.iter().enumerate() {
        for (b, rb) in &boxes[i + 1..] {
            let apart = ra.0 + ra.2 <= rb.0
                || rb.0 + rb.2 <= ra.0
                || ra.1 + ra.3 <= rb.1
                || rb.1 + rb.3 <= ra.1;
            assert!(apart, "{a} {ra:?} overlaps {b} {rb:?}");
        }
    }
}

/// `x` as the picture prints it (fixed decimals, never -0).
fn printed(x: f64, decimals: usize) -> String {
    mupqbaf::picture::num(x, decimals)
}

#[tokio::test]
async fn a_session_picture_shows_every_active_argument_and_relation_with_its_numbers() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", &example1_session()).await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap().to_string();
    // The whole picture; the default (focused) one is checked at the end.
    let path = format!("/v1/sessions/{id}/graph.svg?all=true");

    let first = s.get(&path).await;
    let svg = first.ok_text("image/svg+xml").to_string();
    assert_eq!(first.header("etag"), "\"1\"");
    assert_eq!(
        first.header("x-decision-id"),
        created.header("x-decision-id")
    );
    let drawn = parse_svg(&svg);
    assert!(drawn.title.contains(&id));

    // The numbers the decision endpoint gives are the numbers drawn.
    let decision = s
        .get(&format!("/v1/sessions/{id}/decision?explain=true"))
        .await;
    assert_eq!(decision.status, StatusCode::OK);
    let selected = decision.body["decision"]["selected"].as_str().unwrap();
    assert_eq!(selected, "r");
    let strengths = decision.body["strengths"].as_object().unwrap();
    let scores = created.body["base_scores"].as_object().unwrap();
    // All 23 arguments are drawn; the 5 active (options included) with their strengths.
    assert_eq!(drawn.nodes.len(), 23);
    for (arg, sigma) in strengths {
        let n = &drawn.nodes[arg];
        assert!(n.active, "{arg}");
        assert_eq!(
            n.strength,
            Some(printed(sigma.as_f64().unwrap(), 3)),
            "{arg}"
        );
        assert_eq!(n.base, printed(scores[arg].as_f64().unwrap(), 3), "{arg}");
    }
    assert_eq!(drawn.nodes.values().filter(|n| n.active).count(), 5);
    assert!(drawn.nodes["r"].selected && !drawn.nodes["not_r"].selected);
    assert!(!drawn.nodes["T1"].active && drawn.nodes["T1"].strength.is_none());
    let relations = decision.body["explanation"]["relations"]
        .as_array()
        .unwrap();
    assert_eq!(relations.len(), 6);
    for r in relations {
        let key = (
            r["from"].as_str().unwrap().to_string(),
            r["to"].as_str().unwrap().to_string(),
        );
        let e = &drawn.edges[&key];
        assert!(e.active, "{key:?}");
        assert_eq!(e.kind, r["type"].as_str().unwrap());
        let c = r["contributions"][selected].as_f64().unwrap();
        assert_eq!(e.contribution, Some(printed(c, 4)), "{key:?}");
    }
    // Every template relation is drawn; those touching inactive arguments as inactive.
    assert_eq!(drawn.edges.len(), 30);
    assert_eq!(drawn.edges.values().filter(|e| e.active).count(), 6);
    assert!(
        drawn.desc.contains("5 of 23 arguments are active"),
        "{}",
        drawn.desc
    );
    assert!(drawn.desc.contains("contribution to the strength of r"));
    assert!(drawn.desc.contains("Repeat the test"), "{}", drawn.desc);

    // Same state, same bytes; the ETag gives 304.
    let again = s.get(&path).await;
    assert_eq!(again.ok_text("image/svg+xml"), svg);
    let cached = s
        .send_with(Method::GET, &path, None, &[("if-none-match", "\"1\"")])
        .await;
    assert_eq!(cached.status, StatusCode::NOT_MODIFIED);
    assert!(cached.text.is_empty());
    assert_eq!(cached.header("etag"), "\"1\"");

    // DOT: the same graph for Graphviz, with its own 304.
    let dot_path = format!("/v1/sessions/{id}/graph.dot?all=true");
    let dot = s.get(&dot_path).await;
    let text = dot.ok_text("text/vnd.graphviz");
    assert!(text.starts_with("digraph"));
    assert!(text.contains("{ rank=sink; \"r\"; \"not_r\"; }"));
    assert!(text.contains("\"CR3\" -> \"r\" [style=solid"));
    assert!(text.contains("\"CG4\" -> \"r\" [style=dashed"));
    assert_eq!(text.matches(" -> ").count(), 30);
    assert_eq!(s.get(&dot_path).await.text, text);
    let cached = s
        .send_with(Method::GET, &dot_path, None, &[("if-none-match", "\"1\"")])
        .await;
    assert_eq!(cached.status, StatusCode::NOT_MODIFIED);

    // By default the picture is focused: the options and the active arguments reaching them,
    // with a note on what was left out.
    let focused = s.get(&format!("/v1/sessions/{id}/graph.svg")).await;
    let focused_svg = focused.ok_text("image/svg+xml");
    let drawn = parse_svg(focused_svg);
    assert_eq!(drawn.nodes.len(), 5, "{:?}", drawn.nodes.keys());
    assert!(drawn.nodes.values().all(|n| n.active));
    assert!(focused_svg.contains("class=\"note\""), "the note is drawn");

    // An unknown session is a 404 problem.
    let missing = s
        .get("/v1/sessions/01890000-0000-7000-8000-000000000000/graph.svg")
        .await;
    assert_eq!(missing.status, StatusCode::NOT_FOUND);
    assert_eq!(missing.header("content-type"), "application/problem+json");
    s.stop().await;
}

#[tokio::test]
async fn a_past_decision_is_drawn_as_it_was() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s.post("/v1/sessions", &example1_session()).await;
    let id = created.body["id"].as_str().unwrap().to_string();
    let first = created.header("x-decision-id").to_string();
    let past_path = format!("/v1/decisions/{first}/graph.svg?all=true");
    let before = s.get(&past_path).await;
    let past_svg = before.ok_text("image/svg+xml").to_string();
    assert_eq!(before.header("x-session-id"), id);

    // Example 1's change: T3 brings in T1 and the decision flips to not_r.
    let changed = s
        .patch(&format!("/v1/sessions/{id}"), &json!({"activate": ["T3"]}))
        .await;
    assert_eq!(changed.status, StatusCode::OK, "{}", changed.text);
    assert_eq!(changed.body["decision"]["selected"], "not_r");

    let current = parse_svg(
        s.get(&format!("/v1/sessions/{id}/graph.svg?all=true"))
            .await
            .ok_text("image/svg+xml"),
    );
    let past = s.get(&past_path).await;
    assert_eq!(
        past.ok_text("image/svg+xml"),
        past_svg,
        "a past picture never changes"
    );
    let past = parse_svg(&past_svg);
    assert!(past.nodes["r"].selected && !past.nodes["T3"].active && !past.nodes["T1"].active);
    assert!(
        current.nodes["not_r"].selected && current.nodes["T3"].active && current.nodes["T1"].active
    );
    assert_ne!(past.nodes["r"].strength, current.nodes["r"].strength);
    assert_eq!(past.nodes["r"].strength.as_deref(), Some("0.600"));
    assert_eq!(current.nodes["r"].strength.as_deref(), Some("0.495"));

    let dot = s
        .get(&format!("/v1/decisions/{first}/graph.dot?all=true"))
        .await;
    assert!(
        dot.ok_text("text/vnd.graphviz")
            .contains("\"T3\" [label=\"T3")
    );
    let unknown = s
        .get("/v1/decisions/01890000-0000-7000-8000-000000000000/graph.svg")
        .await;
    assert_eq!(unknown.status, StatusCode::NOT_FOUND);
    s.stop().await;
}

fn example1_request() -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/evaluate-example1.json"
        ))
        .unwrap(),
    )
    .unwrap()
}

#[tokio::test]
async fn evaluate_answers_the_picture_the_accept_header_asks_for() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let body = example1_request();

    let svg = post_accept(&s, "/v1/evaluate", &body, "image/svg+xml").await;
    let drawn = parse_svg(svg.ok_text("image/svg+xml"));
    assert_eq!(drawn.nodes.len(), 7);
    assert_eq!(drawn.edges.len(), 9);
    assert!(drawn.nodes["not_r"].selected);
    // σ(r) = 50/101, σ(not_r) = 51/101 (tests/paper.rs).
    assert_eq!(drawn.nodes["r"].strength.as_deref(), Some("0.495"));
    assert_eq!(drawn.nodes["not_r"].strength.as_deref(), Some("0.505"));
    assert!(drawn.edges.values().all(|e| e.contribution.is_some()));
    let again = post_accept(&s, "/v1/evaluate", &body, "image/svg+xml").await;
    assert_eq!(again.text, svg.text, "same request, same bytes");

    let dot = post_accept(&s, "/v1/evaluate", &body, "text/vnd.graphviz").await;
    assert!(dot.ok_text("text/vnd.graphviz").starts_with("digraph"));
    // A browser's image Accept prefers the picture; q-values are honoured.
    let img = post_accept(&s, "/v1/evaluate", &body, "image/webp,image/*,*/*;q=0.8").await;
    assert_eq!(img.text, svg.text);
    let prefer = post_accept(
        &s,
        "/v1/evaluate",
        &body,
        "application/json;q=0.5, text/vnd.graphviz",
    )
    .await;
    assert_eq!(prefer.text, dot.text);

    // JSON stays the default.
    for accept in [None, Some("*/*"), Some("application/json")] {
        let r = match accept {
            Some(a) => post_accept(&s, "/v1/evaluate", &body, a).await,
            None => s.post("/v1/evaluate", &body).await,
        };
        assert_eq!(r.status, StatusCode::OK);
        assert_eq!(r.header("content-type"), "application/json");
        assert_eq!(r.body["decision"]["selected"], "not_r");
    }

    // An Accept the endpoint cannot serve is a 406 problem naming the header.
    for accept in [
        "application/xml",
        "image/png",
        "image/svg+xml;q=0, application/json;q=0",
    ] {
        let r = post_accept(&s, "/v1/evaluate", &body, accept).await;
        assert_eq!(r.status, StatusCode::NOT_ACCEPTABLE, "{accept}");
        assert_eq!(r.header("content-type"), "application/problem+json");
        assert_eq!(r.body["field"], "Accept");
        assert!(r.body["detail"].as_str().unwrap().contains("image/svg+xml"));
    }

    // Invalid input is still the problem it always was.
    let bad = post_accept(
        &s,
        "/v1/evaluate",
        &json!({"arguments": [{"id": "a", "base_score": 2}]}),
        "image/svg+xml",
    )
    .await;
    assert_eq!(bad.status, StatusCode::UNPROCESSABLE_ENTITY);

    // Without options there is no decision: the picture says why it is not coloured.
    let plain = post_accept(
        &s,
        "/v1/evaluate",
        &json!({"arguments": [{"id": "a"}, {"id": "b", "label": "<b> & \"c\""}],
                    "relations": [{"type": "attack", "from": "a", "to": "b"}]}),
        "image/svg+xml",
    )
    .await;
    let drawn = parse_svg(plain.ok_text("image/svg+xml"));
    assert!(drawn.desc.contains("no options"), "{}", drawn.desc);
    assert!(plain.text.contains("&lt;b&gt; &amp; &quot;c&quot;"));
    s.stop().await;
}

/// Every frailty argument except the derived T1 (which follows T3 and the other task arguments).
fn all_frailty_arguments() -> Vec<String> {
    builtin_frameworks()[0]
        .arguments
        .iter()
        .map(|a| a.id.clone())
        .filter(|id| id != "T1")
        .collect()
}

/// A MUP-QBAF of `n` arguments (options `r`, `not_r`): the first forty attack or support the
/// options, every other one an earlier argument; long labels.
fn generated(n: usize) -> Value {
    let mut arguments = vec![
        json!({"id": "r", "label": "Repeat the test"}),
        json!({"id": "not_r", "label": "Do not repeat the test"}),
    ];
    let mut relations = Vec::new();
    let mut seed: u64 = 12345;
    let mut next = |m: usize| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 33) as usize) % m
    };
    for i in 0..n - 2 {
        let id = format!("A{i}");
        arguments.push(json!({
            "id": id,
            "base_score": (next(11) as f64) / 10.0,
            "label": format!("Argument {i}: an observation or preference worded at some length, as the ward writes them, number {i}"),
        }));
        let kind = if next(2) == 0 { "attack" } else { "support" };
        let to = if i < 40 {
            if next(2) == 0 {
                "r".to_string()
            } else {
                "not_r".to_string()
            }
        } else {
            format!("A{}", next(i))
        };
        relations.push(json!({"type": kind, "from": id, "to": to}));
        if i >= 40 && next(3) == 0 {
            relations.push(json!({"type": "support", "from": id, "to": format!("A{}", next(40))}));
        }
    }
    json!({
        "arguments": arguments,
        "relations": relations,
        "options": ["r", "not_r"],
        // A fixed sample keeps the sampled explanation short in a debug build.
        "samples": 64,
    })
}

#[tokio::test]
async fn the_full_frailty_framework_and_two_hundred_arguments_render_without_overlaps() {
    let (_dir, db) = temp_db();
    let s = Server::builder().at(&db).start().await;
    let created = s
        .post(
            "/v1/sessions",
            &json!({"framework": "frailty-repeat", "active": all_frailty_arguments(),
                    "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                                    "care_recipient": {"r": "-", "not_r": "+"}}}),
        )
        .await;
    assert_eq!(created.status, StatusCode::CREATED, "{}", created.text);
    let id = created.body["id"].as_str().unwrap();
    let drawn = parse_svg(
        s.get(&format!("/v1/sessions/{id}/graph.svg"))
            .await
            .ok_text("image/svg+xml"),
    );
    assert_eq!(drawn.nodes.len(), 23);
    assert!(drawn.nodes.values().all(|n| n.active));
    assert_eq!(drawn.edges.len(), 30);
    assert!(
        drawn
            .edges
            .values()
            .all(|e| e.active && e.contribution.is_some())
    );
    no_overlaps(&drawn);
    // The options share the bottom row, below every other argument.
    let bottom = drawn.nodes["r"].rect.1;
    assert_eq!(drawn.nodes["not_r"].rect.1, bottom);
    assert!(
        drawn
            .nodes
            .iter()
            .all(|(id, n)| id == "r" || id == "not_r" || n.rect.1 < bottom)
    );

    let body = generated(200);
    let r = post_accept(&s, "/v1/evaluate?all=true", &body, "image/svg+xml").await;
    let drawn = parse_svg(r.ok_text("image/svg+xml"));
    assert_eq!(drawn.nodes.len(), 200);
    assert_eq!(
        drawn.edges.len(),
        body["relations"].as_array().unwrap().len()
    );
    no_overlaps(&drawn);
    // Long labels are cut in the box and whole in the tooltip.
    assert!(r.text.contains("…"));
    assert!(r.text.contains("as the ward writes them, number 150"));
    s.stop().await;
}

#[tokio::test]
async fn an_explanation_cut_short_leaves_a_picture_without_colouring() {
    let (_dir, db) = temp_db();
    // Pictures wait half the request timeout (1 s) for their explanation.
    let s = Server::builder()
        .at(&db)
        .config(|c| Config {
            request_timeout: std::time::Duration::from_secs(2),
            ..c
        })
        .start()
        .await;
    let mut body = generated(200);
    // 200,000 permutations of some 250 relations take far longer than a second.
    body["samples"] = json!(200_000);
    let r = post_accept(&s, "/v1/evaluate?all=true", &body, "image/svg+xml").await;
    let drawn = parse_svg(r.ok_text("image/svg+xml"));
    assert_eq!(drawn.nodes.len(), 200);
    assert!(
        drawn.desc.contains("did not finish in time"),
        "{}",
        drawn.desc
    );
    assert!(drawn.edges.values().all(|e| e.contribution.is_none()));
    s.stop().await;
}

// ----------------------------------------------------------------------------------------------
// The committed example pictures (docs/pictures/).

/// A frailty-template state: `active` explicitly active, `scores` overriding τ, preferences.
fn frailty_svg(title: &str, active: &[&str], scores: &[(&str, f64)], prefs: Value) -> String {
    let f = builtin_frameworks()[0].compile().unwrap();
    let q = f.qbaf();
    let mut explicit = vec![false; q.len()];
    for a in active {
        explicit[q.index_of(a).unwrap()] = true;
    }
    let mut base = q.base_scores().to_vec();
    for (a, s) in scores {
        base[q.index_of(a).unwrap()] = *s;
    }
    let prefs: Preferences = serde_json::from_value(prefs).unwrap();
    let profile = parse_preferences(&prefs, f.users(), &f.option_ids(), "preferences", false)
        .expect("valid preferences");
    let state = State {
        explicit,
        base,
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::Report,
    };
    let e = f.evaluate(&state);
    let ex = explain_decision(&f, &state, &e, f.options(), &ExplainOptions::default());
    let picture = framework_picture(title, &f, &state, &e, &e.decision, Ok(&ex));
    Format::Svg.render(&picture)
}

fn caregiver_repeats() -> Value {
    json!({"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}})
}

fn caregiver_does_not_repeat() -> Value {
    json!({"caregiver": {"r": "-", "not_r": "+"}, "care_recipient": {"r": "+", "not_r": "-"}})
}

/// The example pictures: file name and SVG.
fn examples() -> Vec<(&'static str, String)> {
    let ex1 = ["CG4", "CG5", "CR3"];
    let ex1_t3 = ["CG4", "CG5", "CR3", "T3"];
    let ex2 = ["CG1", "CR2"];
    let all: Vec<String> = all_frailty_arguments()
        .into_iter()
        .filter(|a| a != "CG1" && a != "CR2")
        .collect();
    let scenario2: Vec<&str> = all.iter().map(String::as_str).collect();
    vec![
        (
            "example-1a.svg",
            frailty_svg(
                "Paper Example 1 (Sec. 5.3): CG4, CG5 and CR3, every base score 0.5",
                &ex1,
                &[],
                caregiver_repeats(),
            ),
        ),
        (
            "example-1b.svg",
            frailty_svg(
                "Paper Example 1 (Sec. 5.3): the robot observes T3 (lost balance), T1 follows",
                &ex1_t3,
                &[],
                caregiver_repeats(),
            ),
        ),
        (
            "example-2a.svg",
            frailty_svg(
                "Paper Example 2 (Sec. 5.3): CG1 at 0.9, CR2 at 0.7",
                &ex2,
                &[("CG1", 0.9), ("CR2", 0.7)],
                caregiver_does_not_repeat(),
            ),
        ),
        (
            "example-2b.svg",
            frailty_svg(
                "Paper Example 2 (Sec. 5.3): CG1 lowered to 0.6",
                &ex2,
                &[("CG1", 0.6), ("CR2", 0.7)],
                caregiver_does_not_repeat(),
            ),
        ),
        (
            "scenario-2.svg",
            frailty_svg(
                "Paper scenario 2 (Sec. 5.5): caregiver for repeating, care recipient against; its 18 arguments active at 0.5",
                &scenario2,
                &[],
                caregiver_repeats(),
            ),
        ),
    ]
}

#[test]
fn the_committed_example_pictures_are_what_the_code_draws() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/pictures");
    let write = std::env::var_os("MUPQBAF_WRITE_PICTURES").is_some();
    for (name, svg) in examples() {
        let drawn = parse_svg(&svg);
        no_overlaps(&drawn);
        let path = dir.join(name);
        if write {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, &svg).unwrap();
            continue;
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == svg,
            "{} is not what the code draws: run MUPQBAF_WRITE_PICTURES=1 cargo test --test integration pictures::",
            path.display()
        );
    }
}

#[test]
fn example_pictures_show_the_papers_decisions() {
    let pictures: BTreeMap<&str, Drawn> = examples()
        .into_iter()
        .map(|(name, svg)| (name, parse_svg(&svg)))
        .collect();
    let selected = |name: &str| {
        pictures[name]
            .nodes
            .iter()
            .find(|(_, n)| n.selected)
            .map(|(id, _)| id.clone())
    };
    // Sec. 5.3: Example 1 chooses r, then not_r once T3 (and T1) come in; Example 2 chooses
    // not_r, then r once CG1 is lowered (tests/paper.rs has the numbers).
    assert_eq!(selected("example-1a.svg").as_deref(), Some("r"));
    assert_eq!(selected("example-1b.svg").as_deref(), Some("not_r"));
    assert_eq!(selected("example-2a.svg").as_deref(), Some("not_r"));
    assert_eq!(selected("example-2b.svg").as_deref(), Some("r"));
    let s2 = &pictures["scenario-2.svg"];
    assert_eq!(s2.nodes.values().filter(|n| n.active).count(), 21);
    assert_eq!(
        pictures["example-1b.svg"].nodes["r"].strength.as_deref(),
        Some("0.495")
    );
}
