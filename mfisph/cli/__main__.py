"""``python -m mfisph.cli``: the same as the ``mfisph`` command."""

import sys

from mfisph.cli.main import main

sys.exit(main())
