"""Pin the CPU math libraries' vector kernels to AVX2, so that x86-64 hosts agree.

torch, MKL, oneDNN and OpenBLAS pick their kernels by the host CPU when they load (AVX2 on
one machine, AVX-512 on another), and the kernels round differently. A pushing episode is
chaotic in such rounding: on one host, one Go1 Table III cell (500 episodes) kept 5 of 500
records unchanged, and its C1 successes went from 53 to 63, when only torch's kernels were
switched from AVX2 to generic ones (docs/benchmarks.md, "Outcomes depend on the CPU's
kernels"). With these variables every x86-64 host with AVX2 asks for the same kernels; on
this project's AVX2 development host the pin changes no result. A variable already set in
the environment wins. Nothing is set on other architectures, nor where the CPU's flags
(Linux's /proc/cpuinfo) do not show AVX2 and FMA: torch trusts ATEN_CPU_CAPABILITY
without checking the CPU, so asking for AVX2 there would stop on an illegal instruction.

The libraries read the variables once, when they load, so this runs at `import quadpush`,
before any of them (the Snakefile, the CLI and the stage scripts import quadpush first);
subprocesses (Snakemake jobs, torchrun ranks) inherit them.
"""

from __future__ import annotations

import os
import platform
from collections.abc import MutableMapping
from pathlib import Path

AVX2_KERNELS = {
    "ATEN_CPU_CAPABILITY": "avx2",  # torch's own vectorized kernels
    "MKL_CBWR": "AVX2",  # MKL (torch's BLAS on x86-64): conditional numerical reproducibility
    "ONEDNN_MAX_CPU_ISA": "AVX2",  # oneDNN, torch's other kernel library
    "OPENBLAS_CORETYPE": "Haswell",  # OpenBLAS (numpy's BLAS): Haswell = AVX2 kernels
}
X86_64 = {"x86_64", "amd64"}
NEEDED_FLAGS = {"avx2", "fma"}


def _first_cpu(cpuinfo: Path) -> dict[str, str]:
    """The first processor's `name: value` lines of /proc/cpuinfo; empty where there is none."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return {}
    fields = {}
    for line in text.split("\n\n", 1)[0].splitlines():
        name, _, value = line.partition(":")
        fields[name.strip()] = value.strip()
    return fields


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> set[str]:
    """The CPU's feature flags; empty where /proc/cpuinfo does not exist (not Linux)."""
    return set(_first_cpu(cpuinfo).get("flags", "").split())


def cpu_description(cpuinfo: Path = Path("/proc/cpuinfo"),
                    environ: MutableMapping[str, str] = os.environ) -> dict:
    """What chose this process's CPU kernels, for provenance: the CPU model, its vector
    flags, and the pin variables as set."""
    fields = _first_cpu(cpuinfo)
    flags = set(fields.get("flags", "").split())
    return {
        "model": fields.get("model name", "unknown"),
        "vector_flags": sorted(f for f in flags if f in {"sse4_2", "avx", "fma"} or f.startswith(("avx2", "avx512"))),
        "kernel_pins": {key: environ.get(key) for key in AVX2_KERNELS},
    }


def pin_cpu_kernels(environ: MutableMapping[str, str] = os.environ, machine: str | None = None,
                    flags: set[str] | None = None) -> dict[str, str]:
    """Set each of AVX2_KERNELS not already in `environ` on an x86-64 CPU with AVX2 and
    FMA; return what was set."""
    machine = platform.machine() if machine is None else machine
    if machine.lower() not in X86_64 or not NEEDED_FLAGS <= (cpu_flags() if flags is None else flags):
        return {}
    added = {key: value for key, value in AVX2_KERNELS.items() if key not in environ}
    environ.update(added)
    return added
