"""The ``floorsight`` command line."""
