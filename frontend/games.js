// The games page: launch STPG and Voronoi games as jobs, list results, tables and heat maps (thesis chapter 3).
import { $, api, fill, followJob, h, header, plotLayout, plotText, showMessage, table } from "/static/app.js";

header("/games.html");
let cat = null;
const DARK = { paper_bgcolor: "#182029", plot_bgcolor: "#182029", font: { color: "#e6e9ed" }, margin: { t: 40, l: 110, r: 20, b: 80 } };
const layout = (title, x, y, extra = {}) => plotLayout(title, x, y, Object.assign({}, DARK, extra));
const CFG = { displaylogo: false, responsive: true };

async function launch(kind, params) {
  try {
    const j = await api("/api/jobs", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ kind, params }) });
    showMessage($("#launch-msg"), `Job #${j.id} (${kind}) ${j.reused ? "already done" : "queued"} — follow it on the Jobs page; results appear below when it finishes.`, "ok");
    watch(j.id);
  } catch (e) { showMessage($("#launch-msg"), `Could not launch ${kind}: ${e.message}`); }
}
function watch(id) {
  followJob(id, {
    onProgress: j => showMessage($("#launch-msg"), `Job #${id}: ${(j.progress * 100).toFixed(0)}% ${j.message}`, "ok"),
    onEnd: j => {
      if (j.status === "succeeded") loadRuns().then(() => j.result && j.result.game_run_id && show(j.result.game_run_id));
      else showMessage($("#launch-msg"), `Job #${id} ${j.status}: ${j.error || ""}`);
    },
  });
}
function formParams(form) {
  const d = Object.fromEntries(new FormData(form).entries());
  for (const k of ["seed", "cells", "hold", "games"]) if (k in d) d[k] = +d[k];
  return d;
}
$("#stpg").addEventListener("submit", ev => { ev.preventDefault(); launch("stpg-game", formParams(ev.target)); });
$("#tournament").addEventListener("click", () => { const p = formParams($("#stpg")); delete p.home; delete p.away; launch("stpg-tournament", Object.assign(p, { games: 10 })); });
$("#voronoi").addEventListener("submit", ev => { ev.preventDefault(); launch("voronoi-series", formParams(ev.target)); });
$("#rounds").addEventListener("click", () => { const p = formParams($("#voronoi")); launch("voronoi-rounds", { games: Math.min(p.games, 10), seed: p.seed }); });

async function loadRuns() {
  try {
    const runs = await api("/api/games?limit=100");
    fill($("#runs tbody"), runs.map(r => h("tr", {},
      h("td", {}, r.id), h("td", {}, r.game),
      h("td", { class: "muted" }, h("code", {}, JSON.stringify(r.params).slice(0, 120))),
      h("td", { class: "muted" }, r.created_at.replace("T", " ").slice(0, 19)),
      h("td", {}, h("a", { href: "#", dataset: { show: r.id } }, "show"),
        r.match_id ? [" · ", h("a", { href: `/match.html?id=${encodeURIComponent(r.match_id)}` }, "replay")] : null))));
    $("#empty").hidden = runs.length > 0;
  } catch (e) { showMessage($("#list-msg"), "Could not load game results: " + e.message); }
}
$("#runs").addEventListener("click", ev => { if (ev.target.dataset.show) { ev.preventDefault(); show(+ev.target.dataset.show); } });

function heat(div, title, names, z, fmt) {
  const text = z.map(r => r.map(v => v === null || Number.isNaN(v) ? "" : fmt(v)));
  const labels = names.map(plotText);
  Plotly.newPlot(div, [{ type: "heatmap", x: labels, y: labels, z, text, texttemplate: "%{text}", colorscale: "Viridis", hoverongaps: false }],
    layout(title, "away strategy", "home strategy", { yaxis: { autorange: "reversed" } }), CFG);
}

async function show(id) {
  const r = await api(`/api/games/${id}`);
  $("#detail").hidden = false;
  $("#detail-title").textContent = `#${r.id} ${r.game}`;
  fill($("#plot-a")); fill($("#plot-b")); showMessage($("#detail-msg"), "");
  const res = r.results, out = $("#detail-table");
  if (r.game === "stpg-tournament") {
    const names = res.strategies, t = res.thesis || {};
    fill(out, table(["strategy", "wins", "thesis wins (Table 3.3)", "average area %", "thesis area % (Table 3.4)"],
      names.map((n, i) => [n, res.totals[i], t.total_wins ? t.total_wins[n] ?? "–" : "–",
                           (res.average_area_pct ? res.average_area_pct[i] : "–"), t.average_area_pct ? t.average_area_pct[n] ?? "–" : "–"])));
    heat("plot-a", "Games won by the home strategy (Table 3.3)", names, res.wins, v => String(v));
    if (res.areas_pct) heat("plot-b", "Average area held by the home strategy, % (Table 3.4)", names, res.areas_pct, v => v.toFixed(1));
  } else if (r.game === "voronoi") {
    const rows = res.strategies;
    fill(out, table(["strategy", "wins", "mean %", "median %", "thesis wins / mean / median"],
      rows.map(s => [s.strategy, s.wins, s.mean_pct.toFixed(1), s.median_pct.toFixed(1), s.thesis ? `${s.thesis.wins} / ${s.thesis.mean_pct} / ${s.thesis.median_pct}` : "–"])));
    const names = rows.map(s => plotText(s.strategy));
    Plotly.newPlot("plot-a", [
      { type: "bar", name: "matchlab", x: names, y: rows.map(s => s.mean_pct) },
      { type: "bar", name: "thesis (Table 3.5)", x: names, y: rows.map(s => s.thesis ? s.thesis.mean_pct : null) },
    ], layout("Mean area of the home team, %", "strategy", "mean home area %", { barmode: "group", yaxis: { range: [0, 100] } }), CFG);
    Plotly.newPlot("plot-b", rows.map((s, i) => ({ type: "scatter", mode: "lines", line: { shape: "hvh" }, name: names[i],
      x: s.histogram.edges_pct.slice(0, -1).map((e, k) => (e + s.histogram.edges_pct[k + 1]) / 2), y: s.histogram.counts })),
      layout("Games ending with the given area (Fig. 3.16)", "home area %", "games"), CFG);
  } else if (r.game === "voronoi-rounds") {
    const avg = a => a.slice(1).reduce((x, y) => x + y, 0) / Math.max(a.length - 1, 1);
    fill(out, table(["rank", "strategy", "mean area % over rounds 1..R"],
      res.ranking.map((n, i) => [i + 1, n, avg(res.mean_pct_by_round[res.strategies.indexOf(n)]).toFixed(1)])));
    Plotly.newPlot("plot-a", res.strategies.map((s, i) => ({ type: "scatter", mode: "lines", name: plotText(s), y: res.mean_pct_by_round[i] })),
      layout("Home area per round, averaged over opponents and games", "round", "area %"), CFG);
  } else if (r.game === "stpg") {
    const verdict = res.winner === 0 ? `${res.home} wins` : res.winner === 1 ? `${res.away} wins` : "draw";
    fill(out, h("p", {}, `${res.home} v ${res.away} (seed ${res.seed}): ${verdict} after ${res.end_tick} ticks; final areas ${res.final_area_pct[0]} % / ${res.final_area_pct[1]} %. `,
      r.match_id ? h("a", { class: "button", href: `/match.html?id=${encodeURIComponent(r.match_id)}` }, "replay it") : null));
    const ticks = res.area_pct_by_tick.map((_, i) => i);
    Plotly.newPlot("plot-a", [0, 1].map(t => ({ type: "scatter", mode: "lines", name: plotText(t ? res.away : res.home), x: ticks, y: res.area_pct_by_tick.map(a => a[t]) })),
      layout("Area held per tick, %", "tick", "area held %"), CFG);
  }
}

(async () => {
  try {
    cat = await api("/api/games/catalogue");
    document.querySelectorAll(".stpg-strategy").forEach((sel, i) => {
      fill(sel, cat.stpg_strategies.map(s => h("option", {}, s)));
      sel.value = i === 0 ? "Cooperative" : "Team Grow";
    });
    fill($("#conditions"), Object.entries(cat.stpg_conditions).map(([k, v]) => h("option", { value: k }, `${k}: ${v}`)));
  } catch (e) { showMessage($("#launch-msg"), "Could not load the games catalogue: " + e.message); }
  await loadRuns();
  const want = new URLSearchParams(location.search).get("run");
  if (want) show(+want);
})();
