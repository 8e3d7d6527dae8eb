// How the panels write a channel: its axis label, and a value in the readout with as many
// digits as its size and unit deserve.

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
