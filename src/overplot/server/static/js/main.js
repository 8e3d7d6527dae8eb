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
import { Controls, MessageLine } from "./controls.js";
import * as layouts from "./layout.js";
import { connect } from "./connection.js";
import { ChannelCatalog } from "./channels.js";
import { Palette } from "./palette.js";
import { StreamSelect, streamPath } from "./stream_select.js";
import { DerivedForm } from "./derived.js";
import { ManeuverHistory } from "./history.js";
import { ReplayView } from "./replay.js";
import { MarkerForm } from "./markers.js";
import { Cursors } from "./cursors.js";
import { QuickLookView } from "./quicklook.js";

const REDRAW_PERIOD_MS = 400;
const READOUT_PERIOD_MS = 250;  // the panels' readouts, all at once: as often as one reads them
// The composition root: the one module that looks elements up in the document; the others
// are handed the elements they work on.
const $ = (id) => document.getElementById(id);
const body = document.body;

const messages = new MessageLine($("message"));
const catalog = await ChannelCatalog.fetch((why) => messages.show(why));
const palette = new Palette(document.documentElement);
let layout = layouts.loadStored(catalog);
const store = new Store();
const statusBar = new StatusBar({
  rate: $("st-rate"), age: $("st-age"), stale: $("st-stale"), link: $("st-link"),
  dropped: $("st-dropped"), rejected: $("st-rejected"), testpoint: $("st-testpoint"),
  models: $("st-models"), maneuver: $("st-maneuver"), viewers: $("st-viewers"),
  streamNote: $("stream-note"), bus: $("st-bus"), busLost: $("st-bus-lost"),
  busItem: $("st-bus-item"), body,
});
const controls = new Controls({
  testpoint: $("testpoint"), initialize: $("initialize"), halt: $("halt"), role: $("role"),
  tokenForm: $("token-form"), token: $("token"), reports: $("reports"), body,
}, messages, streamPath);
const cursors = new Cursors();
const panels = [];
for (let i = 0; i < layouts.PANELS; i++) {
  panels.push(new Panel(i, $("panels"), { palette, catalog, cursors, onChannel: chooseChannel, onFixed: chooseFixed }));
}
// A derived channel defined here goes on the panel chosen, and into the layout.
const derivedForm = new DerivedForm({
  form: $("derived-form"), name: $("derived-name"), expression: $("derived-expression"), panel: $("derived-panel"),
}, controls, layouts.PANELS, chooseChannel);
// A maneuver of the history, drawn from its recording beside the live view.
const replay = new ReplayView({
  box: $("replay"), title: $("replay-title"), panels: $("replay-panels"), close: $("replay-close"),
}, { palette, catalog }, layouts.PANELS, body);
const drawReplay = () => { if (store.session) replay.draw(panelChannels(), layout, store.markers); };
const history = new ManeuverHistory($("maneuver-list"), streamPath, async (row) => {
  try {
    await replay.open(row, streamPath);
    drawReplay();
  } catch (err) {
    messages.show(`maneuver ${row.number} not opened: ${err.message}`);
  }
});
// The time under the charts' cursor, for a marker dropped "at the cursor".
let cursorT = null;
for (const box of [$("panels"), $("replay-panels")]) {
  box.addEventListener("mousemove", (event) => {
    const panel = [...panels, ...replay.panels].find((p) => p.root.contains(event.target));
    const t = panel ? panel.timeAt(event.clientX) : null;
    if (t !== null) cursorT = t;
  });
}
new MarkerForm({ form: $("marker-form"), text: $("marker-text"), where: $("marker-where") },
  controls, messages, streamPath, () => cursorT);
const quickLook = new QuickLookView({
  box: $("quicklook-box"), title: $("quicklook-title"), verdicts: $("quicklook-verdicts"),
  modes: $("quicklook-modes"), derivatives: $("quicklook-derivatives"), splane: $("quicklook-splane"),
  bars: $("quicklook-bars"), note: $("quicklook-identification"), text: $("quicklook"),
}, palette);
// A cursor set or moved: every chart shows its lines, every readout its deltas, now.
cursors.onChange(() => {
  for (const panel of panels) panel.mustRedraw = true;
  readoutAtMs = -Infinity;
  scheduleDraw();
});
// Told of each message handled and of each drawing: js/bench_probe.js, which the benchmark
// and the browser tests load (?probe); the page itself keeps no record.
const watchers = [];

// -- layout --------------------------------------------------------------------------------
function applyLayout(next) {
  layout = next;
  for (const panel of panels) panel.mustRedraw = true;
  layouts.store(layout);
  $("window").value = String(layout.window_s);
  $("scroll").value = layout.scroll;
  $("scale").value = layout.scale;
  body.classList.toggle("fixed-scale", layout.scale === "fixed");
  configurePanels();
  drawReplay();
  scheduleDraw();
}

// The layout's channel for each panel, of those this session has (js/layout.js).
function panelChannels() {
  return layouts.channelsShown(layout.panels, store.session.channels.map((c) => c.name), catalog);
}

function configurePanels() {
  if (!store.session || !store.session.channels.length) return;
  panelChannels().forEach((name, i) => {
    panels[i].configure(store, name);
    panels[i].setFixed(layout.fixed[name] ?? catalog.fixedHalfRange(name));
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
$("scroll").addEventListener("change", () => applyLayout({ ...layout, scroll: $("scroll").value }));
$("cursors-clear").addEventListener("click", () => cursors.clear());
$("scale").addEventListener("change", () => applyLayout({ ...layout, scale: $("scale").value }));
$("layout-save").addEventListener("click", () => layouts.saveToFile(layout, body));
$("layout-reset").addEventListener("click", () => applyLayout(layouts.defaultLayout()));
$("layout-load").addEventListener("change", async (event) => {
  const file = event.target.files[0];
  event.target.value = "";
  if (!file) return;
  try {
    const loaded = await layouts.loadFromFile(file, catalog);
    applyLayout(loaded);
    messages.show(`layout loaded from ${file.name}`, true);
    if (store.session) await derivedForm.restore(loaded.derived, store.session.derived ?? []);
  } catch (err) {
    messages.show(`layout not loaded: ${err.message}`);
  }
});

// -- drawing -------------------------------------------------------------------------------
let drawPending = false;
let fallback = null;
let readoutAtMs = -Infinity;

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
  // Scrolling continuously, every chart is redrawn whole at every drawing (the cost the
  // pen saves otherwise: docs/display.md).
  const continuous = layout.scroll === "continuous";
  for (const panel of panels) {
    if (continuous || panel.mustRedraw || panel === oldest) panel.update(layout);
    else panel.ink();
  }
  if (now - readoutAtMs >= READOUT_PERIOD_MS) {
    readoutAtMs = now;
    for (const panel of panels) panel.refreshReadout();
  }
  for (const watcher of watchers) watcher.drew();
}

// -- messages ------------------------------------------------------------------------------
function applySession(session) {
  store.setSession(session);
  layout.derived = session.derived ?? [];  // the server's are the layout's, to save
  layouts.store(layout);
  statusBar.setSession(session);
  controls.setSession(session);
  body.classList.toggle("not-initialized", !session.initialized);
  configurePanels();
  scheduleDraw();
}

function addFrame(frame) {
  if (!store.session || frame.init !== store.session.initialized) return false;
  return store.add(frame);
}

function onMessage(message) {
  let taken = false;  // a frame added to the store
  switch (message.type) {
    case "frame":
      statusBar.frameArrived();
      taken = addFrame(message);
      if (taken) scheduleDraw();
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
    case "markers":
      store.markers = message.markers;
      for (const panel of panels) panel.mustRedraw = true;
      drawReplay();
      scheduleDraw();
      break;
    case "quicklook":
      quickLook.show(message);
      break;
    case "pong":  // the answer to a watcher's ping
      break;
    case "error":
      messages.show(`server: ${message.message}`);
      break;
    default:
      console.warn("overplot: unknown message", message.type);
  }
  for (const watcher of watchers) watcher.message(message, taken);
}

const link = connect({
  onMessage,
  onOpen: () => statusBar.setConnected(true),
  onClose: () => statusBar.setConnected(false),
  path: () => streamPath("/ws"),
});

// Another stream chosen: what this page showed of the last one goes; the new stream's
// session, history and events come on the new connection.
new StreamSelect({ select: $("stream"), label: $("stream-choice") }, () => {
  store.events = [];
  quickLook.hide();
  link.reopen();
  controls.streamChanged();
});

applyLayout(layout);

// What a watcher sees of the page; ``watch`` adds one ({message(message, taken), drew()}).
const display = {
  store, panels, link, replay, history, cursors, layout: () => layout, watch: (watcher) => watchers.push(watcher),
};
if (new URLSearchParams(location.search).has("probe")) {
  import("./bench_probe.js").then(({ attach }) => attach(display));
}
