"""Files mobman reads and writes: result CSVs and sidecars, scenarios, staged output sets."""
