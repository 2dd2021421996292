"""The ``tether`` command line (:mod:`tether.cli.main`)."""
