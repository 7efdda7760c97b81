"""``python -m radialinit``: the ``radialinit`` command."""

import sys

from radialinit.cli import main

if __name__ == "__main__":
    sys.exit(main())
