// Vertical scales. After initialize the traces are perturbations from trim, so the scale is
// symmetric about zero and only as wide as the data in the window needs (the paper's
// "favourable scaling": more detail than a strip chart scaled for the whole flight), never
// narrower than a floor per unit, so sensor noise on a quiet channel does not fill the panel.
// Before initialize the values are absolute and the scale spans them.

// The floors (per unit) and the fixed-scale defaults (per channel) are the server's
// (GET /api/channels, js/channels.js): the callers pass them in.

// The next "nice" number (1, 2, 2.5, 5 times a power of ten) at or above x > 0.
export function niceCeil(x) {
  const power = Math.pow(10, Math.floor(Math.log10(x)));
  for (const step of [1, 2, 2.5, 5, 10]) {
    if (step * power >= x * (1 - 1e-9)) return step * power;
  }
  return 10 * power;
}

function extent(columns, widths) {
  let lo = Infinity;
  let hi = -Infinity;
  columns.forEach((column, c) => {
    for (let i = 0; i < column.length; i++) {
      const v = column[i];
      if (v === null) continue;
      // Around a prediction (columns after the first), include its tolerance band.
      const w = c > 0 && widths[i] !== null && widths[i] !== undefined ? widths[i] : 0;
      if (v - w < lo) lo = v - w;
      if (v + w > hi) hi = v + w;
    }
  });
  return [lo, hi];
}

// Symmetric about zero: [-h, h] with h nice, at least ``floor``; it shrinks only when
// the data needs less than 40 % of it (so the scale does not flicker between two steps).
// A channel with a tolerance band gets at least twice the band's absolute half-width, so the
// band fills at most the middle half of a quiet panel.
export function aroundZero(columns, widths, unitFloor, previous, tolerance = null) {
  const [lo, hi] = extent(columns, widths);
  const floor = Math.max(unitFloor, tolerance ? 2 * tolerance.abs : 0);
  if (!Number.isFinite(lo)) return previous ?? [-floor, floor];  // nothing to show yet
  const need = Math.max(Math.abs(lo), Math.abs(hi));
  let half = niceCeil(Math.max(need * 1.08, floor));
  if (previous && previous[1] > half && need < 0.4 * previous[1]) {
    half = Math.max(half, niceCeil(previous[1] * 0.4));
  } else if (previous && previous[1] > half) {
    half = previous[1];
  }
  return [-half, half];
}

// Absolute values (before initialize): the data's span, padded, at least twice the floor.
export function spanning(columns, floor) {
  const [lo, hi] = extent(columns, []);
  if (!Number.isFinite(lo)) return [-1, 1];
  const mid = (lo + hi) / 2;
  const half = niceCeil(Math.max((hi - lo) / 2 * 1.1, floor));
  const step = half / 2;
  return [Math.floor((mid - half) / step) * step, Math.ceil((mid + half) / step) * step];
}

export function fixed(halfRange) {
  return [-halfRange, halfRange];
}
