"""What a person reads: the text summary, figures, the animation and the pages.

The names below keep ``from mobman.report import ...`` of 0.1 working; they are
imported when first used (PEP 562).
"""

from mobman._lazy import exports

_EXPORTS = {
    "ANIMATED": "mobman.report.pages",
    "BudgetError": "mobman.report.pages",
    "FIGURES": "mobman.report.pages",
    "MAX_FRAMES": "mobman.report.pages",
    "PAGE_STYLE": "mobman.report.pages",
    "PaperStudy": "mobman.report.pages",
    "Robot": "mobman.report.pages",
    "SCENARIO_FIGURES": "mobman.report.pages",
    "SLIP_TOLERANCE": "mobman.report.pages",
    "Summary": "mobman.report.pages",
    "TorqueResult": "mobman.report.pages",
    "check_frames": "mobman.report.pages",
    "contact_columns": "mobman.report.pages",
    "contact_overlays": "mobman.report.pages",
    "contact_summary": "mobman.report.pages",
    "index_html": "mobman.report.pages",
    "layout": "mobman.report.pages",
    "paper_files": "mobman.report.pages",
    "result_animation": "mobman.report.pages",
    "result_columns": "mobman.report.pages",
    "result_files": "mobman.report.pages",
    "scenario_files": "mobman.report.pages",
    "scenario_index_html": "mobman.report.pages",
    "slip_verdict": "mobman.report.pages",
    "summary_rows": "mobman.report.pages",
    "summary_table": "mobman.report.pages",
}

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
