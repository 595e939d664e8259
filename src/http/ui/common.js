"use strict";
// Shared by the viewer's pages: API calls with the key the user entered, the key form, small DOM
// helpers and a Server-Sent Events reader over fetch (EventSource cannot send Authorization).
// Data from the API is only ever put into the page as text (textContent), never as markup.

const KEY_ITEM = "mupqbaf.apiKey";

function storedKey() {
  try {
    return sessionStorage.getItem(KEY_ITEM);
  } catch (_) {
    return null;
  }
}

/** An API answer that is not a success; `problem` is its RFC 9457 document when it sent one. */
class ApiError extends Error {
  constructor(status, problem) {
    super((problem && (problem.detail || problem.title)) || "HTTP " + status);
    this.status = status;
    this.problem = problem;
  }
}

async function problemOf(res) {
  try {
    return await res.json();
  } catch (_) {
    return null;
  }
}

/** Aborted when the page goes (navigation, tab closed): an open stream holds one of the
 * browser's few connections per host, and a page kept for "back" would hold it until evicted. */
const pageGone = new AbortController();
window.addEventListener("pagehide", () => pageGone.abort());
// A page restored from the back/forward cache has no streams left: load it afresh.
window.addEventListener("pageshow", (e) => {
  if (e.persisted) location.reload();
});

/** fetch() with `Authorization: Bearer <key>` when a key is stored; 401/403 open the key form. */
async function api(path, options) {
  const opts = Object.assign({ cache: "no-store", signal: pageGone.signal }, options || {});
  const headers = new Headers(opts.headers || {});
  if (!headers.has("Accept")) headers.set("Accept", "application/json");
  const key = storedKey();
  if (key) headers.set("Authorization", "Bearer " + key);
  opts.headers = headers;
  const res = await fetch(path, opts);
  if (res.status === 401 || res.status === 403) {
    const problem = await problemOf(res);
    askForKey(res.status, problem);
    throw new ApiError(res.status, problem);
  }
  return res;
}

/** GET a JSON document; throws ApiError on any non-2xx answer. */
async function getJson(path) {
  const res = await api(path);
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.json();
}

/** Shows the key form with a message saying why it is there. */
function askForKey(status, problem) {
  const panel = document.getElementById("key-panel");
  const message = document.getElementById("key-message");
  if (!panel || !message) return;
  if (status === 403) {
    // The server's detail names the API route refused; a person needs to know what to do.
    message.textContent =
      "Your API key may not read all of this page (a robot's key reads decisions, not the timeline). " +
      "Enter a key with the clinician role or above to see everything.";
  } else if (storedKey()) {
    message.textContent = "The server did not accept your API key. Enter another key.";
  } else {
    message.textContent = "This server requires an API key. Enter yours to see the sessions.";
  }
  if (panel.hidden) {
    panel.hidden = false;
    const input = document.getElementById("key-input");
    if (input) input.focus();
  }
}

function setUpKeyForm() {
  const form = document.getElementById("key-form");
  const forget = document.getElementById("forget-key");
  if (form) {
    form.addEventListener("submit", (e) => {
      e.preventDefault();
      const value = document.getElementById("key-input").value.trim();
      if (!value) return;
      try {
        sessionStorage.setItem(KEY_ITEM, value);
      } catch (_) {
        /* storage off: the key lasts for this page only */
      }
      location.reload();
    });
  }
  if (forget) {
    forget.hidden = !storedKey();
    forget.addEventListener("click", () => {
      try {
        sessionStorage.removeItem(KEY_ITEM);
      } catch (_) {
        /* nothing stored */
      }
      location.reload();
    });
  }
}

/** An element with attributes and children (strings become text nodes). */
function el(tag, attrs, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "text") node.textContent = v;
    else if (k === "class") node.className = v;
    else node.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children) {
    if (c === null || c === undefined) continue;
    node.append(typeof c === "string" ? document.createTextNode(c) : c);
  }
  return node;
}

/** A short message in a box: kind is "error", "warn" or "ok". */
function notice(kind, text) {
  return el("div", { class: "notice " + kind }, el("p", { text }));
}

/** Why a request failed, in words for the page. */
function failure(what, err) {
  if (err instanceof ApiError) {
    if (err.status === 401) return what + ": an API key is needed (see the form above).";
    // Not the server's detail: it names API routes and roles, which mean nothing to a clinician.
    if (err.status === 403) return what + ": your API key may not read this. A key with the clinician role can.";
    if (err.status === 404) return what + ": not found (it may have been erased).";
    return what + ": the server answered " + err.status + " (" + err.message + ").";
  }
  return what + ": the server could not be reached (" + (err && err.message ? err.message : err) + ").";
}

const timeFormat = new Intl.DateTimeFormat(undefined, { dateStyle: "medium", timeStyle: "medium" });

/** A <time> element for an RFC 3339 instant, shown in the reader's time zone. */
function timeEl(iso) {
  const d = new Date(iso);
  return el("time", { datetime: iso, text: isNaN(d) ? iso : timeFormat.format(d) });
}

/** A number for people: three decimals; exact zero stays "0" (the paper's convention). */
function num(x, signed) {
  if (typeof x !== "number") return "–";
  if (x === 0) return "0";
  const s = x.toFixed(3);
  return signed && x > 0 ? "+" + s : s;
}

/** "A", "A and B", "A, B and C" (as the server's sentences join lists). */
function joinWords(items) {
  if (items.length <= 1) return items.join("");
  return items.slice(0, -1).join(", ") + " and " + items[items.length - 1];
}

/** A decision's verdict in words, options by `name`: the choice, or the tie and what happens. */
function verdictWords(d, name) {
  const tied = joinWords((d.tied || []).map(name));
  if (d.selected && d.status === "tie") {
    return name(d.selected) + " (a tie between " + tied + ", settled by the tie policy)";
  }
  if (d.selected) return name(d.selected);
  return "A tie between " + tied + ": the robot asks the users for more arguments";
}

function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

/**
 * Reads an SSE stream with fetch() and a ReadableStream parser (the WHATWG event-stream format),
 * reconnecting with `Last-Event-ID` and exponential backoff (1 s doubling to 30 s) until
 * `handlers.onEvent` returns "stop" or the answer is a 404 or a key refusal.
 * handlers: onEvent({event, data, id}) -> "stop" | "reconnect" | undefined; onState(state, detail).
 */
async function readStream(path, lastEventId, handlers) {
  let last = lastEventId;
  let backoff = 1000;
  for (;;) {
    let verdict;
    try {
      const headers = { Accept: "text/event-stream" };
      if (last !== null && last !== undefined) headers["Last-Event-ID"] = String(last);
      const res = await api(path, { headers });
      if (res.status === 404) {
        handlers.onState("gone");
        return;
      }
      if (!res.ok || !res.body) throw new ApiError(res.status, await problemOf(res));
      handlers.onState("open");
      backoff = 1000;
      verdict = await parseEvents(res.body, (event) => {
        if (event.id !== null) last = event.id;
        return handlers.onEvent(event);
      });
    } catch (err) {
      if (pageGone.signal.aborted) return;
      if (err instanceof ApiError && (err.status === 401 || err.status === 403)) {
        handlers.onState("refused", err);
        return;
      }
      handlers.onState("reconnecting", err);
    }
    if (verdict === "stop") return;
    if (verdict !== "reconnect") {
      handlers.onState("reconnecting");
      await sleep(backoff);
      backoff = Math.min(backoff * 2, 30000);
    }
  }
}

/** Parses event-stream bytes into events; resolves with the first non-empty verdict or at the end. */
async function parseEvents(body, dispatch) {
  const reader = body.pipeThrough(new TextDecoderStream()).getReader();
  let buffer = "";
  let data = [];
  let type = "";
  let id = null;
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return undefined;
    buffer += value;
    for (;;) {
      const m = /\r\n|\r|\n/.exec(buffer);
      // A lone CR at the end may be the first half of CRLF: wait for the next chunk.
      if (!m || (m[0] === "\r" && m.index === buffer.length - 1)) break;
      const line = buffer.slice(0, m.index);
      buffer = buffer.slice(m.index + m[0].length);
      if (line === "") {
        if (data.length > 0) {
          const verdict = dispatch({ event: type || "message", data: data.join("\n"), id });
          if (verdict) {
            reader.cancel().catch(() => {});
            return verdict;
          }
        }
        data = [];
        type = "";
        id = null;
        continue;
      }
      if (line.startsWith(":")) continue; // a heartbeat comment
      const colon = line.indexOf(":");
      const field = colon < 0 ? line : line.slice(0, colon);
      let val = colon < 0 ? "" : line.slice(colon + 1);
      if (val.startsWith(" ")) val = val.slice(1);
      if (field === "data") data.push(val);
      else if (field === "event") type = val;
      else if (field === "id" && !val.includes("\0")) id = val;
    }
  }
}

setUpKeyForm();
