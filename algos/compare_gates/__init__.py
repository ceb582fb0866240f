"""``cogwam-rl compare-gates``: gate policies side by side over the same checkpoints and seeds."""

from .run import CompareGatesConfig, GateRow, compare_gates, parse_rows

__all__ = ["CompareGatesConfig", "GateRow", "compare_gates", "parse_rows"]
