"""``python -m elevator_analysis`` runs the command line
(:func:`elevator_analysis._console.run`)."""

from elevator_analysis._console import console

console()
