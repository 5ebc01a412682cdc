"""Internal helpers shared by every part of crlb (validation, input files, JSON, progress).

Like ``scipy._lib``: private to the package, but importable from any
subpackage. Nothing here is public API.
"""
