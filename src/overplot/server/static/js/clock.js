// The time axis's labels. A simulator or a file replay counts source time in seconds from
// its start; IRIG time and the wall clock count seconds of the day (or since 1970), whose
// ten-digit labels would run into each other: those are shown as the time of day, UTC,
// hh:mm:ss with as many decimals as the tick spacing needs.

const CLOCK_FROM_S = 10000;  // below, plain seconds read better than a time of day
const DAY_S = 86400;

export function isClockTime(tS) {
  return Math.abs(tS) >= CLOCK_FROM_S;
}

export function timeOfDay(tS, spacingS = 1) {
  const decimals = spacingS >= 1 ? 0 : Math.min(3, Math.ceil(-Math.log10(spacingS) - 1e-9));
  const scale = 10 ** decimals;
  const ticks = Math.round((((tS % DAY_S) + DAY_S) % DAY_S) * scale) % (DAY_S * scale);
  const seconds = ticks / scale;
  const two = (n) => String(Math.floor(n)).padStart(2, "0");
  const sec = (seconds % 60).toFixed(decimals).padStart(decimals ? 3 + decimals : 2, "0");
  return `${two(seconds / 3600)}:${two((seconds % 3600) / 60)}:${sec}`;
}

// uPlot's ``values`` for the time axis: seconds, or the time of day past CLOCK_FROM_S.
export function timeLabels(u, splits, axisIndex, space, spacingS) {
  if (!splits.length || !isClockTime(splits[splits.length - 1])) {
    const decimals = spacingS >= 1 ? 0 : Math.min(3, Math.ceil(-Math.log10(spacingS) - 1e-9));
    return splits.map((t) => t.toFixed(decimals));
  }
  return splits.map((t) => timeOfDay(t, spacingS));
}

// Pixels between time ticks: a time of day is three times as wide as a count of seconds.
export function timeSpacingPx(u, axisIndex, min, max) {
  return isClockTime(max) ? 110 : 50;
}
