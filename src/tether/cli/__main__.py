"""``python -m tether.cli``: the same as the ``tether`` command."""
import sys

from .main import main

sys.exit(main())
