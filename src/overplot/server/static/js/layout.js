// Layouts: which channel each panel shows, the window, how it scrolls (``scroll``: "page",
// the window moved a few times a second with room at its head, or "continuous", the newest
// sample always at the right edge; a layout without it pages), the scale mode, the fixed
// ranges and the derived channels (name, expression: the server computes them, js/derived.js).
// Kept per browser (localStorage) and saved to / loaded from a file. A layout from a file is
// checked field by field; a bad one is refused with a message and the current one stays.

const STORAGE_KEY = "overplot.layout";
const VERSION = 1;
export const PANELS = 8;
export const WINDOWS_S = [5, 10, 20, 30, 60];
const MAX_EXPRESSION_CHARS = 200;  // the server's (overplot/derived.py), which checks the rest
export const SCROLLS = ["page", "continuous"];

// The paper's eight parameters: the longitudinal ones in the left column, the
// lateral-directional ones in the right.
export const DEFAULT_CHANNELS = [
  "q_dps", "alpha_deg", "nz_g", "theta_deg", "elevator_deg", "beta_deg", "p_dps", "r_dps",
];

export function defaultLayout() {
  return { version: VERSION, panels: [...DEFAULT_CHANNELS], window_s: 20, scroll: "page", scale: "auto", fixed: {}, derived: [] };
}

// The channel each panel shows of ``wanted`` (a layout's panels, or the live view's for a
// maneuver reopened) where the session's channels ``names`` have it; where they lack it, the
// first unused one of its kind: a surface's panel a surface this aircraft has (``catalog``:
// the x29like's canard in the demo's elevator's place), any other panel the first unused.
export function channelsShown(wanted, names, catalog) {
  const chosen = wanted.map((name) => (names.includes(name) ? name : null));
  const unused = (kind) => names.find((n) => kind(n) && !chosen.includes(n));
  for (let i = 0; i < chosen.length; i++) {
    if (chosen[i] !== null) continue;
    const surface = catalog.isSurface(wanted[i]) ? unused((n) => catalog.isSurface(n)) : undefined;
    chosen[i] = surface ?? unused(() => true) ?? names[0];
  }
  return chosen;
}

// Check a layout read from storage or a file, its channel names by the server's rule
// (``catalog``, js/channels.js); returns it cleaned, or throws an Error that says what is wrong.
export function checkLayout(raw, catalog) {
  if (typeof raw !== "object" || raw === null || Array.isArray(raw)) {
    throw new Error("a layout is a JSON object");
  }
  if (raw.version !== VERSION) throw new Error(`layout version ${raw.version}, expected ${VERSION}`);
  const panels = raw.panels;
  if (!Array.isArray(panels) || panels.length !== PANELS || !panels.every((c) => catalog.isName(c))) {
    throw new Error(`'panels' must be ${PANELS} channel names`);
  }
  if (!WINDOWS_S.includes(raw.window_s)) {
    throw new Error(`'window_s' must be one of ${WINDOWS_S.join(", ")} s, got ${raw.window_s}`);
  }
  const scroll = raw.scroll ?? "page";
  if (!SCROLLS.includes(scroll)) {
    throw new Error(`'scroll' must be one of ${SCROLLS.join(", ")}, got ${JSON.stringify(raw.scroll)}`);
  }
  if (raw.scale !== "auto" && raw.scale !== "fixed") {
    throw new Error(`'scale' must be "auto" or "fixed", got ${JSON.stringify(raw.scale)}`);
  }
  const fixed = {};
  for (const [name, value] of Object.entries(raw.fixed ?? {})) {
    if (!catalog.isName(name) || typeof value !== "number" || !(value > 0) || !Number.isFinite(value)) {
      throw new Error(`'fixed' must map channel names to positive numbers (${name})`);
    }
    fixed[name] = value;
  }
  const derived = raw.derived ?? [];
  const isDerived = (d) => typeof d === "object" && d !== null && catalog.isName(d.name)
    && typeof d.expression === "string" && d.expression.length > 0 && d.expression.length <= MAX_EXPRESSION_CHARS;
  if (!Array.isArray(derived) || !derived.every(isDerived)) {
    throw new Error("'derived' must be a list of {name, expression}, each name a channel name");
  }
  const kept = derived.map(({ name, expression }) => ({ name, expression }));
  return { version: VERSION, panels: [...panels], window_s: raw.window_s, scroll, scale: raw.scale, fixed, derived: kept };
}

export function loadStored(catalog) {
  try {
    const text = localStorage.getItem(STORAGE_KEY);
    return text ? checkLayout(JSON.parse(text), catalog) : defaultLayout();
  } catch {
    return defaultLayout();
  }
}

export function store(layout) {
  try {
    localStorage.setItem(STORAGE_KEY, JSON.stringify(layout));
  } catch {
    // storage full or disabled: the layout still applies to this page
  }
}

// Offer the layout as a download, through a link put in ``parent`` for the moment.
export function saveToFile(layout, parent) {
  const blob = new Blob([JSON.stringify(layout, null, 1) + "\n"], { type: "application/json" });
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = "overplot-layout.json";
  parent.appendChild(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(link.href), 1000);
}

export async function loadFromFile(file, catalog) {
  if (file.size > 64 * 1024) throw new Error(`${file.name} is too large for a layout`);
  let parsed;
  try {
    parsed = JSON.parse(await file.text());
  } catch (err) {
    throw new Error(`${file.name} is not JSON: ${err.message}`);
  }
  return checkLayout(parsed, catalog);
}
