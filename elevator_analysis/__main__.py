"""``python -m elevator_analysis`` runs the command line."""

import sys

from elevator_analysis.cli import main

sys.exit(main())
