"""The participant's page: id, instructions, practice, evaluation; the agent's views.

Plain HTML and JavaScript, no external resources. The flow: the participant enters an
id (normalised by the server; an unregistered one may practise but not play the
evaluation), reads the instructions, plays at least the protocol's minimum of practice
episodes (their outcome is shown) and then goes on to the evaluation (each episode
once; the page says it was recorded and how many remain).

Keys: W or Up forward, A or Left turn left, D or Right turn right, Space stop, which
asks for confirmation (Space or Enter again confirms, Esc or a move cancels); Enter
starts the next episode. The same actions are on-screen buttons. Every key press is one
action: presses made while a step is on its way are queued in order (at most
:data:`QUEUE_MAX`, the count is shown; a press beyond that is refused with a message)
and held keys do not repeat. A blocked forward move is shown (a red frame and
"Blocked") and counted. The participant id is kept in ``localStorage``, so reopening
the page continues at the episode in progress. The images are shown at the configured
resolution, scaled up (3x, or to fit a narrower window) with nearest-neighbour
sampling, in framed panes with a fixed depth legend: no map, no third-person view, no
global information.

>>> "ArrowUp" in PAGE and "/api/step" in PAGE and str(QUEUE_MAX) in PAGE
True
"""

from __future__ import annotations

__all__ = ["PAGE", "QUEUE_MAX"]

QUEUE_MAX = 20  # key presses waiting for the server, at most (2-3 s of fast tapping)

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>torchnav - human baseline</title>
<style>
 body{font-family:system-ui,sans-serif;background:#1e1e1e;color:#eee;margin:20px;
  line-height:1.4}
 h1{font-size:20px;margin:0 0 12px} h2{font-size:17px;margin:14px 0 6px} .dim{color:#bbb}
 .card{max-width:760px} .card li{margin:3px 0} kbd{background:#444;border:1px solid #888;
  border-radius:4px;padding:0 5px;font-family:inherit}
 #views{display:flex;flex-wrap:wrap;gap:14px;margin:10px 0}
 .pane{margin:0;border:3px solid #c8c8c8;background:#000;line-height:0}
 .pane img{width:min(calc(var(--w) * 3px), calc(50vw - 44px));height:auto;
  image-rendering:pixelated;display:block}
 @media (max-width:620px){.pane img{width:calc(100vw - 52px)}}
 .cap{font-size:13px;color:#ccc;margin-top:4px;line-height:1.3}
 #legend{display:flex;align-items:center;gap:6px}
 #ramp{width:120px;height:10px;border:1px solid #888;background:linear-gradient(to right,
  var(--near),#fff)}
 #rgbpane.blocked{border-color:#ff5252;animation:bump .6s}
 @keyframes bump{0%{box-shadow:0 0 0 6px #ff5252}100%{box-shadow:none}}
 #info{font-size:18px} #goal{color:#ffd54f;font-size:22px}
 button{font-size:17px;padding:8px 14px;margin:3px;border-radius:6px;border:1px solid #888;
  background:#3a3a3a;color:#f2f2f2;cursor:pointer} button:disabled{opacity:.45;cursor:default}
 button.primary{background:#2e6b3a;border-color:#6fbf7f}
 button.quiet{background:none;border-color:#aaa;color:#eee;font-size:15px}
 input{font-size:16px;padding:5px}
 #msg,#feedback{min-height:24px;margin-top:6px}
 .ok{color:#8fd18f} .bad{color:#ff8a80} .warn{color:#ffd54f} .info{color:#eee}
 #confirm{border:2px solid #ffd54f;border-radius:8px;padding:8px 12px;margin:8px 0;
  max-width:760px}
 #queue{font-size:15px} [hidden]{display:none!important}
</style></head>
<body style="--w:160;--h:120;--near:#000" data-state="login">
<h1>torchnav &middot; human baseline</h1>
<div id="login" class="card">
 <p>You will drive a robot through houses to find objects, seeing only what its cameras
 see. Enter the participant id the experimenter gave you.</p>
 <label>Participant id <input id="pid" maxlength="64" autocomplete="off"></label>
 <button id="start" class="primary">Continue</button>
</div>
<div id="instructions" class="card" hidden>
 <p>Participant <b id="iwho"></b> <span id="unregistered" class="warn" hidden></span></p>
 <h2>Your task</h2>
 <ul>
  <li>Each episode names an object category (say <i>toilet</i>). Drive to any object of
   that category and stop <b>within <span class="r-success"></span> m</b> of it: then the
   episode is a success. Stopping anywhere else is a failure.</li>
  <li>An episode also ends after <b><span class="r-max"></span> steps</b>. Shorter paths
   score better.</li>
  <li>You see the robot's colour camera and its depth camera (dark = near, light = far,
   see the legend). There is no map.</li>
 </ul>
 <h2>Keys</h2>
 <ul>
  <li><kbd>W</kbd> or <kbd>&uarr;</kbd>: forward <span class="r-forward"></span> m;
   <kbd>A</kbd> or <kbd>&larr;</kbd>: turn left <span class="r-turn"></span>&deg;;
   <kbd>D</kbd> or <kbd>&rarr;</kbd>: turn right <span class="r-turn"></span>&deg;.</li>
  <li><kbd>Space</kbd>: stop. It asks first: press <kbd>Space</kbd> (or <kbd>Enter</kbd>)
   again to stop, <kbd>Esc</kbd> or a move to go on. <kbd>Enter</kbd>: next episode.</li>
  <li>Every key press is one step, also when you press faster than the robot moves (the
   presses wait in a queue of at most <span class="r-queue"></span>, its count is shown).
   Holding a key down does not repeat it: press again for each step.</li>
  <li>A move into a wall or furniture is blocked: it costs a step, and the page shows
   <span class="bad">Blocked</span>.</li>
 </ul>
 <h2>Practice, then evaluation</h2>
 <ul>
  <li>Practice first: at least <b class="r-pmin"></b>. After each
   you see whether it was a success.</li>
  <li>Then the evaluation: <b class="r-eval"></b>, each played
   <b>once</b>, with no retry and no result shown. Closing the browser is safe: you
   continue where you stopped.</li>
 </ul>
 <p id="standing" class="info"></p>
 <button id="practice" class="primary">Start practice</button>
 <button id="evaluation">Go to the evaluation</button>
 <button id="leave" class="quiet">Not you? Change participant</button>
</div>
<div id="game" hidden>
 <div id="info">Find: <b id="goal"></b> &nbsp; <span id="stepline">step <span id="step">0
  </span> / <span id="max"></span></span> &nbsp;
  <span class="dim"><span id="modename"></span> episode <span id="progress"></span>
  &middot; <span id="who"></span> &middot; blocked moves: <span id="bumps">0</span></span></div>
 <div id="views">
  <div><figure id="rgbpane" class="pane"><img id="rgb" alt="RGB camera"></figure>
   <div class="cap">colour camera</div></div>
  <div><figure id="depthpane" class="pane"><img id="depth" alt="depth camera"></figure>
   <div class="cap" id="legend">depth: <span id="near"></span> <span id="ramp"></span>
    <span id="far"></span></div></div>
 </div>
 <div id="controls">
  <button data-action="2">&#8630; Left (A)</button>
  <button data-action="1">&#8593; Forward (W)</button>
  <button data-action="3">&#8631; Right (D)</button>
  <button data-action="0">&#9632; Stop (Space)</button>
  <span id="queue" class="dim"></span>
 </div>
 <div id="confirm" hidden><b>Stop here?</b> This ends the episode.
  <button id="yes" class="primary">Yes, stop (Space)</button>
  <button id="no">Keep going (Esc)</button></div>
 <div id="feedback"></div>
 <div id="after" hidden>
  <button id="next" class="primary">Next episode (Enter)</button>
  <button id="toeval">Go to the evaluation</button>
  <button id="back" class="quiet">Instructions</button>
 </div>
</div>
<div id="msg"></div>
<button id="retry" hidden>Try again</button>
<script>
"use strict";
const $ = id => document.getElementById(id);
const QUEUE_MAX = %(queue_max)d;
let S = null, who = null, queue = [], sending = false, confirming = false, refused = 0;
const KEYS = {w: 1, W: 1, ArrowUp: 1, a: 2, A: 2, ArrowLeft: 2, d: 3, D: 3, ArrowRight: 3,
              " ": 0};
const plural = (n, word) => n + " " + word + (n === 1 ? "" : "s");
function say(el, text, kind) { $(el).textContent = text || ""; $(el).className = kind || "info"; }
function state(name) { document.body.dataset.state = name; }
function screen(name) {
  for (const id of ["login", "instructions", "game"]) $(id).hidden = id !== name;
}
async function post(path, body) {
  let r;
  try {
    r = await fetch(path, {method: "POST", headers: {"Content-Type": "application/json"},
                           body: JSON.stringify(body)});
  } catch (e) {
    const err = new Error("The server is unreachable (is it still running?). Your episode is"
      + " safe: every step so far is saved, and it continues here when the server is back.");
    err.status = 0; throw err;
  }
  let j = {};
  try { j = await r.json(); } catch (e) { j = {error: "bad answer from the server (" + r.status
    + ")"}; }
  if (!r.ok) { const e = new Error(j.error || String(r.status)); e.status = r.status; throw e; }
  return j;
}
function failed(e) {
  say("msg", e.message, "bad");
  $("retry").hidden = e.status !== 0;
}
function showQueue() {
  document.body.dataset.queue = queue.length; document.body.dataset.refused = refused;
  $("queue").textContent = (queue.length ? plural(queue.length, "key press") + " waiting"
    : "") + (refused ? (queue.length ? "; " : "") + plural(refused, "key press")
    + " not taken (too many waiting)" : "");
}
// ---------------------------------------------------------------- participant
function rules(p) {
  const fill = (cls, v) => document.querySelectorAll(cls).forEach(e => e.textContent = v);
  fill(".r-success", p.rules.success_m); fill(".r-max", p.rules.max_steps);
  fill(".r-forward", p.rules.forward_m); fill(".r-turn", p.rules.turn_deg);
  fill(".r-queue", QUEUE_MAX); fill(".r-pmin", plural(p.practice_min, "episode"));
  fill(".r-eval", plural(p.evaluation[1], "episode"));
}
function instructions(p) {
  rules(p); screen("instructions"); state("instructions");
  $("iwho").textContent = p.participant;
  $("unregistered").hidden = p.registered !== false;
  $("unregistered").textContent = "(not registered for this study: you can practise, but "
    + "the evaluation is refused; check the spelling with the experimenter)";
  const [pd, pt] = p.practice, [ed, et] = p.evaluation;
  $("standing").textContent = "Practice: " + pd + " of " + pt + " done (at least "
    + p.practice_min + "). Evaluation: " + ed + " of " + et + " done."
    + (p.evaluation_open ? "" : " The evaluation is not open yet: " + p.evaluation_refusal
       + ".");
  $("practice").hidden = pd >= pt;
  $("practice").textContent = pd ? "Continue practice" : "Start practice";
  $("evaluation").disabled = !p.evaluation_open;
  $("evaluation").className = p.evaluation_open ? "primary" : "";
  $("practice").className = p.evaluation_open ? "" : "primary";
}
async function enter(pid) {
  try {
    const p = await post("/api/participant", {participant: pid});
    who = {participant: p.participant};
    localStorage.setItem("torchnav-human", p.participant);
    say("msg", ""); $("retry").hidden = true;
    if (p.active) play(p.active); else instructions(p);
  } catch (e) { failed(e); }
}
async function refresh() { await enter(who.participant); }
// ---------------------------------------------------------------- episodes
function show(s) {
  S = s;
  $("modename").textContent = s.mode; $("who").textContent = s.participant;
  const st = s.finished ? "finished" : (s.done ? "done" : "playing");
  state(st); screen("game");
  document.querySelectorAll("#controls button").forEach(b => b.disabled = st !== "playing");
  $("progress").textContent = s.finished ? s.progress[1] + " / " + s.progress[1] :
    (s.progress[0] + (s.done ? 0 : 1)) + " / " + s.progress[1];
  $("after").hidden = st === "playing";
  $("views").hidden = $("info").hidden = $("controls").hidden = !!s.finished;
  if (s.finished) {
    $("next").hidden = true;
    $("toeval").hidden = s.mode !== "practice" || s.progress[0] < s.practice_min;
    say("feedback", s.mode === "evaluation" ? "All " + s.progress[1] + " evaluation episodes "
      + "are recorded. Thank you!" : "You have played all practice episodes.", "ok");
    return;
  }
  document.body.style.setProperty("--w", s.width);
  document.body.style.setProperty("--h", s.height);
  const near = Math.round(255 * s.min_depth / s.max_depth);
  document.body.style.setProperty("--near", "rgb(" + near + "," + near + "," + near + ")");
  $("near").textContent = s.min_depth + " m or nearer"; $("far").textContent = s.max_depth
    + " m or farther";
  $("goal").textContent = s.goal; $("step").textContent = s.step;
  $("max").textContent = s.max_steps; $("bumps").textContent = s.collisions;
  $("rgb").src = s.rgb; $("depth").src = s.depth;
  document.body.dataset.step = s.step; document.body.dataset.collisions = s.collisions;
  document.body.dataset.mode = s.mode;
  const pane = $("rgbpane");
  pane.classList.remove("blocked");
  if (s.collided) { void pane.offsetWidth; pane.classList.add("blocked"); }
  if (s.done) {
    closeConfirm(); queue = []; showQueue();
    $("next").hidden = false;
    $("toeval").hidden = s.mode !== "practice" || s.progress[0] < s.practice_min;
    $("next").textContent = (s.remaining ? "Next " + s.mode + " episode" : "Finish")
      + " (Enter)";
    if (s.result) {
      const r = s.result;
      say("feedback", (r.success ? "Success! " : "Not a success: ")
        + (r.success ? "" : r.steps >= s.max_steps ? "the step limit was reached. "
           : "you stopped " + r.dts + " m from the success region. ") + "SPL " + r.spl
        + ", " + plural(r.steps, "step") + ", "
        + plural(r.collisions, "blocked move") + "." + (s.progress[0] >= s.practice_min
           ? " You may go on to the evaluation or practise more." : " " + plural(
             s.practice_min - s.progress[0], "more practice episode") + " before the "
             + "evaluation."), r.success ? "ok" : "bad");
    } else {
      say("feedback", "Episode recorded. " + (s.remaining ? plural(s.remaining,
        "evaluation episode") + " remain" + (s.remaining === 1 ? "s" : "") + "."
        : "That was the last evaluation episode."), "info");
    }
  } else if (s.collided) say("feedback", "Blocked: the robot bumped into something.", "bad");
  else say("feedback", "");
}
async function play(mode) {
  queue = []; refused = 0; showQueue(); closeConfirm();
  try {
    show(await post("/api/episode", Object.assign({mode}, who)));
    say("msg", ""); $("retry").hidden = true;
  } catch (e) {
    if (e.status === 403) await refresh();  // the instructions say what is missing
    failed(e);
  }
}
async function pump() {
  if (sending) return;
  sending = true;
  while (queue.length && S && !S.done && !S.finished) {
    try {
      const s = await post("/api/step", Object.assign(
        {mode: S.mode, episode: S.episode, step: S.step, action: queue[0]}, who));
      queue.shift(); showQueue(); show(s);
    } catch (e) {
      const lost = queue.length; queue = []; showQueue(); failed(e);
      if (e.status === 409) {  // another tab moved on: show where the episode is now
        say("msg", e.message + " (" + plural(lost, "key press") + " not applied)", "bad");
        sending = false; await play(S.mode); return;
      }
      break;
    }
  }
  sending = false;
}
function press(action) {
  if (!S || S.done || S.finished) return;
  if (action === 0) { if (confirming) confirmStop(); else openConfirm(); return; }
  if (confirming) closeConfirm();
  if (queue.length >= QUEUE_MAX) {
    refused += 1; showQueue();
    say("feedback", "Too many key presses waiting: this one was not taken. Wait for the robot"
      + " to catch up.", "warn");
    return;
  }
  queue.push(action); showQueue(); pump();
}
function openConfirm() { confirming = true; $("confirm").hidden = false;
  document.body.dataset.confirm = "1"; }
function closeConfirm() { confirming = false; $("confirm").hidden = true;
  document.body.dataset.confirm = "0"; }
function confirmStop() { closeConfirm(); queue.push(0); showQueue(); pump(); }
// ---------------------------------------------------------------- wiring
function begin() { $("pid").blur(); enter($("pid").value); }
$("start").onclick = begin;
$("pid").addEventListener("keydown", e => { if (e.key === "Enter") begin(); });
$("practice").onclick = () => play("practice");
$("evaluation").onclick = () => play("evaluation");
$("toeval").onclick = () => play("evaluation");
$("back").onclick = () => refresh();
$("next").onclick = () => play(S.mode);
$("retry").onclick = () => { $("retry").hidden = true; who ? refresh() : begin(); };
$("yes").onclick = () => confirmStop();
$("no").onclick = () => closeConfirm();
$("leave").onclick = () => { localStorage.removeItem("torchnav-human"); location.reload(); };
document.querySelectorAll("#controls button").forEach(b => b.onclick = () => {
  b.blur(); press(Number(b.dataset.action)); });
document.addEventListener("keydown", e => {
  if (e.target.tagName === "INPUT") return;
  if (document.body.dataset.state === "playing") {
    if (e.key in KEYS || e.key === "Escape" || e.key === "Enter") e.preventDefault();
    if (e.repeat) return;  // a held key is one press
    if (e.key in KEYS) press(KEYS[e.key]);
    else if (e.key === "Escape") closeConfirm();
    else if (e.key === "Enter" && confirming) confirmStop();
  } else if (e.key === "Enter" && !e.repeat && !$("after").hidden && !$("next").hidden
             && document.body.dataset.state === "done") {
    e.preventDefault(); $("next").click();
  }
});
let saved = localStorage.getItem("torchnav-human");
if (saved && saved.startsWith("{")) saved = JSON.parse(saved).participant;  // older pages
if (saved) { $("pid").value = saved; enter(saved); }
</script>
</body></html>
""".replace("%(queue_max)d", str(QUEUE_MAX))
