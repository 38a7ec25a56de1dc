"""Pin the CPU math libraries' kernels, so that x86-64 machines round alike.

torch, MKL, oneDNN and OpenBLAS pick their kernels by the CPU when they load (AVX2 on one
machine, AVX-512 on another, vendor-specific paths in MKL), and the kernels round
differently. A pushing episode is chaotic in such rounding: on one machine, switching only
torch's kernels from AVX2 to generic ones left 5 of a Go1 Table III cell's 500 records
unchanged and moved its C1 successes from 53 to 63 (docs/benchmarks.md, "Outcomes depend
on the CPU's kernels"). With these variables every x86-64 CPU with AVX2 and FMA asks for
the same kernels: torch's and oneDNN's AVX2 ones, OpenBLAS's Haswell (AVX2) ones, and
MKL's COMPATIBLE branch. A variable already set in the environment wins. Nothing is set on
other architectures, nor where the CPU's flags (Linux's /proc/cpuinfo) do not show AVX2
and FMA: torch trusts ATEN_CPU_CAPABILITY without checking the CPU, so asking for AVX2
there would stop on an illegal instruction.

The libraries read the variables once, when they load, so this runs at `import quadpush`,
before any of them (the Snakefile, the CLI and the stage scripts import quadpush first);
subprocesses (Snakemake jobs, torchrun ranks) inherit them.
"""

from __future__ import annotations

import os
import platform
from collections.abc import MutableMapping
from pathlib import Path

KERNEL_PINS = {
    "ATEN_CPU_CAPABILITY": "avx2",  # torch's own vectorized kernels
    # MKL, torch's BLAS on x86-64, in its reproducibility mode. Its AVX2 branch is for Intel
    # CPUs (on AMD it runs as AUTO, the CPU's own dispatch); COMPATIBLE (SSE2) runs alike
    # on both. It cost nothing measurable in a walker report (23.8-26.7 s against 23.9-24.0 s)
    # but halved the speed of a walker PPO update on an AMD CPU (benchmarks/update_cost.py).
    "MKL_CBWR": "COMPATIBLE",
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
        "vendor_family_model": "/".join(fields.get(k, "?") for k in ("vendor_id", "cpu family", "model")),
        "vector_flags": sorted(f for f in flags if f in {"sse4_2", "avx", "fma"} or f.startswith(("avx2", "avx512"))),
        "kernel_pins": {key: environ.get(key) for key in KERNEL_PINS},
    }


def pin_cpu_kernels(environ: MutableMapping[str, str] = os.environ, machine: str | None = None,
                    flags: set[str] | None = None) -> dict[str, str]:
    """Set each of KERNEL_PINS not already in `environ` on an x86-64 CPU with AVX2 and
    FMA; return what was set."""
    machine = platform.machine() if machine is None else machine
    if machine.lower() not in X86_64 or not NEEDED_FLAGS <= (cpu_flags() if flags is None else flags):
        return {}
    added = {key: value for key, value in KERNEL_PINS.items() if key not in environ}
    environ.update(added)
    return added
