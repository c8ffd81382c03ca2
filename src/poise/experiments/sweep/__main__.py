"""``python -m poise.experiments.sweep SWEEP.yaml --out DIR …``: ``poise sweep`` without the ``poise`` parser."""

from poise.experiments.sweep.cli import main

raise SystemExit(main())
