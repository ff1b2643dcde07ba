"""The packed frame store of synthetic clips: noise-free frames compressed losslessly, sensor noise re-added on read.

Layout, measurements and the byte-identity argument: ``docs/frames.md``.
"""

from omnibench._lazy import attach

__all__, __getattr__, __dir__ = attach(
    __name__, noise="NoiseBank SensorFrame", layout="STORE_SUFFIX FORMAT_VERSION",
    writer="PackedWriter estimated_store_bytes", reader="PackedReader")
