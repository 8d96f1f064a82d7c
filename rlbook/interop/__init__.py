"""Conversions between rlbook and other libraries: :mod:`rlbook.interop.gymnasium`."""
