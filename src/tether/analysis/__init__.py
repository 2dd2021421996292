"""From states to results: measurements on a meridian, tables of states, the fit of the
friction prefactor lambda, the cost table of the workflow."""
