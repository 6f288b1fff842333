"""``python -m f2f_track.app.cli``: the ``f2f-track`` command."""

import sys

from f2f_track.app.cli import main

sys.exit(main())
