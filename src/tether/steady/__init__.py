"""Stationary settling vesicles, solved directly (the method: :mod:`tether.steady.solve`).

* :mod:`~tether.steady.shape_equation`: the first-order system of the stationary shape;
* :mod:`~tether.steady.collocation`: Gauss-Legendre collocation on panels;
* :mod:`~tether.steady.state`: settings, the state on its mesh, the solver's errors;
* :mod:`~tether.steady.problem`: the frozen-traction Newton and the traction of a shape;
* :mod:`~tether.steady.anderson`: Anderson mixing of the outer iteration;
* :mod:`~tether.steady.solve`: the outer iteration, mesh loop and independent checks;
* :mod:`~tether.steady.rescue`: Newton-Krylov on the full problem;
* :mod:`~tether.steady.mesh`: mesh adaptation and transfer of states;
* :mod:`~tether.steady.seeds`: the spheroid guess;
* :mod:`~tether.steady.continuation`: continuation in Bo and Delta;
* :mod:`~tether.steady.files`: the HDF5 state file.
"""
