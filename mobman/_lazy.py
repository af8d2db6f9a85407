"""Lazy re-exports (PEP 562) and the aliases that keep mobman 0.1's flat module paths importable.

A package lists ``name -> module`` and imports the module when the name is first used, so that
``import mobman`` and ``mobman --help`` do not load Pinocchio, SciPy or matplotlib.

mobman 0.1 kept its modules flat (``mobman.results``, ``mobman.contact``, ...); they now live in
layered sub-packages. ``import mobman.results`` still works for the 0.x series: an import hook
answers the old name with the very module object of the new one (so a patch through either name
patches both).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
from collections.abc import Callable
from typing import Any

# mobman 0.1's module paths -> where they live now
MOVED = {
    "mobman.robot_model": "mobman.robot.pinocchio_model",
    "mobman.urdf_tree": "mobman.robot.urdf_tree",
    "mobman.wheel_detection": "mobman.robot.wheels",
    "mobman.kinematics": "mobman.robot.kinematics",
    "mobman.frame_positions": "mobman.robot.frames",
    "mobman.payload": "mobman.robot.payload",
    "mobman.parameters": "mobman.robot.paper_parameters",
    "mobman.description": "mobman.robot.paper_description",
    "mobman.trajectories.one_axis": "mobman.trajectories.jerk.one_axis",
    "mobman.trajectories.cruise": "mobman.trajectories.jerk.cruise",
    "mobman.trajectories.fixed_duration": "mobman.trajectories.jerk.fixed_duration",
    "mobman.trajectories.jerk_limited": "mobman.trajectories.jerk.jerk_limited",
    "mobman.trajectories.compiled": "mobman.trajectories.jerk.compiled",
    "mobman.trajectories.profile_polynomials": "mobman.trajectories.jerk.polynomials",
    "mobman.paper_model": "mobman.dynamics.paper_model",
    "mobman.limits": "mobman.analysis.limits",
    "mobman.contact": "mobman.analysis.contact",
    "mobman.results": "mobman.files.results",
    "mobman.scenario": "mobman.files.scenario",
    "mobman.output": "mobman.files.output",
    "mobman.summary": "mobman.report.summary",
    "mobman.figures": "mobman.report.figures",
    "mobman.contact_figures": "mobman.report.contact_figures",
    "mobman.scene": "mobman.report.scene",
    "mobman.view": "mobman.report.view",
    "mobman.viewer": "mobman.report.animation",
    "mobman.tracking": "mobman.simulation.tracking",
    "mobman.replay": "mobman.simulation.replay",
    "mobman.sweep_cases": "mobman.sweep.cases",
    "mobman.sweep_spec": "mobman.sweep.spec",
    "mobman.sweep_report": "mobman.sweep.report",
    "mobman.study": "mobman.paper.study",
}


def exports(package: str, modules: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``__getattr__``, ``__dir__`` and ``__all__`` for a package whose names are imported on first use.

    ``modules`` maps a module to the names it exports, separated by spaces.
    """
    names = {name: module for module, listed in modules.items() for name in listed.split()}

    def __getattr__(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *names})

    return __getattr__, __dir__, sorted(names)


def _target(fullname: str) -> str | None:
    for old, new in MOVED.items():
        if fullname == old or fullname.startswith(old + "."):
            return new + fullname[len(old):]
    return None


class _Alias(importlib.abc.Loader):
    def __init__(self, target: str) -> None:
        self.target = target
        self.spec: Any = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> Any:
        module = importlib.import_module(self.target)
        self.spec = module.__spec__
        return module

    def exec_module(self, module: Any) -> None:
        module.__spec__ = self.spec  # the import system set the old name's spec on it: give it back


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        new = _target(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Alias(new))


def install() -> None:
    """Answer mobman 0.1's module paths (once per process)."""
    if not any(isinstance(finder, _MovedFinder) for finder in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
