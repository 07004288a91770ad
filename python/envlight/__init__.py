"""HDR environment maps to directional lights, NumPy in and out.

See help(envlight.lights), help(envlight.LightSet) and docs/python.md in the repository.
"""

from ._envlight import (
    DEFAULTS,
    FORMATS,
    EnvlightWarning,
    InputError,
    IrradianceReference,
    IrradianceReport,
    Light,
    LightSet,
    convert,
    irradiance_error,
    lights,
    load_map,
)
from ._envlight import __doc__ as _core_doc

__doc__ = _core_doc
__version__ = "0.1.0"
# FORMATS: LightSet.save's formats, {name: file extension}, the CLI's --format values.
# DEFAULTS: lights()'s defaults {method, count, split, centroid, refit}: the core's, as the CLI's.

__all__ = [
    "DEFAULTS",
    "EnvlightWarning",
    "FORMATS",
    "InputError",
    "IrradianceReference",
    "IrradianceReport",
    "Light",
    "LightSet",
    "convert",
    "irradiance_error",
    "lights",
    "load_map",
]
