"""Generate crlb/_lib/special_coeffs.py: the polynomial tables of crlb._lib.special.erfcx.

Run ``python tools/gen_special_coeffs.py`` (needs mpmath; about 10 s) to rewrite the
table; ``--check`` compares instead and exits 1 if the committed file differs.

The scaled complementary error function ``erfcx(x) = exp(x^2) erfc(x)`` for
``x >= 0`` is tabulated in three regions:

* ``[0, 2^-4)``: its Taylor series ``sum_n (-x)^n / Gamma(n/2 + 1)`` (entire),
  truncated at degree ``TAYLOR_DEGREE`` (next term below 1e-19);
* ``[2^-4, 2^6)``: each binade ``[2^e, 2^(e+1))`` cut into ``SPLIT`` equal pieces,
  on each a polynomial in ``t in [-1, 1]`` (the piece mapped affinely; with
  dyadic ends the reduction ``x -> t`` is exact in floating point), obtained by
  Chebyshev interpolation of degree ``DEGREE`` in 40-digit arithmetic and
  converted to monomial coefficients before rounding to double;
* ``[2^6, inf)``: a continued fraction, no table.

Every number comes from mpmath's ``erfc``; no coefficient is copied from
elsewhere. The generator also prints the largest relative truncation error of
each region, measured against mpmath on a grid of 64 points per piece.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mpmath as mp

DPS = 40
TAYLOR_DEGREE = 13
TAYLOR_END = 2.0**-4
EXPONENTS = range(-4, 6)  # binades [2^e, 2^(e+1)) for e in -4..5: [1/16, 64)
SPLIT = 16
DEGREE = 9
TARGET = Path(__file__).resolve().parent.parent / "crlb" / "_lib" / "special_coeffs.py"


def erfcx(x: mp.mpf) -> mp.mpf:
    return mp.exp(x * x) * mp.erfc(x)


def taylor() -> list[float]:
    """Coefficients of x^0 .. x^TAYLOR_DEGREE of erfcx at 0."""
    with mp.workdps(DPS):
        return [float((-1) ** n / mp.gamma(mp.mpf(n) / 2 + 1)) for n in range(TAYLOR_DEGREE + 1)]


def piece(e: int, j: int) -> tuple[mp.mpf, mp.mpf]:
    """Centre and half-width of piece ``j`` of binade ``e`` (both dyadic)."""
    width = mp.mpf(2) ** e / SPLIT
    return mp.mpf(2) ** e + (j + mp.mpf(0.5)) * width, width / 2


def chebyshev_monomial(e: int, j: int) -> list[float]:
    """Monomial coefficients (t^0 first) of the degree-DEGREE interpolant in t on piece (e, j)."""
    with mp.workdps(DPS):
        c, h = piece(e, j)
        n = DEGREE + 1
        nodes = [mp.cos(mp.pi * (k + mp.mpf(0.5)) / n) for k in range(n)]
        values = [erfcx(c + h * t) for t in nodes]
        # Chebyshev coefficients a_i = (2/n) sum_k f(t_k) T_i(t_k) (a_0 halved)
        cheb = [
            (2 * mp.fsum(v * mp.chebyt(i, t) for v, t in zip(values, nodes)) / n) for i in range(n)
        ]
        cheb[0] /= 2
        # T_i -> monomials, exactly in mp arithmetic
        mono = [mp.mpf(0)] * n
        for a, t_i in zip(cheb, chebyshev_polynomials(DEGREE)):
            for k, b in enumerate(t_i):
                mono[k] += a * b
        return [float(m) for m in mono]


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


def table() -> list[list[float]]:
    return [chebyshev_monomial(e, j) for e in EXPONENTS for j in range(SPLIT)]


def horner(coeffs: list[float], t: mp.mpf) -> mp.mpf:
    out = mp.mpf(0)
    for a in reversed(coeffs):
        out = out * t + mp.mpf(a)
    return out


def truncation_errors(rows: list[list[float]], taylor_coeffs: list[float]) -> tuple[float, float]:
    """Largest relative error of the rounded tables evaluated exactly (no float rounding)."""
    worst_taylor = worst_table = 0.0
    with mp.workdps(DPS):
        for k in range(65):
            x = mp.mpf(TAYLOR_END) * k / 64
            worst_taylor = max(worst_taylor, float(abs(horner(taylor_coeffs, x) / erfcx(x) - 1)))
        for row, (e, j) in zip(rows, [(e, j) for e in EXPONENTS for j in range(SPLIT)]):
            c, h = piece(e, j)
            for k in range(65):
                t = mp.mpf(2 * k - 64) / 64
                err = abs(horner(row, t) / erfcx(c + h * t) - 1)
                worst_table = max(worst_table, float(err))
    return worst_taylor, worst_table


def render(taylor_coeffs: list[float], rows: list[list[float]]) -> str:
    lines = [
        '"""Polynomial tables of ``crlb._lib.special.erfcx`` (generated: do not edit).',
        "",
        "Written by ``python tools/gen_special_coeffs.py`` from mpmath "
        f"({DPS} digits); see that script.",
        '"""',
        "",
        "# fmt: off",
        f"TAYLOR_END = {TAYLOR_END!r}",
        f"FIRST_EXPONENT = {EXPONENTS[0]}",
        f"LAST_EXPONENT = {EXPONENTS[-1]}",
        f"SPLIT = {SPLIT}",
        "",
        "# erfcx(x) = sum_n TAYLOR[n] x^n on [0, TAYLOR_END)",
        "TAYLOR = (",
        *(f"    {a!r}," for a in taylor_coeffs),
        ")",
        "",
        "# row (e - FIRST_EXPONENT) * SPLIT + j: piece j of binade [2^e, 2^(e+1)),",
        "# erfcx = sum_i TABLE[row][i] t^i with t in [-1, 1] across the piece",
        "TABLE = (",
        *(line for row in rows for line in _row_lines(row)),
        ")",
        "# fmt: on",
        "",
    ]
    return "\n".join(lines)


def _row_lines(row: list[float]) -> list[str]:
    """One table row as a tuple literal, three coefficients a line (line length 100)."""
    parts = [", ".join(repr(a) for a in row[k : k + 3]) for k in range(0, len(row), 3)]
    return ["    (", *(f"        {p}," for p in parts), "    ),"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the committed file")
    args = parser.parse_args()
    taylor_coeffs, rows = taylor(), table()
    text = render(taylor_coeffs, rows)
    if args.check:
        same = TARGET.read_text() == text
        print("up to date" if same else f"{TARGET} differs from the generator's output")
        return 0 if same else 1
    worst_taylor, worst_table = truncation_errors(rows, taylor_coeffs)
    print(
        "relative error, rounded coefficients evaluated exactly: "
        f"Taylor {worst_taylor:.2e}, table {worst_table:.2e}"
    )
    TARGET.write_text(text)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
