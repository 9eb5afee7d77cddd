"""Subcommands of the ``ilc-gym`` CLI; each module exposes ``register(subparsers)``."""
