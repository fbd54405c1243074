"""``python -m elevator_analysis`` runs the command line."""

import sys

try:
    from elevator_analysis.cli import main
except KeyboardInterrupt:           # Ctrl-C before the command line could take it over
    sys.stderr.write("elevator-analysis: interrupted\n")
    sys.exit(130)

sys.exit(main())
