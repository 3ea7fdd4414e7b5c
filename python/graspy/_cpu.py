"""Refuses to load graspy's core on a CPU that lacks the instructions it was compiled for.

The core is built for x86-64-v3 (AVX2, FMA; `.cargo/config.toml`); on an older x86-64 CPU its
first AVX2 instruction would kill the interpreter. `rust/graspy-py/build.rs` records the
features the build used in `graspy/_target.py`; this compares them with the CPU's (Linux only).
"""

from __future__ import annotations

import os
import sys

#: Rust's names for the x86 features that /proc/cpuinfo names differently.
_CPUINFO_NAME = {"lzcnt": "abm", "sse3": "pni", "sse4.1": "sse4_1", "sse4.2": "sse4_2", "cmpxchg16b": "cx16"}
#: Features /proc/cpuinfo does not list, or that every x86-64 CPU has.
_IGNORED = {"fxsr", "sse", "sse2", "xsave", "xsavec", "xsaveopt", "xsaves", "crt-static"}


def check() -> None:
    """Raises ImportError naming the missing features, if any."""
    try:
        from graspy._target import ARCH, TARGET_FEATURES
    except ImportError:
        return
    # os.uname and sys.platform, not the platform module: importing that costs 5-15 ms of every
    # command's start.
    if ARCH != "x86_64" or not sys.platform.startswith("linux") or os.uname().machine not in ("x86_64", "AMD64"):
        return
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as handle:
            flags = next((line.split(":", 1)[1].split() for line in handle if line.startswith("flags")), None)
    except OSError:
        return
    if flags is None:
        return
    have = set(flags)
    missing = sorted(f for f in TARGET_FEATURES if f not in _IGNORED and _CPUINFO_NAME.get(f, f.replace(".", "_")) not in have)
    if missing:
        raise ImportError(
            f"graspy's core was compiled for CPU features this CPU lacks ({', '.join(missing)}); "
            "rebuild it for this machine: RUSTFLAGS='-C target-cpu=native' pip install ."
        )
