"""The objects stage's two jobs, as called by its Snakemake scripts."""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from quadpush.objects.decompose import build_prototype, load_prototypes, save_prototype
from quadpush.objects.shapes import load_user_mesh, prototype_params
from quadpush.objects.variants import sample_variant_table, write_variant_table

log = logging.getLogger(__name__)


def make_prototype(shape: str, index: int, shape_params: Mapping[str, Any], coacd_cfg: Mapping[str, Any],
                   out: str | Path) -> None:
    """Build prototype `index` of an unseen shape (procedural or a user mesh) and save it."""
    start = time.perf_counter()
    if shape_params["kind"] == "procedural":
        params = prototype_params(shape, shape_params["ranges"], index, shape_params["seed"])
        log.info("%s prototype %d: %s", shape, index, params)
        proto = build_prototype(shape, params, coacd_cfg)
    else:
        mesh = load_user_mesh(shape_params["path"], shape_params["scale"])
        log.info("%s prototype %d: mesh %s (%d faces)", shape, index, shape_params["path"], len(mesh.faces))
        proto = build_prototype(shape, mesh, coacd_cfg)
    save_prototype(proto, out)
    log.info("%s prototype %d: %d convex parts, volume %.4f m^3, CoACD %.1f s",
             shape, index, len(proto.parts), proto.volume, time.perf_counter() - start)


def make_variant_table(objects_cfg: Mapping[str, Any], robot: str, suite: str, family: str, seed: int,
                       prototype_files: Sequence[str | Path], out: str | Path) -> None:
    """Sample one suite's variant table (config.objects.variants_per_suite rows) and save it."""
    footprints = {key: proto.footprint_radius() for key, proto in load_prototypes(prototype_files).items()}
    n = objects_cfg["variants_per_suite"]
    rows = sample_variant_table(objects_cfg, robot, suite, family, n, seed, footprints)
    write_variant_table(rows, out)
    log.info("%s/%s/%s: %d variants -> %s", robot, suite, family, len(rows), out)
