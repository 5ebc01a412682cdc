"""The answer of :func:`crlb.design.design`, per alpha, and its reports (JSON and text)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from crlb._lib.frozen import freeze_arrays
from crlb._lib.jsonio import json_ready

from ._curves import DesignCurve
from ._problem import DesignProblem

__all__ = ["DesignResult"]


@dataclass(frozen=True, eq=False)
class DesignResult:
    """The answer of :func:`design`, per alpha, from the law and from exact bounds.

    Attributes
    ----------
    problem : DesignProblem
    alpha, g : tuple of float
        LOS fractions and their Fisher information [1/m^2].
    rho : float
        Probability that a new anchor is within R of an agent (law); ``rho_how``
        says which formula.
    law_anchors : tuple of (int or None)
        Smallest M whose law statistic meets the target (None: not within
        ``max_anchors``).
    exact_anchors : tuple of (int or None)
        Smallest M whose upper confidence limit meets the target: the answer.
    exact_point_anchors, exact_lower_anchors : tuple of (int or None)
        The same with the point estimate and with the lower limit: for M in
        ``[exact_lower_anchors, exact_anchors - 1]`` the target is inside the
        confidence interval (ambiguous at this number of deployments).
    law, exact : DesignCurve or None
        The curves at g = 1 (exact: every M evaluated).
    feasible : bool
        The target is reachable within the budget at every alpha.
    reason : str
        Why (or why not), in words.
    per_alpha_feasible : tuple of bool
    alpha_min : float or None
        The smallest alpha at which ``max_anchors`` anchors suffice (by the
        exact upper limit when run, else the law); None when no alpha does or
        M = ``max_anchors`` was not evaluated (every alpha feasible below it).
    paper_anchors : tuple of (int or None)
        Theorem 2's answer (``rho M / 2 I`` for every agent), for comparison:
        ``law_anchors`` is the law that holds in the field.
    paper : DesignCurve or None
        Theorem 2's curve at g = 1.
    law_notes : tuple of (str or None)
        Per alpha, why the law's answer may be more than 10% off (None: its
        second-order expansion holds for the agent that sets the statistic).
    settings : dict
        Method, replicates, base deployments, seed; the evaluation budget
        (``budget_seconds``, ``budget_total_seconds``, ``budget_memory_bytes``)
        and what the exact search made of it: ``exact_max_anchors`` (the
        largest M it could evaluate, below ``max_anchors`` when the budget
        bound it), ``exact_evaluated`` (M values evaluated),
        ``exact_estimated_seconds`` and ``exact_search_complete`` (False: it
        stopped at ``total_seconds``, and an answer is the smallest M
        evaluated that meets the target, perhaps not the smallest that does).
        The four are None for the law alone.

    Examples
    --------
    >>> from crlb.design import DesignProblem, design
    >>> res = design(DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8),
    ...              method="law", n_base=4)
    >>> res.n_anchors == res.law_anchors[0], res.exact is None, res.to_dict()["feasible"]
    (True, True, True)
    """

    problem: DesignProblem
    alpha: tuple
    g: tuple
    rho: float
    rho_how: str
    law_anchors: tuple
    exact_anchors: tuple
    exact_point_anchors: tuple
    exact_lower_anchors: tuple
    law: DesignCurve
    exact: DesignCurve | None
    feasible: bool
    reason: str
    per_alpha_feasible: tuple
    alpha_min: float | None
    settings: dict
    paper_anchors: tuple = ()
    paper: DesignCurve | None = None
    law_notes: tuple = ()

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def n_anchors(self) -> int | None:
        """The answer at the first alpha: exact (conservative) if run, else the law's."""
        return self.exact_anchors[0] if self.exact is not None else self.law_anchors[0]

    def statistic(self, method: str, i: int, m: int | None) -> dict[str, float] | None:
        """The design statistic [m] of ``method`` at alpha index ``i`` and M = ``m``.

        Also ``p_meet`` (with ``p_meet_lower``, ``p_meet_upper``): the fraction of
        deployments meeting the target. None if that M was not evaluated.
        """
        curve = {"law": self.law, "paper": self.paper}.get(method, self.exact)
        if curve is None or m is None or m not in curve.m:
            return None
        row = curve.at(m)
        s = 1.0 / math.sqrt(self.g[i])
        for k in ("value", "lower", "upper"):
            row[k] *= s
        p, lo, hi = curve.probability(m, self.problem.target * math.sqrt(self.g[i]))
        row.update(p_meet=p, p_meet_lower=lo, p_meet_upper=hi)
        return row

    def to_dict(self) -> dict:
        """JSON-ready summary: inf and NaN become None."""
        p = self.problem
        rows = []
        for i, a in enumerate(self.alpha):
            exact = None
            if self.exact is not None:
                exact = {
                    "n_anchors": self.exact_anchors[i],
                    "n_anchors_point_estimate": self.exact_point_anchors[i],
                    "ambiguous_from": self.exact_lower_anchors[i],
                    "statistic": self.statistic("exact", i, self.exact_anchors[i]),
                    "gap_anchors": _gap(self.exact_anchors[i], self.law_anchors[i]),
                }
            rows.append(
                {
                    "alpha": a,
                    "g": self.g[i],
                    "feasible": self.per_alpha_feasible[i],
                    "law": {
                        "n_anchors": self.law_anchors[i],
                        "statistic": self.statistic("law", i, self.law_anchors[i]),
                        "note": self.law_notes[i] if self.law_notes else None,
                    },
                    "paper_law": {
                        "n_anchors": self.paper_anchors[i] if self.paper_anchors else None,
                    },
                    "exact": exact,
                }
            )
        curves = {}
        for c in (self.law, self.paper, self.exact):
            if c is not None:
                curves[c.method] = {
                    "m": c.m.tolist(),
                    "value_g1": c.value.tolist(),
                    "lower_g1": c.lower.tolist(),
                    "upper_g1": c.upper.tolist(),
                    "localizable": c.localizable.tolist(),
                    "n_deployments": c.n_deployments,
                }
        out = {
            "problem": {
                "n_agents": p.n_agents,
                "size_m": p.size,
                "radius_m": p.radius,
                "target_m": p.target,
                "statistic": p.statistic,
                "reliability": p.reliability,
                "los": repr(p.los),
                "nlos": repr(p.nlos),
                "max_anchors": p.max_anchors,
                "existing_anchors": len(p.anchors or ()),
                "agent_positions_given": p.agent_positions is not None,
                "torus": p.torus,
                "confidence": p.confidence,
            },
            "rho": self.rho,
            "rho_how": self.rho_how,
            "answer": self.n_anchors,
            "feasible": self.feasible,
            "reason": self.reason,
            "alpha_min": self.alpha_min,
            "per_alpha": rows,
            "curves": curves,
            "settings": self.settings,
        }
        return json_ready(out)

    def to_text(self) -> str:
        """A short report: the answer, both methods side by side, the CI, the gap, assumptions."""
        p = self.problem
        lines = [
            self._answer_line(),
            f"Deployment: {p.describe()}.",
            f"Target: the {p.describe_statistic()} <= {p.target:g} m in "
            f"{100 * p.reliability:g}% of random deployments; budget {p.max_anchors} new "
            f"anchors; rho = {self.rho:.4g} ({self.rho_how}).",
            *self._table(),
            *(
                f"Law at alpha = {a:g}: {note}."
                for a, note in zip(self.alpha, self.law_notes)
                if note
            ),
            f"Feasible: {self.feasible}. {self.reason}",
            "Assumptions: " + _assumptions(p, self.settings),
        ]
        return "\n".join(lines)

    def _answer_line(self) -> str:
        """The answer at the first alpha, with its interval when the exact route ran."""
        p = self.problem
        a = self.alpha[0]
        if self.exact is None:
            m = self.law_anchors[0]
            return f"Answer by the scaling law (alpha = {a:g}): " + (
                "infeasible within the budget." if m is None else f"M = {m} anchors."
            )
        m = self.exact_anchors[0]
        s = self.statistic("exact", 0, m)
        if s is None:
            top = self.settings.get("exact_max_anchors")
            if self.settings.get("exact_search_complete") is False:
                return (
                    f"Answer (alpha = {a:g}): infeasible within what can be evaluated (the "
                    "exact search stopped at its total budget; see Feasible below)."
                )
            if top is not None and top < p.max_anchors:
                tried = f"M <= {top}" if top >= (0 if p.anchors else 1) else "no M fits"
                return (
                    f"Answer (alpha = {a:g}): infeasible within what can be evaluated "
                    f"({tried}; see Feasible below)."
                )
            return f"Answer (alpha = {a:g}): infeasible within the budget."
        return (
            f"Answer (alpha = {a:g}): M = {m} anchors: in {100 * p.reliability:g}% of deployments "
            f"the {p.describe_statistic()} is at most {s['value']:.3g} m [{s['lower']:.3g}, "
            f"{s['upper']:.3g}] ({100 * p.confidence:g}% CI, {self.exact.n_deployments} "
            f"deployments); {100 * s['p_meet']:.1f}% [{100 * s['p_meet_lower']:.1f}, "
            f"{100 * s['p_meet_upper']:.1f}] of deployments meet {p.target:g} m."
        )

    def _table(self) -> list[str]:
        """One row per alpha: the law's M and statistic, and the exact ones when run."""
        conf = f"{100 * self.problem.confidence:g}%"
        head = f"{'alpha':>6} {'g [1/m^2]':>10} {'paper M':>7} {'law M':>6} {'law [m]':>8}"
        if self.exact is not None:
            head += f" {'exact M':>8} {'exact [m] (' + conf + ' CI)':>26} {'meet':>6} {'gap':>5}"
            head += "  ambiguous"
        rows = [head]
        for i, a in enumerate(self.alpha):
            lm = self.law_anchors[i]
            ls = self.statistic("law", i, lm)
            pm = self.paper_anchors[i] if self.paper_anchors else None
            mark = "*" if self.law_notes and self.law_notes[i] else ""
            row = (
                f"{a:>6.3g} {self.g[i]:>10.4g} {_fmt_m(pm):>7} {_fmt_m(lm) + mark:>6} "
                f"{_fmt_v(ls):>8}"
            )
            if self.exact is not None:
                em = self.exact_anchors[i]
                es = self.statistic("exact", i, em)
                ci = (
                    "-"
                    if es is None
                    else f"{es['value']:.3g} [{es['lower']:.3g}, {es['upper']:.3g}]"
                )
                meet = "-" if es is None else f"{100 * es['p_meet']:.0f}%"
                lo = self.exact_lower_anchors[i]
                amb = "-" if lo is None or em is None or lo >= em else f"M in {lo}..{em - 1}"
                row += f" {_fmt_m(em):>8} {ci:>26} {meet:>6} {_fmt_gap(_gap(em, lm)):>5}  {amb}"
            rows.append(row)
        return rows


def _gap(a, b):
    return None if a is None or b is None else int(a) - int(b)


def _fmt_m(m):
    return "none" if m is None else str(m)


def _fmt_v(s):
    return "-" if s is None else f"{s['value']:.3g}"


def _fmt_gap(g):
    return "-" if g is None else f"{g:+d}"


def _assumptions(p: DesignProblem, settings: dict) -> str:
    parts = [
        "unbiased estimators (CRLB); i.i.d. link noise, so F = g(alpha) F_G (Theorem 1) and "
        "every bound scales as 1/sqrt(g); new anchors uniform in the field",
        f"law: F_G of the agents' own links{' and the existing anchors' if p.anchors else ''} "
        f"on {settings.get('n_base')} agent deployment(s) (the Monte Carlo's first ones), each "
        "agent's MSE from the diagonal blocks of (F_G + M D)^-1 / g, D = blockdiag(Phi_k) the "
        "expected information of one anchor uniform in the field (exact disk-field integrals), "
        "times 1 + its second-order Jensen term (a singular F_G is allowed); paper M: Theorem "
        "2, D = rho/2 I for every agent",
    ]
    if settings.get("replicates"):
        parts.append(
            f"exact: {settings['replicates']} deployments per M through crlb.sweep (seed "
            f"{settings['seed']}; common random numbers nest the anchor sets across M, so every "
            "deployment's bound falls with M and the search is exact); the answer is the "
            "smallest M whose upper confidence limit meets the target"
        )
    parts.append("a non-localizable agent has an infinite bound and misses the target")
    return "; ".join(parts) + "."
