// The jobs page: launch a job of any kind, follow progress (server-sent events), inspect results.
import { $, TERMINAL, api, facts, fill, followJob, h, header, showMessage } from "/static/app.js";

header("/jobs.html");
let kinds = [], matches = [];
const streams = new Map();

function schemaDefaults(schema) {
  const out = {};
  for (const [k, v] of Object.entries(schema.properties || {})) {
    if (k === "match_id" || k === "match_ids") continue;
    if ("default" in v) out[k] = v.default;
  }
  return out;
}
function needsMatches(kind) { const p = kind.params_schema.properties || {}; return ("match_ids" in p) ? "many" : ("match_id" in p) ? "one" : null; }

function renderKind() {
  const kind = kinds.find(k => k.name === $("#kind").value);
  if (!kind) return;
  $("#kind-desc").textContent = kind.description;
  $("#params").value = JSON.stringify(schemaDefaults(kind.params_schema), null, 1);
  $("#match-pick").hidden = !needsMatches(kind);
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
  if (j.params.match_id) return h("a", { href: `/match.html?id=${encodeURIComponent(j.params.match_id)}` }, "open match");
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

async function showJob(id) {
  const j = await api(`/api/jobs/${encodeURIComponent(id)}`);
  const d = $("#detail");
  d.hidden = false;
  const kv = h("dl", { class: "kv" });
  facts(kv, [["parameters", h("code", {}, JSON.stringify(j.params))], ["attempts", j.attempts],
             ["started", j.started_at || "–"], ["finished", j.finished_at || "–"]]);
  fill(d, h("h2", {}, `Job ${j.id} — ${j.kind} `, badge(j.status)), kv,
       j.error ? h("div", { class: "msg error" }, j.error) : null,
       j.traceback ? h("details", {}, h("summary", {}, "traceback"), h("pre", {}, j.traceback)) : null,
       j.result ? [h("h2", {}, "Result"), h("pre", {}, JSON.stringify(j.result, null, 2))] : null);
}

$("#kind").addEventListener("change", renderKind);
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
  let params;
  try { params = JSON.parse($("#params").value || "{}"); } catch (e) { return showMessage($("#launch-msg"), "Parameters are not valid JSON: " + e.message); }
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
