"""``python -m graspy`` runs the command line."""

from graspy.cli import main

main()
