"""The package's version, in one module that every layer may import (pyproject.toml
declares the same number)."""
__version__ = "0.1.0"
