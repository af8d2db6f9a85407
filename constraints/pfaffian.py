"""Pfaffian (velocity-level) constraints A(q) v = 0.

A constraint supplies A(q) (k, nv) and the drift term dA/dt v, so that
differentiating A(q) v = 0 in time gives the acceleration-level constraint

    A(q) a + drift(q, v) = 0.

Rows may be redundant. Subclasses implement :meth:`matrix` and
:meth:`drift`; they may override :meth:`null_space` (a closed-form basis)
and the batch methods (a vectorised version) when they have one. A
constraint that is constant in a planar root's heading frame sets
:attr:`PfaffianConstraint.heading_frame` (:mod:`constraints.heading`):
:func:`constraints.inverse` then solves all states at once.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from constraints.errors import ShapeError
from constraints.heading import HeadingFrame
from constraints.nullspace import orthogonal_complement, orthogonal_complements


class PfaffianConstraint(ABC):
    """A(q) v = 0 over a model with ``nq`` coordinates and ``nv`` velocities."""

    nq: int
    nv: int
    heading_frame: HeadingFrame | None = None
    """A(q) = W(phi) A_h T(phi) with a constant A_h (:mod:`constraints.heading`), or None."""

    @property
    @abstractmethod
    def size(self) -> int:
        """Number of rows k of A(q) (redundant rows count)."""

    @abstractmethod
    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """A(q), shape (k, nv)."""

    @abstractmethod
    def drift(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """(dA/dt) v, shape (k,): the acceleration constraint is A a + drift = 0."""

    def null_space(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """A basis S(q) (nv, nv - rank A) with A(q) S(q) = 0 (orthonormal here)."""
        return orthogonal_complement(self.matrix(q))

    def residual(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """A(q) v, shape (k,): zero on a feasible motion [the constraint's unit]."""
        q, v = _as_vector(q, self.nq, "q"), _as_vector(v, self.nv, "v")
        return self.matrix(q) @ v

    def matrices(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        """A(q) for each row of ``qs`` (N, nq): shape (N, k, nv)."""
        return np.stack([self.matrix(q) for q in qs]) if len(qs) else np.empty((0, self.size, self.nv))

    def drifts(self, qs: NDArray[np.float64], vs: NDArray[np.float64]) -> NDArray[np.float64]:
        """drift(q, v) for each row: shape (N, k)."""
        return np.stack([self.drift(q, v) for q, v in zip(qs, vs)]) if len(qs) else np.empty((0, self.size))

    def null_spaces(self, qs: NDArray[np.float64], matrices: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """S(q) for each row of ``qs``: shape (N, nv, nv - rank). The rank must not change.

        ``matrices``, when given, are this constraint's A(q) for ``qs`` (saves recomputing them).
        """
        return orthogonal_complements(self.matrices(qs) if matrices is None else matrices)


class StackedConstraint(PfaffianConstraint):
    """Several constraints on one model, their rows stacked in order."""

    def __init__(self, parts: Sequence[PfaffianConstraint]) -> None:
        if not parts:
            raise ShapeError("a stacked constraint needs at least one part")
        if len({(c.nq, c.nv) for c in parts}) != 1:
            raise ShapeError("stacked constraints must share nq and nv")
        self.parts = tuple(parts)
        self.nq, self.nv = parts[0].nq, parts[0].nv

    @property
    def size(self) -> int:
        return sum(c.size for c in self.parts)

    def matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.vstack([c.matrix(q) for c in self.parts])

    def drift(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate([c.drift(q, v) for c in self.parts])


def _as_vector(x: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (n,):
        raise ShapeError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name} holds NaN or infinite values: {arr}")
    return arr
