"""``python -m poise …``: the ``poise`` command line (:mod:`poise.cli`), for when the console script is not on PATH."""

from poise.cli import main

raise SystemExit(main())
