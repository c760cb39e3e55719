"""Reproduction of Suzuki & Takahashi's section 4: ``python -m reproduce`` with
PYTHONPATH=tests from the repository root. See ``python -m reproduce --help``."""
