//! One rule, one home (issue 21 item 5): the same evaluate body refused by `mupqbaf evaluate` (read
//! in one pass, or the usual way when that pass hands it back) and by `POST /v1/evaluate` (read
//! into the wire type) names the same problem: status, type, field and argument.

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::support::server::{Reply, Server};

/// The problem document `mupqbaf evaluate -` prints for `body` (exit 2).
fn cli_problem(body: &str) -> Value {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mupqbaf"))
        .args(["evaluate", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the mupqbaf binary runs");
    let mut pipe = child.stdin.take().expect("stdin");
    pipe.write_all(body.as_bytes()).expect("written");
    drop(pipe);
    let out = child.wait_with_output().expect("exits");
    assert_eq!(out.status.code(), Some(2), "{body}");
    assert!(out.stdout.is_empty(), "{body}");
    serde_json::from_slice(&out.stderr)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)))
}

/// What both must agree on.
fn key(p: &Value) -> (Value, Value, Value, Value) {
    (
        p["status"].clone(),
        p["type"].clone(),
        p["field"].clone(),
        p["argument"].clone(),
    )
}

#[tokio::test]
async fn the_cli_and_http_refuse_the_same_bodies_in_the_same_words() {
    let long_label = "x".repeat(300);
    // (body, the field named; "" for none)
    let cases: Vec<(String, &str)> = vec![
        (
            r#"{"arguments":[{"id":"a"},{"id":"b"},{"id":"c"},{"id":"d e"}]}"#.into(),
            "arguments[3].id",
        ),
        (
            r#"{"arguments":[{"id":"a","base_score":1.5}]}"#.into(),
            "arguments[0].base_score",
        ),
        (
            r#"{"arguments":[{"id":"a","base_score":null}]}"#.into(),
            "arguments[0].base_score",
        ),
        (
            r#"{"arguments":[{"id":"a"},{"id":"a"}]}"#.into(),
            "arguments[1].id",
        ),
        (
            format!(r#"{{"arguments":[{{"id":"a","label":"{long_label}"}}]}}"#),
            "arguments[0].label",
        ),
        (
            r#"{"arguments":[{"id":"a","id":"b"}]}"#.into(),
            "arguments[0].id",
        ),
        (r#"{"arguments":[{"base_score":0.5}]}"#.into(), "arguments[0].id"),
        (r#"{"arguments":[["a"]]}"#.into(), "arguments[0]"),
        (r#"{"arguments":[{"id":"a","colour":"red"}]}"#.into(), ""),
        (
            r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"b","to":"a"},{"type":"support","from":"a","to":"zz"}]}"#.into(),
            "relations[2].to",
        ),
        (
            r#"{"relations":[{"type":"attack","from":"q","to":"a"}],"arguments":[{"id":"a"}]}"#
                .into(),
            "relations[0].from",
        ),
        (
            r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"a","to":"b"}]}"#.into(),
            "relations[1]",
        ),
        (
            r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"support","from":"a","to":"b"}]}"#.into(),
            "relations[1]",
        ),
        (
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"undercut","from":"a","to":"a"}]}"#
                .into(),
            "relations[0].type",
        ),
        (
            r#"{"arguments":[{"id":"a"}],"arguments":[{"id":"b"}]}"#.into(),
            "arguments",
        ),
        (r#"{"arguments":[{"id":"a"}],"bogus":1}"#.into(), ""),
        (r#"{"arguments":[{"id":"a"}],"options":["zz"]}"#.into(), "options[0]"),
        (r#"{"arguments":[{"id":"a"}],"topics":["a"]}"#.into(), "topics"),
        (
            r#"{"arguments":[{"id":"a"}],"options":["a"],"preferences":{"u":{"a":"+","a":"-"}}}"#
                .into(),
            "preferences.u.a",
        ),
        (
            r#"{"arguments":[{"id":"a"}],"solver":{"step":0}}"#.into(),
            "solver.step",
        ),
        (
            r#"{"arguments":[{"id":"r"},{"id":"X"}],"relations":[{"type":"attack","from":"r","to":"X"}],"options":["r"]}"#.into(),
            "relations",
        ),
        ("{}".into(), "arguments"),
        ("[]".into(), ""),
        (r#"{"arguments":[{"id":"a"}]"#.into(), ""),
    ];
    let s = Server::start().await;
    for (body, field) in &cases {
        let cli = tokio::task::spawn_blocking({
            let body = body.clone();
            move || cli_problem(&body)
        })
        .await
        .expect("the CLI ran");
        let http = Reply::send(
            s.client()
                .post(s.url("/v1/evaluate"))
                .header("content-type", "application/json")
                .body(body.clone()),
        )
        .await;
        let status = http.status.as_u16();
        assert!(status == 400 || status == 422, "{body}: {}", http.text);
        let http = http.problem(status);
        assert_eq!(key(&cli), key(http), "{body}:\nCLI {cli}\nHTTP {http}");
        if !field.is_empty() {
            assert_eq!(http["field"], *field, "{body}: {http}");
        }
    }
    s.stop().await;
}
