"""``python -m windcam.cli``: the same as the ``windcam`` console script."""

from windcam.cli import entry

entry()
