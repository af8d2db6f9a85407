"""What a person reads: the text summary, figures, the animation and the pages.

Its public names are imported when first used (:mod:`mobman._lazy`)."""

from mobman._lazy import exports

_NAMES = (
    "MAX_FRAMES PAGE_STYLE SCENARIO_FIGURES check_frames contact_overlays result_animation result_file_set "
    "scenario_files scenario_index_html"
)
__getattr__, __dir__, __all__ = exports(__name__, {"mobman.report.pages": _NAMES})
