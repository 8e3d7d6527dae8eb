// The card's limits on a panel, and the tolerance band's meaning in its head.
//
// The server gives each column the card's limits it is drawn with (server/messages.py
// column_limits: a surface's travel on its own panel, its rate limit on its rate panel,
// ``elevator_dps``), absolute. Once initialized the traces are perturbations from trim, so the
// lines are drawn at the limit less the trim, where the trace would touch them. They are
// dashed, in the position-limit event's colour, labelled at the panel's right edge, and the
// automatic scale always takes them in: on a surface's panel, how much travel is left is the
// point.

import { formatValue } from "./format.js";

const MARGIN = 0.08;  // of the span, beyond the outer line, so the label stays inside

// [{value, label}] of ``channel`` (a session column) in the values the panel shows.
export function limitLines(channel, session) {
  const limits = channel && channel.limits;
  if (!limits) return [];
  const offset = session.initialized ? (session.trim[channel.name] ?? 0) : 0;
  return [["max", limits.max], ["min", limits.min]].map(([which, value]) => ({
    value: value - offset,
    label: `${which} ${formatValue(value, channel.unit)} ${channel.unit}`,
  }));
}

// ``range`` [lo, hi] widened to take in every line.
export function withLimits(range, lines) {
  if (!lines.length) return range;
  let [lo, hi] = range;
  for (const { value } of lines) {
    lo = Math.min(lo, value);
    hi = Math.max(hi, value);
  }
  const pad = MARGIN * (hi - lo);
  return [Math.min(range[0], lo - pad), Math.max(range[1], hi + pad)];
}

// Draw ``lines`` on uPlot ``u``'s canvas, dashed, in the ``palette``'s limit colour.
export function drawLimits(u, lines, palette) {
  if (!lines.length) return;
  const { ctx, bbox } = u;
  const ratio = u.pxRatio ?? window.devicePixelRatio ?? 1;
  const { colour, text } = palette.event("position_limit");
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.lineWidth = ratio;
  ctx.setLineDash([6 * ratio, 4 * ratio]);
  ctx.font = `${10 * ratio}px "DejaVu Sans", Arial, sans-serif`;
  ctx.textAlign = "right";
  for (const { value, label } of lines) {
    const y = Math.round(u.valToPos(value, "y", true)) + 0.5;
    if (y < bbox.top || y > bbox.top + bbox.height) continue;
    ctx.beginPath();
    ctx.moveTo(bbox.left, y);
    ctx.lineTo(bbox.left + bbox.width, y);
    ctx.stroke();
    ctx.fillStyle = text || colour;
    ctx.textBaseline = y < bbox.top + 14 * ratio ? "top" : "bottom";
    ctx.fillText(`limit ${label}`, bbox.left + bbox.width - 4 * ratio, y + (ctx.textBaseline === "top" ? 2 : -2) * ratio);
  }
  ctx.restore();
}

// The band's meaning for ``channel`` (its card's tolerance {abs, rel}), or "" without one.
export function toleranceText(channel) {
  const tol = channel && channel.tolerance;
  if (!tol) return "";
  const parts = [];
  if (tol.abs) parts.push(`±${formatValue(tol.abs, channel.unit)} ${channel.unit}`.trim());
  if (tol.rel) parts.push(`${Math.round(tol.rel * 1000) / 10} %`);
  return parts.length ? `tolerance: ${parts.join(" or ")}` : "";
}
