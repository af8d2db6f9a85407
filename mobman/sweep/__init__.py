"""Design sweeps: the spec, the cases, the run (local or Dask) and the table.

The names below keep ``from mobman.sweep import ...`` of 0.1 working; they are
imported when first used (PEP 562).
"""

from mobman._lazy import exports

_EXPORTS = {
    "BUDGET_ERROR": "mobman.sweep.run",
    "BudgetError": "mobman.sweep.run",
    "CHECKS": "mobman.sweep.run",
    "CHUNKS_PER_WORKER": "mobman.sweep.run",
    "Check": "mobman.sweep.run",
    "Chunk": "mobman.sweep.run",
    "ChunkResult": "mobman.sweep.run",
    "FIXED_COLUMNS": "mobman.sweep.run",
    "METRICS": "mobman.sweep.run",
    "Metric": "mobman.sweep.run",
    "ROW_COLUMNS_KEY": "mobman.sweep.run",
    "RobotError": "mobman.sweep.run",
    "STAGING": "mobman.sweep.run",
    "ScenarioError": "mobman.sweep.run",
    "Sweep": "mobman.sweep.run",
    "SweepError": "mobman.sweep.run",
    "SweepOptions": "mobman.sweep.run",
    "SweepRun": "mobman.sweep.run",
    "TABLE": "mobman.sweep.run",
    "Task": "mobman.sweep.run",
    "Value": "mobman.sweep.run",
    "build_case": "mobman.sweep.run",
    "clear_staging": "mobman.sweep.run",
    "run_chunk": "mobman.sweep.run",
    "run_sweep": "mobman.sweep.run",
    "staging_dir": "mobman.sweep.run",
    "sweep_table": "mobman.sweep.run",
    "validate": "mobman.sweep.run",
    "workers_pool": "mobman.sweep.run",
    "write_file": "mobman.sweep.run",
}

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
