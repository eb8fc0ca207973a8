"""``python -m usv_drake.cli`` runs the command line."""

import sys

from usv_drake.cli.app import main

sys.exit(main())
