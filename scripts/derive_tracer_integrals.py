"""Derive the Maxwellian tracer collision integrals of the higher Sonine approximations with sympy.

Writes ``src/granhydro/kinetic/_tracer_integrals.py`` (generated, committed; sympy is a
development-time tool only).  Used by :mod:`granhydro.kinetic.tracer` for the tracer (impurity)
diffusion and mobility of the review's Sec. 6 at Sonine orders 1 to MAX_ORDER (3).

The tracer's linearised operator is L_1 X = -J_12[X, f_2] (tracer-tracer collisions drop out as
x_1 -> 0).  With trial functions f_1M V P_k(x) (x = m_1 V^2/2T_1) projected on V P_l(x), every
matrix element is a combination of the *monomial* integrals (weak form, review Eqs. 2.2-2.3)

    I[a, b, q](ta, tb, c) = int dv1 dv2 phi_a(v1) phi_b(v2) int dsigma Theta(sigma.g) (sigma.g)
                            [psi_a(v1'') - psi_a(v1)] . v1 (ta v1^2)^b (tb v2^2)^q,
    psi_a(v) = v (ta v^2)^a,   v1'' = v1 - c (sigma.g) sigma,   g = v1 - v2,
    phi_t(v) = (t/pi)^(d/2) exp(-t v^2),   c = mu_21 (1 + alpha_12),

velocities in units of v0 (ta = theta_1, tb = theta_2 of Eq. 3.4.1).  Monomials of the
partner's x_2 = tb v2^2 (q = 1, 2) carry the gas cumulant c_2 (an option); b up to 4 carries
the f_1^(0)-weighted trial functions (another option).  The integral is done exactly as in
``derive_collision_integrals.py``: centre-of-mass variables v1 = G + (tb/s) g,
v2 = G - (ta/s) g, s = ta + tb (unit Jacobian), g_hat = e_d, then Gaussian moments in G and g and
the hemisphere moments int_{sigma_d > 0} prod sigma_k^r_k = prod Gamma((r_k+1)/2)/Gamma((sum r + d)/2).
Polynomials are built with sympy ``Poly`` arithmetic (much faster than ``expand``).

Run:  python scripts/derive_tracer_integrals.py [OUT.py]
(about 5 minutes for MAX_ORDER = 3 on an idle core, mostly the common-subexpression code
generation; MAX_ORDER = 4 did not finish in 20 minutes on a loaded machine)
"""

from __future__ import annotations

import pathlib
import time

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

ta, tb, c = sp.symbols("ta tb c", positive=True)
MAX_ORDER = 3  # Sonine orders 1..MAX_ORDER (trial polynomials P_0 .. P_{MAX_ORDER-1})
A_MAX = MAX_ORDER - 1  # psi up to v (ta v^2)^A_MAX
B_MAX_PLAIN = A_MAX + 2  # trial weight up to v (ta v^2)^(A_MAX+2) (P_k times the cumulant polynomial)
Q_MAX = 2  # gas weight (tb v2^2)^q, q <= 2 (the cumulant polynomial of species 2)
B_MAX_GAS = A_MAX  # with q > 0 the trial polynomial itself (no product of cumulants)


def monomial_jobs():
    jobs = [(a, b, 0) for a in range(A_MAX + 1) for b in range(B_MAX_PLAIN + 1)]
    jobs += [(a, b, q) for a in range(A_MAX + 1) for b in range(B_MAX_GAS + 1) for q in range(1, Q_MAX + 1)]
    return jobs


def derive(d: int) -> dict[tuple[int, int, int], sp.Expr]:
    G = sp.symbols(f"G1:{d + 1}")
    E = sp.symbols(f"e1:{d + 1}")
    g = sp.Symbol("g", positive=True)
    al = sp.Symbol("al", positive=True)  # tb/s
    gens = list(G) + list(E) + [g]
    dom = sp.QQ[al, c, ta, tb]

    def P(expr):
        return sp.Poly(expr, *gens, domain=dom)

    v1 = [P(G[k] + (al * g if k == d - 1 else 0)) for k in range(d)]
    v2 = [P(G[k] - ((1 - al) * g if k == d - 1 else 0)) for k in range(d)]
    sg = P(g * E[d - 1])
    vpp = [v1[k] - sg * P(c * E[k]) for k in range(d)]

    def sq(v):
        out = v[0] * v[0]
        for x in v[1:]:
            out = out + x * x
        return out

    v1sq, v2sq, vppsq = sq(v1), sq(v2), sq(vpp)
    x1, x2, xpp = v1sq * P(ta), v2sq * P(tb), vppsq * P(ta)
    dot_pp = vpp[0] * v1[0]
    for k in range(1, d):
        dot_pp = dot_pp + vpp[k] * v1[k]
    one = P(1)
    pw1 = [one]
    pw2 = [one]
    pwpp = [one]
    for _ in range(max(A_MAX, B_MAX_PLAIN, Q_MAX)):
        pw1.append(pw1[-1] * x1)
        pw2.append(pw2[-1] * x2)
        pwpp.append(pwpp[-1] * xpp)
    B = sp.Symbol("B", positive=True)  # ta tb / s
    s = sp.Symbol("s", positive=True)
    omega_d = 2 * sp.pi ** sp.Rational(d, 2) / sp.gamma(sp.Rational(d, 2))
    norm = (ta * tb / sp.pi**2) ** sp.Rational(d, 2)
    out = {}
    for a, b, q in monomial_jobs():
        t0 = time.time()
        # [psi_a(v1'') - psi_a(v1)] . v1 = (x'')^a v1''.v1 - x1^a v1^2
        integrand = (pwpp[a] * dot_pp - pw1[a] * v1sq) * pw1[b] * pw2[q] * sg
        groups: dict[tuple[int, int], sp.Expr] = {}
        for monom, coeff in integrand.terms():
            n, r, qq = monom[:d], monom[d:2 * d], monom[2 * d]
            if any(k % 2 for k in n) or any(k % 2 for k in r[:-1]):
                continue
            fac = sp.Integer(1)
            for k in n:
                fac *= sp.gamma(sp.Rational(k + 1, 2))
            for k in r:
                fac *= sp.gamma(sp.Rational(k + 1, 2))
            fac /= sp.gamma(sp.Rational(sum(r) + d, 2))
            fac *= sp.gamma(sp.Rational(qq + d, 2)) / 2
            key = (sum(n), qq)
            groups[key] = groups.get(key, 0) + dom.to_sympy(coeff) * fac
        total = 0
        for (nsum, qq), coeff in groups.items():
            total += coeff * s ** (-sp.Rational(nsum + d, 2)) * B ** (-sp.Rational(qq + d, 2))
        total = (total * omega_d * norm).subs({B: ta * tb / s, al: tb / s}).subs(s, ta + tb)
        out[(a, b, q)] = total
        print(f"d={d} I[{a},{b},{q}]: {time.time() - t0:.1f} s", flush=True)
    return out


HEADER = '''"""Generated by scripts/derive_tracer_integrals.py -- do not edit by hand.

Exact Maxwellian monomial collision integrals of the tracer operator (review Eqs. 2.2-2.3):

    I[a, b, q](ta, tb, c) = int dv1 dv2 phi_a(v1) phi_b(v2) int dsigma Theta(sigma.g) (sigma.g)
                            [psi_a(v1'') - psi_a(v1)] . v1 (ta v1^2)^b (tb v2^2)^q,
    psi_a(v) = v (ta v^2)^a,  v1'' = v1 - c (sigma.g) sigma,  phi_t(v) = (t/pi)^(d/2) exp(-t v^2),

velocities in units of v0, c = mu_21 (1 + alpha_12).  ``monomials(dim, ta, tb, c)`` returns a
dict {(a, b, q): value} (numpy arrays broadcast; real arithmetic).
"""

from numpy import sqrt

pi = 3.141592653589793

'''


class _Printer(PythonCodePrinter):
    """Integer powers as products / reciprocals; sqrt as sqrt."""

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer:
            n = int(exp)
            bs = self.parenthesize(base, 100)
            prod = "*".join([bs] * abs(n))
            return f"({prod})" if n > 0 else f"(1/({prod}))"
        if exp == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        if exp == -sp.Rational(1, 2):
            return f"(1/sqrt({self._print(base)}))"
        return super()._print_Pow(expr, rational)


def _code(d: int, res: dict) -> str:
    sa, sb, r = sp.symbols("sa sb r", positive=True)
    keys = sorted(res)
    exprs = []
    for k in keys:
        e = res[k].subs({ta: sa**2, tb: sb**2})
        e = sp.expand(sp.powsimp(sp.expand(e), force=True))
        e = e.subs(sp.sqrt(sa**2 + sb**2), r)
        exprs.append(sp.expand(e))
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("w"))
    pr = _Printer()
    lines = [f"def monomials_d{d}(ta, tb, c):", f'    """I[a, b, q] for d = {d}."""',
             "    sa = sqrt(ta)", "    sb = sqrt(tb)", "    r = sqrt(ta + tb)"]
    for sym, val in repl:
        lines.append(f"    {sym} = {pr.doprint(val)}")
    lines.append("    return {")
    for k, e in zip(keys, reduced):
        lines.append(f"        {k!r}: {pr.doprint(e)},")
    lines.append("    }")
    return "\n".join(lines).replace("math.sqrt", "sqrt").replace("math.pi", "pi") + "\n\n\n"


def main() -> None:
    import sys

    target = pathlib.Path(__file__).resolve().parents[1] / "src/granhydro/kinetic/_tracer_integrals.py"
    if len(sys.argv) > 1:  # an alternative output path (e.g. for a trial run)
        target = pathlib.Path(sys.argv[1])
    parts = [HEADER, "\n"]
    for d in (2, 3):
        parts.append(_code(d, derive(d)))
    parts.append("def monomials(dim, ta, tb, c):\n"
                 '    """I[a, b, q] in d = 2 or 3 dimensions (dict keyed by (a, b, q))."""\n'
                 "    return monomials_d2(ta, tb, c) if dim == 2 else monomials_d3(ta, tb, c)\n\n\n")
    parts.append(f"MAX_ORDER = {MAX_ORDER}\n")
    parts.append(f"KEYS = {tuple(sorted(monomial_jobs()))!r}\n")
    target.write_text("".join(parts).rstrip() + "\n")
    print("wrote", target)


if __name__ == "__main__":
    main()
