"""``python -m rotordesign`` runs the command line."""

import sys

from rotordesign.cli import main

sys.exit(main())
