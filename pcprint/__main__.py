"""``python -m pcprint`` = the ``pcprint`` command."""

from pcprint.cli import main

main(prog_name="pcprint")
