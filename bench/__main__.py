"""``python -m bench``: list, run one, or run all benchmarks."""

from bench.runner import main

raise SystemExit(main())
