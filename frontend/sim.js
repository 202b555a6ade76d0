// The simulator page: play a stored match (watched live), tournaments, their tables.
import { $, api, fill, followJob, h, header, showMessage, table, viewerLink } from "/static/app.js";

header("/sim.html");
let viewer = null;

async function launch(kind, params) {
  try {
    const j = await api("/api/jobs", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ kind, params }) });
    showMessage($("#launch-msg"), `Job #${j.id} (${kind}) ${j.reused ? "already done" : "queued"}.`, "ok");
    if (params.live && viewer && viewer.running && !j.reused) {
      $("#live").hidden = false;
      fill($("#live-text"), "Channel ", h("code", {}, params.live), ": ",
           h("a", { id: "watch", target: "_blank", href: viewerLink(viewer, "live", params.live) }, "watch in the viewer"),
           " while it plays (opened in a new tab; the match is played at real time and starts when the viewer watches).");
    }
    watch(j.id);
  } catch (e) { showMessage($("#launch-msg"), `Could not launch ${kind}: ${e.message}`); }
}
function watch(id) {
  const say = j => j.status === "failed" || j.status === "cancelled"
    ? showMessage($("#launch-msg"), `Job #${id} ${j.status}: ${j.error || ""}`)
    : showMessage($("#launch-msg"), `Job #${id}: ${j.status} ${(j.progress * 100).toFixed(0)}% ${j.message || ""}`, "ok");
  followJob(id, { onProgress: say, onEnd: j => { say(j); load(); } });
}
$("#match").addEventListener("submit", ev => {
  ev.preventDefault();
  const f = ev.target, d = Object.fromEntries(new FormData(f).entries());
  const p = { home: d.home, away: d.away, league: d.league, minutes: +d.minutes, seed: +d.seed, noise: f.noise.checked };
  if (f.watch.checked) {
    p.live = `sim-${d.home}-${d.away}-${d.seed}-${Date.now() % 100000}`;
    // Opened now, in the click (a popup opened after the request returns would be blocked): the
    // viewer waits for the channel, and the match kicks off once it watches (from the first frame).
    if (viewer && viewer.running) window.open(viewerLink(viewer, "live", p.live), "_blank");
  }
  launch("sim-match", p);
});
$("#tournament").addEventListener("submit", ev => {
  ev.preventDefault();
  const f = ev.target, d = Object.fromEntries(new FormData(f).entries());
  const teams = [...f.querySelectorAll("input[name=team]:checked")].map(i => i.value);
  launch("sim-tournament", { teams, games: +d.games, minutes: +d.minutes, seed: +d.seed });
});

function resultCell(j) {
  const r = j.result || {};
  if (j.kind === "sim-match" && r.score) {
    const e = r.events || [];
    return `${r.score[0]} – ${r.score[1]}; passes ${e.map(t => t.passes).join(" / ")}`;
  }
  if (j.kind === "sim-tournament" && r.table) return "winner " + r.table[0].team;
  if (j.kind === "control-tournament" && r.pairings) {
    const p = r.pairings;
    return `${p.length} pairings; ${p.reduce((a, x) => a + x.goals_for, 0)} – ${p.reduce((a, x) => a + x.goals_against, 0)} (home – away)`;
  }
  return "";
}
async function load() {
  try {
    const jobs = [...await api("/api/jobs?kind=sim-match&limit=50"), ...await api("/api/jobs?kind=sim-tournament&limit=50"),
                  ...await api("/api/jobs?kind=control-tournament&limit=50")]
      .sort((a, b) => b.id - a.id);
    fill($("#jobs tbody"), jobs.map(j => {
      const p = j.params, r = j.result || {};
      const teams = j.kind === "sim-match" ? `${p.home} v ${p.away} (seed ${p.seed}, ${p.minutes} min)`
        : j.kind === "control-tournament" ? `${(p.teams || []).join(", ")}${p.versus ? " v " + p.versus.join(", ") : ""} (${p.seeds} seeds, ${p.minutes} min)`
        : (p.teams || []).join(", ");
      const link = r.match_id ? h("a", { class: "open-match", href: `/match.html?id=${encodeURIComponent(r.match_id)}` }, "open the match")
        : r.game_run_id ? h("a", { href: "#", dataset: { run: r.game_run_id } }, "table") : null;
      return h("tr", {}, h("td", {}, j.id), h("td", {}, j.kind), h("td", {}, teams), h("td", {}, j.status),
               h("td", {}, resultCell(j)), h("td", {}, link));
    }));
    $("#empty").hidden = jobs.length > 0;
  } catch (e) { showMessage($("#list-msg"), "Could not load the simulator's jobs: " + e.message); }
}
$("#jobs").addEventListener("click", async ev => {
  const id = ev.target.dataset.run;
  if (!id) return;
  ev.preventDefault();
  const r = await api(`/api/games/${encodeURIComponent(id)}`);
  $("#detail").hidden = false;
  $("#detail-title").textContent = `Tournament #${r.id}`;
  if (r.results.pairings) {  // control-tournament: one row per ordered pairing (home = left)
    const t56 = rows => (rows || []).map(x => `${x.play} ${x.frames_reproduced} / ${x.variables_met}`).join("; ");
    fill($("#detail-table"), table(["home", "away", "P", "W", "D", "L", "GF", "GA", "GD mean", "95 %",
                                    "Table 5.6 home (% frames / % variables)"],
      r.results.pairings.map(x => [x.home, x.away, x.played, x.won, x.drawn, x.lost, x.goals_for, x.goals_against,
                                   x.goal_difference_mean.toFixed(2),
                                   `${x.goal_difference_95[0].toFixed(2)} – ${x.goal_difference_95[1].toFixed(2)}`,
                                   t56(x.home_table_5_6)]),
      i => i > 1 && i < 10));
    return;
  }
  fill($("#detail-table"), table(["team", "P", "W", "D", "L", "GF", "GA", "Pts", "passes"],
    r.results.table.map(t => [t.team, t.played, t.won, t.drawn, t.lost, t.goals_for, t.goals_against, t.points, t.passes]),
    i => i > 0));
});

(async () => {
  try {
    const cat = await api("/api/sim/catalogue");
    const names = Object.keys(cat.teams);
    document.querySelectorAll(".team").forEach(sel => {
      fill(sel, names.map(n => h("option", { title: cat.teams[n] }, n)));
      sel.value = "role";
    });
    fill($("#leagues"), cat.leagues.map(l => h("option", { value: l.name },
      `${l.name} (${l.robots_per_team} v ${l.robots_per_team}, ${l.pitch_length} × ${l.pitch_width} m)`)));
    fill($("#tteams"), names.map(n => [h("label", {}, h("input", { type: "checkbox", name: "team", value: n, checked: true }), ` ${n}`), " "]));
    viewer = await api("/api/viewer");
  } catch (e) { showMessage($("#launch-msg"), "Could not load the simulator's catalogue: " + e.message); }
  await load();
})();
