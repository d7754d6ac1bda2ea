"""``python -m lpbench_core`` runs the ``lpbench`` command."""

from .cli import main

main()
