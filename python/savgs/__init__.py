"""Python side of the SAVGS simulator.

`savgs.samples` (generated from the Rust declarations in ipc-types/src/lib.rs)
holds the ctypes structures of every sample, the service names and
PROTOCOL_VERSION.
"""
