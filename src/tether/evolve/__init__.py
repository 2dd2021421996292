"""Time-dependent settling (the method: :mod:`tether.evolve.stepper`).

* :mod:`~tether.evolve.spectral`: the Fourier grid in a polar parameter and its series;
* :mod:`~tether.evolve.dual`: the dual numbers of the exact linearisation;
* :mod:`~tether.evolve.mechanics`: traction jump, tension and divergence operators, the
  single layer on the grid and its geometric derivative;
* :mod:`~tether.evolve.remesh`: resolution, equidistribution, filter, grid-size changes;
* :mod:`~tether.evolve.profiles`: a grid state as functions of arclength;
* :mod:`~tether.evolve.settings`: settings, state, error;
* :mod:`~tether.evolve.frame`: one shape with its operators, stage solves, diagnostics;
* :mod:`~tether.evolve.scheme`: the Rosenbrock-W schemes ROS2 and ROS34PW2;
* :mod:`~tether.evolve.control`: step-size control;
* :mod:`~tether.evolve.stepper`: the stepper of one vesicle;
* :mod:`~tether.evolve.record`: history, snapshots, measurements, the run record;
* :mod:`~tether.evolve.initial`: initial shapes;
* :mod:`~tether.evolve.run`: the run loop;
* :mod:`~tether.evolve.files`: the HDF5 run file;
* :mod:`~tether.evolve.resume`: resuming a run from its checkpoint;
* :mod:`~tether.evolve.long_time`: a run's long-time limit against the stationary solver;
* :mod:`~tether.evolve.step_limits`, :mod:`~tether.evolve.jacobian_probe`,
  :mod:`~tether.evolve.gauge_comparison`: what limits the step, the Jacobians of the
  velocity, the pressure gauges side by side (the studies' computations).
"""
