"""``python -m actvh ...``: the command line (:mod:`actvh.cli`)."""

from actvh.cli import main

raise SystemExit(main())
