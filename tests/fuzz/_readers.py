"""What the reader fuzz tests share: the property, JSON values, and documents with holes.

The property of every reader: it returns a valid result or raises a
:class:`crlb.errors.CrlbError` subclass; never another exception, never a
warning (:func:`outcome`).

The strategies start from valid inputs and put arbitrary values in some of
their positions (:func:`maybe`), so that the fuzzing reaches past the first
check of a reader instead of stopping at "not an object".
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable
from typing import Any

from hypothesis import strategies as st

from crlb.errors import CrlbError

#: Floats a hostile file may hold: every float, with the extremes drawn often.
EXTREME_FLOATS = st.one_of(
    st.floats(),
    st.sampled_from(
        [0.0, -0.0, 1e308, -1e308, 5e-324, 1e-300, 1e300, math.inf, -math.inf, math.nan, 1e15]
    ),
)
#: JSON scalars, with huge integers and extreme floats.
JSON_SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    EXTREME_FLOATS,
    st.text(max_size=12),
    st.sampled_from(["1.5", "false", "true", "0", "", "inf", "NaN", "gps", "range", "veh"]),
)
#: Any JSON value (nested lists and objects, a few levels deep).
JSON_VALUES = st.recursive(
    JSON_SCALARS,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=10,
)


def maybe(valid: st.SearchStrategy, wild: st.SearchStrategy = JSON_VALUES, p_wild: int = 5):
    """``valid`` most of the time, ``wild`` about one time in ``p_wild`` (shrinks to ``valid``)."""
    return st.sampled_from(range(p_wild)).flatmap(lambda i: wild if i == p_wild - 1 else valid)


def one_in(draw, k: int) -> bool:
    """True about one time in ``k`` (hypothesis' integers favour the ends of their range)."""
    return draw(st.sampled_from(range(k))) == 0


def outcome(call: Callable[[], Any], *, echo: int = 0) -> Any:
    """``call()`` with every warning an error; a CrlbError gives None, anything else propagates.

    The error's message must stay short: input is quoted at most about 80
    characters at a time, so 1000 characters is plenty (plus ``echo`` for a
    file name, which messages show whole).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return call()
        except CrlbError as exc:
            message = str(exc)
            assert len(message) < 1000 + echo, f"a message of {len(message)} characters"
            return None


def dumps(value: Any) -> str:
    """JSON text of ``value`` as Python writes it (``NaN`` and ``Infinity`` included)."""
    return json.dumps(value)


# ----------------------------------------------------------------------- node-link documents

NODE_IDS = st.one_of(
    st.integers(0, 6),
    st.sampled_from(["a", "b", "car", "sat"]),
    st.lists(st.integers(0, 2), min_size=1, max_size=2),
)
POSITIONS = maybe(
    st.lists(st.floats(-100.0, 100.0), min_size=2, max_size=2),
    st.one_of(st.lists(JSON_SCALARS, max_size=4), JSON_VALUES),
    p_wild=12,
)
FLAGS = maybe(st.booleans(), JSON_SCALARS, p_wild=12)


def _id_key(n) -> object:
    return repr(n)  # ids are equal exactly when their JSON is equal (no bools among them)


@st.composite
def node_link_documents(draw) -> Any:
    """A node-link document, valid in most of its positions and arbitrary in a few."""
    ids = draw(st.lists(NODE_IDS, min_size=1, max_size=6, unique_by=_id_key))
    if one_in(draw, 12):
        ids.append(draw(st.sampled_from(ids)))  # a second node with the same id
    nodes = []
    for n in ids:
        node = {"id": draw(maybe(st.just(n), JSON_SCALARS, p_wild=12)), "pos": draw(POSITIONS)}
        if draw(st.booleans()):
            node["anchor"] = draw(FLAGS)
        if one_in(draw, 9):
            node[draw(st.text(max_size=5))] = draw(JSON_VALUES)
        if one_in(draw, 15):
            node.pop(draw(st.sampled_from(["id", "pos"])))
        nodes.append(draw(maybe(st.just(node), JSON_VALUES, p_wild=15)))
    edges = []
    for _ in range(draw(st.integers(0, 6 if len(set(map(_id_key, ids))) > 1 else 0))):
        u = draw(st.sampled_from(ids))
        others = [n for n in ids if n != u] or ids
        v = draw(maybe(st.sampled_from(others), st.sampled_from(ids), p_wild=12))
        edge = {"source": u, "target": v}
        for key, values in (
            ("link_class", st.sampled_from(["veh", "sat", "default"])),
            ("modality", st.sampled_from(["range", "bearing", "elevation", "rss", "lidar"])),
            ("path_loss_exponent", st.floats(1.0, 4.0)),
            ("key", st.integers(0, 2)),
        ):
            if one_in(draw, 4):
                edge[key] = draw(maybe(values, JSON_SCALARS, p_wild=8))
        if one_in(draw, 9):
            edge[draw(st.sampled_from(["source", "target"]))] = draw(JSON_VALUES)
        edges.append(draw(maybe(st.just(edge), JSON_VALUES, p_wild=15)))
    doc: dict = {
        "directed": draw(maybe(st.booleans(), JSON_SCALARS, p_wild=10)),
        "multigraph": draw(maybe(st.booleans(), JSON_SCALARS, p_wild=10)),
        "graph": draw(
            maybe(
                st.fixed_dictionaries(
                    {},
                    optional={
                        "torus": maybe(
                            st.one_of(st.floats(1.0, 300.0), st.just([100.0, math.inf])),
                            st.one_of(JSON_SCALARS, st.lists(EXTREME_FLOATS, max_size=4)),
                        )
                    },
                ),
                p_wild=10,
            )
        ),
        "nodes": draw(maybe(st.just(nodes), JSON_VALUES, p_wild=15)),
    }
    doc[draw(st.sampled_from(["edges", "links"]))] = draw(
        maybe(st.just(edges), JSON_VALUES, p_wild=15)
    )
    if one_in(draw, 8):
        doc.pop(draw(st.sampled_from(sorted(doc))), None)
    if one_in(draw, 12):
        doc[draw(st.text(max_size=6))] = draw(JSON_VALUES)
    return draw(maybe(st.just(doc), JSON_VALUES, p_wild=20))


# ----------------------------------------------------------------------- files as bytes


@st.composite
def mutated(draw, sample: bytes) -> bytes:
    """``sample`` with a few bytes flipped, inserted or deleted, or cut short."""
    data = bytearray(sample)
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "truncate", "repeat"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "flip" and data:
            data[at] = draw(st.integers(0, 255))
        elif op == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete" and data:
            del data[at : at + draw(st.integers(1, 8))]
        elif op == "truncate":
            del data[at:]
        elif op == "repeat" and data:
            piece = data[at : at + draw(st.integers(1, 40))]
            data[at:at] = piece * draw(st.integers(1, 50))
    return bytes(data)


def file_bytes(sample: bytes) -> st.SearchStrategy[bytes]:
    """Arbitrary bytes, or a valid file's bytes mutated (the more effective half)."""
    return st.one_of(st.binary(max_size=300), mutated(sample), mutated(sample))
