// What the page knows of channels, as the server describes them (GET /api/channels,
// server/channel_catalog.py): the channel-name rule (lower snake case ending in a unit suffix,
// or a dimensionless name), the unit suffixes, and each channel's default display scales.
// Fetched once at start; the page copies none of it.

const RETRY_MS = 1000;

export class ChannelCatalog {
  constructor(description) {
    this.rule = new RegExp(description.name_pattern);
    this.dimensionless = new Set(description.dimensionless);
    this.units = new Map(description.units.map((u) => [u.suffix, u]));
    this.floorDefault = description.floor_half_range_default;
    this.fixed = new Map(description.standard.map((c) => [c.name, c.fixed_half_range]));
    this.fixedDefault = description.fixed_half_range_default;
    this.surfaces = new Set(description.surfaces);
  }

  // The description from the server; tried again every second until it comes (``onWait`` is
  // told why, each time), since the page can show nothing without it.
  static async fetch(onWait) {
    for (;;) {
      try {
        const answer = await fetch("/api/channels");
        if (answer.ok) return new ChannelCatalog(await answer.json());
        onWait(`the channel description is not available (${answer.status})`);
      } catch (err) {
        onWait(`the server did not answer: ${err.message}`);
      }
      await new Promise((done) => setTimeout(done, RETRY_MS));
    }
  }

  // channels.validate_name's rule: lower snake case, and a known unit suffix or dimensionless.
  isName(name) {
    if (typeof name !== "string" || !this.rule.test(name)) return false;
    return this.dimensionless.has(name) || this.unitOf(name) !== undefined;
  }

  // The unit a name carries in its last "_suffix" (units.unit_of), undefined for none.
  unitOf(name) {
    const cut = name.lastIndexOf("_");
    return cut > 0 ? this.units.get(name.slice(cut + 1)) : undefined;
  }

  // Smallest half-range shown about zero for a channel, by its unit: sensor noise on a quiet
  // channel does not fill the panel.
  floor(name) {
    return this.dimensionless.has(name) ? this.floorDefault : this.unitOf(name)?.floor_half_range ?? this.floorDefault;
  }

  // A control surface's position (channels.SURFACES), whichever aircraft has it.
  isSurface(name) {
    return this.surfaces.has(name);
  }

  // The fixed scale's half-range (about zero) of a channel, where the layout gives none.
  fixedHalfRange(name) {
    return this.fixed.get(name) ?? this.fixedDefault;
  }
}
