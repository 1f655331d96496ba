"""``python -m pedsense`` runs the command line."""

from pedsense.cli import main

main()
