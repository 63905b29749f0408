"""Derive the Maxwellian collision integrals of the first Sonine scheme with sympy.

Writes ``src/granhydro/kinetic/_collision_integrals.py`` (generated, committed; sympy is a
development-time tool only, not a runtime dependency of granhydro).

Every collision frequency of the kinetic core (cooling rates, the Sonine-cumulant integrals,
nu_D, tau_ij, Gamma_ij, Omega_ij) is a linear combination of one generic weak-form integral
of the Boltzmann operator, review Eqs. (2.2)-(2.3):

    int dv psi(v) J_ij[F, G] = sigma_ij^(d-1) int dv1 dv2 F(v1) G(v2)
                               int dsigma Theta(sigma.g) (sigma.g) [psi(v1'') - psi(v1)],
    v1'' = v1 - mu_ji (1 + alpha_ij) (sigma.g) sigma,   g = v1 - v2.

With velocities in units of v0 and F, G normalised Maxwellians times polynomials,

    K[psi; P1, P2](ta, tb, c) = int dv1 dv2 phi_a(v1) phi_b(v2)
          int dsigma Theta(sigma.g)(sigma.g) sum_k [psi_k(v1'') - psi_k(v1)] W_k(v1, v2),
    phi_a(v) = (ta/pi)^(d/2) exp(-ta v^2),  c = mu_ji (1 + alpha_ij),

where W_k is a product of P1(v1) and P2(v2), one of which may carry the vector/tensor index
k contracted with psi.  The integral is done exactly: centre-of-mass variables
v1 = G + (tb/s) g, v2 = G - (ta/s) g (s = ta + tb, unit Jacobian) turn the weight into
exp(-s G^2 - (ta tb/s) g^2); fixing g_hat = e_d, every monomial in (G, sigma, g) has a
closed-form Gaussian / hemisphere moment, and the g_hat directions give 2 pi^(d/2)/Gamma(d/2).

Run:  python scripts/derive_collision_integrals.py   (about a minute)
"""

from __future__ import annotations

import pathlib
import time

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

ta, tb, c, s = sp.symbols("ta tb c s", positive=True)
a_sym = sp.Symbol("a", positive=True)  # a = tb/s, b = 1 - a = ta/s


def _integrate(expr, d: int, G, E, g):
    """Exact integral of a polynomial in (G, E=sigma, g) against the collision measure."""
    gens = list(G) + list(E) + [g]
    poly = sp.Poly(sp.expand(expr), *gens)
    B = sp.Symbol("B", positive=True)  # ta*tb/s
    groups: dict[tuple[int, int], sp.Expr] = {}
    for monom, coeff in poly.terms():
        n = monom[:d]
        r = monom[d : 2 * d]
        q = monom[2 * d]
        if any(k % 2 for k in n) or any(k % 2 for k in r[:-1]):
            continue
        gfac = sp.Integer(1)
        for k in n:
            gfac *= sp.gamma(sp.Rational(k + 1, 2))
        efac = sp.Integer(1)
        for k in r:
            efac *= sp.gamma(sp.Rational(k + 1, 2))
        efac /= sp.gamma(sp.Rational(sum(r) + d, 2))
        rfac = sp.gamma(sp.Rational(q + d, 2)) / 2
        key = (sum(n), q)
        groups[key] = groups.get(key, 0) + coeff * gfac * efac * rfac
    omega_d = 2 * sp.pi ** sp.Rational(d, 2) / sp.gamma(sp.Rational(d, 2))
    norm = (ta * tb / sp.pi**2) ** sp.Rational(d, 2)
    total = 0
    for (nsum, q), coeff in groups.items():
        total += coeff * s ** (-sp.Rational(nsum + d, 2)) * B ** (-sp.Rational(q + d, 2))
    total = total * omega_d * norm
    total = total.subs(B, ta * tb / s).subs(a_sym, tb / s).subs(s, ta + tb)
    return total


def _vectors(d: int):
    G = sp.symbols(f"G1:{d + 1}")
    E = sp.symbols(f"e1:{d + 1}")
    g = sp.Symbol("g", positive=True)
    b = 1 - a_sym
    v1 = [G[k] + (a_sym * g if k == d - 1 else 0) for k in range(d)]
    v2 = [G[k] - (b * g if k == d - 1 else 0) for k in range(d)]
    sg = g * E[d - 1]  # sigma . g
    v1pp = [v1[k] - c * sg * E[k] for k in range(d)]
    return G, E, g, v1, v2, v1pp, sg


def _sq(v):
    return sum(x * x for x in v)


def derive(d: int) -> dict[str, sp.Expr]:
    G, E, g, v1, v2, v1pp, sg = _vectors(d)
    v1sq, v2sq, vppsq = _sq(v1), _sq(v2), _sq(v1pp)

    def sonine(theta, vsq):  # theta^2 v^4 - (d+2) theta v^2 + d(d+2)/4, Eq. (3.4) corrected
        return theta**2 * vsq**2 - (d + 2) * theta * vsq + sp.Rational(d * (d + 2), 4)

    def S(theta, v):  # (theta v^2 - (d+2)/2) v
        vs = _sq(v)
        return [(theta * vs - sp.Rational(d + 2, 2)) * x for x in v]

    def R(v):
        vs = _sq(v)
        return [v[k] * v[l] - (vs / d if k == l else 0) for k in range(d) for l in range(d)]

    out: dict[str, sp.Expr] = {}
    jobs = {
        # scalar moments: cooling rates and fourth moments (cumulant equations)
        "E_00": (vppsq - v1sq),
        "E_s0": (vppsq - v1sq) * sonine(ta, v1sq),
        "E_0s": (vppsq - v1sq) * sonine(tb, v2sq),
        "F_00": (vppsq**2 - v1sq**2),
        "F_s0": (vppsq**2 - v1sq**2) * sonine(ta, v1sq),
        "F_0s": (vppsq**2 - v1sq**2) * sonine(tb, v2sq),
        # momentum transfer (nu_D)
        "V_V0": sum((v1pp[k] - v1[k]) * v1[k] for k in range(d)),
        "V_0V": sum((v1pp[k] - v1[k]) * v2[k] for k in range(d)),
        # traceless tensor (tau_ij)
        "R_R0": sum((x - y) * z for x, y, z in zip(R(v1pp), R(v1), R(v1))),
        "R_0R": sum((x - y) * z for x, y, z in zip(R(v1pp), R(v1), R(v2))),
        # heat-flux vector S (Gamma_ij, Omega_ij)
        "S_S0": sum((x - y) * z for x, y, z in zip(S(ta, v1pp), S(ta, v1), S(ta, v1))),
        "S_0S": sum((x - y) * z for x, y, z in zip(S(ta, v1pp), S(ta, v1), S(tb, v2))),
        "S_V0": sum((x - y) * z for x, y, z in zip(S(ta, v1pp), S(ta, v1), v1)),
        "S_0V": sum((x - y) * z for x, y, z in zip(S(ta, v1pp), S(ta, v1), v2)),
    }
    for name, integrand in jobs.items():
        t0 = time.time()
        integrand = integrand * sg  # the (sigma . g) factor of the collision measure
        res = _integrate(integrand, d, G, E, g)
        res = sp.collect(sp.expand(sp.simplify(res / sp.sqrt(ta + tb))), c, sp.factor)
        out[name] = res * sp.sqrt(ta + tb)
        print(f"d={d} {name}: {time.time() - t0:.1f} s")
    return out


HEADER = '''"""Generated by scripts/derive_collision_integrals.py -- do not edit by hand.

Exact Maxwellian collision integrals K[psi; P1, P2](ta, tb, c) of the weak form of the
Boltzmann operator (review Eqs. 2.2-2.3), velocities in units of v0, normalised Maxwellians
phi(v) = (t/pi)^(d/2) exp(-t v^2) on both particles, c = mu_ji (1 + alpha_ij).  Names:
first letter = psi (E: v^2, F: v^4, V: v, R: traceless vv, S: (ta v^2 - (d+2)/2) v); after
the underscore, the weight on particle 1 then particle 2 (0: 1, s: Sonine polynomial
t^2 v^4 - (d+2) t v^2 + d(d+2)/4, V: v, R: traceless vv, S: the S vector at its own t).

GROUPS[(d, group)] evaluates the integrals of one group at once (common subexpressions
shared; integer powers written as products; works for real and complex arrays).
TABLE[(d, name)] evaluates one integral.
"""

from numpy import sqrt

pi = 3.141592653589793
_JIT = globals().get("_JIT")  # injected by granhydro.kinetic.fast into its compiled copy
kernel = _JIT["njit"] if _JIT is not None else (lambda f: f)
'''

GROUPS = {
    "cooling": ["E_00"],
    "cooling_sonine": ["E_s0", "E_0s"],
    "fourth": ["F_00", "F_s0", "F_0s"],
    "momentum": ["V_V0", "V_0V"],
    "viscosity": ["R_R0", "R_0R"],
    "heat": ["S_S0", "S_0S", "S_V0", "S_0V"],
}


class _Printer(PythonCodePrinter):
    """Integer powers as products / reciprocals (numpy pow is slow); sqrt as sqrt."""

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer:
            n = int(exp)
            b = self.parenthesize(base, 100)
            prod = "*".join([b] * abs(n))
            return f"({prod})" if n > 0 else f"(1/({prod}))"
        if exp == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        if exp == -sp.Rational(1, 2):
            return f"(1/sqrt({self._print(base)}))"
        return super()._print_Pow(expr, rational)


def _group_code(d: int, group: str, names, exprs) -> str:
    sa, sb, r = sp.symbols("sa sb r", positive=True)
    sub = []
    for e in exprs:
        e = e.subs({ta: sa**2, tb: sb**2})
        e = e.subs(sp.sqrt(sa**2 + sb**2), r)
        e = sp.expand(e)
        sub.append(e)
    repl, reduced = sp.cse(sub, symbols=sp.numbered_symbols("w"))
    pr = _Printer()
    lines = ["@kernel", f"def {group}_d{d}(ta, tb, c):", f'    """{", ".join(names)} (d = {d})."""',
             "    sa = sqrt(ta)", "    sb = sqrt(tb)", "    r = sqrt(ta + tb)"]
    for sym, val in repl:
        lines.append(f"    {sym} = {pr.doprint(val)}")
    lines.append("    return (" + ", ".join(pr.doprint(e) for e in reduced) + ",)")
    return "\n".join(lines).replace("math.sqrt", "sqrt").replace("math.pi", "pi") + "\n\n\n"


def write_module(target: pathlib.Path, header: str, groups: dict, derive_d) -> None:
    """Write a generated integrals module: per d the grouped kernels of ``derive_d(d)`` (name -> expression),
    a dim dispatcher per group, and the GROUP_NAMES/GROUPS/TABLE look-ups.  Shared by every
    ``derive_*_integrals.py`` script that produces modules of this layout."""
    lines = [header, "\n"]
    for d in (2, 3):
        res = derive_d(d)
        for group, names in groups.items():
            lines.append(_group_code(d, group, names, [res[n] for n in names]))
    for group, names in groups.items():
        lines.append(f"@kernel\ndef {group}(dim, ta, tb, c):\n"
                     f'    """{", ".join(names)} in d = 2 or 3 dimensions."""\n'
                     f"    return {group}_d2(ta, tb, c) if dim == 2 else {group}_d3(ta, tb, c)\n\n\n")
    lines.append(f"GROUP_NAMES = {dict((g, tuple(n)) for g, n in groups.items())!r}\n\n")
    lines.append("GROUPS = {\n")
    for d in (2, 3):
        for group in groups:
            lines.append(f"    ({d}, {group!r}): {group}_d{d},\n")
    lines.append("}\n\n\n")
    lines.append("def _single(group, k):\n    return lambda ta, tb, c: group(ta, tb, c)[k]\n\n\n")
    lines.append("TABLE = {\n")
    for d in (2, 3):
        for group, names in groups.items():
            for k, n in enumerate(names):
                lines.append(f"    ({d}, {n!r}): _single({group}_d{d}, {k}),\n")
    lines.append("}\n")
    target.write_text("".join(lines).rstrip() + "\n")
    print("wrote", target)


def main() -> None:
    write_module(pathlib.Path(__file__).resolve().parents[1] / "src/granhydro/kinetic/_collision_integrals.py",
                 HEADER, GROUPS, derive)

if __name__ == "__main__":
    main()
