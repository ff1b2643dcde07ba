"""``python -m omnibench`` runs the command-line interface."""

from omnibench.cli import main

if __name__ == "__main__":
    main()
