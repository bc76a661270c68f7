"""Tests of the Python client (client/gmdem_client), run by ctest as
``python3 -m unittest discover -s tests/client -t <repo root>`` with PYTHONPATH=client."""
