"""`python -m tiltrotor_advisor.cli`: the `tiltrotor` command."""

import sys

from . import main

sys.exit(main())
