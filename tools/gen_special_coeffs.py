"""Generate crlb/_lib/special_coeffs.py: the polynomial table of crlb._lib.special.erfcx.

Run ``python tools/gen_special_coeffs.py`` (needs mpmath; a few seconds) to rewrite the
table; ``--check`` compares instead and exits 1 if the committed file differs.

The scaled complementary error function ``erfcx(x) = exp(x^2) erfc(x)`` on
``0 <= x < 2^6`` is a table of degree-``DEGREE`` polynomials, one row each:

* rows ``0 .. (number of binades) * SPLIT - 1``: each binade ``[2^e, 2^(e+1))``
  for ``e`` in ``EXPONENTS`` cut into ``SPLIT`` equal pieces, on each a
  polynomial in ``t in [-1, 1]`` across the piece (with dyadic ends the
  reduction ``x -> t`` is exact in floating point);
* the last row: the piece ``[0, 2^-4)``, a polynomial in ``t = 16 x in [0, 1)``
  (its constant term rounds to exactly 1, so ``erfcx(0) = 1``).

Each polynomial is the Chebyshev interpolant of the piece in 40-digit
arithmetic (mpmath's ``erfc``; no coefficient comes from elsewhere),
converted to monomial coefficients before rounding to double. Beyond 2^6
``crlb._lib.special`` uses a continued fraction, without a table. The script
prints the largest relative error of the rounded table (evaluated exactly),
measured against mpmath on 65 points per piece.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mpmath as mp

DPS = 40
EXPONENTS = range(-4, 6)  # binades [2^e, 2^(e+1)) for e in -4..5: [1/16, 64)
SPLIT = 16
DEGREE = 9
TARGET = Path(__file__).resolve().parent.parent / "crlb" / "_lib" / "special_coeffs.py"


def erfcx(x: mp.mpf) -> mp.mpf:
    return mp.exp(x * x) * mp.erfc(x)


def chebyshev_polynomials(degree: int) -> list[list[int]]:
    """Integer monomial coefficients (t^0 first) of T_0 .. T_degree."""
    polys = [[1], [0, 1]]
    while len(polys) <= degree:
        prev, last = polys[-2], polys[-1]
        nxt = [0, *(2 * a for a in last)]
        for k, a in enumerate(prev):
            nxt[k] -= a
        polys.append(nxt)
    return polys[: degree + 1]


def interpolant(f, centre: mp.mpf, half: mp.mpf) -> list[mp.mpf]:
    """Monomial coefficients in ``tau in [-1, 1]`` of the Chebyshev interpolant of
    ``f(centre + half * tau)`` (degree DEGREE), exact in mp arithmetic."""
    n = DEGREE + 1
    nodes = [mp.cos(mp.pi * (k + mp.mpf(0.5)) / n) for k in range(n)]
    values = [f(centre + half * t) for t in nodes]
    # a_i = (2/n) sum_k f(t_k) T_i(t_k), a_0 halved
    cheb = [2 * mp.fsum(v * mp.chebyt(i, t) for v, t in zip(values, nodes)) / n for i in range(n)]
    cheb[0] /= 2
    mono = [mp.mpf(0)] * n
    for a, t_i in zip(cheb, chebyshev_polynomials(DEGREE)):
        for k, b in enumerate(t_i):
            mono[k] += a * b
    return mono


def compose_affine(coeffs: list[mp.mpf], alpha: mp.mpf, beta: mp.mpf) -> list[mp.mpf]:
    """Coefficients in ``t`` of ``p(alpha t + beta)`` (Horner on coefficient lists)."""
    out = [mp.mpf(0)]
    for a in reversed(coeffs):
        shifted = [mp.mpf(0), *(alpha * c for c in out)]  # out * alpha t
        for k, c in enumerate(out):
            shifted[k] += beta * c  # + out * beta
        shifted[0] += a
        out = shifted
    return out[: len(coeffs)]


def piece(e: int, j: int) -> tuple[mp.mpf, mp.mpf]:
    """Centre and half-width of piece ``j`` of binade ``e`` (both dyadic)."""
    width = mp.mpf(2) ** e / SPLIT
    return mp.mpf(2) ** e + (j + mp.mpf(0.5)) * width, width / 2


def binade_row(e: int, j: int) -> list[float]:
    """Row of piece (e, j): coefficients of t^0 .. t^DEGREE, t in [-1, 1] across the piece."""
    with mp.workdps(DPS):
        c, h = piece(e, j)
        return [float(a) for a in interpolant(erfcx, c, h)]


def zero_row() -> list[float]:
    """Row of [0, 2^EXPONENTS[0]): coefficients in t = x / 2^EXPONENTS[0], t in [0, 1)."""
    with mp.workdps(DPS):
        end = mp.mpf(2) ** EXPONENTS[0]
        in_tau = interpolant(erfcx, end / 2, end / 2)
        # tau = 2 t - 1 maps t in [0, 1] onto [-1, 1]
        return [float(a) for a in compose_affine(in_tau, mp.mpf(2), mp.mpf(-1))]


def table() -> list[list[float]]:
    return [binade_row(e, j) for e in EXPONENTS for j in range(SPLIT)] + [zero_row()]


def horner(coeffs: list[float], t: mp.mpf) -> mp.mpf:
    out = mp.mpf(0)
    for a in reversed(coeffs):
        out = out * t + mp.mpf(a)
    return out


def worst_error(rows: list[list[float]]) -> float:
    """Largest relative error of the rounded table evaluated exactly (no float rounding)."""
    worst = 0.0
    with mp.workdps(DPS):
        end = mp.mpf(2) ** EXPONENTS[0]
        for k in range(65):
            t = mp.mpf(k) / 64
            worst = max(worst, float(abs(horner(rows[-1], t) / erfcx(end * t) - 1)))
        pieces = [(e, j) for e in EXPONENTS for j in range(SPLIT)]
        for row, (e, j) in zip(rows, pieces):
            c, h = piece(e, j)
            for k in range(65):
                t = mp.mpf(2 * k - 64) / 64
                worst = max(worst, float(abs(horner(row, t) / erfcx(c + h * t) - 1)))
    return worst


def _row_lines(row: list[float]) -> list[str]:
    """One table row, four coefficients a line (line length 100), a blank line after."""
    return [" ".join(f"{a!r:>23}" for a in row[k : k + 4]) for k in range(0, len(row), 4)] + [""]


def render(rows: list[list[float]]) -> str:
    # one string parsed at import (np.array(TABLE.split(), float)): compiling 1600 float
    # literals would cost 5 ms in every process that runs without a .pyc cache
    lines = [
        '"""Polynomial table of ``crlb._lib.special.erfcx`` (generated: do not edit).',
        "",
        f"Written by ``python tools/gen_special_coeffs.py`` from mpmath ({DPS} digits); see",
        "that script.",
        '"""',
        "",
        f"FIRST_EXPONENT = {EXPONENTS[0]}",
        f"LAST_EXPONENT = {EXPONENTS[-1]}",
        f"SPLIT = {SPLIT}",
        f"DEGREE = {DEGREE}",
        "",
        "# DEGREE + 1 numbers a row (t^0 first), rows separated by blank lines. Row",
        "# (e - FIRST_EXPONENT) * SPLIT + j: piece j of binade [2^e, 2^(e+1)), erfcx =",
        "# sum_i TABLE[row][i] t^i with t in [-1, 1] across the piece; the last row:",
        "# erfcx on [0, 2^FIRST_EXPONENT) with t = x / 2^FIRST_EXPONENT in [0, 1)",
        'TABLE = """',
        *(line for row in rows for line in _row_lines(row)),
        '"""',
        "",
    ]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the committed file")
    args = parser.parse_args()
    rows = table()
    text = render(rows)
    if args.check:
        same = TARGET.read_text() == text
        print("up to date" if same else f"{TARGET} differs from the generator's output")
        return 0 if same else 1
    print(f"relative error of the rounded table, evaluated exactly: {worst_error(rows):.2e}")
    TARGET.write_text(text)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
