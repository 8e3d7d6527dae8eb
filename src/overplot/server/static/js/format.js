// How the panels write a channel: its axis label and its axes' style, and a value in the
// readout with as many digits as its size and unit deserve.

export const FONT = '"DejaVu Sans", Arial, sans-serif';

// A uPlot axis in the panels' style.
export function axis(label, size) {
  return {
    label,
    size,
    labelSize: 18,
    labelGap: 0,
    labelFont: `bold 12px ${FONT}`,
    font: `12px ${FONT}`,
    stroke: "#222222",
    grid: { stroke: "#e2e2e2", width: 1 },
    ticks: { stroke: "#b0b0b0", width: 1, size: 4 },
  };
}

export function formatValue(v, unit) {
  if (v === null || v === undefined) return "—";
  const a = Math.abs(v);
  const digits = unit === "g" ? 3 : a < 10 ? 2 : a < 100 ? 1 : 0;
  const text = v.toFixed(digits);
  return Number(text) === 0 ? text.replace("-", "") : text;  // no "-0.00"
}

export function channelLabel(channel) {
  return channel.unit ? `${channel.title}, ${channel.unit}` : channel.title;
}
