"""``python -m pierguard`` runs the command-line interface."""

from pierguard.cli import main

main()
