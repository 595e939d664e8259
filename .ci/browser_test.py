"""End-to-end test of the session viewer (/ui/) in headless Chromium, driven by .ci/browser.sh.

Modes:
  test         --open URL --keyed URL --key KEY [--robot-key KEY] [--expect-picture] [--axe FILE]
               the viewer against an open server and a server with API keys (see check_* below);
               with --axe (axe-core's axe.min.js), axe-core audits the list and session pages in
               both orientations: no serious or critical violation
  screenshots  --open URL --screenshots DIR
               PNGs of the viewer for the paper's worked examples 1 and 2 and scenario 2, and of
               the list in landscape, portrait and on a phone

Selenium is pointed at Debian's /usr/bin/chromedriver and /usr/bin/chromium explicitly, and
Selenium Manager is told to stay offline: nothing is downloaded. Every check waits for the page
with a bounded timeout and fails with what it saw.
"""

import argparse
import base64
import functools
import itertools
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

os.environ.setdefault("SE_OFFLINE", "true")  # Selenium Manager: never reach the network

from selenium import webdriver
from selenium.common.exceptions import TimeoutException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

CHROMIUM = os.environ.get("MUPQBAF_CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("MUPQBAF_CHROMEDRIVER", "/usr/bin/chromedriver")
WAIT = float(os.environ.get("MUPQBAF_BROWSER_WAIT", "20"))
PORTRAIT = (800, 1280)
LANDSCAPE = (1280, 800)
PHONE = (390, 844)
AXE = None  # axe-core's source, injected by the test (never served by the page)

CAREGIVER_REPEATS = {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}
CAREGIVER_DOES_NOT = {"caregiver": {"r": "-", "not_r": "+"}, "care_recipient": {"r": "+", "not_r": "-"}}


class Failure(Exception):
    pass


def check(cond, message):
    if not cond:
        raise Failure(message)


# --- the API, for setting up and changing sessions -------------------------------------------


def call(base, method, path, body=None, key=None, headers=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(base + path, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    if key:
        req.add_header("Authorization", "Bearer " + key)
    for k, v in (headers or {}).items():
        req.add_header(k, v)
    try:
        with urllib.request.urlopen(req, timeout=30) as res:
            return res.status, json.loads(res.read() or b"null")
    except urllib.error.HTTPError as e:
        raise Failure(f"{method} {path}: {e.code} {e.read().decode(errors='replace')}") from None


def create_session(base, key=None, **body):
    body.setdefault("framework", "frailty-repeat")
    status, s = call(base, "POST", "/v1/sessions", body, key)
    check(status == 201, f"session not created: {status}")
    return s


def patch(base, sid, change, key=None):
    return call(base, "PATCH", f"/v1/sessions/{sid}", change, key)[1]


# --- the browser ------------------------------------------------------------------------------


def browser():
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in [
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--hide-scrollbars",
        "--no-first-run",
        "--disable-extensions",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--metrics-recording-only",
        "--force-color-profile=srgb",
        "--lang=en-GB",
    ]:
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(WAIT)
    return driver


def viewport(driver, size):
    """The CSS viewport exactly (a tablet at scale 1), whatever the window's decorations."""
    w, h = size
    driver.execute_cdp_cmd(
        "Emulation.setDeviceMetricsOverride", {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": False}
    )


def wait_for(driver, what, fn, timeout=WAIT):
    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: fn(d))
    except TimeoutException:
        raise Failure(
            f"timed out after {timeout:.0f} s waiting for {what}; page says: "
            f"{page_text(driver)[:1500]!r}; console: {console(driver)}"
        ) from None


def page_text(driver):
    try:
        return driver.execute_script("return document.body ? document.body.innerText : ''")
    except Exception:  # noqa: BLE001 - diagnostics only
        return ""


def console(driver):
    try:
        return [e["message"] for e in driver.get_log("browser") if e["level"] in ("SEVERE", "WARNING")][-10:]
    except Exception:  # noqa: BLE001 - diagnostics only
        return []


def js(driver, script, *args):
    return driver.execute_script(script, *args)


def text(driver, css):
    return js(driver, "const e = document.querySelector(arguments[0]); return e ? e.innerText : null", css)


def no_horizontal_overflow(driver, where):
    sw, cw = js(driver, "return [document.documentElement.scrollWidth, document.documentElement.clientWidth]")
    check(sw <= cw, f"{where}: the page scrolls horizontally (scrollWidth {sw} > clientWidth {cw})")


def no_stray_values(driver, where):
    """A JavaScript null or undefined rendered as text is a bug on the page, never a value."""
    stray = re.findall(r"\b(?:null|undefined|NaN)\b", page_text(driver))
    check(not stray, f"{where}: the page shows {sorted(set(stray))} as text")


RAW_ID = re.compile(r"\b(?:CG\d+|CR\d+|T\d+|CGS\d+|CRS\d+|not_r|care_recipient)\b|/v1/")


def no_raw_ids(driver, where):
    """A clinician reads labels, never argument or option ids or API routes (the picture aside:
    its boxes are drawn by the server)."""
    shown = js(
        driver,
        """
        const m = document.querySelector('main').cloneNode(true);
        for (const e of m.querySelectorAll('#picture, script, style')) e.remove();
        return m.textContent;""",
    )
    raw = sorted(set(RAW_ID.findall(shown)))
    check(not raw, f"{where}: the page shows ids or API routes: {raw}")


def axe(driver, where):
    """axe-core on the page as it is: no serious or critical violation."""
    if AXE is None:
        return
    js(driver, AXE)
    result = driver.execute_async_script(
        """
        const done = arguments[arguments.length - 1];
        axe.run(document, {resultTypes: ['violations']})
          .then((r) => done(r.violations.map((v) => ({id: v.id, impact: v.impact, help: v.help,
                nodes: v.nodes.slice(0, 3).map((n) => n.target.join(' '))}))),
                (e) => done({error: String(e)}));"""
    )
    check(not isinstance(result, dict), f"{where}: axe-core failed: {result}")
    bad = [v for v in result if v["impact"] in ("serious", "critical")]
    check(not bad, f"{where}: axe-core finds serious or critical violations: {bad}")
    minor = sorted({v["id"] for v in result})
    print(f"browser: {where}: axe-core clean (serious/critical); minor: {minor or 'none'}")


def touch_targets(driver, where):
    small = js(
        driver,
        """
        const out = [];
        for (const e of document.querySelectorAll('button, input, select, a.button, td a, header a, summary')) {
          const r = e.getBoundingClientRect();
          if (r.width === 0 && r.height === 0) continue;  // hidden
          if (r.height < 44 || r.width < 44) out.push((e.id || e.textContent.trim() || e.tagName) + ' ' + Math.round(r.width) + 'x' + Math.round(r.height));
        }
        return out;""",
    )
    check(not small, f"{where}: touch targets smaller than 44 px: {small}")


def contrast(driver, where):
    """WCAG AA: every text outside the picture at 4.5:1 against its background (3:1 when large:
    24 px, or 18.67 px bold), the background being the nearest opaque one behind it."""
    low = js(
        driver,
        """
        const rgb = (c) => (c.match(/[\\d.]+/g) || []).map(Number);
        const lum = ([r, g, b]) => {
          const f = (v) => { v /= 255; return v <= 0.03928 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4); };
          return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(b);
        };
        const background = (e) => {
          for (; e; e = e.parentElement) {
            const c = rgb(getComputedStyle(e).backgroundColor);
            if (c.length === 3 || (c.length === 4 && c[3] === 1)) return c.slice(0, 3);
          }
          return [255, 255, 255];
        };
        const out = [];
        for (const e of document.querySelectorAll('body *')) {
          if (e.closest('svg') || !e.getClientRects().length) continue;
          if (![...e.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim())) continue;
          const s = getComputedStyle(e);
          if (s.visibility === 'hidden' || e.closest('[hidden]') || e.closest('.visually-hidden')) continue;
          if (e.classList.contains('skip') && e !== document.activeElement) continue;  // off-screen
          const a = lum(rgb(s.color)), b = lum(background(e));
          const ratio = (Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05);
          const size = parseFloat(s.fontSize), bold = Number(s.fontWeight) >= 700;
          const need = size >= 24 || (bold && size >= 18.66) ? 3 : 4.5;
          if (ratio < need) out.push(e.tagName + (e.id ? '#' + e.id : '') + ' ' + ratio.toFixed(2) + ': ' + e.textContent.trim().slice(0, 40));
        }
        return out;""",
    )
    check(not low, f"{where}: text below WCAG AA contrast: {low[:10]}")


def font_sizes(driver, where, picture=True):
    """Every text on screen is rendered at 11 CSS px or more: page text at its computed size, the
    picture's SVG text at its computed size times the scale the picture is drawn at (fitted)."""
    small = js(
        driver,
        """
        const out = [];
        for (const e of document.querySelectorAll('body *')) {
          if (e.closest('svg') || !e.getClientRects().length) continue;
          if (![...e.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim())) continue;
          if (e.closest('[hidden]') || e.closest('.visually-hidden') || getComputedStyle(e).visibility === 'hidden') continue;
          if (e.classList.contains('skip') && e !== document.activeElement) continue;
          const size = parseFloat(getComputedStyle(e).fontSize);
          if (size < 11) out.push(e.tagName + (e.id ? '#' + e.id : '') + ' ' + size.toFixed(1) + ' px: ' + e.textContent.trim().slice(0, 40));
        }
        if (arguments[0]) {
          for (const t of document.querySelectorAll('#picture svg text')) {
            if (!t.textContent.trim() || !t.getClientRects().length) continue;
            const m = t.getScreenCTM();
            const size = parseFloat(getComputedStyle(t).fontSize) * Math.hypot(m.a, m.b);
            if (size < 11) out.push('svg text ' + size.toFixed(1) + ' px: ' + t.textContent.trim().slice(0, 40));
          }
        }
        return out;""",
        picture,
    )
    check(not small, f"{where}: {len(small)} texts rendered below 11 px: {small[:8]}")


def tab_through(driver, where, want, presses=60):
    """Presses Tab from the top of the page; every selector in `want` must receive focus, with a
    visible focus indicator (an outline of at least 2 px)."""
    js(driver, "document.activeElement && document.activeElement.blur(); window.scrollTo(0, 0)")
    body = driver.find_element(By.TAG_NAME, "body")
    body.send_keys(Keys.TAB)
    reached = set()
    for _ in range(presses):
        info = js(
            driver,
            """
            const e = document.activeElement;
            const s = getComputedStyle(e);
            return {matches: arguments[0].filter((q) => e.matches(q)),
                    outline: s.outlineStyle !== 'none' ? parseFloat(s.outlineWidth) : 0,
                    tag: e.tagName, id: e.id};""",
            want,
        )
        for q in info["matches"]:
            check(info["outline"] >= 2, f"{where}: {q} has focus but no visible focus outline ({info})")
            reached.add(q)
        if reached == set(want):
            return
        driver.switch_to.active_element.send_keys(Keys.TAB)
    check(False, f"{where}: keyboard focus never reached {sorted(set(want) - reached)}")


# --- the checks --------------------------------------------------------------------------------


def check_list(driver, base, sid, size):
    where = f"/ui/ at {size[0]}x{size[1]}"
    viewport(driver, size)
    driver.get(base + "/ui/")
    link = f'a[href="/ui/sessions/{sid}"]'
    wait_for(driver, f"{where}: the session's row", lambda d: d.find_elements(By.CSS_SELECTOR, link))
    row = js(driver, "return document.querySelector(arguments[0]).closest('tr').innerText", link)
    check("room=3B" in row and "robot=tiago-2" in row, f"{where}: labels missing from the row: {row!r}")
    check("Repeat the test" in row or "Do not repeat the test" in row, f"{where}: no decision in the row: {row!r}")
    # Room first, then the robot (not alphabetical), in the row's name and its tags.
    name = text(driver, link) or ""
    check(name.startswith("room 3B") and "robot tiago-2" in name, f"{where}: the row's name {name!r}")
    check(row.index("room=3B") < row.index("robot=tiago-2"), f"{where}: tags not room first: {row!r}")
    wait_for(driver, f"{where}: the ward stream", lambda d: js(d, "return document.getElementById('live').dataset.state") == "open")
    no_raw_ids(driver, where)
    axe(driver, where)
    check(js(driver, "return document.querySelectorAll('th[scope=col]').length") == 4, f"{where}: table headers")
    no_horizontal_overflow(driver, where)
    touch_targets(driver, where)
    contrast(driver, where)
    tab_through(
        driver, where, ["a.skip", "#f-label-1", "#f-status", "#f-order", "button[type=submit]", "#add-label", link]
    )
    # The filters are the list endpoint's: a label that matches, then one that does not.
    field = driver.find_element(By.ID, "f-label-1")
    field.clear()
    field.send_keys("room=3B")
    driver.find_element(By.CSS_SELECTOR, "#filters button[type=submit]").click()
    wait_for(
        driver,
        f"{where}: the filtered list",
        lambda d: "label=room%3D3B" in d.current_url and d.find_elements(By.CSS_SELECTOR, link),
    )
    driver.get(base + "/ui/?label=room%3D9Z&status=tie&order=updated")
    wait_for(driver, f"{where}: the empty filtered list", lambda d: "No sessions match" in (text(d, "#status") or ""))
    check(js(driver, "return document.getElementById('f-order').value") == "updated", f"{where}: order not kept")


def open_session(driver, base, sid, size):
    viewport(driver, size)
    driver.get(f"{base}/ui/sessions/{sid}")
    wait_for(
        driver,
        "the session page to load and its live stream to open",
        lambda d: js(
            d,
            "return document.body.dataset.loaded === 'true' && "
            "document.getElementById('live').dataset.state === 'open'",
        ),
    )


def check_picture(driver, where, expect_picture):
    if expect_picture:
        info = js(
            driver,
            """
            const svg = document.querySelector('#picture svg');
            if (!svg) return null;
            const title = svg.querySelector('title');
            return {role: svg.getAttribute('role'), title: title ? title.textContent : '',
                    label: svg.getAttribute('aria-label') || '', width: svg.getBoundingClientRect().width};""",
        )
        check(info is not None, f"{where}: no inline <svg> picture: {text(driver, '#picture')!r}")
        check(
            info["role"] == "img" and (info["title"].strip() or info["label"].strip()),
            f"{where}: the picture has no text alternative: {info}",
        )
        check(info["width"] > 100, f"{where}: the picture is not shown: {info}")
        # Zooming scrolls inside the picture's box, never the page.
        width = "return document.querySelector('#picture svg').getBoundingClientRect().width"
        driver.find_element(By.ID, "zoom-in").click()
        wait_for(driver, f"{where}: the zoomed picture", lambda d: js(d, width) > info["width"] * 1.2)
        no_horizontal_overflow(driver, where + ", picture zoomed")
        driver.find_element(By.ID, "zoom-fit").click()
        wait_for(driver, f"{where}: the fitted picture", lambda d: abs(js(d, width) - info["width"]) < 2)
    else:
        shown = text(driver, "#picture") or ""
        check(
            "Picture unavailable" in shown or js(driver, "return !!document.querySelector('#picture svg')"),
            f"{where}: neither a picture nor 'picture unavailable': {shown!r}",
        )


def rae_sorted(driver, where):
    rows = js(
        driver,
        """
        return [...document.querySelectorAll('#rae-table tbody tr:not([hidden])')].map((tr) =>
          [...tr.querySelectorAll('td')].map((td) => parseFloat(td.innerText.replace('+', ''))));""",
    )
    check(rows, f"{where}: the RAE table is empty")
    infl = [max(abs(x) for x in r) for r in rows]
    check(all(a >= b for a, b in itertools.pairwise(infl)), f"{where}: RAE rows not sorted by |influence|: {infl}")


def check_sse_parser(driver, where):
    """The page's event-stream parser on chunks split at awkward places: CRLF across chunks, a
    comment, multi-line data, an id, a field without a space, an event without data (skipped)."""
    chunks = [
        ": heartbeat\r",
        '\nid: 3\r\nevent: change\r\ndata: {"a":',
        "1}\r\n\r",
        "\nevent: nothing\n\ndata:line 1\ndata: line 2\n\n",
        "event: deleted\ndata: {}\n\n",
    ]
    got = driver.execute_async_script(
        """
        const [chunks, done] = arguments;
        const enc = new TextEncoder();
        const body = new ReadableStream({start(c) { for (const x of chunks) c.enqueue(enc.encode(x)); c.close(); }});
        const seen = [];
        parseEvents(body, (e) => { seen.push(e); return e.event === 'deleted' ? 'stop' : undefined; })
          .then((verdict) => done({verdict, seen}), (err) => done({error: String(err)}));""",
        chunks,
    )
    want = [
        {"event": "change", "data": '{"a":1}', "id": "3"},
        {"event": "message", "data": "line 1\nline 2", "id": None},
        {"event": "deleted", "data": "{}", "id": None},
    ]
    check(got == {"verdict": "stop", "seen": want}, f"{where}: the SSE parser read {got}")


def check_session(
    driver, base, sid, size, change, expect_before, expect_after, observed, key=None, expect_picture=False
):
    where = f"/ui/sessions/{{id}} at {size[0]}x{size[1]}"
    open_session(driver, base, sid, size)
    verdict = text(driver, "#verdict") or ""
    check(verdict == "Selected: " + expect_before, f"{where}: verdict {verdict!r}, expected {expect_before!r}")
    # The because/despite summary leads; the long one is one tap away.
    summary = text(driver, "#summary") or ""
    check(summary.startswith(f'For "{expect_before}"'), f"{where}: summary {summary!r}")
    full = js(driver, "const e = document.getElementById('summary-full'); return e ? e.textContent : ''")
    check(full.startswith(f'The robot chose "{expect_before}"'), f"{where}: the full summary {full!r}")
    case = text(driver, "#case") or ""
    check("C.1" not in case and "users disagree" in case, f"{where}: the case in words {case!r}")
    no_raw_ids(driver, where)
    axe(driver, where)
    rae_sorted(driver, where)
    users = text(driver, "#users") or ""
    check("Caregiver" in users and "Care recipient" in users, f"{where}: users missing: {users!r}")
    check(js(driver, "return document.querySelectorAll('#timeline li').length") >= 1, f"{where}: empty timeline")
    check(js(driver, "return document.querySelector('[aria-live=polite]') !== null"), f"{where}: no live region")
    check_picture(driver, where, expect_picture)
    # Fitted (check_picture leaves it so), on the tablet every label reads.
    font_sizes(driver, where, picture=expect_picture)
    check_sse_parser(driver, where)
    no_horizontal_overflow(driver, where)
    no_stray_values(driver, where)
    touch_targets(driver, where)
    contrast(driver, where)
    tab_through(driver, where, ["a.skip", 'header a[href="/ui/"]', "#zoom-in", "#picture"])

    # A change through the API shows up without a reload: the sentinel set now must survive.
    version = int(js(driver, "return document.body.dataset.version"))
    js(driver, "window.__viewerSentinel = arguments[0]", f"sentinel-{version}")
    t0 = time.monotonic()
    patch(base, sid, dict(change, actor="browser-test"), key)
    wait_for(
        driver,
        f"{where}: the new decision without a reload",
        lambda d: text(d, "#verdict") == "Selected: " + expect_after,
    )
    # Informational (polled every 100 ms, so an upper bound): PATCH sent to the new verdict shown.
    print(f"browser: {where}: the change was on screen {1000 * (time.monotonic() - t0):.0f} ms after the PATCH")
    wait_for(
        driver,
        f"{where}: the new timeline entry",
        lambda d: observed in (text(d, f'#timeline li[data-version="{version + 1}"]') or ""),
    )
    check(js(driver, "return window.__viewerSentinel") == f"sentinel-{version}", f"{where}: the page reloaded")
    # The new entry changed the decision: its button fetches the change explanation's sentence.
    entry = f'#timeline li[data-version="{version + 1}"]'
    check(
        js(driver, "const b = document.querySelector(arguments[0]); if (b) b.click(); return !!b", entry + " button.why"),
        f"{where}: no 'Why did the decision change?' on the change",
    )
    wait_for(
        driver,
        f"{where}: the change explanation's sentence",
        lambda d: (text(d, entry + " .why-text") or "").startswith("The robot changed its mind"),
    )
    first = js(driver, "return document.querySelector('#timeline li').dataset.version")
    check(int(first) == version + 1, f"{where}: the newest change is not first in the timeline ({first})")
    announced = text(driver, "#announce") or ""
    check(f"Version {version + 1}" in announced, f"{where}: the live region did not announce it: {announced!r}")
    wait_for(
        driver,
        f"{where}: the summary of the new decision",
        lambda d: (text(d, "#summary") or "").startswith(f'For "{expect_after}"'),
    )
    # The margin in words beside the decision (issue 25).
    wait_for(driver, f"{where}: the decision's margin in words", lambda d: bool(text(d, "#margin")))
    no_raw_ids(driver, where + " after the change")
    check_picture(driver, where, expect_picture)
    no_horizontal_overflow(driver, where + " after the change")
    no_stray_values(driver, where + " after the change")


def check_large_rae(driver, base):
    """Scenario 2 (every argument active): the 25 most influential relations, then all on a tap."""
    where = "scenario 2"
    _, fw = call(base, "GET", "/v1/frameworks/frailty-repeat")
    s = create_session(base, active=[a["id"] for a in fw["arguments"]], preferences=CAREGIVER_REPEATS)
    open_session(driver, base, s["id"], LANDSCAPE)
    check(text(driver, "#verdict") == "Selected: Do not repeat the test", f"{where}: {text(driver, '#verdict')!r}")
    count = "return document.querySelectorAll('#rae-table tbody tr:not([hidden])').length"
    total = js(driver, "return document.querySelectorAll('#rae-table tbody tr').length")
    check(total > 25 and js(driver, count) == 25, f"{where}: {js(driver, count)} of {total} relations shown, not 25")
    rae_sorted(driver, where)
    driver.find_element(By.ID, "rae-more").click()
    wait_for(driver, f"{where}: every relation", lambda d: js(d, count) == total)
    check(js(driver, "return document.activeElement.id") == "rae-more", f"{where}: focus lost after the toggle")
    rae_sorted(driver, where)
    no_horizontal_overflow(driver, where)


def check_find(driver, base):
    """A 200-argument session: the search box finds an argument by label and shows it in the
    picture (outlined, scrolled into its box); the page's text stays at 11 px or more."""
    where = "200 arguments"
    n = 200
    arguments = [{"id": f"a{i}", "label": f"Reason number {i}", "base_score": 0.5} for i in range(n)]
    # Half speak for o1 or o2 directly, the rest through one of the first half: all reach an option.
    relations = [
        {"type": "support" if i % 3 else "attack", "from": f"a{i}", "to": f"o{1 + i % 2}" if i < n // 2 else f"a{i - n // 2}"}
        for i in range(n)
    ]
    body = {
        "id": "browser-200",
        "name": "Two hundred reasons",
        "options": [
            {"id": "o1", "label": "Go left", "owner": "option", "base_score": 0.5},
            {"id": "o2", "label": "Go right", "owner": "option", "base_score": 0.5},
        ],
        "users": [{"id": "u"}],
        "arguments": arguments,
        "relations": relations,
    }
    status, _ = call(base, "POST", "/v1/frameworks", body)
    check(status == 201, f"{where}: framework not created: {status}")
    s = create_session(base, framework="browser-200", active=[a["id"] for a in arguments], preferences={"u": {"o1": "+", "o2": "+"}})
    open_session(driver, base, s["id"], PORTRAIT)
    check(js(driver, "return !document.getElementById('find').hidden"), f"{where}: no search box")
    check(
        js(driver, "return document.querySelectorAll('#find-list option').length") == n,
        f"{where}: the suggestions are not every argument",
    )
    font_sizes(driver, where, picture=False)
    box = driver.find_element(By.ID, "find-input")
    box.send_keys("Reason number 173")
    box.send_keys(Keys.ENTER)
    wait_for(driver, f"{where}: the search's answer", lambda d: (text(d, "#find-result") or "") != "")
    answer = text(driver, "#find-result") or ""
    if answer.startswith("Shown in the picture"):
        inside = js(
            driver,
            """
            const g = document.querySelector('#picture g.found');
            if (!g || g.dataset.id !== 'a173') return false;
            const b = g.getBoundingClientRect(), r = document.getElementById('picture').getBoundingClientRect();
            return b.left >= r.left - 1 && b.right <= r.right + 1 && b.top >= r.top - 1 && b.bottom <= r.bottom + 1;""",
        )
        check(inside, f"{where}: the argument found is not outlined in view")
    else:
        # Not drawn in the focused picture: one tap draws everything and shows it.
        check("is not in this picture" in answer, f"{where}: the search answered {answer!r}")
        driver.find_element(By.CSS_SELECTOR, "#find-result button").click()
        wait_for(
            driver,
            f"{where}: the argument in the whole picture",
            lambda d: js(d, "const g = document.querySelector('#picture g.found'); return !!g && g.dataset.id === 'a173'"),
        )
    box.clear()
    box.send_keys("no such reason")
    box.send_keys(Keys.ENTER)
    wait_for(driver, f"{where}: no match", lambda d: (text(d, "#find-result") or "").startswith("No argument is called"))
    axe(driver, where)
    no_horizontal_overflow(driver, where)


def check_tie_and_history(driver, base):
    """Example 2 at the balance point (CG1 = CR2): a tie the robot reports; 24 changes later the
    timeline shows the newest 20 and the rest on a tap, each version once, newest first."""
    where = "tie and history"
    s = create_session(
        base, active=["CG1", "CR2"], base_scores={"CG1": 0.7, "CR2": 0.7}, preferences=CAREGIVER_DOES_NOT
    )
    for i in range(24):
        patch(base, s["id"], {"base_scores": {"T7": 0.5 + (i % 2) * 0.1}, "actor": "browser-test"})
    open_session(driver, base, s["id"], PORTRAIT)
    verdict = text(driver, "#verdict")
    check(
        verdict == "A tie between Repeat the test and Do not repeat the test: "
        "the robot asks the users for more arguments",
        f"{where}: {verdict!r}",
    )
    versions = "return [...document.querySelectorAll('#timeline li')].map((li) => Number(li.dataset.version))"
    check(js(driver, versions) == list(range(25, 5, -1)), f"{where}: first page {js(driver, versions)}")
    driver.find_element(By.ID, "older").click()
    wait_for(driver, f"{where}: the older changes", lambda d: js(d, versions) == list(range(25, 0, -1)))
    check(not driver.find_element(By.ID, "older").is_displayed(), f"{where}: 'show older' stays after the last page")


def check_erasure(driver, base):
    """A session erased while it is shown: the stream's `deleted` event says so, the page keeps
    the last state and stops following; opening it afterwards says it is gone."""
    where = "erasure"
    s = create_session(base, active=["CG4", "CG5", "CR3"], preferences=CAREGIVER_REPEATS)
    open_session(driver, base, s["id"], PORTRAIT)
    call(base, "DELETE", f"/v1/sessions/{s['id']}")
    wait_for(driver, f"{where}: the page to say so", lambda d: "was erased" in (text(d, "#problems") or ""))
    check("erased" in (text(driver, "#announce") or ""), f"{where}: not announced: {text(driver, '#announce')!r}")
    check(js(driver, "return document.getElementById('live').dataset.state") == "off", f"{where}: still following")
    check(text(driver, "#verdict") == "Selected: Repeat the test", f"{where}: the last state is gone")
    driver.refresh()
    wait_for(driver, f"{where}: the page of an erased session", lambda d: "does not exist" in (text(d, "#problems") or ""))


def check_keys(driver, base, key, robot_key):
    where = "API keys"
    # A session to see, created with the key.
    s = create_session(base, key, labels={"room": "7C"}, active=["CG4", "CG5", "CR3"], preferences=CAREGIVER_REPEATS)
    viewport(driver, PORTRAIT)
    driver.get(base + "/ui/")
    wait_for(driver, f"{where}: the key form", lambda d: d.find_element(By.ID, "key-panel").is_displayed())
    check("requires an API key" in (text(driver, "#key-message") or ""), f"{where}: {text(driver, '#key-message')!r}")
    check(js(driver, "return document.activeElement.id") == "key-input", f"{where}: the key field has no focus")
    # A wrong key is refused in words.
    driver.find_element(By.ID, "key-input").send_keys("not-the-key" + Keys.ENTER)
    wait_for(
        driver, f"{where}: the refusal of a wrong key", lambda d: "did not accept" in (text(d, "#key-message") or "")
    )
    # The right key: the list appears, and the key is kept for the session page.
    field = driver.find_element(By.ID, "key-input")
    field.clear()
    field.send_keys(key + Keys.ENTER)
    link = f'a[href="/ui/sessions/{s["id"]}"]'
    wait_for(driver, f"{where}: the list after entering the key", lambda d: d.find_elements(By.CSS_SELECTOR, link))
    check(not driver.find_element(By.ID, "key-panel").is_displayed(), f"{where}: the key form stays")
    driver.find_element(By.CSS_SELECTOR, link).click()
    wait_for(
        driver,
        f"{where}: the session page with the key",
        lambda d: js(d, "return document.getElementById('live').dataset.state === 'open'"),
    )
    check(text(driver, "#verdict") == "Selected: Repeat the test", f"{where}: {text(driver, '#verdict')!r}")
    js(driver, "window.__viewerSentinel = 'keys'")
    patch(base, s["id"], {"activate": ["T3"], "actor": "browser-test"}, key)
    wait_for(
        driver,
        f"{where}: the live change with the key",
        lambda d: text(d, "#verdict") == "Selected: Do not repeat the test",
    )
    check(js(driver, "return window.__viewerSentinel") == "keys", f"{where}: the page reloaded")
    if robot_key:
        # A robot key may read the session but not its event log: the page says so.
        js(driver, "sessionStorage.setItem('mupqbaf.apiKey', arguments[0])", robot_key)
        driver.refresh()
        wait_for(
            driver,
            f"{where}: the refusal of the timeline for a robot key",
            lambda d: "may not read this" in (text(d, "#timeline-problems") or ""),
        )
        check(text(driver, "#verdict") == "Selected: Do not repeat the test", f"{where}: robot key verdict")
        check(driver.find_element(By.ID, "key-panel").is_displayed(), f"{where}: no key form after a 403")
        no_raw_ids(driver, where + ", robot key")
    # Forgetting the key brings the form back.
    js(driver, "sessionStorage.setItem('mupqbaf.apiKey', arguments[0])", key)
    driver.refresh()
    wait_for(driver, f"{where}: the forget button", lambda d: d.find_element(By.ID, "forget-key").is_displayed())
    driver.find_element(By.ID, "forget-key").click()
    wait_for(
        driver,
        f"{where}: the key form after forgetting the key",
        lambda d: d.find_element(By.ID, "key-panel").is_displayed(),
    )


def check_live_list(driver, base):
    """The list follows the ward stream: a PATCH updates its row in place (within 1 s, no reload),
    a new session is announced with a way to show it, an erased one is marked."""
    where = "live list"
    room = "L" + str(int(time.time() * 1000) % 100000)
    s = create_session(base, labels={"room": room}, active=["CG4", "CG5", "CR3"], preferences=CAREGIVER_REPEATS)
    viewport(driver, PORTRAIT)
    driver.get(f"{base}/ui/?label=room%3D{room}")
    row = f'tr[data-session="{s["id"]}"]'
    wait_for(
        driver,
        f"{where}: the row and the open ward stream",
        lambda d: d.find_elements(By.CSS_SELECTOR, row)
        and js(d, "return document.getElementById('live').dataset.state") == "open",
    )
    check("Repeat the test" in (text(driver, row + " .verdict") or ""), f"{where}: {text(driver, row)!r}")
    js(driver, "window.__viewerSentinel = 'list'")
    t0 = time.monotonic()
    patch(base, s["id"], {"activate": ["T3"], "actor": "browser-test"})
    wait_for(
        driver,
        f"{where}: the row's new decision",
        lambda d: text(d, row + " .verdict") == "Do not repeat the test",
        timeout=1.0,
    )
    ms = 1000 * (time.monotonic() - t0)
    print(f"browser: {where}: the row showed the new decision {ms:.0f} ms after the PATCH")
    check("1 change" in (text(driver, row + " td.updated") or ""), f"{where}: {text(driver, row + ' td.updated')!r}")
    wait_for(
        driver,
        f"{where}: the row's new summary",
        lambda d: "Do not repeat the test" in (text(d, row + " td.decision .muted") or ""),
    )
    check(js(driver, "return window.__viewerSentinel") == "list", f"{where}: the page reloaded")
    # A new session of the ward is announced, not inserted unasked.
    create_session(base, labels={"room": room, "robot": "tiago-9"}, active=["CG4"], preferences=CAREGIVER_REPEATS)
    wait_for(driver, f"{where}: the new session announced", lambda d: "new session" in (text(d, "#news") or ""))
    check(f"room {room}, robot tiago-9" in (text(driver, "#news") or ""), f"{where}: {text(driver, '#news')!r}")
    axe(driver, where + " with news")
    # Erased while shown.
    call(base, "DELETE", f"/v1/sessions/{s['id']}")
    wait_for(driver, f"{where}: the erased row", lambda d: "Erased" in (text(d, row + " td.decision") or ""))
    check(js(driver, "return window.__viewerSentinel") == "list", f"{where}: the page reloaded")


def check_phone_list(driver, base, sid):
    """On a phone the filters are collapsed: the results are on the first screen."""
    where = f"/ui/ at {PHONE[0]}x{PHONE[1]}"
    viewport(driver, PHONE)
    driver.get(base + "/ui/")
    link = f'a[href="/ui/sessions/{sid}"]'
    wait_for(driver, f"{where}: the session's row", lambda d: d.find_elements(By.CSS_SELECTOR, link))
    check(not js(driver, "return document.getElementById('filter-box').open"), f"{where}: the filters are open")
    top = js(driver, "return document.getElementById('sessions').getBoundingClientRect().top")
    check(top < PHONE[1] * 0.6, f"{where}: the results start at {top:.0f} px, below the first screen")
    driver.find_element(By.ID, "filter-summary").click()
    wait_for(driver, f"{where}: the filters opened", lambda d: d.find_element(By.ID, "f-label-1").is_displayed())
    no_horizontal_overflow(driver, where)


def check_swagger(driver, base, key):
    """Swagger UI with keys on: Authorize takes the bearer key, and Try-it-out of a protected
    operation answers 200 (without the key: 401)."""
    where = "Swagger UI"
    viewport(driver, LANDSCAPE)
    driver.get(base + "/docs/")
    op = "#operations-sessions-listSessions"
    wait_for(driver, f"{where}: the Authorize button", lambda d: d.find_elements(By.CSS_SELECTOR, "button.authorize"))
    driver.find_element(By.CSS_SELECTOR, "button.authorize").click()
    field = wait_for(
        driver,
        f"{where}: the bearer field",
        lambda d: (d.find_elements(By.CSS_SELECTOR, ".auth-container input") or [None])[0],
    )
    field.send_keys(key)
    driver.find_element(By.CSS_SELECTOR, ".auth-container button.authorize").click()
    wait_for(driver, f"{where}: authorized", lambda d: "Authorized" in (text(d, ".auth-container") or ""))
    driver.find_element(By.XPATH, "//div[contains(@class,'auth-container')]//button[normalize-space()='Close']").click()
    wait_for(driver, f"{where}: the list operation", lambda d: d.find_elements(By.CSS_SELECTOR, op + " .opblock-summary"))
    driver.find_element(By.CSS_SELECTOR, op + " .opblock-summary").click()
    wait_for(driver, f"{where}: Try it out", lambda d: d.find_elements(By.CSS_SELECTOR, op + " .try-out__btn"))
    driver.find_element(By.CSS_SELECTOR, op + " .try-out__btn").click()
    wait_for(driver, f"{where}: Execute", lambda d: d.find_elements(By.CSS_SELECTOR, op + " button.execute"))
    driver.find_element(By.CSS_SELECTOR, op + " button.execute").click()
    status = op + " .live-responses-table .response .response-col_status"
    wait_for(driver, f"{where}: the answer", lambda d: (text(d, status) or "").strip()[:3].isdigit())
    got = (text(driver, status) or "").strip()[:3]
    check(got == "200", f"{where}: Try-it-out with the key answered {got}: {text(driver, op + ' .live-responses-table')!r}")
    # The stream operations say they are streams, with curl -N.
    stream = "#operations-sessions-streamSessions"
    driver.find_element(By.CSS_SELECTOR, stream + " .opblock-summary").click()
    wait_for(driver, f"{where}: the stream's description", lambda d: "curl -N" in (text(d, stream) or ""))


class OwnServer:
    """A server this test starts itself, so it can stop and restart it on the same port and file."""

    def __init__(self, binary, workdir):
        self.binary, self.workdir, self.proc, self.listen = binary, workdir, None, "127.0.0.1:0"

    def start(self):
        port_file = os.path.join(self.workdir, "addr")
        if os.path.exists(port_file):
            os.remove(port_file)
        log = open(os.path.join(self.workdir, "server.log"), "ab")  # noqa: SIM115 - closed with the process
        self.proc = subprocess.Popen(
            [self.binary, "serve", "--listen", self.listen, "--port-file", port_file,
             "--database", os.path.join(self.workdir, "db.sqlite")],
            stdout=log, stderr=subprocess.STDOUT,
        )  # fmt: skip
        deadline = time.monotonic() + 30
        while not (os.path.exists(port_file) and os.path.getsize(port_file) > 0):
            check(self.proc.poll() is None, "the reconnect test's server exited during start-up")
            check(time.monotonic() < deadline, "the reconnect test's server did not start within 30 s")
            time.sleep(0.05)
        with open(port_file) as f:
            self.listen = f.read().strip()
        return "http://" + self.listen

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def check_reconnect(driver, binary):
    """The stream ends when the server stops; the page retries with backoff and, once the server is
    back (same port, same file), resumes with Last-Event-ID: a change made right after the restart
    appears without a reload."""
    where = "reconnect"
    with tempfile.TemporaryDirectory() as work:
        server = OwnServer(binary, work)
        try:
            base = server.start()
            s = create_session(base, labels={"room": "9R"}, active=["CG4", "CG5", "CR3"], preferences=CAREGIVER_REPEATS)
            open_session(driver, base, s["id"], PORTRAIT)
            js(driver, "window.__viewerSentinel = 'reconnect'")
            server.stop()
            wait_for(
                driver,
                f"{where}: the page to notice the server went",
                lambda d: js(d, "return document.getElementById('live').dataset.state") == "reconnecting",
            )
            base = server.start()
            patch(base, s["id"], {"activate": ["T3"], "actor": "browser-test"})
            wait_for(
                driver,
                f"{where}: the change made while the page was reconnecting",
                lambda d: (
                    text(d, "#verdict") == "Selected: Do not repeat the test"
                    and d.find_elements(By.CSS_SELECTOR, '#timeline li[data-version="2"]')
                ),
                timeout=WAIT + 10,
            )
            wait_for(
                driver,
                f"{where}: the stream open again",
                lambda d: js(d, "return document.getElementById('live').dataset.state") == "open",
            )
            check(js(driver, "return window.__viewerSentinel") == "reconnect", f"{where}: the page reloaded")
            n = js(driver, "return document.querySelectorAll('#timeline li').length")
            check(n == 2, f"{where}: the timeline has {n} entries, not 2 (a repeated or lost event)")
        finally:
            server.stop()


PASSED = []


def run_tests(args):
    driver = browser()
    timings = PASSED
    try:
        s = create_session(
            args.open,
            labels={"room": "3B", "robot": "tiago-2"},
            active=["CG4", "CG5", "CR3"],
            preferences=CAREGIVER_REPEATS,
        )
        sid = s["id"]
        # Example 1: the lost balance (T3) brings in the risk of falling (T1) and flips the decision;
        # at the other size it is taken back.
        session_cases = [
            ("portrait", PORTRAIT, {"activate": ["T3"]}, "Repeat the test", "Do not repeat the test", "Lost balance"),
            (
                "landscape",
                LANDSCAPE,
                {"deactivate": ["T3"]},
                "Do not repeat the test",
                "Repeat the test",
                "Lost balance",
            ),
        ]
        picture = {"expect_picture": args.expect_picture}
        steps = [
            ("list, portrait", lambda: check_list(driver, args.open, sid, PORTRAIT)),
            ("list, landscape", lambda: check_list(driver, args.open, sid, LANDSCAPE)),
            ("list, phone", lambda: check_phone_list(driver, args.open, sid)),
            ("live list", lambda: check_live_list(driver, args.open)),
            *[
                (f"session, {name}", functools.partial(check_session, driver, args.open, sid, *case, **picture))
                for name, *case in session_cases
            ],
            ("large RAE table", lambda: check_large_rae(driver, args.open)),
            ("search in a 200-argument session", lambda: check_find(driver, args.open)),
            ("tie and history", lambda: check_tie_and_history(driver, args.open)),
            ("erasure", lambda: check_erasure(driver, args.open)),
            ("API keys", lambda: check_keys(driver, args.keyed, args.key, args.robot_key)),
            ("Swagger UI with keys", lambda: check_swagger(driver, args.keyed, args.key)),
            ("reconnect", lambda: check_reconnect(driver, args.bin)),
        ]
        for name, step in steps:
            t0 = time.monotonic()
            step()
            timings.append((name, time.monotonic() - t0))
            print(f"browser: ok   {name} ({timings[-1][1]:.1f} s)", flush=True)
    finally:
        driver.quit()
    print(f"browser: {len(timings)} passed, 0 failed")


# --- screenshots ---------------------------------------------------------------------------------


def screenshot(driver, path, full):
    if full:
        h = js(driver, "return Math.ceil(document.documentElement.scrollHeight)")
        w = js(driver, "return document.documentElement.clientWidth")
        shot = driver.execute_cdp_cmd(
            "Page.captureScreenshot",
            {
                "format": "png",
                "captureBeyondViewport": True,
                "clip": {"x": 0, "y": 0, "width": w, "height": h, "scale": 1},
            },
        )
        data = base64.b64decode(shot["data"])
    else:
        data = driver.get_screenshot_as_png()
    with open(path, "wb") as f:
        f.write(data)
    print(f"browser: wrote {path} ({len(data) // 1024} KiB)")


def settle(driver):
    """Waits until the live change has been rendered and announced, then for the picture."""
    time.sleep(0.5)
    wait_for(
        driver,
        "the page to settle",
        lambda d: js(
            d, "return !document.querySelector('#picture p') || !!document.getElementById('picture-unavailable')"
        ),
    )


def run_screenshots(args):
    base = args.open
    os.makedirs(args.screenshots, exist_ok=True)
    _, fw = call(base, "GET", "/v1/frameworks/frailty-repeat")
    every_argument = [a["id"] for a in fw["arguments"]]
    # The paper's Example 1 (Sec. 5.3): CG4, CG5 and CR3, the caregiver for repeating; then the
    # robot observes the lost balance (T3), which brings in the risk of falling (T1).
    ex1 = create_session(
        base, labels={"example": "1", "room": "3B"}, active=["CG4", "CG5", "CR3"], preferences=CAREGIVER_REPEATS
    )
    patch(base, ex1["id"], {"activate": ["T3"], "actor": "robot-1"})
    # Example 2: CG1 (0.9) against CR2 (0.7), the caregiver against repeating; then CG1 drops to 0.6.
    ex2 = create_session(
        base,
        labels={"example": "2", "room": "4A"},
        active=["CG1", "CR2"],
        base_scores={"CG1": 0.9, "CR2": 0.7},
        preferences=CAREGIVER_DOES_NOT,
    )
    patch(base, ex2["id"], {"base_scores": {"CG1": 0.6}, "actor": "caregiver-app"})
    # Scenario 2 (Table 3): the caregiver for repeating, the care recipient against; every argument
    # active, every base score 0.5.
    sc2 = create_session(
        base, labels={"scenario": "2", "room": "5C"}, active=every_argument, preferences=CAREGIVER_REPEATS
    )
    driver = browser()
    try:
        viewport(driver, LANDSCAPE)
        driver.get(base + "/ui/")
        wait_for(driver, "the list", lambda d: len(d.find_elements(By.CSS_SELECTOR, "#rows tr")) >= 3)
        screenshot(driver, os.path.join(args.screenshots, "list-landscape.png"), full=False)
        for name, size in [("list-portrait", PORTRAIT), ("list-phone", PHONE)]:
            viewport(driver, size)
            driver.get(base + "/ui/")
            wait_for(driver, "the list", lambda d: len(d.find_elements(By.CSS_SELECTOR, "#rows tr")) >= 3)
            screenshot(driver, os.path.join(args.screenshots, f"{name}.png"), full=False)
        for name, s in [("example-1", ex1), ("example-2", ex2), ("scenario-2", sc2)]:
            open_session(driver, base, s["id"], PORTRAIT)
            settle(driver)
            screenshot(driver, os.path.join(args.screenshots, f"{name}-portrait.png"), full=True)
        open_session(driver, base, ex1["id"], LANDSCAPE)
        settle(driver)
        screenshot(driver, os.path.join(args.screenshots, "example-1-landscape.png"), full=False)
    finally:
        driver.quit()


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--open", required=True, help="base URL of a server without API keys")
    p.add_argument("--keyed", help="base URL of a server with --api-keys")
    p.add_argument("--key", help="a clinician (or admin) key of the keyed server")
    p.add_argument("--robot-key", help="a robot key of the keyed server")
    p.add_argument("--bin", help="the mupqbaf binary (the reconnect test starts and stops its own server)")
    p.add_argument("--expect-picture", action="store_true", help="the picture must be an inline SVG")
    p.add_argument("--screenshots", metavar="DIR", help="write screenshots instead of testing")
    p.add_argument("--axe", metavar="FILE", help="axe-core's axe.min.js: audit the pages with it")
    args = p.parse_args()
    if args.axe:
        global AXE
        with open(args.axe, encoding="utf-8") as f:
            AXE = f.read()
    try:
        if args.screenshots:
            run_screenshots(args)
        else:
            if not (args.keyed and args.key and args.bin):
                p.error("the test needs --keyed, --key and --bin")
            run_tests(args)
    except Failure as e:
        print(f"browser: FAIL {e}", file=sys.stderr)
        print(f"browser: {len(PASSED)} passed, 1 failed")
        sys.exit(1)


if __name__ == "__main__":
    main()
