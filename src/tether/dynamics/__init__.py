"""Time-dependent settling on the stationary solver's collocation panels (the method:
:mod:`tether.dynamics.step` and :mod:`tether.dynamics.stepper`).

* :mod:`~tether.dynamics.equations`: the shape equations of a moving vesicle;
* :mod:`~tether.dynamics.bdf`: variable-step BDF formulas, predictor, local error;
* :mod:`~tether.dynamics.condensed`: the collocation Jacobian by panel condensation;
* :mod:`~tether.dynamics.step`: the equations of one implicit step and their Newton solve;
* :mod:`~tether.dynamics.kernel`: the single layer's shape derivative, column by column;
* :mod:`~tether.dynamics.stepper`: step-size and order control, mesh adaptation,
  stationarity;
* :mod:`~tether.dynamics.handover`: initial states (spheroid, stationary states, grid runs);
* :mod:`~tether.dynamics.stability`: the spectrum of a stationary state on the panels;
* :mod:`~tether.dynamics.record`, :mod:`~tether.dynamics.run`,
  :mod:`~tether.dynamics.files`: what a run records, the run loop, the HDF5 file;
* :mod:`~tether.dynamics.grid_diagnosis`: why a grid run is not yet the stationary state.
"""
