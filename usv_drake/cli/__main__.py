"""``python -m usv_drake.cli`` runs the command line."""

import sys

from usv_drake.cli.main import main

sys.exit(main())
