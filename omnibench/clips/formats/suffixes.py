"""File-name suffixes that tell a format before its reader is imported (``omnibench.clips.loader.detect_format``)."""

#: The native annotation file's suffix (``docs/formats.md``; :mod:`omnibench.clips.formats.native`).
NATIVE_SUFFIX = ".omnibench.json"
