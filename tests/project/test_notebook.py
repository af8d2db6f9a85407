"""The notebook runs top to bottom (nbclient), so it never rots; the notebook extra installs what it imports."""

from __future__ import annotations

import re
import sys
from importlib.metadata import distributions, packages_distributions
from pathlib import Path

import nbformat
from nbclient import NotebookClient

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "notebooks" / "paper_reproduction.ipynb"


def test_notebook_executes_and_shows_figures(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 8  # Figures 2-7, the residual and the path
    text = "".join(o.get("text", "") for o in outputs)
    assert "violates the no-slip constraint" in text
    assert "formulations (a) and (b) differ by" in text


def _normal(name: str) -> str:
    """A distribution's name as pip compares them (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _names(requirements: list[str]) -> set[str]:
    return {_normal(re.match(r"[A-Za-z0-9._-]+", r).group()) for r in requirements}


def _distribution(module: str, top_level: dict[str, list[str]]) -> str:
    """The installed distribution that provides the top-level ``module`` (pinocchio's "pin" ships it in a prefix)."""
    if module in top_level:
        return top_level[module][0]
    for dist in distributions():
        if any(str(f).endswith(f"/{module}/__init__.py") for f in dist.files or ()):
            return dist.metadata["Name"]
    raise AssertionError(f"no installed distribution provides {module!r}")


def test_notebook_extra_installs_what_the_notebook_imports():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    source = "\n".join(cell.source for cell in nb.cells if cell.cell_type == "code")
    modules = set(re.findall(r"^\s*(?:from|import)\s+([A-Za-z_]\w*)", source, re.M)) - set(sys.stdlib_module_names)
    assert {"mobman", "numpy", "pinocchio", "IPython"} <= modules  # the parse finds the imports
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    extras = project["optional-dependencies"]
    notebook = _names(extras["notebook"])
    installed = _names(project["dependencies"]) | notebook | {_normal(project["name"])}
    top_level = packages_distributions()
    missing = sorted(m for m in modules if _normal(_distribution(m, top_level)) not in installed)
    assert not missing, f"the notebook imports {missing}, which neither the dependencies nor .[notebook] install"
    assert {"notebook", "ipykernel", "nbclient", "nbformat"} <= notebook  # Jupyter, the kernel, jupyter execute
    assert notebook - {"notebook"} <= _names(extras["test"])  # the test above runs it with the test extra
