"""Derives the position polynomials of the no-cruise time-optimal profiles (otg/src/step1.rs).

The up-direction profile has the jerk pattern +J, 0, -J, (cruise), -J, 0, +J. Without a cruise
the middle -J ramps merge, leaving four shapes by which acceleration plateaus are reached.
Each shape has one free parameter x once the velocity equation is solved for the other
unknown; the position equation is then a polynomial in x, printed here as Rust.

    python3 otg/tools/derive_step1.py
"""
import re

import sympy as sp

J, a0, v0, af, vf, pd, amax, amin, x = sp.symbols("j a0 v0 af vf pd a_max a_min x", real=True)


def position(segments):
    """Position reached from (0, v0, a0) after (duration, jerk) segments."""
    p, v, a = 0, v0, a0
    for t, jerk in segments:
        p = p + v * t + a * t**2 / 2 + jerk * t**3 / 6
        v = v + a * t + jerk * t**2 / 2
        a = a + jerk * t
    return p


def rust(expr):
    """An expanded polynomial as Rust, powers spelled as the precomputed names `a0_2` etc."""
    text = sp.sstr(sp.expand(expr))
    text = re.sub(r"([a-z_0-9]+)\*\*(\d+)", lambda m: f"{m.group(1)}_{m.group(2)}", text)
    return re.sub(r"(?<![\w.])(\d+)(?![\w.])", lambda m: m.group(1) + ".0", text)


def shape(name, t0, t1, t2, t5, t6, multiplier):
    residual = position([(t0, J), (t1, 0), (t2, -J), (t5, 0), (t6, J)]) - pd
    poly = sp.Poly(sp.expand(sp.cancel(residual * multiplier)), x)
    coeffs = poly.all_coeffs()
    print(f"// {name}: residual * ({multiplier}), degree {poly.degree()} in x")
    for k, c in enumerate(coeffs):
        print(f"c[{poly.degree() - k}] = {rust(c)};")
    print()


K = 2 * J * (vf - v0) + a0**2 - af**2

# NONE: x is the middle ramp's duration; a1 from the velocity equation a1^2 - (a1 - Jx)^2 = K/2.
a1 = (K / 2 + J**2 * x**2) / (2 * J * x)
shape("none (x = middle ramp)", (a1 - a0) / J, 0, x, 0, (af - a1 + J * x) / J, x**3 * J**3 * 24)

# ACC0: plateau at a_max; x is the middle ramp's duration; t1 from the velocity equation.
a2 = amax - J * x
t1 = (vf - v0 - (2 * amax**2 - a0**2 - 2 * a2**2 + af**2) / (2 * J)) / amax
shape("acc0 (x = middle ramp)", (amax - a0) / J, t1, x, 0, (af - a2) / J, 24 * J**3 * amax**2)

# ACC1: plateau at a_min; x is the first ramp's duration; t5 from the velocity equation.
a1 = a0 + J * x
t5 = (vf - v0 - (2 * a1**2 - a0**2 - 2 * amin**2 + af**2) / (2 * J)) / amin
shape("acc1 (x = first ramp)", x, 0, (a1 - amin) / J, t5, (af - amin) / J, 24 * J**3 * amin**2)

# ACC0_ACC1: both plateaus; x is the a_min plateau's duration; t1 from the velocity equation.
t1 = (vf - v0 - (2 * amax**2 - a0**2 - 2 * amin**2 + af**2) / (2 * J) - amin * x) / amax
shape("acc0_acc1 (x = a_min plateau)", (amax - a0) / J, t1, (amax - amin) / J, x, (af - amin) / J, 24 * J**2 * amax)
