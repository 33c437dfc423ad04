"""``python -m mltcl ...``: the same as the ``mltcl`` command."""
import sys

from mltcl.cli import main

if __name__ == "__main__":
    sys.exit(main())
