"""What a person reads: the text summary, figures, the animation and the pages.

The names below keep ``from mobman.report import ...`` of 0.1 working; they are
imported when first used (PEP 562).
"""

from mobman._lazy import exports

_EXPORTS = {
    "MAX_FRAMES": "mobman.report.pages",
    "PAGE_STYLE": "mobman.report.pages",
    "SCENARIO_FIGURES": "mobman.report.pages",
    "check_frames": "mobman.report.pages",
    "contact_overlays": "mobman.report.pages",
    "result_animation": "mobman.report.pages",
    "result_file_set": "mobman.report.pages",
    "scenario_files": "mobman.report.pages",
    "scenario_index_html": "mobman.report.pages",
}

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
