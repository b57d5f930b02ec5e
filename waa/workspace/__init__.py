"""The visual action workspace."""
