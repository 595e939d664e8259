//! Several replicas on one PostgreSQL database (issue 13): two real `mupqbaf serve` processes
//! (the debug binary) on a fresh database of the server `MUPQBAF_TEST_POSTGRES` names. Without
//! that variable each test says it was skipped and passes.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::time::{Duration, Instant};

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::support::database;
use crate::support::server::Process;

/// A replica: `mupqbaf serve` on `db` (tests/support/server.rs), ready.
async fn replica(db: &database::TestDb) -> Process {
    Process::start(db.dir(), db.path(), &["--database-pool", "4"]).await
}

/// A fresh database and two replicas on it; `None` (the test is skipped) without a server.
async fn two_replicas(test: &str) -> Option<(database::TestDb, Process, Process)> {
    let Some(db) = database::TestDb::postgres() else {
        eprintln!(
            "{test}: skipped (set {}=postgres://…)",
            database::POSTGRES_VAR
        );
        return None;
    };
    // Started together: migrations and built-ins must come out once.
    let (a, b) = tokio::join!(replica(&db), replica(&db));
    Some((db, a, b))
}

/// Paper Example 1's session, on `r`; its id.
async fn create(client: &Client, r: &Process) -> String {
    let body = json!({
        "framework": "frailty-repeat",
        "active": ["CG4", "CG5", "CR3"],
        "preferences": {"caregiver": {"r": "+", "not_r": "-"},
                        "care_recipient": {"r": "-", "not_r": "+"}}
    });
    let res = client
        .post(r.url("/v1/sessions"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let v: Value = res.json().await.unwrap();
    v["id"].as_str().unwrap().to_string()
}

/// A change tagged by its actor, so its event can be found again.
fn change(actor: &str, n: usize) -> Value {
    json!({"base_scores": {"T1": 0.01 * (n % 97 + 1) as f64}, "actor": actor})
}

/// PATCH; the status and, when accepted, the version it made.
async fn patch(
    client: &Client,
    r: &Process,
    id: &str,
    body: &Value,
    if_match: Option<i64>,
) -> Result<(StatusCode, Option<i64>), reqwest::Error> {
    let mut req = client
        .patch(r.url(&format!("/v1/sessions/{id}")))
        .json(body);
    if let Some(v) = if_match {
        req = req.header("if-match", format!("\"{v}\""));
    }
    let res = req.send().await?;
    let status = res.status();
    let v: Value = res.json().await?;
    Ok((status, v["version"].as_i64()))
}

async fn version(client: &Client, r: &Process, id: &str) -> i64 {
    let v: Value = client
        .get(r.url(&format!("/v1/sessions/{id}")))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    v["version"].as_i64().expect("a version")
}

/// Every event of a session: version → actor.
async fn events(client: &Client, r: &Process, id: &str) -> BTreeMap<i64, Option<String>> {
    let mut out = BTreeMap::new();
    let mut path = format!("/v1/sessions/{id}/events?limit=1000");
    loop {
        let page: Value = client
            .get(r.url(&path))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        for e in page["items"].as_array().expect("items") {
            let actor = e["actor"].as_str().map(str::to_string);
            out.insert(e["version"].as_i64().unwrap(), actor);
        }
        match page["next"].as_str() {
            Some(next) => path = format!("/v1/sessions/{id}/events?limit=1000&cursor={next}"),
            None => return out,
        }
    }
}

/// Versions 1..=n, each once: nothing lost, nothing doubled.
fn assert_contiguous(events: &BTreeMap<i64, Option<String>>, n: i64) {
    let versions: Vec<i64> = events.keys().copied().collect();
    assert_eq!(versions, (1..=n).collect::<Vec<_>>());
}

#[tokio::test]
async fn concurrent_changes_from_both_replicas_lose_nothing() {
    let Some((_db, a, b)) =
        two_replicas("concurrent_changes_from_both_replicas_lose_nothing").await
    else {
        return;
    };
    let (a, b) = (Arc::new(a), Arc::new(b));
    let client = Client::new();
    let ids = [create(&client, &a).await, create(&client, &b).await];
    let mut tasks = Vec::new();
    // Four writers, two on each replica, all changing both sessions.
    for w in 0..4 {
        let (client, r, ids) = (client.clone(), [&a, &b][w % 2].clone(), ids.clone());
        tasks.push(tokio::spawn(async move {
            let mut acked = Vec::new();
            for n in 0..25 {
                let id = &ids[n % 2];
                let actor = format!("w{w}-{n}");
                let (status, v) = patch(&client, &r, id, &change(&actor, n), None)
                    .await
                    .unwrap();
                assert_eq!(status, StatusCode::OK);
                acked.push((id.clone(), v.unwrap(), actor));
            }
            acked
        }));
    }
    let mut acked = Vec::new();
    for t in tasks {
        acked.extend(t.await.unwrap());
    }
    for id in &ids {
        let on_a = events(&client, &a, id).await;
        let mine: Vec<_> = acked.iter().filter(|(s, ..)| s == id).collect();
        // Every acknowledged change after the creation, versions 1..=n each once.
        let n = 1 + mine.len() as i64;
        assert_contiguous(&on_a, n);
        for (_, v, actor) in mine {
            assert_eq!(on_a[v].as_deref(), Some(actor.as_str()), "version {v}");
        }
        assert_eq!(events(&client, &b, id).await, on_a);
        assert_eq!(version(&client, &b, id).await, n);
    }
}

/// Eight writers on one session, four on each replica: every change applies (a lost race is
/// computed again, across replicas too), none is refused as contended.
#[tokio::test]
async fn one_session_changed_from_both_replicas_applies_every_change() {
    let Some((_db, a, b)) =
        two_replicas("one_session_changed_from_both_replicas_applies_every_change").await
    else {
        return;
    };
    let (a, b) = (Arc::new(a), Arc::new(b));
    let client = Client::new();
    let id = create(&client, &a).await;
    let mut tasks = Vec::new();
    for w in 0..8 {
        let (client, r, id) = (client.clone(), [&a, &b][w % 2].clone(), id.clone());
        tasks.push(tokio::spawn(async move {
            let mut refused = Vec::new();
            for n in 0..40 {
                let actor = format!("w{w}-{n}");
                let (status, _) = patch(&client, &r, &id, &change(&actor, n), None)
                    .await
                    .unwrap();
                if status != StatusCode::OK {
                    refused.push((actor, status));
                }
            }
            refused
        }));
    }
    let mut refused = Vec::new();
    for t in tasks {
        refused.extend(t.await.unwrap());
    }
    assert_eq!(refused, [], "changes refused");
    assert_contiguous(&events(&client, &b, &id).await, 1 + 8 * 40);
}

#[tokio::test]
async fn an_if_match_race_across_replicas_has_exactly_one_winner() {
    let Some((_db, a, b)) =
        two_replicas("an_if_match_race_across_replicas_has_exactly_one_winner").await
    else {
        return;
    };
    let client = Client::new();
    let id = create(&client, &a).await;
    for round in 0..20 {
        let v = 1 + round;
        let (from_a, from_b) = (change("a", round as usize), change("b", round as usize + 1));
        let (on_a, on_b) = tokio::join!(
            patch(&client, &a, &id, &from_a, Some(v)),
            patch(&client, &b, &id, &from_b, Some(v)),
        );
        let mut statuses = [on_a.unwrap().0, on_b.unwrap().0];
        statuses.sort();
        assert_eq!(
            statuses,
            [StatusCode::OK, StatusCode::PRECONDITION_FAILED],
            "round {round}"
        );
    }
    assert_contiguous(&events(&client, &b, &id).await, 21);
}

#[tokio::test]
async fn a_write_acknowledged_by_one_replica_is_read_on_the_other() {
    let Some((_db, a, b)) =
        two_replicas("a_write_acknowledged_by_one_replica_is_read_on_the_other").await
    else {
        return;
    };
    let client = Client::new();
    let id = create(&client, &a).await;
    for n in 0..30 {
        // B has the session cached at the version before; A changes it.
        let before = version(&client, &b, &id).await;
        let (writer, reader) = if n % 2 == 0 { (&a, &b) } else { (&b, &a) };
        let (status, v) = patch(&client, writer, &id, &change("w", n), None)
            .await
            .unwrap();
        assert_eq!(status, StatusCode::OK);
        assert_eq!(v, Some(before + 1));
        assert_eq!(version(&client, reader, &id).await, before + 1);
        let decision: Value = client
            .get(reader.url(&format!("/v1/sessions/{id}/decision")))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_eq!(decision["version"], before + 1, "{decision}");
    }
}

/// The next SSE event of `res` with `event: name`: its data.
async fn next_event(res: &mut reqwest::Response, buf: &mut String, name: &str) -> Value {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        while let Some(end) = buf.find("\n\n") {
            let block: String = buf.drain(..end + 2).collect();
            let event = block.lines().find_map(|l| l.strip_prefix("event: "));
            let data = block.lines().find_map(|l| l.strip_prefix("data: "));
            if let (Some(e), Some(d)) = (event, data)
                && e == name
            {
                return serde_json::from_str(d).unwrap();
            }
        }
        let left = deadline.saturating_duration_since(Instant::now());
        let chunk = tokio::time::timeout(left, res.chunk())
            .await
            .expect("an event within 10 s")
            .unwrap()
            .expect("the stream stays open");
        buf.push_str(&String::from_utf8_lossy(&chunk));
    }
}

#[tokio::test]
async fn streams_on_one_replica_see_changes_made_on_the_other() {
    let Some((_db, a, b)) =
        two_replicas("streams_on_one_replica_see_changes_made_on_the_other").await
    else {
        return;
    };
    let client = Client::new();
    let id = create(&client, &a).await;
    let mut session = client
        .get(b.url(&format!("/v1/sessions/{id}/stream")))
        .send()
        .await
        .unwrap();
    assert_eq!(session.status(), StatusCode::OK);
    let mut ward = client.get(b.url("/v1/stream")).send().await.unwrap();
    assert_eq!(ward.status(), StatusCode::OK);
    let (mut s_buf, mut w_buf) = (String::new(), String::new());
    for n in 0..3 {
        let (status, v) = patch(&client, &a, &id, &change("on-a", n), None)
            .await
            .unwrap();
        assert_eq!(status, StatusCode::OK);
        let got = next_event(&mut session, &mut s_buf, "change").await;
        assert_eq!(got["version"].as_i64(), v, "{got}");
        let got = next_event(&mut ward, &mut w_buf, "change").await;
        assert_eq!(
            (got["session_id"].as_str(), got["version"].as_i64()),
            (Some(id.as_str()), v),
            "{got}"
        );
    }
    // An erasure on A ends B's session stream.
    let res = client
        .delete(a.url(&format!("/v1/sessions/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), StatusCode::NO_CONTENT);
    next_event(&mut session, &mut s_buf, "deleted").await;
}

#[tokio::test]
async fn a_replica_killed_under_load_loses_nothing_acknowledged() {
    let Some((_db, mut a, b)) =
        two_replicas("a_replica_killed_under_load_loses_nothing_acknowledged").await
    else {
        return;
    };
    let client = Client::builder()
        .timeout(Duration::from_secs(10))
        .build()
        .unwrap();
    let ids: Vec<String> = {
        let mut ids = Vec::new();
        for _ in 0..4 {
            ids.push(create(&client, &b).await);
        }
        ids
    };
    let (a_url, b_url) = (a.url(""), b.url(""));
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let mut tasks = Vec::new();
    // Six writers, three on each replica, for a bounded time.
    for w in 0..6 {
        let base = if w % 2 == 0 {
            a_url.clone()
        } else {
            b_url.clone()
        };
        let (client, ids, stop) = (client.clone(), ids.clone(), stop.clone());
        tasks.push(tokio::spawn(async move {
            let (mut acked, mut failed_after) = (Vec::new(), 0usize);
            for n in 0..2000 {
                if stop.load(std::sync::atomic::Ordering::Relaxed) {
                    break;
                }
                let id = &ids[(w + n) % ids.len()];
                let actor = format!("w{w}-{n}");
                let res = client
                    .patch(format!("{base}/v1/sessions/{id}"))
                    .json(&change(&actor, n))
                    .send()
                    .await;
                match res {
                    Ok(r) if r.status() == StatusCode::OK => {
                        let v: Value = r.json().await.unwrap_or(Value::Null);
                        if let Some(v) = v["version"].as_i64() {
                            acked.push((id.clone(), v, actor));
                        }
                    }
                    // The killed replica refuses connections from now on.
                    _ => failed_after += 1,
                }
            }
            (w, acked, failed_after)
        }));
    }
    tokio::time::sleep(Duration::from_millis(800)).await;
    a.kill();
    tokio::time::sleep(Duration::from_millis(800)).await;
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let (mut acked, mut b_failures) = (Vec::new(), 0);
    for t in tasks {
        let (w, got, failed) = t.await.unwrap();
        if w % 2 == 1 {
            b_failures += failed;
        }
        acked.extend(got);
    }
    assert_eq!(b_failures, 0, "the surviving replica kept serving");
    let mut found = 0;
    let mut lost = Vec::new();
    let mut logs = HashMap::new();
    for id in &ids {
        let log = events(&client, &b, id).await;
        assert_contiguous(&log, version(&client, &b, id).await);
        logs.insert(id.clone(), log);
    }
    for (id, v, actor) in &acked {
        if logs[id].get(v).and_then(|a| a.as_deref()) == Some(actor.as_str()) {
            found += 1;
        } else {
            lost.push((id, v, actor));
        }
    }
    eprintln!(
        "kill -9 under load: acknowledged {}, found {found}, lost {}",
        acked.len(),
        lost.len()
    );
    assert!(acked.len() > 100, "the load ran: {}", acked.len());
    assert!(lost.is_empty(), "lost: {lost:?}");
    // B still answers after the kill.
    assert_eq!(
        patch(&client, &b, &ids[0], &change("after", 1), None)
            .await
            .unwrap()
            .0,
        StatusCode::OK
    );
}
