// The Canvas-GUI page: live Canvas, gestures -> tool calls, forms, episode controls, recorded episodes.
"use strict";

const $ = (id) => document.getElementById(id);
const token = new URLSearchParams(location.search).get("token") || "";
const waa = (window.waa = {
  role: null, view: null, frames: 0, awaiting: false, preview: null, staged: null, latencyMs: [],
  refs: { point: [], region: [], seed: [], action: [] }, errors: [], recorded: null, ended: null, trace: null, traces: [],
});
let ws, pendingView = null, dragStart = null, previewSeq = 0, previewBusy = false, previewNext = null;

function api(path) {
  return fetch(path, { headers: { "X-WAA-Token": token } }).then((r) => r.json());
}
function send(msg) { ws.send(JSON.stringify(msg)); }
function canAct() { return waa.role === "control" && waa.awaiting; }
function call(name, args) {
  if (!canAct()) { showError(waa.role !== "control" ? "this page only watches" : "the episode is not waiting for you"); return; }
  send({ type: "call", name, arguments: args || {} });
  waa.awaiting = false;
  setStatus();
}
function showError(m) {
  waa.errors.push(m);
  $("feedback").innerHTML = `<span class="bad">${escapeHtml(m)}</span>`;
}
function escapeHtml(s) { return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c])); }

function setStatus(text) {
  const s = $("status");
  const v = waa.view;
  const waiting = waa.role === "control" ? "your call" : "waiting for the person in control";
  s.textContent = text || (v ? `turn ${v.turn} · ${waa.awaiting ? waiting : v.paused ? "paused" : "working…"}` : "no episode");
  s.className = "badge" + (waa.awaiting ? " awaiting" : "");
  for (const b of document.querySelectorAll("#quick button, .send-tool")) b.disabled = !canAct();
  for (const b of document.querySelectorAll("#start, #stop, #pause, #resume, #take-over, #hand-back, #continue-human, #continue-agent"))
    b.disabled = waa.role !== "control";
}

function connect() {
  ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws?token=${encodeURIComponent(token)}`);
  ws.binaryType = "arraybuffer";
  ws.onmessage = (ev) => (typeof ev.data === "string" ? onJson(JSON.parse(ev.data)) : onFrame(ev.data));
  ws.onclose = (ev) => { $("role").textContent = `disconnected (${ev.code})`; $("role").className = "badge"; };
}

function onJson(m) {
  switch (m.type) {
    case "hello": case "role":
      if (m.state && !$("task").value) { $("task").value = m.state.task; $("init").value = m.state.init; }
      waa.role = m.role;
      $("role").textContent = m.role === "control" ? "you control" : "watching (read-only)";
      $("role").className = "badge " + m.role;
      setStatus();
      break;
    case "view": pendingView = m; break;
    case "turn": logLine(m.ok ? "ok" : "bad", m.message, m.tool); break;
    case "preview": onPreview(m); break;
    case "latency": if (m.ms !== null) { waa.latencyMs.push(m.ms); $("latency").textContent = `Canvas → page ${m.ms.toFixed(0)} ms`; } break;
    case "episode_start":
      if (!m.handover) $("log").innerHTML = "";
      waa.ended = null; waa.trace = m.out; waa.traces.push(m.out);
      setStatus("starting " + m.pilot + "…");
      break;
    case "episode_end":
      if (m.continued_in) {  // a hand-over: this trace ends here, a branch of it goes on
        waa.awaiting = false; clearStaged();
        logLine("handover", `${m.reason} — continues in a new trace`);
        break;
      }
      waa.ended = m; waa.awaiting = false; clearStaged(); setStatus(`ended: ${m.success ? "SUCCESS" : "failure"} (${m.terminated_by})`);
      $("feedback").innerHTML = `episode ended — ${m.success ? '<span class="ok">success</span>' : '<span class="bad">' + escapeHtml(m.reason || "failure") + "</span>"}<br><span class="dim">${escapeHtml(m.out)}</span>`;
      break;
    case "pilot_state": if (waa.view) waa.view.paused = m.paused; setStatus(); break;
    case "branched": $("log").innerHTML = ""; break;
    case "error":
      if (m.request === "preview_drag") onPreview({ ok: false, error: m.message, id: m.id });
      else showError(m.message);
      break;
  }
}

function logLine(cls, message, tool) {
  const li = document.createElement("li");
  li.innerHTML = tool ? `<span class="${cls}">${escapeHtml(tool)}</span> ${escapeHtml(message)}` : `<span class="${cls}">${escapeHtml(message)}</span>`;
  $("log").appendChild(li);
  li.scrollIntoView({ block: "nearest" });
}

function onFrame(buf) {
  const seq = new DataView(buf).getUint32(0);
  const img = $("canvas");
  const v = pendingView && pendingView.seq === seq ? pendingView : waa.view;
  const url = URL.createObjectURL(new Blob([new Uint8Array(buf, 4)], { type: (v && v.image_type) || "image/bmp" }));
  img.onload = () => {
    URL.revokeObjectURL(url);
    if (v && !v.replay) send({ type: "frame_ack", seq, t_client: Date.now() });
    waa.frames += 1;
    applyView(v);
  };
  img.src = url;
}

function applyView(v) {
  const first = !waa.view || JSON.stringify(waa.view.tools) !== JSON.stringify(v.tools);
  waa.view = v;
  waa.awaiting = v.awaiting;
  const ov = $("overlay"), img = $("canvas");
  ov.width = img.naturalWidth; ov.height = img.naturalHeight;
  ov.style.width = img.width + "px"; ov.style.height = img.height + "px";
  clearStaged();
  $("instruction").textContent = v.instruction;
  $("context").textContent = v.context;
  refsFromContext(v.context);
  if (v.feedback) {
    $("feedback").innerHTML = `<span class="${v.feedback.ok ? "ok" : "bad"}">${v.feedback.ok ? "ok" : "refused"}</span> ${escapeHtml(v.feedback.message)}`;
    noteRefs(v.feedback.data || {});
  }
  if (first) buildToolForms($("tools"), v.tools, call);
  setStatus();
}

// The control context lists the valid references and the pending action (also after a branch).
function refsFromContext(text) {
  const valid = (text.match(/VALID REFERENCES:(.*)/) || [])[1] || "";
  for (const k of ["point", "region", "action"]) {
    const ids = [...valid.matchAll(new RegExp(`\\b${k}_\\d+`, "g"))].map((m) => m[0]);
    waa.refs[k] = waa.refs[k].filter((id) => ids.includes(id));
    for (const id of ids) if (!waa.refs[k].includes(id)) waa.refs[k].push(id);
  }
  const pending = (text.match(/PENDING ACTION:\s*(action_\d+)/) || [])[1];
  if (pending) waa.refs.action = waa.refs.action.filter((id) => id !== pending).concat([pending]);
  noteRefs({});
}

function noteRefs(d) {
  for (const k of ["point", "region", "action"]) {
    const id = d[k + "_id"];
    if (id) waa.refs[k] = waa.refs[k].filter((x) => x !== id).concat([id]);
  }
  if (Array.isArray(d.seeds)) waa.refs.seed = d.seeds.map((s) => s.seed_id);
  const last = (k) => waa.refs[k][waa.refs[k].length - 1] || "—";
  $("refs").innerHTML = `last point <code id="ref-point">${last("point")}</code> region <code id="ref-region">${last("region")}</code>
    action <code id="ref-action">${last("action")}</code> seeds <code id="ref-seeds">${waa.refs.seed.join(", ") || "—"}</code>`;
}

// ---------------------------------------------------------------- gestures on the Canvas
function canvasXY(ev) {
  const ov = $("overlay"), r = ov.getBoundingClientRect();
  return [((ev.clientX - r.left) * ov.width) / r.width, ((ev.clientY - r.top) * ov.height) / r.height];
}
function panelAt(x, y) {
  if (!waa.view) return null;
  return waa.view.calibration.panels.find((p) => x >= p.rect[0] && x < p.rect[0] + p.rect[2] && y >= p.rect[1] && y < p.rect[1] + p.rect[3]) || null;
}
function axis() { return document.querySelector('input[name="axis"]:checked').value; }
function label(fallback) { return ($("label").value || fallback).replace(/@/g, " "); }
const r1 = (v) => Math.round(v * 10) / 10;

function draw(extra) {
  const ctx = $("overlay").getContext("2d");
  ctx.clearRect(0, 0, ctx.canvas.width, ctx.canvas.height);
  if (extra) extra(ctx);
}
function arrow(ctx, a, b, color, width, dash) {
  ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []);
  ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke(); ctx.setLineDash([]);
  const ang = Math.atan2(b[1] - a[1], b[0] - a[0]);
  ctx.beginPath(); ctx.moveTo(b[0], b[1]);
  ctx.lineTo(b[0] - 9 * Math.cos(ang - 0.4), b[1] - 9 * Math.sin(ang - 0.4));
  ctx.lineTo(b[0] - 9 * Math.cos(ang + 0.4), b[1] - 9 * Math.sin(ang + 0.4)); ctx.fill();
}

function requestPreview(start, end) {
  const msg = { type: "preview_drag", id: ++previewSeq, start, end, axis: axis(), from_tcp: $("from-tcp").checked };
  waa.previewId = msg.id;
  if (previewBusy) { previewNext = msg; return; }
  previewBusy = true;
  send(msg);
}
function onPreview(m) {
  previewBusy = false;
  if (previewNext) { const n = previewNext; previewNext = null; previewBusy = true; send(n); }
  if (!dragStart && !waa.staged) return;
  waa.preview = m;
  const raw = dragStart ? [dragStart, dragStart.end] : waa.staged ? [waa.staged.start, waa.staged.end] : null;
  draw((ctx) => {
    if (raw && raw[1]) arrow(ctx, raw[0], raw[1], "rgba(255,255,255,.6)", 1, [4, 3]);
    if (m.ok) arrow(ctx, m.line[0], m.line[1], "#ffb020", 3);
  });
  const cm = (v) => (v * 100).toFixed(1);
  $("preview-text").innerHTML = m.ok
    ? `move_tcp_delta ${m.axis} in ${m.panel}: Δ = [${m.delta_m.map(cm).join(", ")}] cm${m.note ? ` <span class="bad">(${escapeHtml(m.note)})</span>` : ""}`
    : `<span class="bad">${escapeHtml(m.error)}</span>`;
  $("drag-box").hidden = false;
  $("send-drag").disabled = !m.ok || !canAct() || m.id !== waa.previewId;
}
function clearStaged() { waa.staged = null; waa.preview = null; $("drag-box").hidden = true; draw(); }
function sendStaged() {
  if (!waa.preview || !waa.preview.ok || !waa.staged || waa.preview.id !== waa.previewId) return;
  const c = waa.preview.call;
  call(c.name, c.arguments);
}

function initGestures() {
  const ov = $("overlay");
  ov.addEventListener("mousedown", (ev) => {
    const [x, y] = canvasXY(ev);
    const p = panelAt(x, y);
    if (!p) return;
    dragStart = [x, y]; dragStart.panel = p;
    waa.staged = null;
  });
  ov.addEventListener("mousemove", (ev) => {
    if (!dragStart) return;
    const [x, y] = canvasXY(ev);
    dragStart.end = [x, y];
    if (Math.hypot(x - dragStart[0], y - dragStart[1]) < 4) return;
    if (dragStart.panel.contact) requestPreview([dragStart[0], dragStart[1]], [x, y]);
    else draw((ctx) => { ctx.strokeStyle = "#3ad0ff"; ctx.lineWidth = 2; ctx.strokeRect(dragStart[0], dragStart[1], x - dragStart[0], y - dragStart[1]); });
  });
  window.addEventListener("mouseup", (ev) => {
    if (!dragStart) return;
    const s = dragStart, [x, y] = canvasXY(ev);
    dragStart = null;
    if (Math.hypot(x - s[0], y - s[1]) < 4) {
      draw((ctx) => { ctx.strokeStyle = "#3ad0ff"; ctx.lineWidth = 2; ctx.beginPath(); ctx.arc(s[0], s[1], 6, 0, 7); ctx.stroke(); });
      call("locate_point", { query: `${label("clicked point")} @ [${r1(s[0])}, ${r1(s[1])}]` });
    } else if (s.panel.contact) {
      waa.staged = { start: [s[0], s[1]], end: [x, y] };
      requestPreview([s[0], s[1]], [x, y]);
    } else {
      const pr = s.panel.rect, cx = (v, lo, n) => Math.min(Math.max(v, lo), lo + n - 0.01);
      const box = [s[0], s[1], cx(x, pr[0], pr[2]), cx(y, pr[1], pr[3])].map(r1);
      call("detect_region", { query: `${label("boxed object")} @ [${box.join(", ")}]` });
    }
  });
}

// ---------------------------------------------------------------- keyboard and buttons
const last = (k) => waa.refs[k][waa.refs[k].length - 1];
const KEYS = {
  o: () => call("open_gripper"),
  c: () => call("close_gripper"),
  "[": () => call("rotate_tcp_delta", { angle_deg: -5 }),
  "]": () => call("rotate_tcp_delta", { angle_deg: 5 }),
  g: () => last("region") ? call("propose_grasps", { region_id: last("region") }) : showError("box an object first (detect_region)"),
  e: () => last("action") ? call("execute_action", { action_id: last("action") }) : showError("no action previewed yet"),
  x: () => last("action") ? call("discard_action", { action_id: last("action") }) : showError("no action previewed yet"),
  f: () => confirm("End the episode (finish_task, success = true)?") && call("finish_task", { success: true }),
  Enter: sendStaged,
  Escape: clearStaged,
  p: () => send({ type: "control", action: waa.view && waa.view.paused ? "resume" : "pause" }),
  t: () => send({ type: "control", action: "take_over" }),
  b: () => send({ type: "control", action: "hand_back" }),
};
for (const [k, ax] of Object.entries({ a: "auto", h: "horizontal", v: "vertical", d: "diagonal" }))
  KEYS[k] = () => { document.querySelector(`input[name="axis"][value="${ax}"]`).checked = true; };
for (let i = 1; i <= 5; i++)
  KEYS[String(i)] = () => waa.refs.seed[i - 1] ? call("preview_grasp", { seed_id: waa.refs.seed[i - 1] }) : showError(`no grasp candidate ${i}: press g first`);

function initKeys() {
  document.addEventListener("keydown", (ev) => {
    const t = ev.target.tagName;
    if ((t === "INPUT" && ev.target.type !== "radio" && ev.target.type !== "checkbox") || t === "TEXTAREA" || t === "SELECT") return;
    const fn = KEYS[ev.key];
    if (fn) { ev.preventDefault(); fn(); }
  });
  for (const b of document.querySelectorAll("#quick button")) b.onclick = () => KEYS[b.dataset.key]();
  $("send-drag").onclick = sendStaged;
  $("cancel-drag").onclick = clearStaged;
  $("start").onclick = () =>
    send({ type: "start", pilot: $("pilot").value, task: $("task").value.trim() || null, init: $("init").value === "" ? null : Number($("init").value) });
  $("stop").onclick = () => send({ type: "stop" });
  for (const [id, action] of [["pause", "pause"], ["resume", "resume"], ["take-over", "take_over"], ["hand-back", "hand_back"]])
    $(id).onclick = () => send({ type: "control", action });
}

// ---------------------------------------------------------------- recorded episodes
async function listEpisodes() {
  const eps = await api("/api/episodes");
  const sel = $("episodes");
  sel.innerHTML = "";
  for (const e of eps) sel.appendChild(new Option(`${e.path} · ${e.pilot} · ${e.turns} turns · ${e.success ? "success" : "failure"}`, e.path));
}
async function openEpisode(path) {
  const ep = await api("/api/episode?path=" + encodeURIComponent(path));
  if (ep.error) return showError(ep.error);
  waa.recorded = ep;
  $("recorded").hidden = false;
  const s = $("scrub"), n = ep.turns.length;  // the slider holds turn numbers: a branch starts past 1
  s.min = n ? ep.turns[0].turn : 1; s.max = n ? ep.turns[n - 1].turn : 1;
  s.value = n ? ep.turns[Math.floor((n - 1) / 2)].turn : 1;
  showTurn();
}
function recordedTurn() {
  const ep = waa.recorded, n = Number($("scrub").value);
  return ep && ep.turns.find((t) => t.turn === n);
}
function showTurn() {
  const ep = waa.recorded, t = recordedTurn();
  if (!t) return;
  const parent = ep.episode.parent ? ` · continues ${ep.episode.parent.run_dir} at turn ${ep.episode.parent.turn}` : "";
  $("scrub-turn").textContent = `turn ${t.turn} of ${ep.turns[0].turn}–${ep.turns[ep.turns.length - 1].turn}${parent}`;
  $("rec-canvas").src = `/api/episode/canvas?path=${encodeURIComponent(ep.path)}&turn=${t.turn}&token=${encodeURIComponent(token)}`;
  $("rec-call").textContent = `${t.call.name}(${JSON.stringify(t.call.arguments)})`;
  $("rec-feedback").innerHTML = `<span class="${t.feedback.ok ? "ok" : "bad"}">${t.feedback.ok ? "ok" : "refused"}</span> ${escapeHtml(t.feedback.message)}`;
}
function initRecorded() {
  $("refresh").onclick = listEpisodes;
  $("open-episode").onclick = () => $("episodes").value && openEpisode($("episodes").value);
  $("scrub").oninput = showTurn;
  const branch = (pilot) => recordedTurn() && send({ type: "branch", path: waa.recorded.path, turn: recordedTurn().turn, pilot });
  $("continue-human").onclick = () => branch("human");
  $("continue-agent").onclick = () => branch($("continue-pilot").value);
  listEpisodes();
}

initGestures();
initKeys();
initRecorded();
connect();
