"""The CPU kernel pin of quadpush.numerics: what it sets, what it leaves alone, and that
torch obeys it when quadpush is imported first."""

import json
import os
import platform
import subprocess
import sys

import pytest

from quadpush.numerics import KERNEL_PINS, cpu_description, cpu_flags, pin_cpu_kernels


AVX2_FLAGS = {"sse4_2", "avx", "avx2", "fma"}


def test_sets_every_variable_on_x86_64_with_avx2():
    environ = {}
    assert pin_cpu_kernels(environ, "x86_64", AVX2_FLAGS) == KERNEL_PINS
    assert environ == KERNEL_PINS


@pytest.mark.parametrize("flags", [set(), {"sse4_2", "avx"}, {"avx2"}])
def test_nothing_set_without_avx2_and_fma(flags):
    environ = {}
    assert pin_cpu_kernels(environ, "x86_64", flags) == {}
    assert environ == {}


def test_a_variable_the_user_set_wins():
    environ = {"ATEN_CPU_CAPABILITY": "default", "PATH": "/bin"}
    added = pin_cpu_kernels(environ, "AMD64", AVX2_FLAGS)
    assert "ATEN_CPU_CAPABILITY" not in added
    assert environ["ATEN_CPU_CAPABILITY"] == "default"
    assert environ["MKL_CBWR"] == "COMPATIBLE"


@pytest.mark.parametrize("machine", ["aarch64", "arm64", "ppc64le"])
def test_nothing_set_on_other_architectures(machine):
    environ = {}
    assert pin_cpu_kernels(environ, machine, AVX2_FLAGS) == {}
    assert environ == {}


def _after_import(preset: dict[str, str]) -> tuple[dict[str, str], str]:
    """The pinned variables and torch's CPU capability in a fresh interpreter that imports
    quadpush, then torch, with only `preset` of the variables set beforehand."""
    env = {k: v for k, v in os.environ.items() if k not in KERNEL_PINS} | preset
    code = ("import json, os, quadpush, torch; from quadpush.numerics import KERNEL_PINS; "
            "print(json.dumps([{k: os.environ.get(k) for k in KERNEL_PINS}, torch.backends.cpu.get_cpu_capability()]))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    variables, capability = json.loads(out)
    return variables, capability


def test_cpu_flags_reads_the_flags_line(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nmodel name\t: x\nflags\t\t: fpu sse2 avx2 fma\n\nprocessor\t: 1\n")
    assert cpu_flags(cpuinfo) == {"fpu", "sse2", "avx2", "fma"}
    assert cpu_flags(tmp_path / "missing") == set()


@pytest.mark.skipif(platform.machine().lower() not in {"x86_64", "amd64"} or not {"avx2", "fma"} <= cpu_flags(),
                    reason="the pin is for x86-64 CPUs with AVX2")
def test_import_quadpush_pins_torch_before_it_loads():
    variables, capability = _after_import({})
    assert variables == KERNEL_PINS
    # AVX2 on any host that has it, never AVX-512 (which torch picks unpinned where it can)
    assert capability in {"AVX2", "DEFAULT"}
    variables, capability = _after_import({"ATEN_CPU_CAPABILITY": "default"})
    assert (variables["ATEN_CPU_CAPABILITY"], capability) == ("default", "DEFAULT")


def test_cpu_description_names_model_vector_flags_and_pins(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 25\nmodel\t\t: 1\n"
                       "model name\t: AMD EPYC\nflags\t\t: fpu sse4_2 avx avx2 fma avx512f aes\n")
    described = cpu_description(cpuinfo, {"MKL_CBWR": "AVX2"})
    assert described["model"] == "AMD EPYC"
    assert described["vendor_family_model"] == "AuthenticAMD/25/1"
    assert described["vector_flags"] == ["avx", "avx2", "avx512f", "fma", "sse4_2"]
    assert described["kernel_pins"] == {key: ("AVX2" if key == "MKL_CBWR" else None) for key in KERNEL_PINS}


def test_archive_provenance_records_the_cpu():
    from quadpush.archive import provenance

    assert provenance("summary")["cpu"] == cpu_description()
