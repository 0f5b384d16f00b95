"""``python -m skidsteer`` runs the command line."""

from .cli import entry

entry()
