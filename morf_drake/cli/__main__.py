"""``python -m morf_drake.cli``: the same as the ``morf-drake`` command."""

import sys

from morf_drake.cli.main import main

sys.exit(main())
