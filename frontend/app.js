// Shared helpers for the dashboard pages (no build step: plain ES modules).
//
// Every value that comes from a log, a job or a user reaches the page as text: pages build their
// DOM with h() and fill(), which only ever create text nodes for strings (never innerHTML), and
// the server's Content-Security-Policy allows scripts from this origin only. A team called
// "<img src=x onerror=...>" is shown as those characters.
export const $ = (sel, root = document) => root.querySelector(sel);

function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === null || c === undefined || c === false) continue;
    el.append(c instanceof Node ? c : String(c));  // a string becomes a text node
  }
}

// Links are ours (paths) or the viewer's (http/https); anything else (javascript:, data:) is dropped.
export function safeHref(url) {
  const u = new URL(String(url), location.href);
  return ["http:", "https:"].includes(u.protocol) ? u.href : "#";
}

// h("a", { href: "/x", class: "c", dataset: { id: 3 }, onclick: f }, "text", child, [more]) -> element
export function h(tag, props = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(props || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "class") el.className = v;
    else if (k === "dataset") for (const [d, x] of Object.entries(v)) el.dataset[d] = String(x);
    else if (k.startsWith("on")) el.addEventListener(k.slice(2), v);
    else if (k === "href") el.setAttribute("href", safeHref(v));
    else if (k === "value" || k === "checked" || k === "selected") el[k] = v;
    else el.setAttribute(k, v === true ? "" : String(v));
  }
  append(el, children);
  return el;
}

// Replace an element's children (strings become text).
export function fill(el, ...children) {
  el.replaceChildren();
  append(el, children);
  return el;
}

export const TERMINAL = ["succeeded", "failed", "cancelled"];

// Follow a job (its server-sent events) until it ends: onProgress(job) on every update while it
// runs, onEnd(job) once when it succeeded, failed or was cancelled. A broken stream is closed,
// not retried for ever (the pages reload their lists instead).
export function followJob(id, { onProgress = () => {}, onEnd = () => {} } = {}) {
  const es = new EventSource(`/api/jobs/${encodeURIComponent(id)}/events`);
  es.addEventListener("progress", ev => {
    const j = JSON.parse(ev.data);
    if (TERMINAL.includes(j.status)) { es.close(); onEnd(j); } else onProgress(j);
  });
  es.onerror = () => es.close();
  return es;
}

export function token() { return localStorage.getItem("matchlab-token") || ""; }

export async function api(path, opts = {}) {
  const headers = Object.assign({}, opts.headers || {});
  if (token()) headers["Authorization"] = "Bearer " + token();
  const res = await fetch(path, Object.assign({}, opts, { headers }));
  let body = null;
  const text = await res.text();
  try { body = text ? JSON.parse(text) : null; } catch { body = { detail: text }; }
  if (!res.ok) {
    let detail = body && body.detail;
    if (Array.isArray(detail)) detail = detail.map(d => `${(d.loc || []).join(".")}: ${d.msg}`).join("\n");
    if (res.status === 401 && !detail) detail = "this needs the admin token (top right)";
    const err = new Error(typeof detail === "string" ? detail : (detail ? JSON.stringify(detail) : `${res.status} ${res.statusText}`));
    err.status = res.status;
    throw err;
  }
  return body;
}

export function showMessage(el, text, kind = "error") {
  fill(el, text ? h("div", { class: `msg ${kind}` }, text) : null);
}

const PAGES = [["/", "Matches"], ["/analyses.html", "Analyses & hubs"], ["/jobs.html", "Jobs"], ["/games.html", "Games"], ["/sim.html", "Simulator"], ["/lab.html", "Lab"], ["/learn.html", "Learning"], ["/docs", "API"]];

export function header(active) {
  const input = h("input", { id: "token", type: "password", placeholder: "for delete / robots", value: token() });
  input.addEventListener("change", e => localStorage.setItem("matchlab-token", e.target.value.trim()));
  document.body.prepend(h("header", {},
    h("span", { class: "brand" }, "⚽ matchlab"),
    h("nav", {}, PAGES.map(([href, label]) => h("a", { href, class: href === active ? "active" : "" }, label))),
    h("label", { class: "token" }, "admin token ", input)));
}

export function makeSortable(table, getRows, render) {
  // getRows() returns the current array of row objects; render(rows) redraws tbody.
  // Header cells carry data-key (and data-desc to sort descending first).
  let key = null, dir = 1;
  table.querySelectorAll("th[data-key]").forEach(th => {
    th.classList.add("sortable");
    th.addEventListener("click", () => {
      const k = th.dataset.key;
      dir = key === k ? -dir : (th.dataset.desc ? -1 : 1);
      key = k;
      table.querySelectorAll("th").forEach(x => x.classList.remove("sorted-asc", "sorted-desc"));
      th.classList.add(dir > 0 ? "sorted-asc" : "sorted-desc");
      const rows = getRows();
      rows.sort((a, b) => (a[k] > b[k] ? 1 : a[k] < b[k] ? -1 : 0) * dir);
      render(rows);
    });
  });
}

// A definition list [[term, value], ...] where a value is text or nodes.
export function facts(el, pairs) {
  fill(el, pairs.map(([k, v]) => [h("dt", {}, k), h("dd", {}, v)]));
}

// A table of text cells.
export function table(heads, rows, numeric = () => true) {
  return h("table", {}, h("thead", {}, h("tr", {}, heads.map(x => h("th", {}, x)))),
    h("tbody", {}, rows.map(r => h("tr", {}, r.map((c, i) => h("td", { class: numeric(i) ? "num" : "" }, c))))));
}

// -- viewer and plots (match page) ------------------------------------------------------------

// Address of the browser viewer (GET /api/viewer gives host and port) showing a match or a live
// channel, optionally at a frame. viser's client drops the page's query from its websocket URL,
// so the selection travels in the websocket path (?websocket=ws://HOST:PORT/KIND/KEY[/FRAME]).
export function viewerLink(viewer, kind, key, frame = null) {
  const host = ["0.0.0.0", "::", ""].includes(viewer.host) ? location.hostname : viewer.host;
  const k = encodeURIComponent(key);
  const at = frame == null ? "" : `/${frame}`;
  return `http://${host}:${viewer.port}/?${kind}=${k}${frame == null ? "" : `&frame=${frame}`}` +
    `&websocket=ws://${host}:${viewer.port}/${kind}/${k}${at}`;
}

// plotly renders trace names, titles and hover texts as (a subset of) HTML: escape what comes
// from data before handing it over.
export function plotText(s) {
  return String(s ?? "").replace(/[&<>"']/g, c => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));
}

// Dark plotly layout matching style.css; `extra` is merged on top (one level deep for axes).
export function plotTheme(extra = {}) {
  const axis = { gridcolor: "#253140", zerolinecolor: "#3a4a5c", linecolor: "#3a4a5c" };
  const base = { paper_bgcolor: "#182029", plot_bgcolor: "#0f1419", font: { color: "#c9d2dc", size: 12 },
                 xaxis: { ...axis }, yaxis: { ...axis } };
  const out = { ...base, ...extra };
  for (const a of ["xaxis", "yaxis", "yaxis2"]) if (extra[a]) out[a] = { ...axis, ...extra[a] };
  return out;
}

// Every plot's layout: a title and both axes named. plotly.js 3+ (the one the plotly pip package
// ships, served at /vendor/plotly.min.js) ignores plain-string titles, so they are always objects.
export function plotLayout(title, xTitle, yTitle, extra = {}) {
  const out = plotTheme(extra);
  const margin = Object.assign({ l: 60, r: 15, b: 45 }, extra.margin || {});
  margin.t = Math.max(margin.t ?? 0, 40);
  out.margin = margin;
  out.title = { text: plotText(title), x: 0.01, xanchor: "left", font: { size: 14 } };
  out.xaxis = Object.assign({}, out.xaxis, { title: { text: plotText(xTitle) } });
  out.yaxis = Object.assign({}, out.yaxis, { title: { text: plotText(yTitle) } });
  return out;
}
