// The matches page: upload, list (filter, sort), delete.
import { $, api, fill, h, header, showMessage, makeSortable } from "/static/app.js";

header("/");
let rows = [];

function render(list) {
  fill($("#matches tbody"), list.map(m => h("tr", { dataset: { id: m.id } },
    h("td", {}, m.id),
    h("td", { class: "team-left" }, h("a", { href: `/match.html?id=${m.id}` }, m.left)),
    h("td", {}, h("strong", {}, `${m.score[0]} – ${m.score[1]}`)),
    h("td", { class: "team-right" }, m.right),
    h("td", {}, m.league, " ", h("span", { class: "muted" }, `${m.format} v${m.format_version}`)),
    h("td", { class: "num" }, m.frames),
    h("td", { class: "muted" }, (m.played_at || m.created_at || "").replace("T", " ").slice(0, 16)),
    h("td", {}, h("a", { href: `/match.html?id=${m.id}` }, "open"), " ",
      h("button", { class: "danger", dataset: { delete: m.id } }, "delete")))));
  $("#empty").hidden = list.length > 0;
  $("#count").textContent = `${list.length} match${list.length === 1 ? "" : "es"}`;
}

async function load() {
  try {
    const team = $("#filter-team").value.trim();
    const page = await api(`/api/matches?limit=500${team ? "&team=" + encodeURIComponent(team) : ""}`);
    rows = page.items.map(m => Object.assign(m, { left: m.teams[0], right: m.teams[1], score_text: m.score.join("-"),
                                                  date: m.played_at || m.created_at }));
    render(rows);
    showMessage($("#list-msg"), "");
  } catch (e) { showMessage($("#list-msg"), "Could not load matches: " + e.message); }
}

$("#upload").addEventListener("submit", async ev => {
  ev.preventDefault();
  const file = $("#file").files[0];
  if (!file) return;
  const fd = new FormData(); fd.append("file", file);
  $("#upload-button").disabled = true;
  showMessage($("#upload-msg"), `Uploading ${file.name}…`, "ok");
  try {
    const res = await api("/api/matches", { method: "POST", body: fd });
    const m = res.match;
    showMessage($("#upload-msg"), `${res.created ? "Stored" : "Already stored"}: ${m.teams[0]} ${m.score[0]}-${m.score[1]} ${m.teams[1]} (${m.frames} frames)`, "ok");
    $("#file").value = "";
    load();
  } catch (e) {
    showMessage($("#upload-msg"), e.status === 401 ? "Uploading needs the admin token here (top right; it is in var/token)."
                                                     : `Upload failed: ${e.message}`);
  } finally { $("#upload-button").disabled = false; }
});

$("#matches").addEventListener("click", async ev => {
  const id = ev.target.dataset.delete;
  if (!id) return;
  if (!confirm(`Delete match #${id} and everything computed from it?`)) return;
  try { await api(`/api/matches/${id}`, { method: "DELETE" }); load(); }
  catch (e) { showMessage($("#list-msg"), e.status === 401 ? "Deleting needs the admin token (top right; it is in var/token)." : e.message); }
});
let typing = null;
$("#filter-team").addEventListener("input", () => { clearTimeout(typing); typing = setTimeout(load, 250); });
makeSortable($("#matches"), () => rows, render);
load();
