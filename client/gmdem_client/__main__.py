"""``python3 -m gmdem_client ...``: see gmdem_client.cli."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
