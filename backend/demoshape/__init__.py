"""demoshape: active demonstration collection for learning-from-demonstration studies."""

__version__ = "0.1.0"
