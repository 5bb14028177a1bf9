"""vinenav: behavior-tree vineyard row coverage with a fast deterministic simulator."""

__version__ = "0.1.0"
