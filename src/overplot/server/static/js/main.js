// The control-room display: eight overplot panels fed by the server's websocket.
//
// Messages (server/messages.py): "session" sets what is compared and starts the traces
// again; "history" fills them for a page that just joined; "frame" adds one sample;
// "events" and "status" replace what is shown. Drawing runs once per animation frame
// however many frames came, so a busy page skips straight to the newest data. In each
// drawing, the chart that has waited longest is redrawn whole if it is due (each about
// every REDRAW_PERIOD_MS: eight in turn, 2.5 Hz each), and so is any chart that shows
// something else than the store; the others ink the new samples.

import { Store } from "./store.js";
import { Panel } from "./panel.js";
import { StatusBar } from "./statusbar.js";
import { Controls, showMessage } from "./controls.js";
import * as layouts from "./layout.js";
import { connect } from "./connection.js";
import { FIXED_DEFAULTS } from "./scales.js";

const MAX_SAMPLES = 5000;
const REDRAW_PERIOD_MS = 400;
const READOUT_PERIOD_MS = 250;  // the panels' readouts, all at once: as often as one reads them
const $ = (id) => document.getElementById(id);
const wallMs = () => performance.timeOrigin + performance.now();

// What the tests and the benchmark read: counts, and latencies from the source time stamp
// (meaningful when the source stamps frames with the wall clock, as the benchmark does).
// Every frame's draw latency is counted, up to the first draw that shows it: a draw that
// coalesces several frames must not hide how long the older ones waited.
const stats = {
  messages: 0, frames: 0, draws: 0, lastFrame: null,
  receiveLatencyMs: [], drawLatencyMs: [], pingMs: [],
};

function keep(samples, value) {
  samples.push(value);
  if (samples.length > MAX_SAMPLES) samples.splice(0, samples.length - MAX_SAMPLES);
}

let layout = layouts.loadStored();
const store = new Store();
const statusBar = new StatusBar();
const controls = new Controls();
const panels = [];
for (let i = 0; i < layouts.PANELS; i++) {
  panels.push(new Panel(i, $("panels"), { onChannel: chooseChannel, onFixed: chooseFixed }));
}

// -- layout --------------------------------------------------------------------------------
function applyLayout(next) {
  layout = next;
  for (const panel of panels) panel.mustRedraw = true;
  layouts.store(layout);
  $("window").value = String(layout.window_s);
  $("scale").value = layout.scale;
  document.body.classList.toggle("fixed-scale", layout.scale === "fixed");
  configurePanels();
  scheduleDraw();
}

// The layout's channel for each panel, or (where this session lacks it) the first unused one.
function panelChannels() {
  const names = store.session.channels.map((c) => c.name);
  const chosen = layout.panels.map((name) => (names.includes(name) ? name : null));
  for (let i = 0; i < chosen.length; i++) {
    if (chosen[i] === null) chosen[i] = names.find((n) => !chosen.includes(n)) ?? names[0];
  }
  return chosen;
}

function configurePanels() {
  if (!store.session || !store.session.channels.length) return;
  panelChannels().forEach((name, i) => {
    panels[i].configure(store, name);
    panels[i].setFixed(layout.fixed[name] ?? FIXED_DEFAULTS[name] ?? 1);
  });
}

function chooseChannel(index, name) {
  layout.panels[index] = name;
  applyLayout(layout);
}

function chooseFixed(name, value) {
  layout.fixed[name] = value;
  applyLayout(layout);
}

$("window").addEventListener("change", () => applyLayout({ ...layout, window_s: Number($("window").value) }));
$("scale").addEventListener("change", () => applyLayout({ ...layout, scale: $("scale").value }));
$("layout-save").addEventListener("click", () => layouts.saveToFile(layout));
$("layout-reset").addEventListener("click", () => applyLayout(layouts.defaultLayout()));
$("layout-load").addEventListener("change", async (event) => {
  const file = event.target.files[0];
  event.target.value = "";
  if (!file) return;
  try {
    applyLayout(await layouts.loadFromFile(file));
    showMessage(`layout loaded from ${file.name}`, true);
  } catch (err) {
    showMessage(`layout not loaded: ${err.message}`);
  }
});

// -- drawing -------------------------------------------------------------------------------
let drawPending = false;
let fallback = null;
let readoutAtMs = -Infinity;
let undrawnSrc = [];  // source stamps (s) of the frames received since the last draw
const afterCommit = new MessageChannel();  // a task queued in a draw runs after its paint

afterCommit.port1.onmessage = (event) => {
  const now = wallMs();
  for (const src of event.data) keep(stats.drawLatencyMs, now - src * 1000);
};

function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(draw);
  fallback = setTimeout(draw, 100);  // a page the browser does not animate still updates
}

function draw() {
  if (!drawPending) return;
  drawPending = false;
  clearTimeout(fallback);
  const now = performance.now();
  const due = panels.filter((p) => now - p.redrawnAtMs >= REDRAW_PERIOD_MS);
  const oldest = due.reduce((a, b) => (b.redrawnAtMs < a.redrawnAtMs ? b : a), due[0]);
  for (const panel of panels) {
    if (panel.mustRedraw || panel === oldest) panel.update(layout);
    else panel.ink();
  }
  if (now - readoutAtMs >= READOUT_PERIOD_MS) {
    readoutAtMs = now;
    for (const panel of panels) panel.refreshReadout();
  }
  stats.draws++;
  // Drawn means painted: uPlot draws in microtasks at the end of this animation frame, the
  // canvases are rasterized as the frame is committed, and a message posted now is handled
  // in a task after that.
  afterCommit.port2.postMessage(undrawnSrc);
  undrawnSrc = [];
}

// -- messages ------------------------------------------------------------------------------
function applySession(session) {
  store.setSession(session);
  statusBar.setSession(session);
  controls.setSession(session);
  document.body.classList.toggle("not-initialized", !session.initialized);
  configurePanels();
  scheduleDraw();
}

function addFrame(frame) {
  if (!store.session || frame.init !== store.session.initialized) return false;
  return store.add(frame);
}

function onMessage(message) {
  stats.messages++;
  switch (message.type) {
    case "frame":
      stats.frames++;
      stats.lastFrame = message;
      statusBar.frameArrived();
      if (addFrame(message)) {
        keep(stats.receiveLatencyMs, wallMs() - message.src * 1000);
        undrawnSrc.push(message.src);
        scheduleDraw();
      }
      break;
    case "session":
      applySession(message);
      break;
    case "history":
      for (const frame of message.frames) addFrame(frame);
      scheduleDraw();
      break;
    case "events":
      store.events = message.events;
      scheduleDraw();
      break;
    case "status":
      statusBar.setStatus(message);
      break;
    case "quicklook":
      $("quicklook-title").textContent = `Maneuver ${message.maneuver}, quick look`;
      $("quicklook").textContent = message.lines.join("\n");
      $("quicklook-box").hidden = false;
      break;
    case "pong":
      if (pings.has(message.id)) {
        keep(stats.pingMs, performance.now() - pings.get(message.id));
        pings.delete(message.id);
      }
      break;
    case "error":
      showMessage(`server: ${message.message}`);
      break;
    default:
      console.warn("overplot: unknown message", message.type);
  }
}

const pings = new Map();
const link = connect({
  onMessage,
  onOpen: () => statusBar.setConnected(true),
  onClose: () => statusBar.setConnected(false),
});

function ping() {
  const id = link.ping();
  if (id !== null) pings.set(id, performance.now());
  return id;
}

applyLayout(layout);
window.overplot = { stats, store, panels, ping, layout: () => layout, send: (text) => link.send(text) };
