// The learning page: start a learn run (a job), list the runs, show one: goal difference per
// generation with its 95 % interval, the held-out comparison, the learnt representatives, links.
import { $, api, fill, followJob, h, header, plotLayout, plotText, showMessage, table } from "/static/app.js";

header("/learn.html");

const signed = x => x == null ? "–" : (x > 0 ? "+" : "") + x.toFixed(2);
const withInterval = f => f.goal_difference == null ? "–"
  : signed(f.goal_difference) + (f.interval ? ` [${signed(f.interval[0])}, ${signed(f.interval[1])}]` : "");
const record = f => `W${f.wins} D${f.draws} L${f.losses}`;
const matchLink = (m, text) => m.match_id ? h("a", { class: "match", href: `/match.html?id=${encodeURIComponent(m.match_id)}` }, text) : text;

$("#learn").addEventListener("submit", async ev => {
  ev.preventDefault();
  const d = Object.fromEntries(new FormData(ev.target).entries());
  const params = { opponent: d.opponent, start: d.start.trim(), generations: +d.generations, matches: +d.matches,
                   minutes: +d.minutes, seed: +d.seed, desirable: d.desirable,
                   held_out_seeds: d.held_out_seeds.split(",").map(s => s.trim()).filter(Boolean).map(Number) };
  try {
    const j = await api("/api/jobs", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ kind: "learn", params }) });
    showMessage($("#launch-msg"), `Job #${j.id} ${j.reused ? "already done" : "queued"}.`, "ok");
    const say = x => showMessage($("#launch-msg"), `Job #${j.id}: ${x.status} ${(x.progress * 100).toFixed(0)}% ${x.message || ""}`,
                                 ["failed", "cancelled"].includes(x.status) ? "error" : "ok");
    followJob(j.id, { onProgress: say, onEnd: x => { say(x); load(); } });
  } catch (e) { showMessage($("#launch-msg"), "Could not start the learn run: " + e.message); }
});

async function load() {
  try {
    const runs = await api("/api/learn/runs");
    fill($("#runs tbody"), runs.map(r => h("tr", {},
      h("td", {}, r.id), h("td", {}, r.opponent), h("td", {}, r.start), h("td", { class: "num" }, r.generations.length),
      h("td", { class: "num" }, r.held_out.start ? withInterval(r.held_out.start) : "–"),
      h("td", { class: "num" }, r.held_out.learnt ? withInterval(r.held_out.learnt) : "–"),
      h("td", {}, r.learnt || "–"),
      h("td", {}, h("a", { href: `#run-${r.id}`, class: "open-run", dataset: { run: r.id } }, "open")))));
    $("#empty").hidden = runs.length > 0;
    const wanted = /^#run-(\d+)$/.exec(location.hash);
    if (wanted) show(wanted[1]);
  } catch (e) { showMessage($("#list-msg"), "Could not load the learn runs: " + e.message); }
}

function plot(rep) {
  const gens = rep.generations, x = gens.map(g => g.generation);
  const y = gens.map(g => g.goal_difference);
  const up = gens.map(g => g.interval ? g.interval[1] - g.goal_difference : 0);
  const down = gens.map(g => g.interval ? g.goal_difference - g.interval[0] : 0);
  const traces = [{ name: "goal difference (95 % interval)", x, y, type: "scatter", mode: "lines+markers",
                    error_y: { type: "data", symmetric: false, array: up, arrayminus: down },
                    text: gens.map(g => plotText(g.strategy_name)), hovertemplate: "%{text}: %{y:.2f}<extra></extra>" }];
  const held = rep.held_out, last = x.length + 1;
  for (const [side, color, dx] of [["start", "#e0a458", -0.15], ["learnt", "#6cc070", 0.15]]) {
    const f = held[side];
    if (f.goal_difference == null) continue;
    traces.push({ name: `held out: ${side}`, x: [last + dx], y: [f.goal_difference], type: "scatter", mode: "markers",
                  marker: { color, size: 10 },
                  error_y: f.interval ? { type: "data", symmetric: false, array: [f.interval[1] - f.goal_difference],
                                          arrayminus: [f.goal_difference - f.interval[0]] } : undefined });
  }
  Plotly.newPlot("plot", traces, plotLayout("Goal difference per match, 95 % interval", "generation", "goal difference per match",
                                             { xaxis: { tickvals: [...x, last], ticktext: [...x.map(String), "held out"] } }),
                 { displaylogo: false, responsive: true });
}

async function show(id) {
  const rep = await api(`/api/learn/runs/${encodeURIComponent(id)}`);
  $("#detail").hidden = false;
  const s = rep.settings;
  $("#detail-title").textContent = `Learn run #${rep.run_id}: ${rep.start.name} vs ${s.opponent}, ${s.generations} × ${s.matches} matches of ${s.minutes} min`;
  plot(rep);
  const held = rep.held_out;
  fill($("#held"), table(["", "goal difference [95 %]", "record", "matches"],
    ["start", "learnt"].map(side => [side, withInterval(held[side]), record(held[side]),
      h("span", {}, held[side].matches.map((m, i) => [i ? ", " : "", matchLink(m, `seed ${m.seed}: ${m.score[0]}–${m.score[1]}`)]))])
      .concat([["learnt − start (paired)", withInterval(held.learnt_minus_start), "", ""]]), i => i === 1));
  fill($("#reps"), h("p", {}, "Strategy ", h("code", {}, rep.learnt.spec || "not stored"), ` (${rep.learnt.name})`),
    rep.learnt.plays.map(p => h("div", {}, h("h4", {}, p.play, h("span", { class: "muted" }, ` — ${p.source}`)),
      table(["variable", "relation", "robots", "value"], p.requirements.map(q => [q.label, q.relation, q.robots, q.value.toFixed(2)]),
            i => i >= 2))));
  fill($("#gens"), table(["generation", "strategy", "goal difference [95 %]", "record", "matches", "hubs for the next"],
    rep.generations.map(g => [g.generation, g.strategy, withInterval(g), record(g),
      h("span", {}, g.matches.map((m, i) => [i ? ", " : "", matchLink(m, `${m.score[0]}–${m.score[1]}`)])),
      h("span", {}, g.hubs.length ? g.hubs.map((hb, i) => [i ? "; " : "", `${hb.play} ← ${hb.concept} `,
        hb.analysis ? h("a", { href: `/analyses.html?run=${encodeURIComponent(hb.analysis)}` }, `analysis ${hb.analysis} hub ${hb.hub}`) : "hub"])
        : "no new hub")]), i => i === 2));
}

$("#runs").addEventListener("click", ev => {
  const id = ev.target.dataset.run;
  if (id) show(id).catch(e => showMessage($("#list-msg"), "Could not load the run: " + e.message));
});
load();
