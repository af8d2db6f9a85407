"""The package's layers, bottom to top as the data flows: no module imports one above it.

Every import of a mobman module counts, at the top of a file or inside a function (a lazy import is
still a dependency), and so do imports made only for type checkers.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

LAYERS = (  # bottom to top; a module may import its own layer and those below
    ("mobman._lazy", "mobman.errors", "mobman.memory", "mobman.numbers", "mobman.tolerances", "mobman.version",
     "mobman.workers"),
    ("mobman.robot",),
    ("mobman.trajectories",),
    ("mobman.motion",),
    ("mobman.dynamics",),
    ("mobman.analysis",),
    ("mobman.files",),
    ("mobman.report",),
    ("mobman.simulation",),
    ("mobman.retime",),
    ("mobman.sweep",),
    ("mobman.ros",),
    ("mobman.paper",),
    ("mobman.cli", "mobman.__main__", "mobman"),
)


def layer(module: str) -> int:
    best, level = -1, None
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, level = len(prefix), i
    assert level is not None, f"{module} belongs to no layer: add it to LAYERS"
    return level


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path: Path, package: str) -> list[tuple[int, str]]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the importing package
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                name = ".".join([*base, node.module] if node.module else base)
            else:
                name = node.module or ""
            found.append((node.lineno, name))
            # "from mobman.x import y" may import the module mobman.x.y
            found += [(node.lineno, f"{name}.{alias.name}") for alias in node.names
                      if (ROOT / Path(*name.split("."), alias.name)).exists()
                      or (ROOT / Path(*name.split("."), alias.name + ".py")).exists()]
    return found


def test_no_module_imports_a_layer_above_it():
    wrong = []
    for path in sorted((ROOT / "mobman").rglob("*.py")):
        me = module_name(path)
        package = me if path.name == "__init__.py" else me.rpartition(".")[0]
        for line, name in imports(path, package):
            if (name == "mobman" or name.startswith("mobman.")) and layer(name) > layer(me):
                wrong.append(f"{path.relative_to(ROOT)}:{line} ({me}) imports {name}")
    assert not wrong, "imports that climb a layer:\n" + "\n".join(wrong)


def imports_of(folder: str, package: str) -> list[str]:
    """Every import in ``folder`` of ``package`` or one of its modules, as "file:line imports name"."""
    return [
        f"{path.relative_to(ROOT)}:{line} imports {name}"
        for path in sorted((ROOT / folder).rglob("*.py"))
        for line, name in imports(path, folder)
        if name == package or name.startswith(package + ".")
    ]


def test_constraints_never_import_mobman():
    wrong = imports_of("constraints", "mobman")
    assert not wrong, "\n".join(wrong)


def test_the_layer_rule_sees_a_climbing_import(tmp_path):
    """The checker itself: a robot module importing the report would be caught."""
    assert layer("mobman.robot.robot") < layer("mobman.report.pages")
    assert layer("mobman.trajectories.jerk.one_axis") < layer("mobman.motion")
    assert layer("mobman.files.results") > layer("mobman.analysis.limits")


def test_benchmarks_never_import_the_tests():
    wrong = imports_of("benchmarks", "tests")
    assert not wrong, "\n".join(wrong)


def test_the_architecture_page_names_every_part_and_module():
    """docs/architecture.md's tree names every sub-package and every module, in the layers' order."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    tree = text[text.index("```\n") : text.index("```", text.index("```\n") + 4)]
    missing = []
    for package in ("mobman", "constraints"):
        for path in sorted((ROOT / package).rglob("*.py")):
            if path.name != "__init__.py" and path.stem not in tree:
                missing.append(str(path.relative_to(ROOT)))
        for folder in sorted(p for p in (ROOT / package).rglob("*") if (p / "__init__.py").is_file()):
            if folder.name + "/" not in tree:
                missing.append(str(folder.relative_to(ROOT)) + "/")
    assert not missing, f"docs/architecture.md does not name {missing}"
    parts = [prefix for prefixes in LAYERS[1:-1] for prefix in prefixes]
    where = [next(tree.index(prefix.replace(".", "/") + end) for end in ("/", ".py") if prefix.replace(".", "/") + end
                  in tree) for prefix in parts]  # fmt: skip
    assert where == sorted(where), f"docs/architecture.md lists the layers out of order: {parts}"
