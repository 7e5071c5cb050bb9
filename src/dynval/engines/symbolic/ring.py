"""The polynomial ring the derivation computes in: cos q_i, sin q_i reduced by cos^2 + sin^2 = 1.

The energies of a revolute-joint robot are polynomials in ``c_i = cos q_i`` and
``s_i = sin q_i`` (prismatic joints: in ``q_i`` itself), the joint velocities and
accelerations, with coefficients in the parameters. :class:`Ring` keeps every result
reduced modulo ``s_i^2 + c_i^2 - 1``: the remainder on division by these polynomials,
which is unique because they form a Groebner basis (their leading terms ``s_i^2`` are
pairwise coprime; Cox, Little & O'Shea, *Ideals, Varieties, and Algorithms*, ch. 2).
So the reduced form is canonical, an expression that is zero reduces to 0, and no
general simplifier is needed. Differentiation is the chain rule through ``c_i`` and
``s_i``; results go back to sines and cosines of sums of joint angles (their Fourier
form, by the product-to-sum identities) with :meth:`Ring.to_trig`.
"""

from __future__ import annotations

import sympy as sp


def factor(expr):
    """``sympy.factor_terms`` that pulls out common symbolic factors (``g (...)``) but
    leaves a long rational (from an irrational rotation) distributed over the sum."""
    f = sp.factor_terms(expr)
    c, rest = f.as_coeff_Mul()
    if c.is_Rational and (c.q > 10**6 or abs(c.p) > 10**6):
        factors = sp.Mul.make_args(rest)
        sums = [x for x in factors if x.is_Add]
        if len(sums) != 1:
            return sp.expand(expr)
        return sp.Mul(*(x for x in factors if not x.is_Add)) * sp.expand(c * sums[0])
    return f


class Ring:
    """Exact arithmetic on the equations: polynomials in c_i = cos q_i, s_i = sin q_i
    (revolute joints) or q_i (prismatic), the velocities and accelerations, with
    coefficients in the parameters.

    Every result is reduced modulo ``s_i^2 + c_i^2 - 1`` (each ``s_i^k``, k >= 2,
    rewritten with ``(1 - c_i^2)``), a canonical form: an expression that is zero is
    reduced to 0, so cancellations (``cos^2 + sin^2 = 1``) happen exactly, without a
    general simplifier. ``diff_q`` and ``ddt`` are the chain rule with
    ``d c_i/d q_i = -s_i``, ``d s_i/d q_i = c_i``; :meth:`to_trig` writes a result as
    sines and cosines of sums of joint angles (its Fourier form, also canonical).
    """

    def __init__(self, joint_types):
        n = len(joint_types)
        self.n = n
        self.q = tuple(sp.Symbol(f"q{i + 1}") for i in range(n))
        self.qd = tuple(sp.Symbol(f"qd{i + 1}") for i in range(n))
        self.qdd = tuple(sp.Symbol(f"qdd{i + 1}") for i in range(n))
        self.revolute = tuple(t != "prismatic" for t in joint_types)
        self.c = tuple(sp.Dummy(f"c{i + 1}") if r else None for i, r in enumerate(self.revolute))
        self.s = tuple(sp.Dummy(f"s{i + 1}") if r else None for i, r in enumerate(self.revolute))
        self.sines = tuple(x for x in self.s if x is not None)
        self.cosines = tuple(x for x in self.c if x is not None)
        self.rev_index = tuple(i for i in range(n) if self.revolute[i])
        self._series_cache = {}

    # ----- ring arithmetic
    def reduce(self, expr):
        """Expanded, with every ``s_i^k`` (k >= 2) replaced by ``s_i^(k mod 2) (1 - c_i^2)^(k // 2)``."""
        expr = sp.expand(sp.sympify(expr))
        if not self.sines or expr == 0 or not any(expr.has(x) for x in self.sines):
            return expr
        poly = sp.Poly(expr, *self.sines)
        if poly.total_degree() < 2 or all(max(m) < 2 for m in poly.monoms()):
            return expr
        out = []
        for monom, coeff in poly.terms():
            term = coeff
            for x, c, k in zip(self.sines, self.cosines, monom):
                term *= x ** (k % 2) * (1 - c**2) ** (k // 2)
            out.append(term)
        return sp.expand(sp.Add(*out))

    def matrix(self, M):
        return M.applyfunc(self.reduce)

    def _partial_q(self, expr, i):
        """d expr / d q_i, unreduced: through c_i = cos q_i and s_i = sin q_i for a revolute
        joint, and through q_i itself wherever it appears bare (a spring's 1/2 k q_i^2)."""
        dq = sp.diff(expr, self.q[i])
        if self.revolute[i]:
            dq += sp.diff(expr, self.c[i]) * -self.s[i] + sp.diff(expr, self.s[i]) * self.c[i]
        return dq

    def diff_q(self, expr, i):
        """d expr / d q_i."""
        return self.reduce(self._partial_q(expr, i))

    def ddt(self, expr):
        """Total time derivative along q(t): ``sum_i d/dq_i qd_i + d/dqd_i qdd_i``."""
        out = sp.S.Zero
        for i in range(self.n):
            out += self._partial_q(expr, i) * self.qd[i] + sp.diff(expr, self.qd[i]) * self.qdd[i]
        return self.reduce(out)

    # ----- back to sines and cosines
    def _series(self, monom):
        """cos/sin monomial ``prod c_i^a_i s_i^b_i`` as a Fourier sum {freq: (cos coeff, sin coeff)}."""
        if monom in self._series_cache:
            return self._series_cache[monom]
        k = len(self.rev_index)
        series = {(0,) * k: (sp.S.One, sp.S.Zero)}
        half = sp.Rational(1, 2)

        def add(acc, f, a, b):
            nz = next((x for x in f if x != 0), 0)
            if nz < 0:
                f, b = tuple(-x for x in f), -b
            if all(x == 0 for x in f):
                b = sp.S.Zero
            A, B = acc.get(f, (sp.S.Zero, sp.S.Zero))
            acc[f] = (A + a, B + b)

        for j in range(k):
            for power, is_sin in ((monom[j], False), (monom[k + j], True)):
                for _ in range(power):
                    acc = {}
                    for f, (A, B) in series.items():
                        up = tuple(x + (1 if m == j else 0) for m, x in enumerate(f))
                        dn = tuple(x - (1 if m == j else 0) for m, x in enumerate(f))
                        if not is_sin:  # A cos f cos x + B sin f cos x
                            add(acc, up, half * A, half * B)
                            add(acc, dn, half * A, half * B)
                        else:  # A cos f sin x + B sin f sin x
                            add(acc, up, -half * B, half * A)
                            add(acc, dn, half * B, -half * A)
                    series = {f: ab for f, ab in acc.items() if ab != (0, 0)}
        self._series_cache[monom] = series
        return series

    def _angle(self, f):
        return sp.Add(*(x * self.q[i] for x, i in zip(f, self.rev_index)))

    def to_trig(self, expr, rates=()):
        """``expr`` (reduced) with c_i, s_i written back as sines and cosines of sums of
        joint angles, each coefficient factored; grouped by the monomials of ``rates``."""
        expr = self.reduce(expr)
        if expr == 0:
            return sp.S.Zero
        groups = sp.Poly(expr, *rates).terms() if rates else [((), expr)]
        out = []
        for rmon, coeff in groups:
            rate = sp.Mul(*(r**k for r, k in zip(rates, rmon)))
            coeff = sp.expand(coeff)
            if not self.sines:
                out.append(rate * factor(coeff))
                continue
            acc = {}
            for monom, c in sp.Poly(coeff, *self.cosines, *self.sines).terms():
                for f, (A, B) in self._series(monom).items():
                    a0, b0 = acc.get(f, (sp.S.Zero, sp.S.Zero))
                    acc[f] = (a0 + c * A, b0 + c * B)
            terms = []
            for f in sorted(acc):
                A, B = (factor(sp.expand(x)) for x in acc[f])
                angle = self._angle(f)
                if A != 0:
                    terms.append(A * sp.cos(angle))
                if B != 0:
                    terms.append(B * sp.sin(angle))
            out.append(rate * factor(sp.Add(*terms)))
        return sp.Add(*out)

    def trig_matrix(self, M, rates=()):
        return M.applyfunc(lambda e: self.to_trig(e, rates))
