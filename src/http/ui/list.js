// The session list (GET /ui/): the page's query string is the list endpoint's (label, status,
// selected, framework, order, cursor), so a filtered page can be bookmarked and shared; and
// `label_order` (label keys, comma-separated) says which labels name a row first. The rows shown
// follow the ward stream (GET /v1/stream): a change updates its row in place, a new session is
// announced, an erased one is marked.

const FILTERS = ["status", "selected", "framework", "order"];
const PAGE_SIZE = 50;
const query = new URLSearchParams(location.search);
/** Labels that name a row first, in this order; the others follow alphabetically. */
const LABEL_ORDER = (query.get("label_order") || "room,subject,robot")
  .split(",").map((k) => k.trim()).filter(Boolean);
/** Narrow screens: the filters start collapsed so the results are on the first screen. */
const NARROW = window.matchMedia("(max-width: 48rem)");

const list = {
  labels: new Map(), // framework/option -> option label
  frameworks: new Map(), // framework id -> name
  rows: new Map(), // session id -> its <tr>
  fresh: new Map(), // session id -> labels, of sessions created since the page loaded
};

function labelRow(value) {
  const rows = document.getElementById("label-rows");
  const n = rows.children.length + 1;
  const id = "f-label-" + n;
  const input = el("input", {
    id, name: "label", type: "text", value: value || "", placeholder: "room=3B",
    autocomplete: "off", spellcheck: "false",
  });
  const remove = el("button", {
    type: "button", class: "secondary", "aria-label": "Remove label filter " + n, text: "Remove",
  });
  remove.addEventListener("click", () => {
    row.remove();
    const first = rows.querySelector("input");
    if (first) first.focus();
    else document.getElementById("add-label").focus();
  });
  const row = el("div", { class: "row" }, el("label", { for: id, class: "visually-hidden", text: "Label filter " + n }), input, remove);
  rows.append(row);
  return input;
}

function fillForm() {
  const labels = query.getAll("label");
  for (const v of labels.length ? labels : [""]) labelRow(v);
  document.getElementById("add-label").addEventListener("click", () => labelRow("").focus());
  for (const name of FILTERS) {
    const v = query.get(name);
    if (v !== null) document.getElementById("f-" + name).value = v;
  }
  const order = document.getElementById("f-label_order");
  if (query.get("label_order")) order.value = query.get("label_order");
  else order.disabled = true; // not sent: the default order
  const active = [...query.entries()].filter(([k, v]) => k !== "cursor" && k !== "label_order" && v.trim()).length;
  document.getElementById("filter-summary").textContent =
    "Filters" + (active ? " (" + active + " in use)" : "");
  document.getElementById("filter-box").open = !NARROW.matches;
  // Empty fields are left out of the URL (the API would refuse an empty label selector).
  document.getElementById("filters").addEventListener("formdata", (e) => {
    const kept = [...e.formData.entries()].filter(([, v]) => typeof v === "string" && v.trim() !== "");
    for (const k of new Set(e.formData.keys())) e.formData.delete(k);
    for (const [k, v] of kept) e.formData.append(k, v.trim());
  });
}

/** The list endpoint's query for this page: the filters, the cursor, summaries, a page size. */
function apiQuery() {
  const q = new URLSearchParams();
  for (const v of query.getAll("label")) if (v.trim()) q.append("label", v.trim());
  for (const name of FILTERS.concat(["cursor"])) {
    const v = query.get(name);
    if (v !== null && v.trim() !== "") q.set(name, v.trim());
  }
  q.set("include", "summary");
  q.set("limit", String(PAGE_SIZE));
  return q;
}

function optionLabels(frameworks) {
  const labels = new Map();
  for (const f of frameworks) {
    for (const o of f.options || []) labels.set(f.id + "/" + o.id, o.label || o.id);
  }
  return labels;
}

/** Label entries, those of LABEL_ORDER first in its order, then the others alphabetically. */
function orderedLabels(labels) {
  const rank = (k) => {
    const i = LABEL_ORDER.indexOf(k);
    return i < 0 ? LABEL_ORDER.length : i;
  };
  return Object.entries(labels || {}).sort(([a], [b]) => rank(a) - rank(b) || a.localeCompare(b));
}

function rowName(labels) {
  const entries = orderedLabels(labels);
  return entries.length ? entries.map(([k, v]) => k + " " + v).join(", ") : "Unlabelled session";
}

/** The first sentence of a summary shown, the rest one tap away. */
function summaryParts(summary) {
  if (!summary) return [];
  const cut = summary.search(/\.\s+(?=[A-Z"])/);
  const first = cut < 0 ? summary : summary.slice(0, cut + 1);
  const rest = cut < 0 ? "" : summary.slice(cut + 1).trim();
  const parts = [el("br"), el("span", { class: "muted", text: first })];
  if (rest) parts.push(el("details", {}, el("summary", { text: "Why" }), el("p", { class: "muted", text: rest })));
  return parts;
}

function decisionCell(framework, d, summary) {
  const name = (id) => list.labels.get(framework + "/" + id) || id;
  return el("td", { class: "decision" }, el("strong", { class: "verdict", text: verdictWords(d, name) }),
    ...summaryParts(summary));
}

function updatedCell(iso, version) {
  return el("td", { class: "updated" }, timeEl(iso), el("br"),
    el("span", { class: "muted", text: version === 1 ? "no changes yet" : (version - 1) + " change" + (version === 2 ? "" : "s") }));
}

function row(s) {
  const tags = orderedLabels(s.labels).map(([k, v]) => el("span", { class: "tag", text: k + "=" + v }));
  const tr = el("tr", { "data-session": s.id },
    el("td", {},
      el("a", { href: "/ui/sessions/" + encodeURIComponent(s.id), text: rowName(s.labels) }),
      el("br"),
      el("span", { class: "muted", text: list.frameworks.get(s.framework) || s.framework })),
    el("td", {}, ...(tags.length ? tags : [el("span", { class: "muted", text: "none" })])),
    decisionCell(s.framework, s.decision, s.summary),
    updatedCell(s.updated_at, s.version));
  list.rows.set(s.id, tr);
  return tr;
}

/** A change of a shown session: its decision, summary and last change, in place. */
async function updateRow(e) {
  const tr = list.rows.get(e.session_id);
  if (!tr || tr.dataset.erased) return;
  if (Number(tr.dataset.version || 0) >= e.version) return;
  tr.dataset.version = String(e.version);
  tr.querySelector("td.decision").replaceWith(decisionCell(e.framework, e.decision, null));
  tr.querySelector("td.updated").replaceWith(updatedCell(e.time, e.version));
  tr.classList.add("fresh");
  const name = (id) => list.labels.get(e.framework + "/" + id) || id;
  announce(tr.querySelector("a").textContent + ": " + (e.description || "changed") + ". Decision: " + verdictWords(e.decision, name) + ".");
  // The summary sentence is the decision's explanation (the list's is of the version it read).
  try {
    const dv = await getJson("/v1/sessions/" + encodeURIComponent(e.session_id) + "/decision?explain=true");
    // A later change arrived meanwhile: its own update brings its sentence.
    if (Number(tr.dataset.version) !== e.version) return;
    const x = dv.explanation || {};
    tr.querySelector("td.decision").replaceWith(decisionCell(e.framework, dv.decision, x.summary));
  } catch (_) {
    // The decision shown is the event's; only its sentence is missing.
  }
}

function announce(text) {
  document.getElementById("announce").textContent = text;
}

/** A session created since the page loaded: announced, with a way to show it. */
function announceNew(e) {
  if (list.rows.has(e.session_id) || list.fresh.has(e.session_id)) return;
  list.fresh.set(e.session_id, rowName(e.change && e.change.labels));
  const n = list.fresh.size;
  const names = joinWords([...list.fresh.values()].slice(0, 3)) + (n > 3 ? " and " + (n - 3) + " more" : "");
  const reload = el("a", { class: "button", id: "show-new", href: location.pathname + location.search, text: "Show the new session" + (n === 1 ? "" : "s") });
  document.getElementById("news").replaceChildren(el("div", { class: "notice ok", id: "new-sessions" },
    el("p", { text: (n === 1 ? "A new session: " : n + " new sessions: ") + names + "." }), reload));
}

function markErased(e) {
  const tr = list.rows.get(e.session_id);
  if (!tr) return;
  tr.dataset.erased = "true";
  tr.classList.add("erased");
  tr.querySelector("td.decision").replaceChildren(el("strong", { text: "Erased" }), el("br"),
    el("span", { class: "muted", text: "This session was erased with its history." }));
  announce(tr.querySelector("a").textContent + " was erased.");
}

function setLive(state, text) {
  document.getElementById("live").dataset.state = state;
  document.getElementById("live-state").textContent = "Live updates: " + text;
}

/** The ward stream with the list's label and framework filters (a row whose decision leaves the
 * status or option filter still updates: it is on the page). */
function follow() {
  const q = new URLSearchParams();
  for (const v of query.getAll("label")) if (v.trim()) q.append("label", v.trim());
  if (query.get("framework")) q.set("framework", query.get("framework").trim());
  const path = "/v1/stream" + (q.toString() ? "?" + q.toString() : "");
  readStream(path, null, {
    onState(state) {
      if (state === "open") setLive("open", "on");
      else if (state === "reconnecting") setLive("reconnecting", "reconnecting…");
      else setLive("off", "off");
    },
    onEvent(ev) {
      let e;
      try {
        e = JSON.parse(ev.data);
      } catch (_) {
        return undefined;
      }
      if (ev.event === "change") {
        if (list.rows.has(e.session_id)) updateRow(e);
        else if (e.version === 1) announceNew(e);
      } else if (ev.event === "erased") {
        markErased(e);
      } else if (ev.event === "lagged") {
        return "reconnect";
      }
      return undefined;
    },
  });
}

async function load() {
  const status = document.getElementById("status");
  const problems = document.getElementById("problems");
  try {
    const frameworks = await getJson("/v1/frameworks?limit=1000");
    list.labels = optionLabels(frameworks.items || []);
    const known = document.getElementById("frameworks");
    for (const f of frameworks.items || []) {
      known.append(el("option", { value: f.id, text: f.name || f.id }));
      if (f.name) list.frameworks.set(f.id, f.name);
    }
  } catch (_) {
    // Without the frameworks, options are shown by id; the sessions' own error says the rest.
  }
  let page;
  try {
    page = await getJson("/v1/sessions?" + apiQuery().toString());
  } catch (err) {
    status.textContent = "The sessions could not be loaded.";
    problems.replaceChildren(notice("error", failure("Sessions", err)));
    return;
  }
  const rows = document.getElementById("rows");
  rows.replaceChildren(...page.items.map((s) => row(s)));
  for (const s of page.items) list.rows.get(s.id).dataset.version = String(s.version);
  const filtered = [...query.keys()].some((k) => k !== "cursor" && k !== "label_order");
  status.textContent = page.items.length === 0
    ? "No sessions" + (filtered ? " match these filters." : " yet.")
    : page.items.length + " session" + (page.items.length === 1 ? "" : "s") + " on this page" +
      (page.next ? "; more on the next page." : ".");
  document.getElementById("sessions-caption").textContent =
    "Sessions, newest first by " + (query.get("order") === "updated" ? "latest change" : "creation");
  const next = document.getElementById("next-page");
  if (page.next) {
    const q = new URLSearchParams(query);
    q.set("cursor", page.next);
    next.href = "/ui/?" + q.toString();
    next.hidden = false;
  }
  if (query.has("cursor")) {
    const q = new URLSearchParams(query);
    q.delete("cursor");
    document.getElementById("first-page").href = "/ui/" + (q.toString() ? "?" + q.toString() : "");
    document.getElementById("first-page").hidden = false;
  }
}

fillForm();
load().then(() => {
  document.body.dataset.loaded = "true";
  follow();
});
