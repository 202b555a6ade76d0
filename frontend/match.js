// The match page: facts, viewer links, events timeline and the spatial report (thesis Figs. 3.17-3.18).
import { $, api, facts, fill, h, header, showMessage, plotLayout, plotText, token, viewerLink } from "/static/app.js";

header("/");
const id = new URLSearchParams(location.search).get("id");
const COLORS = { left: "#f2c230", right: "#e0474c", neutral: "#8a96a3" };
let match = null, viewer = null;

function fmtTime(s) {
  const m = Math.floor(s / 60);
  return `${String(m).padStart(2, "0")}:${(s - 60 * m).toFixed(1).padStart(4, "0")}`;
}

async function loadMatch() {
  if (!id || !/^\d+$/.test(id)) {
    showMessage($("#page-msg"), "No match given: open a match from the list (match.html?id=NUMBER).");
    return false;
  }
  try { match = await api(`/api/matches/${id}`); }
  catch (e) {
    showMessage($("#page-msg"), e.status === 404 ? `Match #${id} is not stored (it may have been deleted).` : `Could not load match #${id}: ${e.message}`);
    return false;
  }
  document.title = `matchlab — ${match.teams[0]} ${match.score[0]}–${match.score[1]} ${match.teams[1]}`;
  // the teams' own colours (the log's, or the league's: blue and yellow robots) on the whole page
  if (match.colours_rgb) {
    [COLORS.left, COLORS.right] = match.colours_rgb;
    document.documentElement.style.setProperty("--left", COLORS.left);
    document.documentElement.style.setProperty("--right", COLORS.right);
  }
  $("#watch-live").textContent = `Watch as live (${liveRate()} Hz, the log's rate)`;
  fill($("#title"), h("span", { class: "team-left" }, match.teams[0]), ` ${match.score[0]} – ${match.score[1]} `,
       h("span", { class: "team-right" }, match.teams[1]));
  const duration = match.frames / match.frame_rate_hz;
  facts($("#facts"), [
    ["League", [match.league, " ", h("span", { class: "muted" }, `${match.format} v${match.format_version}`)]],
    ["Frames", `${match.frames} at ${match.frame_rate_hz} Hz (${fmtTime(duration)})`],
    ["Pitch", `${match.pitch.length} × ${match.pitch.width} m, goal ${match.pitch.goal_width} m`],
    ["Players", `${match.players[0].filter(Boolean).length} v ${match.players[1].filter(Boolean).length}`],
    ["Played", (match.played_at || "unknown").replace("T", " ")],
    ["File", [match.name, " ", h("span", { class: "muted" }, `${match.sha256.slice(0, 12)}…`)]],
  ]);
  $("#content").hidden = false;
  return true;
}

async function loadViewer() {
  const btn = $("#open-viewer");
  try { viewer = await api("/api/viewer"); } catch { viewer = { running: false }; }
  if (!viewer.running) {
    btn.removeAttribute("href");
    btn.classList.add("disabled");
    $("#viewer-note").textContent = "the viewer is not running (see the server log)";
    return;
  }
  btn.href = viewerLink(viewer, "match", id);
  $("#viewer-note").textContent = `viewer on port ${viewer.port}`;
}

function clipLinks() {
  const start = Math.max(0, parseInt($("#clip-start").value || "0", 10));
  const stop = Math.max(start + 1, parseInt($("#clip-stop").value || "1", 10));
  for (const fmt of ["mp4", "gif"]) {
    $(`#clip-${fmt}`).href = `/api/matches/${id}/export.${fmt}?start=${start}&stop=${stop}&overlays=cells,trees,owner,numbers`;
  }
}

// A clip is made by POST (a job: 202, which we follow; 200 when it is made already), then
// fetched by GET of the same URL.
async function fetchClip(fmt) {
  const url = $(`#clip-${fmt}`).href;
  const auth = token() ? { Authorization: "Bearer " + token() } : {};
  const made = await fetch(url, { method: "POST", headers: auth });
  if (made.status === 202) {
    const job = (await made.json()).job;
    showMessage($("#clip-msg"), `rendering the clip as job #${job.id}…`, "info");
    await followJob(job.id);
  } else if (!made.ok) {
    let detail = `the clip could not be made (${made.status})`;
    try { detail = (await made.json()).detail || detail; } catch {}
    throw new Error(typeof detail === "string" ? detail : JSON.stringify(detail));
  }
  const r = await fetch(url, { headers: auth });
  if (!r.ok) throw new Error(`the clip could not be fetched (${r.status})`);
  return await r.blob();
}

async function followJob(id) {
  for (;;) {
    const j = await api(`/api/jobs/${id}`);
    if (j.status === "succeeded") return j;
    if (["failed", "cancelled"].includes(j.status)) throw new Error(`job #${id} ${j.status}: ${j.error || ""}`);
    showMessage($("#clip-msg"), `rendering the clip as job #${id}: ${(100 * j.progress).toFixed(0)} %`, "info");
    await new Promise(done => setTimeout(done, 1000));
  }
}

// The exported MP4 is H.264, which every browser plays: preview the clip before downloading it.
async function playClip() {
  const video = $("#clip-video");
  showMessage($("#clip-msg"), "rendering the clip…", "info");
  let blob;
  try { blob = await fetchClip("mp4"); } catch (e) { showMessage($("#clip-msg"), e.message); video.hidden = true; return; }
  video.onloadeddata = () => showMessage($("#clip-msg"), "");
  video.onerror = () => { showMessage($("#clip-msg"), "the clip could not be played"); video.hidden = true; };
  if (video.src.startsWith("blob:")) URL.revokeObjectURL(video.src);
  video.src = URL.createObjectURL(blob);
  video.hidden = false;
  video.play().catch(() => {});
}

async function downloadClip(ev) {
  ev.preventDefault();
  const fmt = ev.currentTarget.id.endsWith("gif") ? "gif" : "mp4";
  showMessage($("#clip-msg"), `rendering the ${fmt.toUpperCase()}…`, "info");
  try {
    const blob = await fetchClip(fmt);
    const a = h("a", { download: new URL($(`#clip-${fmt}`).href).pathname.split("/").pop().replace("export", `match-${id}`) });
    a.href = URL.createObjectURL(blob);
    document.body.append(a);
    a.click();
    a.remove();
    showMessage($("#clip-msg"), "");
  } catch (e) { showMessage($("#clip-msg"), e.message); }
}

// "Watch as live" plays the log at its own frame rate, as its source produced it (a 10 Hz
// RoboCup log at 10 Hz, a 31.25 Hz Mirosot log at 31.25 Hz), at 1x.
function liveRate() { return Math.min(240, Math.round(match.frame_rate_hz * 100) / 100); }

async function watchLive() {
  const name = `replay-${id}`;
  showMessage($("#live-msg"), "");
  let channel;
  try {
    channel = await api("/api/live/replay", { method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ match_id: Number(id), channel: name, rate_hz: liveRate() }) });
  } catch (e) {
    if (e.status !== 409) { showMessage($("#live-msg"), `Could not start the live replay: ${e.message}`); return; }
    channel = await api(`/api/live/${name}`);
  }
  const link = viewer && viewer.running ? viewerLink(viewer, "live", channel.name) : null;
  fill($("#live-msg"), "channel ", h("code", {}, channel.name), " running",
       link ? [" · ", h("a", { href: link, target: "_blank", rel: "noopener" }, "open it in the viewer")] : null,
       " · ", h("a", { href: "#", id: "stop-live" }, "stop"));
  $("#stop-live").addEventListener("click", async ev => {
    ev.preventDefault();
    try { await api(`/api/live/${name}`, { method: "DELETE" }); $("#live-msg").textContent = "stopped"; }
    catch (e) { $("#live-msg").textContent = e.message; }
  });
  if (link) window.open(link, "_blank", "noopener");
}

async function loadEvents() {
  let tl;
  try { tl = await api(`/api/matches/${id}/timeline`); }
  catch (e) { showMessage($("#events-msg"), `Events could not be detected: ${e.message}`); return; }
  const c = tl.counts;
  $("#event-counts").textContent = `${c.goal} goals · ${c.shot} shots · ${c.pass} passes · ${c.kick_off} kick-offs`;
  if (!tl.moments.length) { showMessage($("#events-msg"), "No events found in this match.", "ok"); return; }
  showMessage($("#events-msg"), "");
  const lanes = ["pass", "shot", "goal", "kick_off"];
  const traces = [];
  for (const kind of lanes) {
    for (const team of [0, 1, -1]) {
      const ms = tl.moments.filter(m => m.kind === kind && m.team === team);
      if (!ms.length) continue;
      const side = team === 0 ? "left" : team === 1 ? "right" : "neutral";
      const name = plotText(team < 0 ? kind.replace("_", "-") : `${kind.replace("_", "-")} ${match.teams[team]}`);
      traces.push({
        type: "scatter", mode: "markers", name, x: ms.map(m => m.t / 60), y: ms.map(() => kind.replace("_", "-")),
        customdata: ms.map(m => m.frame),
        text: ms.map(m => `${kind.replace("_", "-")} ${team >= 0 ? plotText(match.teams[team]) : ""} ${plotText(m.label)}<br>cycle ${m.cycle} · ${fmtTime(m.t)}`),
        hovertemplate: "%{text}<extra></extra>",
        marker: { color: COLORS[side], size: kind === "goal" ? 13 : kind === "pass" ? 6 : 9,
                  symbol: ms.map(m => kind === "goal" ? "star" : m.label === "lost" ? "circle-open" : "circle") },
      });
    }
  }
  const layout = plotLayout("Events over the match (click one to open the viewer there)", "minutes", "event", {
    height: 250, margin: { l: 70, r: 10, b: 40 },
    yaxis: { categoryorder: "array", categoryarray: lanes.map(k => k.replace("_", "-")) }, showlegend: false });
  await Plotly.newPlot("events-plot", traces, layout, { displaylogo: false, responsive: true });
  $("#events-plot").on("plotly_click", ev => {
    const frame = ev.points && ev.points[0] && ev.points[0].customdata;
    if (frame != null && viewer && viewer.running) window.open(viewerLink(viewer, "match", id, frame), "_blank", "noopener");
  });
}

async function loadSpace() {
  showMessage($("#space-msg"), "Computing team space for every frame… (once per match; stored afterwards)", "ok");
  let out;
  try { out = await api(`/api/matches/${id}/space`); }
  catch (e) { showMessage($("#space-msg"), `The spatial report could not be computed: ${e.message}`); return; }
  showMessage($("#space-msg"), "");
  const r = out.report;
  const dt = 1 / match.frame_rate_hz;
  const pct = v => v == null ? "—" : `${v.toFixed(1)} %`;
  const corr = v => v == null ? "—" : v.toFixed(2);
  const pair = v => [h("span", { class: "team-left" }, pct(v[0])), " / ", h("span", { class: "team-right" }, pct(v[1]))];
  facts($("#space-facts"), [
    ["Average team area", [pair(r.team_area_mean_pct), ` of ${out.pitch_area_m2.toFixed(0)} m²`]],
    ["Largest team area", pair(r.team_area_max_pct)],
    ["Possession margin", pct(r.possession_margin_pct)],
    ["Area follows the ball", ["best lag ", h("strong", {}, `${r.ball_area_lag_frames} frames`),
      ` (${(r.ball_area_lag_frames * dt).toFixed(1)} s), r = ${corr(r.ball_area_corr)}; at lag 0 r = ${corr(r.ball_area_corr_lag0)}`]],
    ["Frames counted", `${r.frames} of open play (${r.frames_excluded} excluded: stopped clock, kick-offs, goals)`],
  ]);
  if (!r.series_frame.length) { showMessage($("#space-msg"), "No frames of open play to plot.", "ok"); return; }

  const lag = r.ball_area_lag_frames;
  const series = [
    { type: "scatter", mode: "lines", name: "ball x (m)", x: r.series_frame, y: r.series_ball_x, line: { color: "#e6e9ed", width: 1 }, connectgaps: false },
    { type: "scatter", mode: "lines", name: `${plotText(match.teams[0])} area (%)`, x: r.series_frame, y: r.series_left_area_pct, yaxis: "y2", line: { color: COLORS.left, width: 1.5 }, connectgaps: false },
    { type: "scatter", mode: "lines", name: `area shifted back ${lag} frames (best lag, r = ${corr(r.ball_area_corr)})`, x: r.series_frame.map(f => f - lag), y: r.series_left_area_pct, yaxis: "y2", line: { color: COLORS.left, width: 1, dash: "dot" }, visible: "legendonly" },
  ];
  const seriesLayout = plotLayout("Ball position and team area over time (Fig. 3.18)", "cycle", "ball x (m)", {
    height: 360, margin: { l: 55, r: 55, t: 40, b: 90 }, legend: { orientation: "h", y: -0.3 },
    yaxis: { zeroline: true },
    yaxis2: { title: { text: "area (% of pitch)" }, overlaying: "y", side: "right", range: [0, 100], showgrid: false,
              tickmode: "linear", tick0: 0, dtick: 20 },
  });
  const edges = r.histogram_edges_pct;
  const centres = edges.slice(0, -1).map((e, i) => (e + edges[i + 1]) / 2);
  const hist = [0, 1].map(s => ({ type: "bar", name: plotText(match.teams[s]), x: centres, y: s ? r.histogram_right : r.histogram_left,
    marker: { color: s ? COLORS.right : COLORS.left } }));
  const histLayout = plotLayout("How often each team held how much of the pitch (Fig. 3.17)", "team area (% of pitch)", "frames",
    { height: 360, barmode: "group", bargap: 0.1, margin: { l: 55, r: 15, t: 40, b: 90 },
      legend: { orientation: "h", y: -0.3 }, xaxis: { range: [0, 100] } });
  const cfg = { displaylogo: false, responsive: true };
  await Plotly.newPlot("series-plot", series, seriesLayout, cfg);
  await Plotly.newPlot("hist-plot", hist, histLayout, cfg);
}

// -- team statistics and pitch maps ---------------------------------------------------------

async function loadStats() {
  let ev;
  try { ev = await api(`/api/matches/${id}/events`); }
  catch (e) { showMessage($("#stats-msg"), `Team statistics could not be computed: ${e.message}`); return; }
  showMessage($("#stats-msg"), "");
  const [a, b] = ev.teams;
  const pct = (x, n) => n ? `${(100 * x / n).toFixed(0)} %` : "–";
  const rows = [
    ["Goals", a.goals, b.goals],
    ["Shots", a.shots, b.shots],
    ["Passes", a.passes, b.passes],
    ["Completed passes", `${a.successful_passes} (${pct(a.successful_passes, a.passes)})`,
                         `${b.successful_passes} (${pct(b.successful_passes, b.passes)})`],
    ["Possession", `${a.possession_pct.toFixed(1)} %`, `${b.possession_pct.toFixed(1)} %`],
  ];
  fill($("#team-stats"), h("table", { id: "team-stats-table" },
    h("thead", {}, h("tr", {}, h("th", {}, ""), h("th", { class: "num team-left" }, match.teams[0]),
                                h("th", { class: "num team-right" }, match.teams[1]))),
    h("tbody", {}, rows.map(([k, x, y]) => h("tr", {}, h("th", {}, k), h("td", { class: "num" }, x),
                                                 h("td", { class: "num" }, y))))));
}

// The pitch's markings as plotly shapes (x along the length, the left team defends x < 0).
function pitchShapes(p) {
  const L = p.length / 2, W = p.width / 2, g = p.goal_width / 2, d = p.length / 45, line = { color: "#c9d2dc", width: 1 };
  const r = Math.min(p.width, p.length) * 0.135;  // the centre circle: 9.15 m of 68 m
  return [
    { type: "rect", x0: -L, y0: -W, x1: L, y1: W, line, layer: "below" },
    { type: "line", x0: 0, y0: -W, x1: 0, y1: W, line, layer: "below" },
    { type: "circle", x0: -r, y0: -r, x1: r, y1: r, line, layer: "below" },
    { type: "rect", x0: -L - d, y0: -g, x1: -L, y1: g, line: { color: "#ffffff", width: 2 }, layer: "below" },
    { type: "rect", x0: L, y0: -g, x1: L + d, y1: g, line: { color: "#ffffff", width: 2 }, layer: "below" },
  ];
}

function pitchLayout(title, extra = {}) {
  const p = match.pitch, m = p.length / 20;
  return plotLayout(title, `x (m): ${match.teams[0]} defends the left goal`, "y (m)", Object.assign({
    height: 380, margin: { l: 50, r: 15, t: 40, b: 95 }, shapes: pitchShapes(p), legend: { orientation: "h", y: -0.3 },
    xaxis: { range: [-p.length / 2 - m, p.length / 2 + m], zeroline: false, showgrid: false, constrain: "domain" },
    yaxis: { range: [-p.width / 2 - m, p.width / 2 + m], zeroline: false, showgrid: false, scaleanchor: "x" },
  }, extra));
}

// Segments [x0, y0, x1, y1] as one line trace (null between segments).
function segmentsTrace(segs, name, color, dash) {
  const x = [], y = [];
  for (const [x0, y0, x1, y1] of segs) { x.push(x0, x1, null); y.push(y0, y1, null); }
  return { type: "scatter", mode: "lines", name, x, y, line: { color, width: 1.2, dash }, hoverinfo: "skip", opacity: 0.85 };
}

async function loadPitchMaps() {
  let pm;
  try { pm = await api(`/api/matches/${id}/pitch-maps`); }
  catch (e) { showMessage($("#pitch-msg"), `The pitch maps could not be computed: ${e.message}`); return; }
  showMessage($("#pitch-msg"), "");
  const name = s => plotText(match.teams[s]);
  const colour = s => (s ? COLORS.right : COLORS.left);
  const cfg = { displaylogo: false, responsive: true };
  const passes = [];
  for (const s of [0, 1]) {
    const t = pm.teams[s], done = t.passes.filter((_, i) => t.pass_success[i]), lost = t.passes.filter((_, i) => !t.pass_success[i]);
    passes.push(segmentsTrace(done, `${name(s)} completed (${done.length})`, colour(s), "solid"));
    passes.push(segmentsTrace(lost, `${name(s)} failed (${lost.length})`, colour(s), "dot"));
    passes.push({ type: "scatter", mode: "markers", showlegend: false, hoverinfo: "skip", x: t.passes.map(q => q[0]),
                  y: t.passes.map(q => q[1]), marker: { color: colour(s), size: 4 } });
  }
  const shots = [0, 1].map(s => {
    const t = pm.teams[s];
    return { type: "scatter", mode: "markers", name: `${name(s)} shots (${t.shots.length}, ${t.shot_scored.filter(Boolean).length} scored)`,
             x: t.shots.map(q => q[0]), y: t.shots.map(q => q[1]), text: t.shot_scored.map(g => (g ? "goal" : "no goal")),
             hovertemplate: "%{text}<extra></extra>",
             marker: { color: colour(s), size: t.shot_scored.map(g => (g ? 16 : 10)), symbol: t.shot_scored.map(g => (g ? "star" : "circle-open")),
                       line: { width: 2, color: colour(s) } } };
  });
  const cx = pm.edges_x.slice(0, -1).map((e, i) => (e + pm.edges_x[i + 1]) / 2);
  const cy = pm.edges_y.slice(0, -1).map((e, i) => (e + pm.edges_y[i + 1]) / 2);
  // the colour scale stops at the 95th percentile of the occupied zones: a goalkeeper's one zone
  // would otherwise leave the rest of the team's pitch dark
  const top = z => { const v = z.flat().filter(x => x > 0).sort((a, b) => a - b); return v.length ? v[Math.floor(0.95 * (v.length - 1))] : 1; };
  const heat = s => [{ type: "heatmap", x: cx, y: cy, z: cy.map((_, j) => pm.teams[s].heat_pct.map(row => row[j])),
    zmin: 0, zmax: top(pm.teams[s].heat_pct),
    colorscale: [[0, "rgba(15,20,25,0)"], [1, colour(s)]], colorbar: { title: { text: "% of time" }, thickness: 12 },
    hovertemplate: "%{z:.1f} % of the time<extra></extra>" }];
  await Promise.all([
    Plotly.newPlot("pass-map", passes, pitchLayout("Pass map: kick to arrival, completed (solid) and failed (dotted)"), cfg),
    Plotly.newPlot("shot-map", shots, pitchLayout("Shot map: where the ball was at each shot (stars scored)"), cfg),
    Plotly.newPlot("heat-left", heat(0), pitchLayout(`Heat map: where ${name(0)}'s players stood (open play)`), cfg),
    Plotly.newPlot("heat-right", heat(1), pitchLayout(`Heat map: where ${name(1)}'s players stood (open play)`), cfg),
  ]);
}

// Controlled matches (a control-match job or `matchlab control match --store`): Table 5.6's figures.
async function loadControl() {
  if (!match.controlled) return;
  let c;
  try { c = await api(`/api/control/matches/${id}`); } catch { return; }
  const s = c.summary, lat = s.latency || {};
  $("#control").hidden = false;
  facts($("#control-facts"), [["Strategy", s.strategy], ["Method", h("code", {}, s.method)],
    ["Targets met the representative", `${s.targets_met_pct} % of the frames in play`],
    ["Controller latency", `p50 ${lat.p50_ms} ms, p99 ${lat.p99_ms} ms over ${lat.frames} frames`]]);
  fill($("#control-table tbody"), s.reproduction.map(r => h("tr", {},
    h("td", {}, r.play), h("td", { class: "num" }, r.frames),
    h("td", { class: "num" }, `${r.frames_reproduced.toFixed(1)} %`), h("td", { class: "num" }, `${r.variables_met.toFixed(1)} %`),
    h("td", {}, h("code", {}, r.variables.map(v => `${v.label}${v.relation}${v.robots}: ${v.mean.toFixed(2)}`).join("  "))))));
}

async function main() {
  if (typeof Plotly === "undefined") {
    showMessage($("#page-msg"), "plotly.js did not load (/vendor/plotly.min.js); plots are unavailable.");
  }
  if (!(await loadMatch())) return;
  await loadViewer();
  clipLinks();
  $("#clip-play").addEventListener("click", playClip);
  $("#clip-mp4").addEventListener("click", downloadClip);
  $("#clip-gif").addEventListener("click", downloadClip);
  $("#clip-start").addEventListener("input", clipLinks);
  $("#clip-stop").addEventListener("input", clipLinks);
  $("#watch-live").addEventListener("click", watchLive);
  if (typeof Plotly === "undefined") { loadStats(); return; }
  await Promise.all([loadStats(), loadPitchMaps(), loadEvents(), loadSpace(), loadControl()]);
}

main();
