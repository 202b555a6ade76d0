// The analyses page: abstraction runs, their variables, hubs (filtered, sorted, paged), chance, representatives.
import { $, api, fill, h, header, plotLayout, showMessage, table } from "/static/app.js";

header("/analyses.html");
const THESIS = { single: 0.80, pair: 0.907, triple: 0.939 };  // §4.3.4, Table 4.13
const pct = x => x === null || x === undefined ? "–" : (100 * x).toFixed(1) + " %";
const SIZES = ["best_single", "best_pair", "best_triple"];
const NAMES = { best_single: "single", best_pair: "pair", best_triple: "triple" };
// a nested figure: accuracy on the unseen test half with its interval, e.g. "79.5 % [75.5–82.9 %]"
const figure = b => b && b.accuracy !== null ? `${pct(b.accuracy)} [${pct(b.interval[0]).replace(" %", "")}–${pct(b.interval[1])}]` : "–";
const dash = () => h("span", { class: "muted" }, "–");
const nestedCell = v => !v || !v.nested ? dash()
  : v.nested.meaningful ? SIZES.map(k => figure(v.nested[k])).join(" / ")
  : h("span", { class: "muted", title: v.nested.reason }, "test split too small");
const thesisCell = v => v ? SIZES.map(k => pct(v.thesis_protocol[k])).join(" / ") : dash();
let runId = null, sort = "rectangle", order = "desc", offset = 0, isPlay = false, playOf = null, strategyHub = null;
// play concepts whose hubs a controller can rebuild (their validity is a half of the pitch)
const PLAY_OF = { "IN HOME": "IN HOME", "IHIP": "IN HOME", "IHOP": "IN HOME", "IN AWAY": "IN AWAY", "IAIP": "IN AWAY", "IAOP": "IN AWAY" };

async function loadRuns() {
  try {
    const runs = await api("/api/analyses?limit=200");
    fill($("#runs tbody"), runs.map(r => h("tr", {},
      h("td", {}, h("a", { href: `?run=${r.id}`, dataset: { run: r.id } }, r.id)),
      h("td", {}, r.concept),
      h("td", { class: "num" }, r.match_ids.length),
      h("td", { class: "num" }, `${r.primitives} (${r.desirable} / ${r.undesirable})`),
      h("td", { class: "num" }, r.significant), h("td", { class: "num" }, r.common),
      h("td", { class: "nested" }, nestedCell(r.validation)), h("td", { class: "thesis" }, thesisCell(r.validation)),
      h("td", { class: "muted" }, r.created_at.replace("T", " ").slice(0, 16)))));
    $("#empty").hidden = runs.length > 0;
  } catch (e) { showMessage($("#list-msg"), "Could not load analyses: " + e.message); }
}

async function openRun(id) {
  runId = id; offset = 0;
  history.replaceState(null, "", `?run=${id}`);
  $("#run").hidden = false;
  let r;
  try { r = await api(`/api/analyses/${id}`); } catch (e) { showMessage($("#list-msg"), e.message); return; }
  const rep = r.report, v = r.validation;
  $("#run-title").textContent = `#${r.id} ${r.concept}${rep.compare_with ? " vs " + rep.compare_with : ""}`;
  playOf = PLAY_OF[r.concept] || null; isPlay = !!playOf;
  document.querySelectorAll(".play-only").forEach(el => el.hidden = !isPlay);
  $("#strategy-panel").hidden = true;
  const pairs = [["matches", r.match_ids.join(", ")], ["primitives", `${r.primitives}: ${r.desirable} desirable, ${r.undesirable} undesirable, ${rep.indifferent} indifferent`],
    ["variables", `${r.variables} measured; ${r.significant} significant, ${r.common} common` + ((rep.outcome_revealing || rep.excluded_variables).length ? `; left out as outcome-revealing: ${(rep.outcome_revealing || rep.excluded_variables).join(", ")}` : "")],
    ["leakage guard", guardText(rep.leakage), "leakage"],
    ["maximal hubs", rep.hubs ? `${rep.hubs.count}${rep.hubs.truncated ? " (truncated)" : ""}` : "not enumerated (large corpus; ranked search below)"]];
  const n = v && v.nested, t = v && v.thesis_protocol;
  if (n && n.meaningful) pairs.push(["held-out accuracy, nested", SIZES.map(k => `best ${NAMES[k]} ${figure(n[k])}` +
      (n[k] && n[k].contained !== null ? ` of ${n[k].contained}` : "") + (n[k] && n[k].variables ? ` ⟨${n[k].variables.join(", ")}⟩` : "")).join(", ") + ` test primitives (${Math.round(100 * n.confidence)} % Wilson interval);
      chosen on ${n.n_selection[0]} + ${n.n_selection[1]} held-out primitives, measured on ${n.n_test[0]} + ${n.n_test[1]} others it never saw`, "nested"]);
  else if (n) pairs.push(["held-out accuracy, nested", `not given: ${n.reason}`, "nested"]);
  if (t) pairs.push(["thesis protocol (§4.3.4)", `best single ${pct(t.best_single)} (thesis ${pct(THESIS.single)}), pair ${pct(t.best_pair)} (${pct(THESIS.pair)}),
      triple ${pct(t.best_triple)} (${pct(THESIS.triple)}): each chosen on the same ${t.n_test[0]} + ${t.n_test[1]} held-out primitives that measure it;
      trained on ${v.n_train[0]} + ${v.n_train[1]}; sign test p = ${v.sign_test_p.toExponential(2)}`, "thesis"]);
  const sp = rep.validation && rep.validation.samples;
  if (sp) {
    const r3 = (fig, k) => `${pct(fig[k].mean)} (${pct(fig[k].min)}–${pct(fig[k].max)})`;
    if (sp.nested) pairs.push([`nested, over ${sp.samples} training samples`, "mean (min–max): " + SIZES.map(k => `${NAMES[k]} ${r3(sp.nested, k)}`).join(", ")]);
    pairs.push([`thesis protocol, over ${sp.samples} training samples`, "mean (min–max): " + SIZES.map(k => `${NAMES[k]} ${r3(sp, k)}`).join(", ")]);
  }
  if (!r.ranked_exact) pairs.push(["ranked search", "stopped at its time budget: the hubs below are the best found, not proven the best"]);
  fill($("#run-facts"), pairs.map(([k, x, id]) => [h("dt", {}, k), h("dd", { dataset: id ? { field: id } : {} }, x)]));
  fill($("#run-notes"), rep.notes.map(n => h("div", { class: "msg ok" }, n)));
  loadHubs(true);
  loadVariables();
  const sizes = Object.keys(rep.chance).map(Number);
  if (sizes.length) Plotly.newPlot("chance", [
      { name: "measured frequency of the most frequent hub", x: sizes, y: sizes.map(k => rep.chance[k].frequency), mode: "markers", type: "scatter" },
      { name: "chance probability", x: sizes, y: sizes.map(k => rep.chance[k].chance_probability), mode: "lines", type: "scatter" }],
    plotLayout("Most frequent hub against chance, by hub size", "hub size", "probability (log)",
      { paper_bgcolor: "#182029", plot_bgcolor: "#182029", font: { color: "#e6e9ed" }, yaxis: { type: "log" } }),
    { displaylogo: false, responsive: true });
  else fill($("#chance"), h("div", { class: "empty" }, "Needs the maximal hubs (small corpora)."));
  const reps = await api(`/api/analyses/${id}/representatives`);
  const thr = s => typeof s.threshold === "number" ? s.threshold.toFixed(2) : "";
  fill($("#reps"), reps.length ? reps.map(x => h("div", {}, h("strong", {}, x.kind), ` ${x.name}: `,
      h("code", {}, (x.payload.variables || []).map(s => `${s.name} ${s.relation} ${thr(s)}`).join(", "))))
    : h("div", { class: "empty" }, "None."));
}

// the leakage guard's verdict (classify/leakage.py): flagged variables, why, and whether they were left out
function guardText(g) {
  if (!g) return "off";
  if (!g.applied) return `not applied: ${g.reason}`;
  if (!g.flagged.length) return `none of ${g.checked} variables flagged`;
  return `${g.names.length} flagged, ${g.left_out ? "left out" : "kept as asked"}: ` + g.flagged.map(f => `${f.name} (${f.test}): ${f.reason}`).join("; ");
}

async function loadHubs(reset) {
  if (reset) { offset = 0; fill($("#hubs tbody")); }
  const f = Object.fromEntries([...new FormData($("#filters")).entries()].filter(([, v]) => v !== ""));
  const q = new URLSearchParams(Object.assign(f, { sort, order, offset, limit: 100 }));
  try {
    const page = await api(`/api/analyses/${runId}/hubs?${q}`);
    $("#hubs tbody").append(...page.items.map(x => h("tr", {},
      h("td", { class: "num" }, x.size), h("td", { class: "num" }, x.support),
      h("td", { class: "num" }, pct(x.specificity)), h("td", { class: "num" }, pct(x.broadness)),
      h("td", { class: "num" }, x.rectangle_number),
      h("td", {}, h("code", {}, x.variables.map((n, i) =>
        `${n} ${x.relations[i]} ${x.thresholds[i] === null ? "" : (+x.thresholds[i]).toFixed(2)}`).join(", "))),
      h("td", { class: "muted" }, x.source),
      h("td", { class: "play-only" }, isPlay ? h("button", { class: "secondary", dataset: { hub: x.id, warning: x.warning || "" },
        title: x.warning || "" }, x.warning ? "→ strategy (thin evidence)" : "→ strategy") : null))));
    offset += page.items.length;
    $("#hub-count").textContent = `${page.total} hubs`;
    $("#more").hidden = offset >= page.total;
    showMessage($("#hubs-msg"), page.total ? "" : "No hubs match these filters.", "ok");
  } catch (e) { showMessage($("#hubs-msg"), e.message); }
}

async function loadVariables() {
  const c = await api(`/api/analyses/${runId}/variables`);
  const sig = new Map(c.significant.map(s => [s.name, s])), com = new Map(c.common.map(s => [s.name, s]));
  const f = x => x === null || x === undefined ? "–" : (+x).toFixed(2);
  const rows = c.names.map((n, i) => [n, sig.has(n) ? `significant ${sig.get(n).relation}` : com.has(n) ? "common" : "–",
                                      f(c.global_mean[i]), f(c.desirable_mean[i]), f(c.undesirable_mean[i])])
    .filter(r => r[1] !== "–");
  fill($("#variables"), table(["variable", "class", "Ma", "Ga", "Ba"], rows, i => i >= 2));
}

$("#hubs").addEventListener("click", ev => {
  const id = ev.target.dataset.hub;
  if (!id) return;
  strategyHub = +id;
  $("#strategy-hub").textContent = `#${id}`;
  $("#strategy-play").textContent = playOf;
  fill($("#strategy-out")); showMessage($("#strategy-msg"), ev.target.dataset.warning || "");
  $("#strategy-panel").hidden = false;
  $("#strategy-panel").scrollIntoView({ behavior: "smooth", block: "nearest" });
});

// A requirement as a sentence: "x28 Home players closer to the ball than the closest opponent:
// at most 1 of 5 robots" (Table 5.3's relation and robots), not "x28<1".
const RELATION_TEXT = { ">": "at least", "<": "at most", "=": "exactly" };
function requirementText(q, n) {
  const what = (q.description || q.name).replace(/ \(mean over frames\)$/, "");
  return [h("code", {}, q.label), " ", what, ": ", h("strong", {}, `${RELATION_TEXT[q.relation] || q.relation} ${q.robots} of ${n} robots`)];
}

// What building the strategy left out, grouped: one line per reason, the variables listed once.
function notesBlock(notes) {
  if (!notes.length) return null;
  const unbuildable = [], other = [];
  for (const n of notes) {
    const m = n.match(/^(.*) left out: a controller cannot rebuild it$/);
    if (m) unbuildable.push(m[1]); else other.push(n);
  }
  return h("details", { class: "muted" },
    h("summary", {}, `${notes.length} of the hub's variables could not be used as they are`),
    unbuildable.length ? h("p", {}, `Left out, a controller cannot rebuild them (${unbuildable.length}): `, unbuildable.join(", "), ".") : null,
    other.map(n => h("p", {}, n)));
}

$("#strategy-form").addEventListener("submit", async ev => {
  ev.preventDefault();
  const f = new FormData(ev.target);
  try {
    const s = await api("/api/control/strategies", { method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ hubs: [{ analysis: runId, hub: strategyHub }], base: +f.get("base"), name: f.get("name") || null }) });
    const play = h("button", { id: "strategy-play-match" }, "Play a controlled match");
    fill($("#strategy-out"), ...(s.warnings || []).map(w => h("div", { class: "msg" }, "warning: " + w)),
      h("div", { class: "msg ok" }, "Stored as ", h("code", { id: "strategy-spec" }, s.spec), "."),
      s.plays.map(p => h("div", { class: "strategy-play" }, h("strong", {}, p.play), " ", h("span", { class: "muted" }, p.source),
        h("ul", {}, p.requirements.map(q => h("li", {}, requirementText(q, s.team_size || 5)))),
        notesBlock(p.notes || []))),
      h("p", {}, play, " ", h("span", { class: "muted" }, "(a ", h("code", {}, "control-match"),
        " job against the role-based team; or ", h("code", {}, `matchlab control match --strategy ${s.spec}`), ")")));
    play.addEventListener("click", async () => {
      try {
        const job = await api("/api/jobs", { method: "POST", headers: { "Content-Type": "application/json" },
          body: JSON.stringify({ kind: "control-match", params: { strategy: s.spec, minutes: 2 } }) });
        location.href = `/jobs.html?job=${job.id}`;
      } catch (e) { showMessage($("#strategy-msg"), e.message); }
    });
  } catch (e) { showMessage($("#strategy-msg"), e.message); }
});

$("#filters").addEventListener("submit", ev => { ev.preventDefault(); loadHubs(true); });
$("#more").addEventListener("click", () => loadHubs(false));
document.querySelectorAll("#hubs th[data-sort]").forEach(th => { th.classList.add("sortable"); th.addEventListener("click", () => {
  order = sort === th.dataset.sort && order === "desc" ? "asc" : "desc"; sort = th.dataset.sort;
  document.querySelectorAll("#hubs th").forEach(x => x.classList.remove("sorted-asc", "sorted-desc"));
  th.classList.add(order === "asc" ? "sorted-asc" : "sorted-desc"); loadHubs(true); }); });
$("#runs").addEventListener("click", ev => { if (ev.target.dataset.run) { ev.preventDefault(); openRun(+ev.target.dataset.run); } });

await loadRuns();
const want = new URLSearchParams(location.search).get("run");
if (want) openRun(+want);
