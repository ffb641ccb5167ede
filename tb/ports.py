"""The core's run-time setting ports as the RTL defines them, for the commands that check a user's settings.

The field widths are read from rtl/sbm_pipeline.vh (SBM_CFG_*_W, the configuration word's one definition) and
the frame-size port width from stereo_bm_core's DIM_W default, so the checks cannot drift from the RTL.
"""
from __future__ import annotations

import functools
import re

from models.pairs import PROJECT_ROOT

RTL_DIR = PROJECT_ROOT / "rtl"
# the configuration word's fields by setting name
CFG_FIELDS = {"cap": "CAP", "texture": "TEX", "uniqueness": "UNIQ", "fb": "FB", "min_disp": "MIND"}
# the fields in two's complement (the others are unsigned)
SIGNED_FIELDS = frozenset({"min_disp"})


@functools.cache
def pipeline_vh() -> str:
    """The text of rtl/sbm_pipeline.vh, the pipeline's contract (latencies, configuration fields)."""
    return (RTL_DIR / "sbm_pipeline.vh").read_text()


@functools.cache
def cfg_bits() -> dict[str, int]:
    """Setting name -> port width in bits (cap, texture, uniqueness, fb, min_disp)."""
    text = pipeline_vh()
    widths = {m.group(1): int(m.group(2)) for m in re.finditer(r"SBM_CFG_(\w+)_W\s*=\s*(\d+)", text)}
    return {name: widths[field] for name, field in CFG_FIELDS.items()}


@functools.cache
def dim_bits() -> int:
    """The default width of cfg_width / cfg_height (stereo_bm_core's DIM_W)."""
    text = (RTL_DIR / "stereo_bm_core.v").read_text()
    return int(re.search(r"parameter\s+integer\s+DIM_W\s*=\s*(\d+)", text).group(1))


def lr_ports(lr_max_diff: int) -> tuple[int, int]:
    """(cfg_lr_on, cfg_lr_max) for OpenCV's disp12MaxDiff: on when >= 0, the limit saturated at 255 (a limit
    of NDISP or more never invalidates a pixel)."""
    return int(lr_max_diff >= 0), min(max(lr_max_diff, 0), 255)


def port_max(setting: str) -> int:
    """The largest value a setting's port holds."""
    bits = cfg_bits()[setting]
    return (1 << (bits - 1)) - 1 if setting in SIGNED_FIELDS else (1 << bits) - 1


def port_min(setting: str) -> int:
    """The smallest value a setting's port holds (negative for a two's complement field)."""
    return -(1 << (cfg_bits()[setting] - 1)) if setting in SIGNED_FIELDS else 0


def port_value(setting: str, value: int) -> int:
    """The bits a setting's port is driven with: the value itself, or its two's complement."""
    if not port_min(setting) <= value <= port_max(setting):
        raise ValueError(f"{setting} = {value} does not fit its port ({port_min(setting)} .. {port_max(setting)})")
    return value & ((1 << cfg_bits()[setting]) - 1)


@functools.cache
def nbands_default() -> int:
    """stereo_bm_core's default NBANDS (the obstacle column bands)."""
    text = (RTL_DIR / "stereo_bm_core.v").read_text()
    return int(re.search(r"parameter\s+integer\s+NBANDS\s*=\s*(\d+)", text).group(1))


# stereo_bm_core's PREFILTER codes by the model's prefilter names (BMConfig.prefilter)
PREFILTER_CODES = {"none": 0, "xsobel": 1, "normalized": 2}


def prefilter_params(prefilter: str, size: int = 9) -> dict[str, int]:
    """The core's PREFILTER (and, for the normalized prefilter, PREFILTER_SIZE) parameters."""
    params = {"PREFILTER": PREFILTER_CODES[prefilter]}
    if prefilter == "normalized":
        params["PREFILTER_SIZE"] = size
    return params


def prefilter_of(params: dict) -> tuple[str, int]:
    """(prefilter name, size) of a build's parameters: the inverse of prefilter_params (xsobel by default)."""
    code = params.get("PREFILTER", 1)
    name = {v: k for k, v in PREFILTER_CODES.items()}[code]
    return name, params.get("PREFILTER_SIZE", 9)


@functools.cache
def prefilter_latency(size: int) -> int:
    """The normalized prefilter's latency in enabled clocks, from sbm_pipeline.vh's sbm_lat_pf (PREFILTER = 2)."""
    text = pipeline_vh()
    m = re.search(r"sbm_lat_pf\s*=\s*\(prefilter == 2\)\s*\?\s*(\d+)\s*\+\s*(\d+)\s*\*\s*\$clog2\(size\)", text)
    return int(m.group(1)) + int(m.group(2)) * (size - 1).bit_length()


@functools.cache
def lr_check_latency(ndisp: int) -> int:
    """sbm_lr_check's latency in enabled clocks, from sbm_pipeline.vh's sbm_lat_lr (NDISP + SBM_LAT_LR_EXTRA)."""
    text = pipeline_vh()
    return ndisp + int(re.search(r"SBM_LAT_LR_EXTRA\s*=\s*(\d+)", text).group(1))
