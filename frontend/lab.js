// The Lab page: connect a vision source and an output, start/stop the strategy, e-stop, drive one
// robot by hand, and watch the pitch (the live channel "lab", with the controller's overlay), the
// robots, the loop's timing and its events. Everything from the server is inserted as text.
import { $, api, fill, h, header, plotLayout, showMessage, token, viewerLink } from "/static/app.js";

header("/lab.html");
const msg = $("#msg");
let lastSeq = 0, status = null, meta = null, frame = null, viewer = null;
const timing = { t: [], age: [], ctrl: [], p50: [], p99: [] };

// -- commands ------------------------------------------------------------------------------------
async function post(path, body) {
  try {
    const opts = { method: "POST" };
    if (body) { opts.headers = { "Content-Type": "application/json" }; opts.body = JSON.stringify(body); }
    const st = await api(path, opts);
    showMessage(msg, "");
    render(st);
    return st;
  } catch (e) { showMessage(msg, `${path}: ${e.message}`); return null; }
}
$("#config").addEventListener("submit", ev => {
  ev.preventDefault();
  const d = Object.fromEntries(new FormData(ev.target).entries());
  d.vision_timeout_ms = +d.vision_timeout_ms;
  post("/api/lab/open", d).then(st => { if (st) connectLive(); });
});
$("#close").addEventListener("click", () => post("/api/lab/close"));
$("#start").addEventListener("click", () => post("/api/lab/start"));
$("#stop").addEventListener("click", () => post("/api/lab/stop"));
$("#reset").addEventListener("click", () => post("/api/lab/reset"));
const estop = () => post("/api/lab/estop");
$("#estop").addEventListener("click", estop);
document.addEventListener("keydown", ev => { if (ev.key === "Escape") { ev.preventDefault(); estop(); } });

// -- status --------------------------------------------------------------------------------------
function fmt(v, d = 3) { return v === null || v === undefined ? "—" : (+v).toFixed(d); }

function render(st) {
  status = st;
  const state = st.state || "closed";
  const badge = $("#state");
  badge.className = `state ${state}`;
  badge.textContent = state;
  $("#reason").textContent = st.reason || "";
  $("#play").textContent = st.play ? `· ${st.play}` : "";
  $("#start").disabled = !st.open || ["running", "holding", "estopped"].includes(state);
  $("#stop").disabled = !st.open || !["running", "holding"].includes(state);
  $("#reset").disabled = state !== "estopped";
  $("#open").disabled = !!st.open;
  $("#close").disabled = !st.open;
  const robots = st.robots || [];
  fill($("#robots tbody"), robots.map(r => h("tr", { dataset: { robot: r.id } },
    h("td", {}, String(r.id)), h("td", {}, r.seen ? "yes" : "no"), h("td", { class: "num" }, fmt(r.age_ms, 0)),
    h("td", {}, r.pose ? r.pose.map(v => fmt(v, 2)).join(", ") : "lost"),
    h("td", {}, r.target ? r.target.map(v => fmt(v, 2)).join(", ") : "—"),
    h("td", { class: "num" }, `${r.command[0]} / ${r.command[1]}${r.manual ? " (manual)" : ""}`),
    h("td", {}, r.battery === null ? "not reported" : `${r.battery} %`))));
  const sel = $("#manual-robot");
  if (sel.options.length !== robots.length) fill(sel, robots.map(r => h("option", { value: r.id }, `robot ${r.id}`)));
  for (const ev of st.events || []) addEvent(ev);
  if ((st.sessions || []).length) fill($("#sessions"), st.sessions.map(s => h("div", {},
    h("a", { href: `/match.html?id=${s.match_id}`, class: "session" }, `match #${s.match_id}`), ` — ${s.frames} frames, ${s.name}`)));
  const t = st.timing;
  if (t && st.open) {
    const e = t.end_to_end_ms, c = t.controller_ms, age = st.vision ? st.vision.age_ms : null;
    $("#timing-now").textContent = `vision age ${fmt(age, 1)} ms · controller p50 ${fmt(c.p50)} ms, p99 ${fmt(c.p99)} ms · ` +
      `end to end p50 ${fmt(e.p50)} ms, p99 ${fmt(e.p99)} ms · ${st.vision.frames} frames, ${st.radio.sent} commands sent`;
    pushTiming(age, c.p50, e.p50, e.p99);
  }
}

function addEvent(ev) {
  if (ev.seq <= lastSeq) return;
  lastSeq = ev.seq;
  const when = new Date(ev.t * 1000).toLocaleTimeString();
  $("#events").prepend(h("div", { class: `event ${ev.kind}` }, `${when} `, h("span", { class: "state" }, ev.kind), ` ${ev.message}`));
}

async function poll() {
  try { render(await api(`/api/lab?since=${lastSeq}`)); } catch (e) { showMessage(msg, "lab status: " + e.message); }
  setTimeout(poll, 200);
}

// -- timing chart (plotly, redrawn twice a second) -----------------------------------------------
let lastPlot = 0;
function pushTiming(age, ctrl, p50, p99) {
  const now = Date.now() / 1000;
  for (const [k, v] of [["t", now], ["age", age], ["ctrl", ctrl], ["p50", p50], ["p99", p99]]) {
    timing[k].push(v);
    if (timing[k].length > 600) timing[k].shift();
  }
  if (now - lastPlot < 1.0 || !window.Plotly || document.hidden) return;
  lastPlot = now;
  const x = timing.t.map(t => t - now);
  const line = (y, name) => ({ x, y, name, mode: "lines", type: "scatter" });
  Plotly.react($("#timing"), [line(timing.age, "vision age"), line(timing.ctrl, "controller p50"),
    line(timing.p50, "end to end p50"), line(timing.p99, "end to end p99")],
    plotLayout("Vision age and controller time", "time (s)", "ms", { margin: { l: 45, r: 10, b: 35 },
      yaxis: { rangemode: "tozero" }, legend: { orientation: "h" } }), { displayModeBar: false });
}

// -- the pitch, from the live channel ------------------------------------------------------------
let ws = null;
function connectLive() {
  if (ws && ws.readyState <= 1) return;
  ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws/live/lab?cells=0`);
  ws.onmessage = ev => {
    const m = JSON.parse(ev.data);
    if (m.type === "meta") { meta = m; if (viewer && viewer.running) { const a = $("#viewer-link"); a.hidden = false; a.href = viewerLink(viewer, "live", "lab"); } }
    else if (m.type === "frame") { frame = m; scheduleDraw(); }
  };
  ws.onclose = () => { ws = null; setTimeout(() => { if (status && status.open) connectLive(); }, 1000); };
}

// Frames arrive at up to 30 Hz; the pitch is drawn at most once per animation frame, so a slow
// machine draws fewer frames instead of queueing them.
let drawPending = false;
function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; draw(); });
}

function draw() {
  const cv = $("#pitch"), g = cv.getContext("2d");
  if (!meta) return;
  const p = meta.pitch, m = 0.12, L = p.length, W = p.width;
  const s = Math.min(cv.width / (L + 2 * m), cv.height / (W + 2 * m));
  const X = x => cv.width / 2 + x * s, Y = y => cv.height / 2 - y * s;
  g.fillStyle = "#0a3d1f"; g.fillRect(0, 0, cv.width, cv.height);
  g.strokeStyle = "#e6e9ed"; g.lineWidth = 2;
  g.strokeRect(X(-L / 2), Y(W / 2), L * s, W * s);
  g.beginPath(); g.moveTo(X(0), Y(W / 2)); g.lineTo(X(0), Y(-W / 2)); g.stroke();
  g.beginPath(); g.arc(X(0), Y(0), (p.centre_circle_radius || 0.2) * s, 0, 2 * Math.PI); g.stroke();
  for (const side of [-1, 1]) g.strokeRect(side < 0 ? X(-L / 2 - (p.goal_depth || 0.15)) : X(L / 2), Y(p.goal_width / 2), (p.goal_depth || 0.15) * s, p.goal_width * s);
  const c = frame.control;
  if (c) {
    for (const r of c.regions || []) {
      g.strokeStyle = r.met ? "rgba(62,207,142,0.8)" : "rgba(255,107,107,0.8)"; g.lineWidth = 1.5;
      g.beginPath();
      if (r.kind === "disc" && r.radius) g.arc(X(r.centre[0]), Y(r.centre[1]), r.radius * s, 0, 2 * Math.PI);
      else if (r.kind === "polygon") r.vertices.forEach(([x, y], i) => (i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y))));
      g.closePath(); g.stroke();
    }
    g.fillStyle = "rgba(0,255,255,0.35)";
    for (const [x, y] of c.candidates || []) g.fillRect(X(x) - 1.5, Y(y) - 1.5, 3, 3);
  }
  const HEX = { yellow: "#f2c230", blue: "#3fa7ff", red: "#e0474c", orange: "#f58c28", green: "#3cbe6e", white: "#ebebeb", black: "#282828", pink: "#f078be", purple: "#9664dc", cyan: "#3cc8dc" };
  const colours = meta.colours && meta.colours.every(c => HEX[c]) ? meta.colours.map(c => HEX[c])
    : meta.teams.map(t => (String(t).startsWith("yellow") ? "#f2c230" : "#3fa7ff"));
  frame.players.forEach((team, k) => team.forEach((pt, i) => {
    const tg = frame.targets && frame.targets[k] && frame.targets[k][i];
    if (pt && tg) {
      g.strokeStyle = "rgba(0,255,255,0.7)"; g.setLineDash([4, 4]);
      g.beginPath(); g.moveTo(X(pt[0]), Y(pt[1])); g.lineTo(X(tg[0]), Y(tg[1])); g.stroke(); g.setLineDash([]);
      g.strokeStyle = "#00ffff"; g.beginPath();
      g.moveTo(X(tg[0]) - 6, Y(tg[1]) - 6); g.lineTo(X(tg[0]) + 6, Y(tg[1]) + 6);
      g.moveTo(X(tg[0]) + 6, Y(tg[1]) - 6); g.lineTo(X(tg[0]) - 6, Y(tg[1]) + 6); g.stroke();
    }
    if (!pt) return;
    g.fillStyle = colours[k]; g.fillRect(X(pt[0]) - 0.0375 * s, Y(pt[1]) - 0.0375 * s, 0.075 * s, 0.075 * s);
    const heading = frame.body && frame.body[k] ? frame.body[k][i] : null;  // the robot's orientation, rad
    if (heading != null) {  // from the centre out past the front edge, as grSim and soccerwindow2 draw it
      g.strokeStyle = "#101418"; g.lineWidth = Math.max(2, 0.012 * s);
      g.beginPath(); g.moveTo(X(pt[0]), Y(pt[1]));
      g.lineTo(X(pt[0] + 0.055 * Math.cos(heading)), Y(pt[1] + 0.055 * Math.sin(heading))); g.stroke();
      g.lineWidth = 2;
    }
    g.fillStyle = "#000"; g.font = "bold 12px sans-serif"; g.textAlign = "center"; g.textBaseline = "middle";
    g.fillText(String(i), X(pt[0]), Y(pt[1]));
  }));
  if (frame.ball) { g.fillStyle = "#ff8c1a"; g.beginPath(); g.arc(X(frame.ball[0]), Y(frame.ball[1]), Math.max(4, 0.0213 * s), 0, 2 * Math.PI); g.fill(); }
  g.fillStyle = "#e6e9ed"; g.font = "13px sans-serif"; g.textAlign = "left";
  g.fillText(`${meta.teams[0]}  ·  ${meta.teams[1]}   (${frame.playmode})`, 8, 16);
}

// -- manual drive --------------------------------------------------------------------------------
let drive = null, stick = { x: 0, y: 0, held: false }, keys = new Set();
function driveSocket() {
  if (drive && drive.readyState <= 1) return drive;
  drive = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws/lab/drive?token=${encodeURIComponent(token())}`);
  drive.onclose = ev => { if (ev.code === 1008) $("#manual-state").textContent = "manual drive needs the admin token (top right)"; drive = null; };
  drive.onmessage = ev => { const m = JSON.parse(ev.data); if (m.type === "error") $("#manual-state").textContent = m.detail; };
  return drive;
}
function wheels() {
  // forward = stick up, turn = stick sideways; mixed into left/right pulses
  const max = +$("#manual-max").value;
  let fwd = stick.y, turn = stick.x;
  if ($("#manual-keys").checked && keys.size) {
    fwd = (keys.has("ArrowUp") ? 1 : 0) - (keys.has("ArrowDown") ? 1 : 0);
    turn = (keys.has("ArrowRight") ? 1 : 0) - (keys.has("ArrowLeft") ? 1 : 0);
  }
  const l = Math.max(-1, Math.min(1, fwd + turn * 0.6)), r = Math.max(-1, Math.min(1, fwd - turn * 0.6));
  return [Math.round(l * max), Math.round(r * max)];
}
function holding() { return stick.held || ($("#manual-keys").checked && keys.size > 0); }
let wasHolding = false;
setInterval(() => {
  if (holding()) {
    const s = driveSocket();
    if (s.readyState === 1) {
      const [left, right] = wheels();
      s.send(JSON.stringify({ robot: +$("#manual-robot").value, left, right }));
      $("#manual-state").textContent = `robot ${$("#manual-robot").value}: ${left} / ${right} pulses`;
    }
    wasHolding = true;
  } else if (wasHolding) {
    wasHolding = false;
    if (drive && drive.readyState === 1) drive.send(JSON.stringify({ type: "release" }));
    $("#manual-state").textContent = "released";
  }
}, 50);
$("#manual-max").addEventListener("input", e => { $("#manual-max-v").textContent = e.target.value; });
const pad = $("#joystick"), knob = $("#knob");
function moveStick(ev) {
  const b = pad.getBoundingClientRect(), R = b.width / 2;
  let x = (ev.clientX - b.left - R) / R, y = -(ev.clientY - b.top - R) / R;
  const n = Math.hypot(x, y); if (n > 1) { x /= n; y /= n; }
  stick.x = x; stick.y = y;
  knob.style.left = `${R + x * R - 23}px`; knob.style.top = `${R - y * R - 23}px`;
}
pad.addEventListener("pointerdown", ev => { stick.held = true; pad.setPointerCapture(ev.pointerId); moveStick(ev); });
pad.addEventListener("pointermove", ev => { if (stick.held) moveStick(ev); });
const letGo = () => { stick = { x: 0, y: 0, held: false }; knob.style.left = "62px"; knob.style.top = "62px"; };
pad.addEventListener("pointerup", letGo);
pad.addEventListener("pointercancel", letGo);
document.addEventListener("keydown", ev => {
  if ($("#manual-keys").checked && ev.key.startsWith("Arrow")) { ev.preventDefault(); keys.add(ev.key); }
});
document.addEventListener("keyup", ev => keys.delete(ev.key));
window.addEventListener("blur", () => { keys.clear(); letGo(); });

// -- start ---------------------------------------------------------------------------------------
(async () => {
  try {
    const opts = await api("/api/lab/options");
    fill($("#strategies"), opts.strategies.map(s => h("option", { value: s.spec, title: s.description }, s.name)));
    if (opts.strategies.some(s => s.spec === "3")) $("#strategies").value = "3";  // the example, Table 5.1
    fill($("#vision-presets"), opts.vision.map(v => h("option", { value: v.spec }, v.name)));
    fill($("#radio-presets"), opts.radio.map(v => h("option", { value: v.spec }, v.name)));
    viewer = await api("/api/viewer");
  } catch (e) { showMessage(msg, "lab options: " + e.message); }
  poll();
  connectLive();
})();
