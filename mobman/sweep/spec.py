"""Sweep files (TOML): a base scenario and the scenario keys to vary, resolved into cases.

```toml
scenario = "tiago_arc.toml"      # the base scenario, relative to this file
mode = "grid"                    # "grid" (Cartesian product) | "zip" (side by side) | "random"
samples = 100                    # random only: how many cases
seed = 1                         # random only (default 0)
[vary]
"joints.arm_1_joint.vmax" = [0.2, 0.4, 0.6]                 # a list of values
"payload.mass" = { start = 0.0, stop = 5.0, num = 11 }      # evenly spaced, both ends included
"platform" = [{ type = "unicycle", speed = [0.2] }, { type = "unicycle", speed = [0.4] }]  # whole tables
"time.dt" = { low = 0.01, high = 0.02 }                      # random only: uniform in [low, high)
```

A key path names a scenario key by its tables (``joints.arm_1_joint.vmax``);
missing tables are created (``payload.mass`` adds a ``[payload]``). In
``grid`` mode the last key varies fastest; in ``zip`` mode every list has
the same length; in ``random`` mode each case draws every key independently
(a list or a ``start/stop/num`` range: one of its values; ``low/high``:
uniform), with ``np.random.default_rng(seed)``.

Each case's key is a hash of the base scenario (its tables and the folder
relative paths are taken from), the varied key paths, the case's values and
the contents of the files they name (the robot's URDF, csv samples:
:mod:`mobman.sweep.inputs`), so a resumed sweep recognises the cases it has
already computed, whatever their order, and never those of an edited robot.
Cases are resolved when asked (:attr:`Case.data`), sharing the base
scenario's tables: a sweep of 10^6 cases holds their values, not 10^6
scenarios.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mobman.errors import MAX_SHOWN, MobmanError, shown
from mobman.files.scenario import ScenarioError, _check_keys, _hint, read_toml
from mobman.numbers import finite_number

SWEEP_KEYS = {"scenario", "mode", "samples", "seed", "vary"}
MODES = ("grid", "zip", "random")
RANGE_KEYS = {"start", "stop", "num"}
MAX_CASES = 1_000_000
"""The most cases one sweep may have (each is kept as a table row; a resume reads them back)."""
UNIFORM_KEYS = {"low", "high"}


class SweepError(MobmanError, ValueError):
    """A sweep file or one of its cases cannot be used; the message names the case and the key."""


@dataclass(frozen=True)
class Case:
    """One resolved case.

    Attributes:
        index: its position in the sweep (the case id), from 0.
        key: hash of the base scenario, its folder, the varied key paths and this case's values (hex).
        values: the varied values, in the order of :attr:`Sweep.keys`.
        base: the base scenario's tables (shared by every case: never changed).
        paths: the varied key paths (shared by every case).
    """

    index: int
    key: str
    values: tuple[Any, ...]
    base: dict[str, Any] = field(repr=False, compare=False)
    paths: tuple[str, ...] = field(repr=False, compare=False)

    @property
    def data(self) -> dict[str, Any]:
        """The resolved scenario tables, built when asked (a sweep of 10^6 cases never holds 10^6 of them)."""
        return resolved(self.base, self.paths, self.values)

    def label(self, keys: tuple[str, ...]) -> str:
        """``case 3 (payload.mass=2.5, joints.arm_1_joint.vmax=0.4)``."""
        return f"case {self.index} (" + ", ".join(f"{k}={_text(v)}" for k, v in zip(keys, self.values)) + ")"


class Cases(Sequence[Case]):
    """A sweep's cases, each built when asked (its values from its index, its key hashed then): a grid of 10^6
    cases costs its keys' values, not 10^6 cases, until it runs.

    ``choices``: each key's values (a list or a range); ``rows``: the drawn values of a random sweep (None for
    a grid or zip, whose values follow from the index: the last key fastest in a grid, as itertools.product).
    """

    def __init__(
        self,
        count: int,
        choices: list[Sequence[Any]],
        rows: list[tuple[Any, ...]] | None,
        mode: str,
        base: dict[str, Any],
        paths: tuple[str, ...],
        key: Callable[[tuple[Any, ...]], str],
    ) -> None:
        self.size, self.choices, self.rows, self.mode = count, choices, rows, mode
        self.base, self.paths, self.key = base, paths, key

    def __len__(self) -> int:
        return self.size

    def values(self, index: int) -> tuple[Any, ...]:
        """The varied values of case ``index``."""
        if self.rows is not None:
            return self.rows[index]
        if self.mode == "zip":
            return tuple(c[index] for c in self.choices)
        out = []
        for c in reversed(self.choices):  # mixed radix: the last key varies fastest
            index, digit = divmod(index, len(c))
            out.append(c[digit])
        return tuple(reversed(out))

    def column(self, k: int) -> Sequence[Any]:
        """The values key ``k`` takes over the cases, repeats possible (a grid's or zip's: its own list or range)."""
        if self.rows is None:
            return self.choices[k]
        return [row[k] for row in self.rows]

    def first_at(self, k: int, position: int) -> int:
        """The index of the first case whose key ``k`` has the value at ``position`` of :meth:`column` (in a grid,
        the other keys at their first values)."""
        if self.rows is not None or self.mode == "zip":
            return position
        return position * math.prod(len(c) for c in self.choices[k + 1 :])

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self.size))]
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"case indices are integers, got {i!r}")
        if not -self.size <= i < self.size:
            raise IndexError(i)
        index = int(i) % self.size
        values = self.values(index)
        return Case(index, self.key(values), tuple(values), self.base, self.paths)

    def __iter__(self) -> Iterator[Case]:
        return (self[i] for i in range(self.size))


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep: where it came from, the base scenario's folder, the varied keys and the cases."""

    source: str
    base: Path
    mode: str
    keys: tuple[str, ...]
    cases: Sequence[Case]


def _text(value: Any) -> str:
    """A varied value as a case label shows it, cut to a bounded length (a value may be 1 MB or 400 digits)."""
    text = json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else repr(value)
    return text if len(text) <= MAX_SHOWN else f"{text[: MAX_SHOWN - 20]}... ({len(text)} characters)"


def _canonical(value: Any) -> bytes:
    return json.dumps(value, sort_keys=True, separators=(",", ":")).encode("utf-8")


def case_keys(data: dict[str, Any], base: Path, paths: tuple[str, ...]) -> Callable[[tuple[Any, ...]], str]:
    """The key of a case from its values: SHA-256 (first 20 hex digits) of the canonical JSON of the base
    scenario, its folder, the varied key paths, mobman's version and the contents of the files the scenario
    names (:mod:`mobman.sweep.inputs`: its URDF, csv samples...), then of the values and of the files they name;
    the common part is hashed once, each file read once."""
    from mobman.sweep.inputs import contents, named_files, value_files
    from mobman.version import __version__

    known: dict[str, str] = {}
    files = contents(list(named_files(data)), base, known)
    common = hashlib.sha256(_canonical({"base": str(base.resolve()), "scenario": data, "paths": list(paths),
                                        "mobman": __version__, "files": files}))  # fmt: skip

    def key(values: tuple[Any, ...]) -> str:
        digest = common.copy()
        digest.update(_canonical(list(values)))
        for path, value in zip(paths, values):
            if isinstance(value, (str, dict, list)) and (names := value_files(path, value)):
                digest.update(_canonical(contents(names, base, known)))
        return digest.hexdigest()[:20]

    return key



def _finite(value: Any, where: str) -> float:
    return finite_number(value, where, error=SweepError)


def _choices(key: str, spec: Any, mode: str) -> list[Any] | tuple[float, float]:
    """The values of one varied key: a list, or (low, high) for a uniform draw in random mode."""
    where = f"vary.{key!r}"
    if isinstance(spec, list):
        if not spec:
            raise SweepError(f"{where} is an empty list")
        return spec
    if not isinstance(spec, dict):
        raise SweepError(f"{where} must be a list of values or a table {{ start, stop, num }}, got {spec!r}")
    if set(spec) == UNIFORM_KEYS:
        if mode != "random":
            raise SweepError(f'{where}: low/high draws are for mode = "random"; use {{ start, stop, num }}')
        low, high = _finite(spec["low"], f"{where}.low"), _finite(spec["high"], f"{where}.high")
        if not high > low:
            raise SweepError(f"{where}: high must exceed low, got low={low!r}, high={high!r}")
        return (low, high)
    try:
        _check_keys(spec, RANGE_KEYS, f"{where}.")
    except ScenarioError as exc:
        raise SweepError(str(exc)) from None
    missing = sorted(RANGE_KEYS - set(spec))
    if missing:
        raise SweepError(f"{where} lacks {', '.join(missing)} (a range is {{ start, stop, num }})")
    num = spec["num"]
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise SweepError(f"{where}.num must be a positive integer, got {num!r}")
    if num > MAX_CASES:
        raise SweepError(f"{where}.num is {num}, more than the {MAX_CASES} cases a sweep may have")
    start, stop = _finite(spec["start"], f"{where}.start"), _finite(spec["stop"], f"{where}.stop")
    return Range(start, stop, num)  # type: ignore[return-value]


class Range(Sequence[float]):
    """``np.linspace(start, stop, num)`` value by value, never built whole (a range of 10^6 values costs nothing
    until a case asks for one): ``start + i * step``, the last one ``stop``, as numpy computes them."""

    def __init__(self, start: float, stop: float, num: int) -> None:
        self.start, self.stop, self.num = start, stop, num
        self.step = (stop - start) / (num - 1) if num > 1 else 0.0

    def __len__(self) -> int:
        return self.num

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self.num))]
        if not -self.num <= i < self.num:
            raise IndexError(i)
        i %= self.num
        return self.stop if i == self.num - 1 and self.num > 1 else float(i * self.step + self.start)


def _size(key: str, spec: Any) -> int | None:
    """How many values a varied key gives, read from the spec before any value is built (None: a low/high draw)."""
    if isinstance(spec, list):
        return len(spec)
    if isinstance(spec, dict) and set(spec) == RANGE_KEYS:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise SweepError(f"vary.{key!r}.num must be a positive integer, got {shown(num)}")
        return num
    return None


def _check_count(source: str, keys: list[str], vary: dict[str, Any], mode: str, samples: int) -> int:
    """The number of cases, from the sizes the spec states, refused beyond :data:`MAX_CASES` before values are built."""
    sizes = [_size(k, vary[k]) for k in keys]
    for key, size in zip(keys, sizes):
        if size is not None and size > MAX_CASES:
            raise SweepError(f"{source}: vary.{key!r} has {size} values, more than the {MAX_CASES} cases allowed")
    if mode == "random":
        return samples
    known = [n for n in sizes if n is not None]
    if mode == "zip":
        return max(known, default=0)
    total = math.prod(known)  # exact: Python integers do not overflow
    if total > MAX_CASES:
        count = str(total) if total < 10**18 else f"about 10^{len(str(total)) - 1}"
        raise SweepError(f"{source}: the grid has {count} cases, more than the {MAX_CASES} a sweep may have")
    return total


def _draws(choices: list[Any], samples: int, seed: int) -> list[tuple[Any, ...]]:
    """The values of a random sweep's cases: each key drawn in turn, case after case, with ``default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(samples):
        row = []
        for c in choices:
            if isinstance(c, tuple):
                row.append(float(rng.uniform(c[0], c[1])))
            else:
                row.append(c[int(rng.integers(len(c)))])
        out.append(tuple(row))
    return out


def set_key(data: dict[str, Any], path: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for the path ``a.b.c``, creating missing tables.

    The tables along the path are copied first, so that tables ``data`` shares with another (the base scenario
    of every case) are never changed; the others stay shared.
    """
    parts = path.split(".")
    if any(not p for p in parts):
        raise SweepError(f"vary key {path!r} is not a key path (names joined by '.')")
    table = data
    for i, part in enumerate(parts[:-1]):
        nxt = table.get(part, {})
        if not isinstance(nxt, dict):
            raise SweepError(f"vary key {path!r}: {'.'.join(parts[: i + 1])} is {nxt!r}, not a table")
        table[part] = dict(nxt)
        table = table[part]
    table[parts[-1]] = copy.deepcopy(value)


def resolved(base: dict[str, Any], paths: tuple[str, ...], values: tuple[Any, ...]) -> dict[str, Any]:
    """The scenario tables of a case: ``base`` with each path set to its value (``base`` itself unchanged)."""
    data = dict(base)
    for path, value in zip(paths, values):
        set_key(data, path, value)
    return data


def sweep_from_data(data: dict[str, Any], folder: Path, source: str) -> Sweep:
    """Resolve a sweep given as tables; ``folder`` is the sweep file's folder (the base scenario is relative to it)."""
    try:
        _check_keys(data, SWEEP_KEYS, "")
    except ScenarioError as exc:
        raise SweepError(f"{source}: {exc}") from None
    scenario = data.get("scenario")
    if not isinstance(scenario, str):
        raise SweepError(f"{source}: scenario must be the path of the base scenario, got {scenario!r}")
    mode = data.get("mode", "grid")
    if mode not in MODES:
        raise SweepError(f"{source}: mode must be one of {', '.join(MODES)}, got {mode!r}{_hint(mode, MODES)}")
    samples, seed = data.get("samples"), data.get("seed", 0)
    if mode == "random":
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise SweepError(f'{source}: mode = "random" needs samples, a positive integer, got {samples!r}')
        if samples > MAX_CASES:
            raise SweepError(f"{source}: samples is {samples}, more than the {MAX_CASES} cases a sweep may have")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise SweepError(f"{source}: seed must be a non-negative integer, got {seed!r}")
    elif samples is not None:
        raise SweepError(f'{source}: samples is for mode = "random" (mode is {mode!r})')
    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise SweepError(f"{source}: [vary] must name at least one scenario key, got {vary!r}")
    path = folder / scenario
    base_data = read_toml(path)
    keys = list(vary)
    count = _check_count(source, keys, vary, mode, samples or 0)
    choices = [_choices(k, vary[k], mode) for k in keys]
    if mode == "zip":
        lengths = {k: len(c) for k, c in zip(keys, choices)}
        if len(set(lengths.values())) > 1:
            listed = ", ".join(f"{k}: {n}" for k, n in lengths.items())
            raise SweepError(f'mode = "zip" needs lists of one length, got {listed}')
    paths = tuple(keys)
    rows = _draws(choices, samples or 0, seed) if mode == "random" else None
    cases = Cases(count, choices, rows, mode, base_data, paths, case_keys(base_data, path.parent, paths))  # type: ignore[arg-type]
    if count:
        resolved(base_data, paths, cases.values(0))  # a key path through a value that is not a table: said now
    return Sweep(source, path.parent, mode, paths, cases)


def load_sweep(path: str | Path) -> Sweep:
    """Read and resolve a sweep file (see the module's docstring); errors are :class:`SweepError`."""
    path = Path(path)
    try:
        data = read_toml(path)
    except ScenarioError as exc:
        raise SweepError(str(exc).replace("scenario", "sweep", 1)) from None
    return sweep_from_data(data, path.parent, str(path))
