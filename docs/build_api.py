"""Build the API reference of mobman and constraints from their docstrings (pdoc), as HTML pages.

    python docs/build_api.py OUT      (needs the docs extra: pip install -e '.[docs]')

Every module of both packages is listed from the source tree (pdoc alone would follow the packages'
``__all__``, which names functions and classes, not modules), ``mobman.__main__`` aside (importing it
runs the command line). Modules are imported as pdoc documents them; none needs an optional extra
(pyarrow, Dask, rosbags, YAML) at import. Exit status 1, with pdoc's warnings, when a module cannot be
imported or documented; 0 when every page is written. OUT/index.html is the start page.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("mobman", "constraints")
LEFT_OUT = ("mobman.__main__",)


def modules(root: Path = ROOT) -> list[str]:
    """Every module of :data:`PACKAGES` below ``root``, packages before their modules, sorted."""
    found = []
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            name = ".".join(parts)
            if name not in LEFT_OUT:
                found.append(name)
    return sorted(found)


def build(out: Path) -> list[str]:
    """Write the pages into ``out``; pdoc's warnings, one line each (none when every module was documented)."""
    import pdoc

    sys.path.insert(0, str(ROOT))
    pdoc.render.configure(docformat="google", footer_text="mobman")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.filterwarnings("ignore", "zmq.eventloop.ioloop is deprecated", DeprecationWarning)  # meshcat's
        specs: list[str] = []
        covered: set[str] = set()
        for name in modules():  # a package without __all__ brings its modules along: name each once
            if name not in covered:
                specs.append(name)
                covered.update(pdoc.extract.walk_specs([name]))
        pdoc.pdoc(*specs, output_directory=out)
    return [" ".join(str(w.message).split())[:300] for w in caught]


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python docs/build_api.py OUT", file=sys.stderr)
        return 2
    problems = build(Path(argv[0]))
    for line in problems:
        print(f"pdoc: {line}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
