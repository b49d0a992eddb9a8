"""Named slices of a flat vector: the loop state, the law's inputs and outputs, packed calls.

Data travels by name: code reads ``layout["obs"]`` (a slice) or ``layout.split(v)["u"]`` rather
than an offset computed by hand, and the layout is built where the vector is, from its parts'
sizes.
"""

from __future__ import annotations


class Layout:
    """Consecutive named parts of a vector, in order: ``Layout([("x", 22), ("u", 1), ...])``."""

    def __init__(self, parts):
        self._slices: dict[str, slice] = {}
        start = 0
        for name, size in parts:
            if name in self._slices:
                raise ValueError(f"layout: part {name!r} given twice")
            self._slices[name] = slice(start, start + int(size))
            start += int(size)
        self.size = start

    @classmethod
    def of_inputs(cls, fn) -> "Layout":
        """The layout of a CasADi function's inputs, stacked (each column-major)."""
        return cls((fn.name_in(i), fn.nnz_in(i)) for i in range(fn.n_in()))

    @classmethod
    def of_outputs(cls, fn) -> "Layout":
        """The layout of a CasADi function's outputs, stacked (each column-major)."""
        return cls((fn.name_out(i), fn.nnz_out(i)) for i in range(fn.n_out()))

    @property
    def names(self) -> list[str]:
        """The parts' names, in order."""
        return list(self._slices)

    def size_of(self, name: str) -> int:
        """The number of entries of a part."""
        s = self._slices[name]
        return s.stop - s.start

    def __getitem__(self, name: str) -> slice:
        return self._slices[name]

    def __contains__(self, name: str) -> bool:
        return name in self._slices

    def index(self, name: str) -> int:
        """The position of a part of one entry."""
        s = self._slices[name]
        if s.stop - s.start != 1:
            raise ValueError(f"layout: part {name!r} has {s.stop - s.start} entries, not one")
        return s.start

    def offsets(self) -> list[int]:
        """The parts' starts and the end, as ``casadi.vertsplit`` takes them."""
        return [s.start for s in self._slices.values()] + [self.size]

    def split(self, v) -> dict:
        """The parts of ``v`` (numpy or CasADi, of :attr:`size` entries) by name."""
        return {name: v[s] for name, s in self._slices.items()}
