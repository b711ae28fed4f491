"""pcprint: print-ready artificial Pacinian corpuscles for the Formlabs Form 2.

The pure API lives in :mod:`pcprint.api`; the command line in :mod:`pcprint.cli`.
"""

__version__ = "0.1.0"
