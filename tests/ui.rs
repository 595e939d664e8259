//! The session viewer's pages (`/ui/`, `/ui/sessions/{id}`) against the real server: status, media
//! type, a strict Content-Security-Policy that admits exactly the page's own inline script, caching,
//! no external URL anywhere in a page, and that the pages are served without a key when keys are on
//! (they hold no data; the API behind them still asks). Every API response is checked against the
//! OpenAPI document; the pages themselves are not API and are not in it. The pages in a browser:
//! `.ci/browser.sh`.

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use mupqbaf::http::Config;
use reqwest::{Client, Method, StatusCode, redirect};
use sha2::{Digest, Sha256};

use crate::support::database::TestDb;
use crate::support::server::{Reply, Server};

const SESSION_PAGE: &str = "/ui/sessions/01a279dc-282c-7108-92eb-8fcd69a434cc";

/// A server with the nurse's key when `keys` is given (else open), whose client does not follow
/// redirects.
async fn start(keys: Option<&str>) -> Server {
    let db = TestDb::new();
    let api_keys = keys.map(|key| {
        let digest: String = Sha256::digest(key.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let path = db.dir().join("keys.json");
        std::fs::write(
            &path,
            format!(r#"[{{"name":"nurse","role":"clinician","key_sha256":"{digest}"}}]"#),
        )
        .unwrap();
        path
    });
    let client = Client::builder()
        .redirect(redirect::Policy::none())
        .build()
        .unwrap();
    Server::builder()
        .on(db)
        .config(|c| Config { api_keys, ..c })
        .client(client)
        .start()
        .await
}

/// The text between `<script>` and `</script>` (each page has exactly one inline script).
fn inline_script(html: &str) -> &str {
    assert_eq!(html.matches("<script").count(), 1, "one script element");
    let start = html.find("<script>").expect("an inline script") + "<script>".len();
    let end = html[start..].find("</script>").expect("the script ends") + start;
    &html[start..end]
}

/// Asserts what every page must be: HTML, a policy naming no origin but its own and admitting only
/// the page's own script (by hash), revalidated caching, and nothing loaded from elsewhere.
fn assert_page(r: &Reply, path: &str) {
    assert_eq!(r.status, StatusCode::OK, "{path}");
    assert_eq!(
        r.header("content-type"),
        "text/html; charset=utf-8",
        "{path}"
    );
    assert_eq!(r.header("cache-control"), "no-cache", "{path}");
    assert_eq!(r.header("x-content-type-options"), "nosniff", "{path}");
    assert!(r.header("etag").starts_with("\"ui-"), "{path}");
    let csp = r.header("content-security-policy");
    let directives: Vec<&str> = csp.split(';').map(str::trim).collect();
    for d in [
        "default-src 'none'",
        "connect-src 'self'",
        "base-uri 'none'",
        "frame-ancestors 'none'",
        "form-action 'self'",
    ] {
        assert!(directives.contains(&d), "{path}: {d} missing from {csp}");
    }
    let hash = BASE64.encode(Sha256::digest(inline_script(&r.text).as_bytes()));
    let script_src = format!("script-src 'sha256-{hash}'");
    assert!(
        directives.contains(&script_src.as_str()),
        "{path}: the policy does not admit exactly the page's script ({script_src}): {csp}"
    );
    assert!(
        !csp.contains("http") && !csp.contains('*'),
        "{path}: the policy names an origin: {csp}"
    );
    // No external URL anywhere (the page works offline), and nothing loaded by reference.
    let html = &r.text;
    for needle in [
        "http://",
        "https://",
        "<script src",
        "<iframe",
        "@import",
        "url(",
    ] {
        assert!(!html.contains(needle), "{path} contains {needle:?}");
    }
    for link in html.match_indices("<link").map(|(i, _)| &html[i..]) {
        // Only the empty icon (so the browser asks for no /favicon.ico).
        assert!(
            link.starts_with("<link rel=\"icon\" href=\"data:,\">"),
            "{path}: {link:.60}"
        );
    }
    assert!(html.starts_with("<!doctype html>"), "{path}");
    assert!(html.contains("<html lang=\"en\">"), "{path}");
    assert!(
        html.contains("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"),
        "{path}"
    );
    assert!(
        html.contains("<main id=\"main\""),
        "{path}: no main landmark"
    );
    assert!(
        html.contains("aria-live=\"polite\""),
        "{path}: no live region"
    );
    assert!(
        !html.contains("{{"),
        "{path}: a template placeholder is left"
    );
}

#[tokio::test]
async fn pages_are_self_contained_html_under_a_strict_policy() {
    let s = start(None).await;
    for path in ["/ui/", SESSION_PAGE, "/ui/sessions/not-a-session"] {
        let r = s.get(path).await;
        assert_page(&r, path);
        // The list page is the list; the session page is the session.
        let marker = if path == "/ui/" {
            "id=\"filters\""
        } else {
            "id=\"timeline\""
        };
        assert!(r.text.contains(marker), "{path}");

        // Revalidation: the same page is a 304 with the same validators and policy.
        let etag = r.header("etag").to_string();
        let again = s
            .send_with(Method::GET, path, None, &[("if-none-match", etag.as_str())])
            .await;
        assert_eq!(again.status, StatusCode::NOT_MODIFIED, "{path}");
        assert!(again.text.is_empty());
        assert_eq!(again.header("etag"), etag);
        assert_eq!(
            again.header("content-security-policy"),
            r.header("content-security-policy")
        );
        let stale = s
            .send_with(Method::GET, path, None, &[("if-none-match", "\"ui-0\"")])
            .await;
        assert_eq!(stale.status, StatusCode::OK, "{path}");
    }

    // Both pages read the API the same way: the list endpoint with its filters, the session's
    // decision with its explanation, its events newest first and its stream.
    let list = s.get("/ui/").await.text;
    for name in ["label", "status", "selected", "framework", "order"] {
        // In the markup, or made by the script (one field per label selector).
        assert!(
            list.contains(&format!("name=\"{name}\""))
                || list.contains(&format!("name: \"{name}\"")),
            "filter {name}"
        );
    }
    // The list follows the ward stream for its rows, and names rows room, subject, robot first
    // unless `label_order` says otherwise.
    for needle in [
        "\"/v1/stream\"",
        "label_order",
        "room,subject,robot",
        "id=\"filter-box\"",
    ] {
        assert!(list.contains(needle), "the list page lacks {needle:?}");
    }
    let page = s.get(SESSION_PAGE).await.text;
    for needle in [
        "/decision?",
        "explain=true&counterfactuals=true",
        "order: \"desc\"",
        "/stream",
        "Last-Event-ID",
        "/graph.svg",
        "Authorization",
    ] {
        assert!(page.contains(needle), "the session page lacks {needle:?}");
    }

    // HEAD is answered like GET; other methods are the usual 405 problem; /ui goes to /ui/.
    let head = s.send_with(Method::HEAD, "/ui/", None, &[]).await;
    assert_eq!(head.status, StatusCode::OK);
    assert_eq!(head.header("content-type"), "text/html; charset=utf-8");
    let post = s.send_with(Method::POST, "/ui/", None, &[]).await;
    assert_eq!(post.status, StatusCode::METHOD_NOT_ALLOWED);
    assert_eq!(post.header("content-type"), "application/problem+json");
    let bare = s.get("/ui").await;
    assert_eq!(bare.status, StatusCode::PERMANENT_REDIRECT);
    assert_eq!(bare.header("location"), "/ui/");
    let unknown = s.get("/ui/nothing-here").await;
    assert_eq!(unknown.status, StatusCode::NOT_FOUND);
    assert_eq!(unknown.header("content-type"), "application/problem+json");
    s.stop().await;
}

#[tokio::test]
async fn with_keys_the_pages_are_open_and_the_api_behind_them_is_not() {
    let s = start(Some("nurse-key")).await;
    for path in ["/ui/", SESSION_PAGE] {
        assert_page(&s.get(path).await, path);
    }
    // What the pages fetch still needs the key: 401 without, 200 with it.
    let r = s.get("/v1/sessions?include=summary&limit=50").await;
    assert_eq!(r.status, StatusCode::UNAUTHORIZED);
    let r = s
        .send_with(
            Method::GET,
            "/v1/sessions?include=summary&limit=50",
            None,
            &[("authorization", "Bearer nurse-key")],
        )
        .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text);
    s.stop().await;
}
