"""What the paper claims, checked: the bound formulas, the fixed-time experiment, and the
CasADi closed loop with its Lyapunov and worst-case checks.

- ``bounds``: the re-derived bounds (numbers only).
- ``fixed_time``: settling time against initial error, growth exponents, generated claims.
- ``closed_loop`` and ``checks``: the symbolic uncertain closed loop (CasADi).
"""
