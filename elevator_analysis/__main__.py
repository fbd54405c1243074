"""``python -m elevator_analysis`` runs the command line.

An interrupt that passed through code run by ``exec`` (numba's cache, some imports) leaves
Python 3.11 set to re-raise SIGINT at its own exit, even though the command caught it and
returned 130 (or 143): the process would then end by the signal, not by the documented
status. So an interrupted command flushes its output and ends at once with its status.
"""

import os
import sys

try:
    from elevator_analysis.cli import main
except KeyboardInterrupt:           # Ctrl-C before the command line could take it over
    sys.stderr.write("elevator-analysis: interrupted\n")
    sys.stderr.flush()
    os._exit(130)

status = main()
if status in (130, 143):
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)
sys.exit(status)
