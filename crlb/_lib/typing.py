"""Type aliases of the public API (random seeds, sample sizes).

``SeedLike`` is what :func:`numpy.random.default_rng` accepts, the ``rng``
argument of every stochastic function in crlb (SPEC 7): ``None`` (fresh
entropy), an int or a sequence of ints, a :class:`numpy.random.SeedSequence`,
a :class:`numpy.random.BitGenerator` or a :class:`numpy.random.Generator`
(used as it is, not copied).

>>> import numpy as np
>>> from crlb._lib.typing import SeedLike
>>> def draw(rng: SeedLike = None) -> float:
...     return float(np.random.default_rng(rng).uniform())
>>> draw(7) == draw(np.random.SeedSequence(7))
True
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

__all__ = ["SeedLike", "ShapeLike"]

SeedLike: TypeAlias = (
    int
    | np.integer
    | Sequence[int]
    | NDArray[np.integer]
    | np.random.SeedSequence
    | np.random.BitGenerator
    | np.random.Generator
    | None
)

#: A sample size: a count or an array shape.
ShapeLike: TypeAlias = int | tuple[int, ...]
