"""``python -m optitraj.cli``."""

from . import main

main()
