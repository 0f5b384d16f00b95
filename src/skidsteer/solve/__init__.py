"""Layer 2, the solvers: steady states and time simulation of the dynamic model.

- :mod:`~skidsteer.solve.equations`: the steady-state equations (eq. 3.1) and their exact
  Jacobian;
- :mod:`~skidsteer.solve.steady`: :func:`solve_steady_state`, damped Newton with fallbacks;
- :mod:`~skidsteer.solve.by_simulation`: the paper's method, simulation to steady state;
- :mod:`~skidsteer.solve.trajectory` and :mod:`~skidsteer.solve.simulate`: time
  simulation (adaptive ``solve_ivp`` and a batched fixed-step RK4);
- :mod:`~skidsteer.solve.backend`: the choice of numpy or the compiled engine
  :mod:`~skidsteer.solve._engine` (tyre laws in :mod:`~skidsteer.solve._laws`; the
  kernels import nothing of the package).

Imports only :mod:`skidsteer.model` and :mod:`skidsteer.base`.
"""
