"""The participant's page: the agent's RGB and depth views, goal, step count, controls.

Plain HTML and JavaScript, no external resources. Keys: W or Up forward, A or Left
turn left, D or Right turn right, Space stop (Enter: next episode); the same actions
as on-screen buttons. The participant id and mode are kept in ``localStorage``, so
reopening the page continues at the episode in progress or the next unplayed one.
The images are shown at the configured resolution, scaled up 3x in CSS with
nearest-neighbour sampling: no map, no third-person view, no global information.

>>> "ArrowUp" in PAGE and "/api/step" in PAGE
True
"""

from __future__ import annotations

__all__ = ["PAGE"]

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>torchnav - human baseline</title>
<style>
 body{font-family:system-ui,sans-serif;background:#1e1e1e;color:#eee;margin:24px}
 h1{font-size:20px;margin:0 0 12px} .dim{color:#999}
 #views{display:flex;gap:12px;margin:12px 0}
 #views figure{margin:0} #views figcaption{font-size:13px;color:#aaa}
 #views img{width:calc(var(--w) * 3px);height:calc(var(--h) * 3px);image-rendering:pixelated;
  background:#000;display:block}
 #info{font-size:18px} #goal{color:#ffd54f;font-size:22px}
 button{font-size:17px;padding:8px 14px;margin:3px;border-radius:6px;border:1px solid #666;
  background:#333;color:#eee;cursor:pointer} button:disabled{opacity:.4}
 input,select{font-size:16px;padding:5px} #msg{min-height:26px;margin-top:8px;color:#8fd18f}
 #msg.error{color:#ff8a80} [hidden]{display:none!important}
</style></head>
<body style="--w:160;--h:120">
<h1>torchnav &middot; human baseline</h1>
<div id="login">
 <p>Drive the robot to an object of the named category and press <b>Stop</b> when you
 are within 1 m of it. You see what the robot sees: its colour camera and its depth camera
 (dark = near, light = far, black = out of range).</p>
 <label>Participant id <input id="pid" maxlength="64" autocomplete="off"></label>
 <label>Mode <select id="mode"><option value="practice">practice</option>
 <option value="evaluation">evaluation</option></select></label>
 <button id="start">Start</button>
</div>
<div id="game" hidden>
 <div id="info">Find: <b id="goal"></b> &nbsp; step <span id="step">0</span> /
  <span id="max"></span> &nbsp; <span class="dim">episode <span id="progress"></span>
  (<span id="modename"></span>, <span id="who"></span>)</span></div>
 <div id="views">
  <figure><img id="rgb" alt="RGB camera"><figcaption>RGB</figcaption></figure>
  <figure><img id="depth" alt="depth camera"><figcaption>depth</figcaption></figure>
 </div>
 <div id="controls">
  <button data-action="2">&#8630; Left (A)</button>
  <button data-action="1">&#8593; Forward (W)</button>
  <button data-action="3">&#8631; Right (D)</button>
  <button data-action="0">&#9632; Stop (Space)</button>
 </div>
 <button id="next" hidden>Next episode (Enter)</button>
 <button id="leave" class="dim">Change participant</button>
</div>
<div id="msg"></div>
<script>
"use strict";
const $ = id => document.getElementById(id);
let S = null, busy = false, who = null;
const KEYS = {w: 1, W: 1, ArrowUp: 1, a: 2, A: 2, ArrowLeft: 2, d: 3, D: 3, ArrowRight: 3,
              " ": 0};
function msg(text, error) { $("msg").textContent = text || ""; $("msg").className = error ?
  "error" : ""; }
async function post(path, body) {
  const r = await fetch(path, {method: "POST", headers: {"Content-Type": "application/json"},
                               body: JSON.stringify(body)});
  let j = {};
  try { j = await r.json(); } catch (e) { j = {error: "bad response (" + r.status + ")"}; }
  if (!r.ok) { const e = new Error(j.error || String(r.status)); e.status = r.status; throw e; }
  return j;
}
function show(s) {
  S = s;
  const state = s.finished ? "finished" : (s.done ? "done" : "playing");
  document.body.dataset.state = state;
  $("login").hidden = true; $("game").hidden = false;
  $("modename").textContent = s.mode; $("who").textContent = s.participant;
  $("progress").textContent = s.finished ? s.progress[1] + " / " + s.progress[1] :
    (s.progress[0] + (s.done ? 0 : 1)) + " / " + s.progress[1];
  document.querySelectorAll("#controls button").forEach(b => b.disabled = state !== "playing");
  $("next").hidden = state !== "done";
  if (s.finished) {
    $("views").hidden = true; $("info").hidden = true;
    msg("All " + s.progress[1] + " " + s.mode + " episodes are done. Thank you!");
    return;
  }
  $("views").hidden = false; $("info").hidden = false;
  document.body.style.setProperty("--w", s.width);
  document.body.style.setProperty("--h", s.height);
  $("goal").textContent = s.goal; $("step").textContent = s.step;
  $("max").textContent = s.max_steps;
  $("rgb").src = s.rgb; $("depth").src = s.depth;
  document.body.dataset.step = s.step;
  if (s.done) {
    const r = s.result;
    msg(r ? (r.success ? "Success! " : "Not successful. ") + "SPL " + r.spl + ", distance to the"
      + " goal " + r.dts + " m, " + r.steps + " steps." : "Episode finished.");
  } else msg("");
}
async function load() {
  busy = true;
  try { show(await post("/api/episode", who)); } catch (e) { msg(e.message, true); }
  busy = false;
}
async function act(action) {
  if (!S || S.done || S.finished || busy) return;
  busy = true;
  try {
    show(await post("/api/step", Object.assign({episode: S.episode, step: S.step, action},
                                               who)));
  } catch (e) {
    msg(e.message, true);
    if (e.status === 409) { busy = false; await load(); return; }
  }
  busy = false;
}
function begin() {
  who = {participant: $("pid").value.trim(), mode: $("mode").value};
  localStorage.setItem("torchnav-human", JSON.stringify(who));
  $("pid").blur(); load();
}
$("start").onclick = begin;
$("pid").addEventListener("keydown", e => { if (e.key === "Enter") begin(); });
$("next").onclick = () => load();
$("leave").onclick = () => { localStorage.removeItem("torchnav-human"); location.reload(); };
document.querySelectorAll("#controls button").forEach(b => b.onclick = () => {
  b.blur(); act(Number(b.dataset.action)); });
document.addEventListener("keydown", e => {
  if (e.target.tagName === "INPUT" || e.target.tagName === "SELECT") return;
  if (e.key in KEYS) { e.preventDefault(); act(KEYS[e.key]); }
  else if (e.key === "Enter" && S && S.done) { e.preventDefault(); load(); }
});
const saved = JSON.parse(localStorage.getItem("torchnav-human") || "null");
if (saved && saved.participant) {
  $("pid").value = saved.participant; $("mode").value = saved.mode; who = saved; load();
}
</script>
</body></html>
"""
