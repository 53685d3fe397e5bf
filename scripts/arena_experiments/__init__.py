"""Arena experiment driver: the paper's sweeps (sections 5 and 6), statistics, figures, report.

Entry point: ``scripts/reproduce`` (``python -m arena_experiments``). See docs/experiments.md.
"""

__version__ = "1.0"
