// One session (GET /ui/sessions/{id}): the decision and its summary, the picture, the RAE table,
// the counterfactuals, the users' preferences and the timeline; live through the session's stream.

const sessionId = decodeURIComponent(location.pathname.split("/").filter(Boolean).pop() || "");
const base = "/v1/sessions/" + encodeURIComponent(sessionId);
const TIMELINE_PAGE = 20;
const RAE_ROWS = 25;
const SIGNS = { "+": "for", "-": "against", "0": "neutral" };
// From this many arguments on, the picture gets a search box (a 200-argument session is too
// large to find an argument in by eye).
const FIND_FROM = 40;

const view = {
  names: new Map(), // argument, option and user id -> label
  options: [], // option ids in framework order
  users: [], // user ids in framework order
  shown: new Set(), // versions in the timeline
  olderCursor: null,
  zoom: null,
  erased: false,
  allRelations: false,
  all: false, // draw every argument (graph.svg?all=true) rather than the focused picture
  arguments: [], // argument ids in framework order, then those the session added
};

function name(id) {
  return view.names.get(id) || id;
}


/** What the robot does on a tie, in words. */
function tiePolicyWords(p) {
  if (p === "report" || !p) return "On a tie the robot asks the users for more arguments";
  if (p === "first") return "On a tie the robot takes the first option";
  if (typeof p === "object" && p.prefer) return "On a tie the robot takes " + name(p.prefer);
  return "On a tie the robot follows its tie policy";
}

/** The conflict cases (SPEC §4) in words: how the users' preferences relate. */
const CASE_WORDS = {
  "C.1": "one user wants an option another is against",
  "C.2": "the users want different options",
  "C.3": "the users reject different options",
  "NC.1": "the users agree",
  "NC.2": "the options some users want, no one wants another option instead",
  "NC.3": "no user wants any option",
  unclassified: "the users' preferences are mixed",
};

/** Why the robot weighed the options it did, in a sentence. */
function caseWords(d) {
  const cases = (d.cases && d.cases.length ? d.cases : [d.case]).filter((c) => c in CASE_WORDS);
  const over = joinWords((d.candidates || []).map(name));
  if (cases.length === 0) return "The robot weighed " + over + ".";
  const conflict = cases.some((c) => c.startsWith("C.") || c === "unclassified");
  const how = joinWords(cases.map((c) => CASE_WORDS[c]));
  const first = how.charAt(0).toUpperCase() + how.slice(1);
  return conflict
    ? "The users disagree: " + how + ". So the robot weighed every option: " + over + "."
    : first + ", so the robot chose among " + over + ".";
}

/** A warning as a sentence with labels (the server's message names ids). */
function warningWords(w) {
  if (w.kind !== "inconsistent_user" || !w.user || !w.option) return w.message || w.kind;
  const who = name(w.user);
  const option = name(w.option);
  if (w.preference === "+") return who + " wants " + option + ", but none of their active arguments speaks for it.";
  if (w.preference === "-") return who + " is against " + option + ", but none of their active arguments speaks against it.";
  const only = /only (pro|con) it$/.exec(w.message || "");
  const side = only && only[1] === "con" ? "against" : "for";
  return who + " has no preference about " + option + ", but their active arguments speak only " + side + " it.";
}

function learnNames(framework) {
  for (const a of (framework.options || []).concat(framework.arguments || [])) {
    if (a.label) view.names.set(a.id, a.label);
  }
  for (const u of framework.users || []) if (u.label) view.names.set(u.id, u.label);
  view.arguments = (framework.arguments || []).map((a) => a.id);
  view.options = (framework.options || []).map((o) => o.id);
  view.users = (framework.users || []).map((u) => u.id);
  view.frameworkName = framework.name || "";
}

function renderSession(s) {
  for (const a of s.added_arguments || []) {
    if (a.label) view.names.set(a.id, a.label);
    if (!view.arguments.includes(a.id)) view.arguments.push(a.id);
  }
  renderFindList();
  const labels = Object.entries(s.labels || {});
  const title = labels.length ? labels.map(([k, v]) => k + " " + v).join(", ") : "Unlabelled session";
  document.getElementById("title").textContent = title;
  document.title = title + " · mupqbaf";
  const changes = s.version - 1;
  document.getElementById("subtitle").replaceChildren(
    (view.frameworkName || "A decision").replace(/[.?!]?$/, (p) => p || ".") + " Started ", timeEl(s.created_at),
    changes === 0 ? "; not changed since." : "; " + changes + (changes === 1 ? " change" : " changes") + " since, the last ",
    ...(changes === 0 ? [] : [timeEl(s.updated_at), "."]),
    " " + tiePolicyWords(s.tie_policy) + ".",
    // A session decides on the framework revision it runs on until it is migrated.
    " Framework revision " + (s.framework_revision || 1) + ".");
  document.body.dataset.version = String(s.version);
  document.body.dataset.revision = String(s.framework_revision || 1);
  renderUsers(s);
}

function renderUsers(s) {
  const prefs = s.preferences || {};
  const users = view.users.length ? view.users : Object.keys(prefs);
  const options = view.options.length ? view.options : Object.keys(s.decision.strengths || {});
  if (users.length === 0) {
    document.getElementById("users").replaceChildren(el("p", { class: "muted", text: "This framework declares no users." }));
    return;
  }
  const head = el("tr", {}, el("th", { scope: "col", text: "User" }),
    ...options.map((o) => el("th", { scope: "col", text: name(o) })));
  const rows = users.map((u) => el("tr", {}, el("th", { scope: "row", text: name(u) }),
    ...options.map((o) => {
      const sign = (prefs[u] || {})[o] || "0";
      const mark = { "+": "+ ", "-": "\u2212 ", "0": "" }[sign] || "";
      return el("td", { class: sign === "+" ? "pro" : sign === "-" ? "con" : "" }, mark + (SIGNS[sign] || sign));
    })));
  document.getElementById("users").replaceChildren(el("div", { class: "table-wrap" },
    el("table", {}, el("caption", { text: "Each user's preference for each option" }),
      el("thead", {}, head), el("tbody", {}, ...rows))));
}

function verdictText(d) {
  return verdictWords(d, name);
}

function renderDecision(dv) {
  const d = dv.decision;
  const x = dv.explanation || {};
  const box = document.getElementById("decision");
  const options = view.options.length ? view.options : Object.keys(d.strengths);
  const strengths = el("ul", { class: "strengths", "aria-label": "Option strengths" },
    ...options.filter((o) => o in d.strengths).map((o) => {
      const bar = el("span");
      bar.style.width = Math.max(0, Math.min(1, d.strengths[o])) * 100 + "%";
      return el("li", { class: o === d.selected ? "selected" : "" },
        el("span", { text: name(o) }), el("span", { class: "bar", "aria-hidden": "true" }, bar),
        el("span", { class: "num", text: num(d.strengths[o]) }));
    }));
  const warnings = (d.warnings || []).map((w) => notice("warn", warningWords(w)));
  // The because/despite summary first; the long one (strengths and relations) on a tap.
  const lead = x.for_and_despite || x.summary || "";
  const full = x.for_and_despite && x.summary
    ? [el("details", { id: "summary-more" }, el("summary", { text: "The full explanation" }),
      el("p", { id: "summary-full", text: x.summary }))]
    : [];
  box.replaceChildren(
    el("p", { class: "verdict", id: "verdict" }, d.selected ? "Selected: " : "", verdictText(d)),
    el("p", { class: "summary", id: "summary", text: lead }),
    ...full,
    strengths,
    el("p", { class: "muted", id: "case", text: caseWords(d) }),
    ...warnings);
  box.dataset.decisionId = d.decision_id || "";
  renderRae(x);
  renderCounterfactuals(x);
}

function relationText(r) {
  return name(r.from) + (r.type === "attack" ? " speaks against " : " speaks for ") + name(r.to);
}

function renderRae(x) {
  const target = document.getElementById("rae");
  const relations = (x.relations || []).slice();
  if (relations.length === 0) {
    target.replaceChildren(el("p", { class: "muted", text: "No active relations: nothing moved the options' strengths." }));
    return;
  }
  const topics = view.options.filter((o) => o in relations[0].contributions);
  for (const t of Object.keys(relations[0].contributions)) if (!topics.includes(t)) topics.push(t);
  const influence = (r) => Math.max(...topics.map((t) => Math.abs(r.contributions[t] || 0)));
  // Largest |influence| first; a stable sort keeps the framework's order among equals.
  relations.sort((a, b) => influence(b) - influence(a));
  const sampled = x.method === "sampled";
  const head = el("tr", {}, el("th", { scope: "col", text: "Relation" }),
    ...topics.map((t) => el("th", { scope: "col", class: "num", text: "On " + name(t) })));
  const rows = relations.map((r) => el("tr", {},
    el("th", { scope: "row" }, relationText(r)),
    ...topics.map((t) => {
      const c = r.contributions[t] || 0;
      const se = sampled && r.std_error ? r.std_error[t] : undefined;
      return el("td", { class: "num " + (c > 0 ? "pro" : c < 0 ? "con" : "muted") },
        num(c, true) + (se ? " ± " + num(se) : ""));
    })));
  const how = sampled
    ? "Sampled Shapley values (" + x.samples + " permutations" + (x.seed !== undefined ? ", seed " + x.seed : "") + ")"
    : "Exact Shapley values";
  // Large frameworks: the most influential first, the rest one tap away.
  const hidden = rows.length > RAE_ROWS && !view.allRelations;
  rows.forEach((row, i) => { row.hidden = hidden && i >= RAE_ROWS; });
  const more = rows.length > RAE_ROWS
    ? el("button", { type: "button", class: "secondary", id: "rae-more", "aria-controls": "rae-table",
      text: hidden ? "Show all " + rows.length + " relations" : "Show the " + RAE_ROWS + " most influential" })
    : null;
  if (more) {
    more.addEventListener("click", () => {
      view.allRelations = !view.allRelations;
      renderRae(x);
      document.getElementById("rae-more").focus();
    });
  }
  target.replaceChildren(el("div", { class: "table-wrap" },
    el("table", { id: "rae-table" },
      el("caption", { text: how + "; positive values raise the option's strength, negative ones lower it. 0 means no path to the option." +
        (hidden ? " The " + RAE_ROWS + " most influential of " + rows.length + " relations." : "") }),
      el("thead", {}, head), el("tbody", {}, ...rows))),
    // replaceChildren would write a null as the text "null".
    ...(more ? [el("div", { class: "pager" }, more)] : []));
}

function renderCounterfactuals(x) {
  const target = document.getElementById("counterfactuals");
  const list = x.counterfactuals || [];
  if (list.length === 0) {
    target.replaceChildren(el("p", { text: "No single change of one argument's base score or activation flips this decision." }));
    return;
  }
  // The server's sentence names who raised the argument; the fallback is for older servers.
  target.replaceChildren(el("ul", { class: "plain", id: "counterfactual-list" }, ...list.map((c) => el("li", {},
    c.sentence || (c.kind === "base_score"
      ? "If " + name(c.argument) + " weighed " + num(c.to) + " instead of " + num(c.from) +
        ", the robot would choose " + name(c.selected) + "."
      : "Without " + name(c.argument) + ", the robot would choose " + name(c.selected) + ".")))));
}

function timelineItem(e, fresh) {
  const who = e.actor ? " by " + e.actor + (e.on_behalf_of ? " for " + e.on_behalf_of : "") : "";
  const d = e.decision;
  const item = el("li", { class: fresh ? "fresh" : "", "data-version": e.version },
    el("div", { class: "when" }, "Version " + e.version + " · ", timeEl(e.time), who),
    el("p", { class: e.kind === "migrated" ? "what migrated" : "what", text: e.description || e.kind }),
    el("div", { class: "muted", text: "Decision: " + verdictText(d) + (d.selected && d.strengths ? " (" + num(d.strengths[d.selected]) + ")" : "") }));
  // A change of decision links its change explanation: fetched on a tap, shown as its sentence.
  if (e.explanation) {
    const why = el("button", { type: "button", class: "secondary why", text: "Why did the decision change?" });
    const answer = el("p", { class: "why-text", "aria-live": "polite" });
    why.addEventListener("click", async () => {
      why.disabled = true;
      try {
        const x = await getJson(e.explanation);
        answer.textContent = x.sentence;
        why.remove();
      } catch (err) {
        answer.textContent = failure("The explanation", err);
        why.disabled = false;
      }
    });
    item.append(why, answer);
  }
  return item;
}

/** Adds events to the timeline, newest first, each version once. */
function addEvents(events, fresh) {
  const list = document.getElementById("timeline");
  for (const e of events) {
    if (view.shown.has(e.version)) continue;
    view.shown.add(e.version);
    const item = timelineItem(e, fresh);
    const later = [...list.children].find((li) => Number(li.dataset.version) < e.version);
    list.insertBefore(item, later || null);
  }
}

async function loadEvents() {
  const q = new URLSearchParams({ order: "desc", limit: String(TIMELINE_PAGE) });
  if (view.olderCursor) q.set("cursor", view.olderCursor);
  const problems = document.getElementById("timeline-problems");
  try {
    const page = await getJson(base + "/events?" + q.toString());
    addEvents(page.items, false);
    view.olderCursor = page.next;
    document.getElementById("older").hidden = !page.next;
    problems.replaceChildren();
  } catch (err) {
    problems.replaceChildren(notice("error", failure("The timeline", err)));
  }
}

/** The picture (graph.svg), inlined so its title and description reach assistive technology. */
async function loadPicture() {
  const box = document.getElementById("picture");
  let res;
  try {
    res = await api(base + "/graph.svg" + (view.all ? "?all=true" : ""), { headers: { Accept: "image/svg+xml" } });
  } catch (err) {
    box.replaceChildren(el("p", { class: "unavailable", text: failure("Picture unavailable", err) }));
    return;
  }
  if (!res.ok) {
    const why = res.status === 404
      ? "Picture unavailable: this server does not draw this session's framework (404)."
      : "Picture unavailable: the server answered " + res.status + ".";
    box.replaceChildren(el("p", { class: "unavailable", id: "picture-unavailable", text: why }));
    return;
  }
  const doc = new DOMParser().parseFromString(await res.text(), "image/svg+xml");
  const svg = doc.documentElement;
  if (!svg || svg.localName !== "svg" || doc.querySelector("parsererror")) {
    box.replaceChildren(el("p", { class: "unavailable", text: "Picture unavailable: the server's picture could not be read." }));
    return;
  }
  // Defence in depth (the policy already blocks inline scripts): no scripts or handlers.
  for (const s of svg.querySelectorAll("script, foreignObject")) s.remove();
  for (const node of [svg, ...svg.querySelectorAll("*")]) {
    for (const a of [...node.attributes]) if (/^on/i.test(a.name)) node.removeAttribute(a.name);
  }
  if (!svg.getAttribute("role")) svg.setAttribute("role", "img");
  if (!svg.querySelector("title") && !svg.getAttribute("aria-label")) {
    svg.setAttribute("aria-label", "The session's framework: its arguments and relations");
  }
  const node = document.importNode(svg, true);
  box.replaceChildren(node);
  // A focused picture says what it leaves out (its note): then everything can be drawn on request.
  const drawAll = document.getElementById("draw-all");
  drawAll.hidden = !view.all && !node.querySelector("text.note");
  drawAll.textContent = view.all ? "Draw the focused picture" : "Draw everything";
  applyZoom();
}

/** The search box's suggestions: every argument by label (the id when it has none). */
function renderFindList() {
  const form = document.getElementById("find");
  form.hidden = view.arguments.length < FIND_FROM;
  if (form.hidden) return;
  const list = document.getElementById("find-list");
  if (list.childElementCount === view.arguments.length) return;
  list.replaceChildren(...view.arguments.map((id) => el("option", { value: name(id) })));
}

/** The argument the words name: a label or id equal to them, else the first that contains them. */
function findArgument(words) {
  const q = words.trim().toLowerCase();
  if (!q) return null;
  const exact = view.arguments.find((id) => id.toLowerCase() === q || name(id).toLowerCase() === q);
  return exact || view.arguments.find((id) => name(id).toLowerCase().includes(q) || id.toLowerCase().includes(q)) || null;
}

/** Shows argument `id` in the picture: at least actual size, scrolled to it, outlined. */
function showArgument(id) {
  const box = document.getElementById("picture");
  const result = document.getElementById("find-result");
  for (const g of box.querySelectorAll("g.found")) g.classList.remove("found");
  const node = box.querySelector('g[data-id="' + CSS.escape(id) + '"]');
  if (!node) {
    result.replaceChildren("\u201c" + name(id) + "\u201d is not in this picture (it is inactive or has no path to an option). ");
    if (!view.all) {
      const more = el("button", { type: "button", class: "secondary", text: "Draw everything" });
      more.addEventListener("click", async () => {
        view.all = true;
        await loadPicture();
        showArgument(id);
      });
      result.append(more);
    }
    return;
  }
  node.classList.add("found");
  const svg = box.querySelector("svg");
  if (view.zoom === null || view.zoom < 1) {
    view.zoom = Math.max(1, fitScale(svg));
    applyZoom();
  }
  const b = node.getBoundingClientRect();
  const r = box.getBoundingClientRect();
  box.scrollLeft += b.left + b.width / 2 - (r.left + r.width / 2);
  box.scrollTop += b.top + b.height / 2 - (r.top + r.height / 2);
  result.textContent = "Shown in the picture: \u201c" + name(id) + "\u201d.";
}

function setUpFind() {
  document.getElementById("find").addEventListener("submit", (e) => {
    e.preventDefault();
    const words = document.getElementById("find-input").value;
    const id = findArgument(words);
    if (id) showArgument(id);
    else document.getElementById("find-result").textContent = "No argument is called \u201c" + words.trim() + "\u201d.";
  });
  document.getElementById("draw-all").addEventListener("click", () => {
    view.all = !view.all;
    loadPicture();
  });
}

function naturalWidth(svg) {
  const vb = svg.viewBox && svg.viewBox.baseVal;
  if (vb && vb.width) return vb.width;
  return parseFloat(svg.getAttribute("width")) || 800;
}

/** The scale at which the picture fits its box (never above its natural size). */
function fitScale(svg) {
  const box = document.getElementById("picture");
  return Math.min(1, (box.clientWidth - 2) / naturalWidth(svg));
}

/** `view.zoom` is null (fit the box) or a scale of the picture's natural size. */
function applyZoom() {
  const box = document.getElementById("picture");
  const svg = box.querySelector("svg");
  if (!svg) return;
  const fit = view.zoom === null || view.zoom <= fitScale(svg);
  box.classList.toggle("zoomed", !fit);
  svg.style.width = fit ? "" : Math.round(naturalWidth(svg) * view.zoom) + "px";
  const percent = Math.round((fit ? fitScale(svg) : view.zoom) * 100);
  document.getElementById("zoom-level").textContent = fit ? "Fitted (" + percent + " %)" : percent + " %";
}

function setUpZoom() {
  const current = () => {
    const svg = document.querySelector("#picture svg");
    return svg ? (view.zoom === null ? fitScale(svg) : view.zoom) : 1;
  };
  const set = (scale) => () => {
    const box = document.getElementById("picture");
    const svg = box.querySelector("svg");
    if (!svg) return;
    // Keep the point at the box's centre where it is (from the fitted view: the middle).
    const cx = (box.scrollLeft + box.clientWidth / 2) / box.scrollWidth;
    const cy = (box.scrollTop + box.clientHeight / 2) / box.scrollHeight;
    const z = scale(current());
    view.zoom = z === null || z <= fitScale(svg) ? null : Math.min(3, z);
    applyZoom();
    box.scrollLeft = cx * box.scrollWidth - box.clientWidth / 2;
    box.scrollTop = cy * box.scrollHeight - box.clientHeight / 2;
  };
  document.getElementById("zoom-in").addEventListener("click", set((z) => z * 1.5));
  document.getElementById("zoom-out").addEventListener("click", set((z) => z / 1.5));
  document.getElementById("zoom-fit").addEventListener("click", set(() => null));
  document.getElementById("zoom-actual").addEventListener("click", set(() => 1));
  window.addEventListener("resize", applyZoom);
  document.getElementById("older").addEventListener("click", loadEvents);
}

/** What the decision panel asks for, most first: a session too large to explain so within the
 * server's deadline is refused at once (422 naming request_timeout), and is then asked for less. */
const DECISION_ASKS = [
  "explain=true&counterfactuals=true&next=true&robustness=true",
  "explain=true&next=true",
  "next=true",
];

function tooCostly(err) {
  return err instanceof ApiError && err.status === 422 &&
    !!err.problem && !!err.problem.limit && err.problem.limit.name === "request_timeout";
}

async function loadDecision() {
  let dv = null;
  for (const [i, ask] of DECISION_ASKS.entries()) {
    try {
      dv = await getJson(base + "/decision?" + ask);
      break;
    } catch (err) {
      if (!tooCostly(err) || i === DECISION_ASKS.length - 1) throw err;
    }
  }
  renderDecision(dv);
  document.getElementById("decision").append(...unknownWords(dv), ...marginWords(dv));
}

/** The decision's margin in words (issue 25): how much the reasons' weights may change before
 * the decision does. */
function marginWords(dv) {
  if (!dv.margin || !dv.margin.sentence) return [];
  return [el("p", { class: "muted", id: "margin", text: dv.margin.sentence })];
}

/** The unknown observations in words (issue 25): whether the decision is settled whatever they
 * turn out to be, the other outcomes they allow, and what to check first. Nothing for a session
 * without unknowns (its one completion). */
function unknownWords(dv) {
  const outcomes = dv.outcomes || [];
  const total = outcomes.reduce((n, o) => n + o.completions, 0);
  if (total <= 1) return [];
  const what = (o) => o.selected ? name(o.selected) : "a tie of " + o.tied.map(name).join(" and ");
  const lines = [dv.determined
    ? "Settled: the decision is the same whatever the observations not yet known turn out to be."
    : "Not settled by what is known: it would be " +
      outcomes.map((o) => what(o) + " in " + o.completions + " of " + total + " cases").join(", ") + "."];
  if (dv.next && dv.next.length) lines.push("Check first: " + dv.next[0].sentence);
  return lines.map((t) => el("p", { class: "muted", id: "unknowns-" + lines.indexOf(t), text: t }));
}

let refreshing = null;
let refreshAgain = false;

/** Re-reads the session, decision and picture; changes arriving meanwhile cause one more pass. */
function refresh() {
  if (refreshing) {
    refreshAgain = true;
    return refreshing;
  }
  refreshing = (async () => {
    do {
      refreshAgain = false;
      const problems = document.getElementById("problems");
      try {
        const [s] = await Promise.all([getJson(base), loadDecision(), loadPicture()]);
        renderSession(s);
        problems.replaceChildren();
      } catch (err) {
        if (!view.erased) problems.replaceChildren(notice("error", failure("Refreshing the session", err)));
      }
    } while (refreshAgain);
    refreshing = null;
  })();
  return refreshing;
}

function setLive(state, text) {
  document.getElementById("live").dataset.state = state;
  document.getElementById("live-state").textContent = "Live updates: " + text;
}

function announce(text) {
  document.getElementById("announce").textContent = text;
}

function follow(version) {
  readStream(base + "/stream", version, {
    onState(state, err) {
      if (state === "open") setLive("open", "on");
      else if (state === "reconnecting") setLive("reconnecting", "reconnecting…");
      else if (state === "gone") setLive("off", "off (the session is gone)");
      // Not the server's detail: it quotes the API route refused.
      else if (state === "refused") {
        setLive("off", err && err.status === 403 ? "off (your API key may not follow this session live)" : "off (an API key is needed)");
      }
    },
    onEvent(ev) {
      if (ev.event === "change") {
        let e;
        try {
          e = JSON.parse(ev.data);
        } catch (_) {
          return undefined;
        }
        addEvents([e], true);
        announce("Version " + e.version + ": " + (e.description || e.kind) + ". Decision: " + verdictText(e.decision) + ".");
        refresh();
      } else if (ev.event === "deleted") {
        view.erased = true;
        setLive("off", "off (the session was erased)");
        announce("This session was erased.");
        document.getElementById("problems").replaceChildren(notice("warn", "This session was erased; what is shown is its last state."));
        return "stop";
      } else if (ev.event === "lagged") {
        return "reconnect";
      }
      return undefined;
    },
  });
}

async function start() {
  setUpZoom();
  setUpFind();
  const problems = document.getElementById("problems");
  let s;
  try {
    s = await getJson(base);
  } catch (err) {
    const text = err instanceof ApiError && err.status === 404
      ? "This session does not exist (it may have been erased)."
      : failure("The session", err);
    problems.replaceChildren(notice("error", text));
    document.getElementById("decision").replaceChildren();
    setLive("off", "off");
    return;
  }
  try {
    learnNames(await getJson("/v1/frameworks/" + encodeURIComponent(s.framework) +
      "?revision=" + (s.framework_revision || 1)));
  } catch (_) {
    // Without the framework, arguments and users are shown by id.
  }
  renderSession(s);
  await Promise.all([
    loadDecision().catch((err) => problems.append(notice("error", failure("The decision", err)))),
    loadPicture(),
    loadEvents(),
  ]);
  document.body.dataset.loaded = "true";
  follow(s.version);
}

start();
