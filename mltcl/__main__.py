"""``python -m mltcl ...``: the same as the ``mltcl`` command."""
import sys

if __name__ == "__main__":
    try:
        from mltcl.cli import run
    except KeyboardInterrupt:  # Ctrl-C while importing
        sys.exit(130)
    sys.exit(run())
