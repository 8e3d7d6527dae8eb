"""The envelope-expansion campaign (docs/campaign.md): every flight of a campaign through the
engine, one table of its maneuvers, and the trend of each mode to the planned next points."""
