// The jobs page: launch a job of any kind, follow progress (server-sent events), inspect results.
import { $, TERMINAL, api, facts, fill, followJob, h, header, showMessage } from "/static/app.js";

header("/jobs.html");
let kinds = [], matches = [];
const streams = new Map();

let strategies = [];

function needsMatches(kind) { const p = kind.params_schema.properties || {}; return ("match_ids" in p) ? "many" : ("match_id" in p) ? "one" : null; }

// A property's own schema and whether it may be left out (pydantic writes `X | None` as anyOf).
function resolve(prop) {
  if (!prop.anyOf) return { base: prop, nullable: false };
  const base = prop.anyOf.find(x => x.type !== "null") || {};
  return { base: Object.assign({}, base, { description: prop.description, title: prop.title, default: prop.default }), nullable: true };
}

// One input per parameter, from its JSON schema: a list where the schema names the choices
// (concepts, strategies), a checkbox for a flag, a number box with its bounds, text otherwise.
function field(name, prop) {
  const { base, nullable } = resolve(prop);
  const title = base.title || name, hint = base.description ? h("span", { class: "hint" }, base.description) : null;
  const dflt = prop.default;
  let input;
  const choices = base["x-picker"] === "strategy" ? strategies.map(s => [s.spec, `${s.spec}: ${s.name}`]) : (base.enum || []).map(v => [v, v]);
  if (choices.length) {
    input = h("select", { name, dataset: { kind: "string" } },
      nullable ? h("option", { value: "" }, "(none)") : null,
      choices.map(([v, label]) => h("option", { value: v, selected: v === dflt }, label)));
  } else if (base.type === "boolean" && !nullable) {
    input = h("input", { type: "checkbox", name, checked: !!dflt, dataset: { kind: "boolean" } });
    return h("label", { class: "check" }, input, ` ${title}`, hint ? [" ", hint] : null);
  } else if (base.type === "boolean") {
    input = h("select", { name, dataset: { kind: "boolean" } }, h("option", { value: "" }, "(default)"),
              h("option", { value: "true" }, "yes"), h("option", { value: "false" }, "no"));
  } else if (base.type === "integer" || base.type === "number") {
    const min = base.minimum ?? base.exclusiveMinimum, max = base.maximum ?? base.exclusiveMaximum;
    input = h("input", { type: "number", name, value: dflt ?? "", min, max, step: base.type === "integer" ? 1 : "any",
                         placeholder: nullable ? "(default)" : "", required: !nullable && dflt === undefined, class: "w14",
                         dataset: { kind: base.type } });
  } else if (base.type === "array") {
    input = h("input", { type: "text", name, value: (dflt || []).join(", "), placeholder: "comma-separated (default when empty)",
                         dataset: { kind: base.items && base.items.type === "integer" ? "int-list" : "list" } });
  } else {
    input = h("input", { type: "text", name, value: dflt ?? "", pattern: base.pattern, placeholder: nullable ? "(none)" : "",
                         required: !nullable && dflt === undefined, dataset: { kind: "string" } });
  }
  return h("label", {}, h("span", {}, title), input, hint);
}

// The form's values as the job's parameters: what is left empty is left out (the default).
function formParams() {
  const out = {};
  for (const el of $("#param-form").querySelectorAll("[name]")) {
    const k = el.name, kind = el.dataset.kind;
    if (kind === "boolean" && el.type === "checkbox") { out[k] = el.checked; continue; }
    const v = el.value.trim();
    if (v === "") continue;
    if (kind === "integer" || kind === "number") out[k] = Number(v);
    else if (kind === "boolean") out[k] = v === "true";
    else if (kind === "list") out[k] = v.split(",").map(x => x.trim()).filter(Boolean);
    else if (kind === "int-list") out[k] = v.split(",").map(x => Number(x.trim())).filter(x => !Number.isNaN(x));
    else out[k] = v;
  }
  return out;
}
function showJson() { $("#params-json").textContent = JSON.stringify(formParams(), null, 1); }

function renderKind() {
  const kind = kinds.find(k => k.name === $("#kind").value);
  if (!kind) return;
  $("#kind-desc").textContent = kind.description;
  const props = Object.entries(kind.params_schema.properties || {}).filter(([k]) => k !== "match_id" && k !== "match_ids");
  fill($("#param-form"), props.length ? props.map(([k, v]) => field(k, v)) : h("span", { class: "muted" }, "No parameters besides the matches."));
  $("#match-pick").hidden = !needsMatches(kind);
  showJson();
}

async function loadMatches() {
  const page = await api("/api/matches?limit=500");
  matches = page.items;
  fill($("#matches"), matches.length ? matches.map(m => h("label", { class: "block" },
      h("input", { type: "checkbox", class: "pick", value: m.id }),
      ` #${m.id} `, h("span", { class: "team-left" }, m.teams[0]), ` ${m.score[0]}–${m.score[1]} `,
      h("span", { class: "team-right" }, m.teams[1])))
    : "No matches stored: upload some on the Matches page first.");
}

const badge = s => h("span", { class: `badge ${s}` }, s);

function row(j) {
  const done = TERMINAL.includes(j.status);
  return h("tr", { dataset: { id: j.id } },
    h("td", {}, h("a", { href: "#", dataset: { show: j.id } }, j.id)),
    h("td", {}, j.kind),
    h("td", {}, badge(j.status), j.reused ? [" ", h("span", { class: "muted" }, "reused")] : null),
    h("td", {}, h("progress", { max: 1, value: j.progress }), ` ${(j.progress * 100).toFixed(0)}%`),
    h("td", {}, j.error || j.message),
    h("td", { class: "muted" }, j.created_at.replace("T", " ").slice(0, 19)),
    h("td", {}, done ? resultLink(j) : h("button", { class: "danger", dataset: { cancel: j.id } }, "cancel")));
}
function resultLink(j) {
  if (j.status !== "succeeded" || !j.result) return null;
  if (j.result.run_id) return h("a", { href: `/analyses.html?run=${encodeURIComponent(j.result.run_id)}` }, "open hubs");
  const m = j.result.match_id || j.params.match_id;
  if (m) return h("a", { class: "open-match", href: `/match.html?id=${encodeURIComponent(m)}` }, "open match");
  if (j.result.tournament_id || j.result.games_id) return h("a", { href: "/games.html" }, "open games");
  return h("a", { href: "#", dataset: { show: j.id } }, "result");
}

async function loadJobs() {
  try {
    const jobs = await api("/api/jobs?limit=100");
    fill($("#jobs tbody"), jobs.map(row));
    $("#empty").hidden = jobs.length > 0;
    for (const j of jobs) if (!TERMINAL.includes(j.status)) follow(j.id);
    showMessage($("#list-msg"), "");
  } catch (e) { showMessage($("#list-msg"), "Could not load jobs: " + e.message); }
}

function follow(id) {
  if (streams.has(id)) return;
  const show = j => {
    const tr = document.querySelector(`tr[data-id="${Number(id)}"]`);
    if (tr) tr.replaceWith(row(j));
  };
  const es = followJob(id, { onProgress: show, onEnd: j => { show(j); streams.delete(id); } });
  streams.set(id, es);
  es.addEventListener("error", () => streams.delete(id));
}

let detailStream = null;
async function showJob(id) {
  const j = await api(`/api/jobs/${encodeURIComponent(id)}`);
  renderJob(j);
  if (detailStream) detailStream.close();
  detailStream = TERMINAL.includes(j.status) ? null
    : followJob(j.id, { onProgress: p => renderJob(Object.assign({}, j, p)),
                        onEnd: async () => renderJob(await api(`/api/jobs/${encodeURIComponent(id)}`)) });
}
function renderJob(j) {
  const d = $("#detail");
  d.hidden = false;
  const kv = h("dl", { class: "kv" });
  facts(kv, [["parameters", h("code", {}, JSON.stringify(j.params))], ["attempts", j.attempts],
             ["started", j.started_at || "–"], ["finished", j.finished_at || "–"]]);
  const running = !TERMINAL.includes(j.status);
  const made = j.status === "succeeded" && j.result && j.result.match_id;
  fill(d, h("h2", {}, `Job ${j.id} — ${j.kind} `, badge(j.status)), kv,
       running ? h("p", {}, h("progress", { max: 1, value: j.progress }), ` ${(j.progress * 100).toFixed(0)} % ${j.message || ""}`) : null,
       made ? h("p", {}, h("a", { class: "button", id: "job-match", href: `/match.html?id=${encodeURIComponent(j.result.match_id)}` },
                           `open the match #${j.result.match_id}`), " ",
                h("span", { class: "muted" }, j.kind === "control-match" ? "(its controller's figures are on the match page)" : "")) : null,
       j.error ? h("div", { class: "msg error" }, j.error) : null,
       j.traceback ? h("details", {}, h("summary", {}, "traceback"), h("pre", {}, j.traceback)) : null,
       j.result ? [h("h2", {}, "Result"), h("pre", {}, JSON.stringify(j.result, null, 2))] : null);
}

$("#kind").addEventListener("change", renderKind);
$("#param-form").addEventListener("input", showJson);
$("#param-form").addEventListener("change", showJson);
$("#all").addEventListener("click", () => document.querySelectorAll(".pick").forEach(c => c.checked = true));
$("#none").addEventListener("click", () => document.querySelectorAll(".pick").forEach(c => c.checked = false));
$("#jobs").addEventListener("click", async ev => {
  if (ev.target.dataset.cancel) {
    try { await api(`/api/jobs/${ev.target.dataset.cancel}`, { method: "DELETE" }); } catch (e) { showMessage($("#list-msg"), e.message); }
    loadJobs();
  }
  if (ev.target.dataset.show) { ev.preventDefault(); showJob(ev.target.dataset.show); }
});
$("#launch").addEventListener("submit", async ev => {
  ev.preventDefault();
  const kind = kinds.find(k => k.name === $("#kind").value);
  if (!$("#launch").reportValidity()) return;
  const params = formParams();
  const picked = [...document.querySelectorAll(".pick:checked")].map(c => +c.value);
  const mode = needsMatches(kind);
  if (mode && !picked.length) return showMessage($("#launch-msg"), "Select at least one match.");
  const bodies = mode === "one" ? picked.map(id => Object.assign({}, params, { match_id: id }))
               : [mode === "many" ? Object.assign({}, params, { match_ids: picked }) : params];
  try {
    const made = [];
    for (const p of bodies) made.push(await api("/api/jobs", { method: "POST", headers: { "Content-Type": "application/json" },
                                                               body: JSON.stringify({ kind: kind.name, params: p, reuse: !$("#no-reuse").checked }) }));
    showMessage($("#launch-msg"), `Launched ${made.map(j => "#" + j.id + (j.reused ? " (reused)" : "")).join(", ")}`, "ok");
    loadJobs();
  } catch (e) { showMessage($("#launch-msg"), "Could not launch: " + e.message); }
});

(async () => {
  try {
    kinds = await api("/api/jobs/kinds");
    try { strategies = await api("/api/control/strategies"); } catch { strategies = []; }
    fill($("#kind"), kinds.map(k => h("option", { value: k.name }, k.name)));
    const want = new URLSearchParams(location.search).get("kind");
    if (want && kinds.some(k => k.name === want)) $("#kind").value = want;
    renderKind();
    await loadMatches();
  } catch (e) { showMessage($("#launch-msg"), "Could not load job kinds: " + e.message); }
  loadJobs();
  const job = new URLSearchParams(location.search).get("job");  // a job launched from another page
  if (job && /^\d+$/.test(job)) showJob(+job).catch(e => showMessage($("#list-msg"), e.message));
})();
