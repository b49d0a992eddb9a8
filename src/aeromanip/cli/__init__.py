"""The ``aeromanip`` command line."""
