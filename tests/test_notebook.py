"""The notebook runs top to bottom (nbclient), so it never rots."""

from __future__ import annotations

from pathlib import Path

import nbformat
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().parent.parent / "notebooks" / "paper_reproduction.ipynb"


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
