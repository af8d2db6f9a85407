"""Design sweeps: the spec, the cases, the run (local or Dask) and the table.

Its public names are imported when first used (:mod:`mobman._lazy`)."""

from mobman._lazy import exports

_NAMES = (
    "BUDGET_ERROR CHUNKS_PER_WORKER FIXED_COLUMNS ROW_COLUMNS_KEY STAGING SweepOptions SweepRun TABLE "
    "clear_staging run_sweep staging_dir sweep_table validate"
)
__getattr__, __dir__, __all__ = exports(__name__, {"mobman.sweep.run": _NAMES})
