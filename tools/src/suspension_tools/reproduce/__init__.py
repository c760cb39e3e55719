"""Reproduction of Suzuki & Takahashi's section 4: ``suspension-reproduce`` (or
``python -m suspension_tools.reproduce``), see its ``--help`` and README.md here."""
