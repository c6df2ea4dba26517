"""``python -m asmm.cli``: the ``asmm`` command."""

import sys

from . import main

if __name__ == "__main__":
    sys.exit(main())
