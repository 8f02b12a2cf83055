"""Linear programs solved as ``scipy.optimize.linprog(method="highs")`` solves them, for less.

For the stability stage's small LPs (tens of rows and columns) linprog costs about 2 ms a call,
of which HiGHS's solve is about a third: the rest is Python — each option checked through a new
``HighsOptionsManager``, the inputs cleaned and converted to a sparse matrix, the result
wrapped. :class:`LinearProgram` hands HiGHS — scipy's own binding,
``scipy.optimize._highspy._core``, the one linprog calls — the same model (the same cost,
bounds and column-wise matrix arrays) with the same options linprog sets, so HiGHS runs the
same solve and returns the same numbers; a problem whose constraints stay fixed while the cost
changes (the support points of :mod:`kcdesign.stability.capacity`) builds them once. The
answer is then checked for feasibility as linprog checks it (``_check_result``: bounds, slack
and equality residuals within √tol · 10, tol = 1e-9), so ``success`` is linprog's
``status == 0``.

Where that binding is not there (a scipy without it, or with other names), every solve calls
linprog itself; ``tests/stability/test_highs.py`` holds both to the same bits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

try:  # scipy's binding of HiGHS, as linprog(method="highs") uses it
    from scipy.optimize._highspy import _core as _h

    #: The options linprog(method="highs") sets besides the two tolerances (its defaults:
    #: presolve on, no debug or log output, the dual simplex; the others it leaves unset).
    _LINPROG_OPTIONS: dict[str, Any] = {
        "presolve": "on",
        "highs_debug_level": _h.HighsDebugLevel.kHighsDebugLevelNone,
        "log_to_console": False,
        "output_flag": False,
        "simplex_strategy": _h.simplex_constants.SimplexStrategy.kSimplexStrategyDual,
    }
    _OPTIMAL = _h.HighsModelStatus.kOptimal
    _COLWISE = _h.MatrixFormat.kColwise
    _ERROR = _h.HighsStatus.kError
    _INF = float(_h.kHighsInf)
    _h.HighsOptions, _h.HighsLp, _h._Highs  # noqa: B018  # the classes a solve uses: there
except (ImportError, AttributeError):  # pragma: no cover - depends on the scipy installed
    _h = None


def _highs_inf(x: np.ndarray) -> np.ndarray:
    """±inf as HiGHS's infinity (linprog's ``_replace_inf``)."""
    out = np.array(x, dtype=float)
    inf = np.isinf(out)
    out[inf] = np.sign(out[inf]) * _INF
    return out


#: linprog's feasibility tolerance of a returned solution: √(1e-9) · 10 (``_check_result``).
_CHECK_TOL = math.sqrt(1e-9) * 10


@dataclass(frozen=True)
class LPSolution:
    """What the stability LPs read of a solve.

    Attributes
    ----------
    success : bool
        linprog's ``status == 0``: HiGHS found the optimum and it passes linprog's check.
    x : (n,) float or None
        The solution (None when HiGHS gives none).
    ineq_marginals : (m_ub,) float or None
        Duals of the inequality rows (linprog's ``ineqlin.marginals``).
    """

    success: bool
    x: np.ndarray | None
    ineq_marginals: np.ndarray | None


class LinearProgram:
    """min cᵀx s.t. A_ub x ≤ b_ub, A_eq x = b_eq, lb ≤ x ≤ ub, for any number of costs c.

    Parameters
    ----------
    a_ub, b_ub : (m_ub, n), (m_ub,) float
    a_eq, b_eq : (m_eq, n), (m_eq,) float
    lb, ub : (n,) float
        Bounds (±inf for none).
    primal_feasibility_tolerance, dual_feasibility_tolerance : float
        The two HiGHS options the stability LPs set (``LP_OPTIONS``).
    """

    def __init__(
        self,
        a_ub: np.ndarray,
        b_ub: np.ndarray,
        a_eq: np.ndarray,
        b_eq: np.ndarray,
        lb: np.ndarray,
        ub: np.ndarray,
        *,
        primal_feasibility_tolerance: float,
        dual_feasibility_tolerance: float,
    ) -> None:
        self.a_ub = np.asarray(a_ub, dtype=float)
        self.b_ub = np.asarray(b_ub, dtype=float)
        self.a_eq = np.asarray(a_eq, dtype=float)
        self.b_eq = np.asarray(b_eq, dtype=float)
        self.lb = np.asarray(lb, dtype=float)
        self.ub = np.asarray(ub, dtype=float)
        self.tolerances = {
            "primal_feasibility_tolerance": primal_feasibility_tolerance,
            "dual_feasibility_tolerance": dual_feasibility_tolerance,
        }
        if _h is None:  # pragma: no cover - depends on the scipy installed
            return
        from scipy.sparse import csc_array

        a = csc_array(np.vstack((self.a_ub, self.a_eq)))  # linprog's conversion
        self._matrix = (a.indptr, a.indices, a.data)
        lower = np.concatenate((np.full(len(self.b_ub), -np.inf), self.b_eq))
        self._rows_lower = _highs_inf(lower)
        self._rows_upper = _highs_inf(np.concatenate((self.b_ub, self.b_eq)))
        self._cols = (_highs_inf(self.lb), _highs_inf(self.ub))
        self._options = _h.HighsOptions()
        for key, value in {**_LINPROG_OPTIONS, **self.tolerances}.items():
            setattr(self._options, key, value)

    def solve(self, c: np.ndarray) -> LPSolution:
        """The LP with cost ``c`` (n,)."""
        c = np.asarray(c, dtype=float)
        if _h is None:  # pragma: no cover - depends on the scipy installed
            return self._solve_by_linprog(c)
        n, m = len(c), len(self._rows_upper)
        lp = _h.HighsLp()
        lp.num_col_ = n
        lp.num_row_ = m
        lp.a_matrix_.num_col_ = n
        lp.a_matrix_.num_row_ = m
        lp.a_matrix_.format_ = _COLWISE
        lp.col_cost_ = c
        lp.col_lower_, lp.col_upper_ = self._cols
        lp.row_lower_ = self._rows_lower
        lp.row_upper_ = self._rows_upper
        lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = self._matrix
        highs = _h._Highs()
        if highs.passOptions(self._options) == _ERROR:  # pragma: no cover - never here
            return self._solve_by_linprog(c)
        if highs.passModel(lp) == _ERROR:  # linprog: a model error, not optimal
            return LPSolution(False, None, None)
        if highs.run() == _ERROR or highs.getModelStatus() != _OPTIMAL:
            return LPSolution(False, None, None)
        sol = highs.getSolution()
        x = np.array(sol.col_value)
        residual = self._rows_upper - np.array(sol.row_value)
        m_ub = len(self.b_ub)
        fun = highs.getInfo().objective_function_value
        return LPSolution(self._feasible(x, fun, residual[:m_ub], residual[m_ub:]), x,
                          np.array(sol.row_dual)[:m_ub])  # fmt: skip

    def _feasible(self, x: np.ndarray, fun: float, slack: np.ndarray, con: np.ndarray) -> bool:
        """linprog's check of an optimal solution (``_check_result`` with status 0)."""
        if np.isnan(x).any() or np.isnan(fun) or np.isnan(slack).any() or np.isnan(con).any():
            return False
        tol = _CHECK_TOL
        bounds = np.all((x >= self.lb - tol) & (x <= self.ub + tol))
        return bool(bounds and not (slack < -tol).any() and not (np.abs(con) > tol).any())

    def _solve_by_linprog(self, c: np.ndarray) -> LPSolution:
        from scipy.optimize import linprog

        res = linprog(
            c,
            A_ub=self.a_ub,
            b_ub=self.b_ub,
            A_eq=self.a_eq,
            b_eq=self.b_eq,
            bounds=np.column_stack([self.lb, self.ub]),
            method="highs",
            options=self.tolerances,
        )
        return LPSolution(res.status == 0, res.x, res.ineqlin.marginals)


def solve_lp(
    c: Any, a_ub: Any, b_ub: Any, a_eq: Any, b_eq: Any, lb: Any, ub: Any, options: dict
) -> LPSolution:
    """One LP of :class:`LinearProgram` (``options``: its two tolerances, ``LP_OPTIONS``)."""
    return LinearProgram(a_ub, b_ub, a_eq, b_eq, lb, ub, **options).solve(c)
