"""HDR environment maps to directional lights, NumPy in and out.

See help(envlight.lights), help(envlight.LightSet) and the README's Python section.
"""

from ._envlight import (
    EnvlightWarning,
    InputError,
    IrradianceReference,
    IrradianceReport,
    Light,
    LightSet,
    irradiance_error,
    lights,
    load_map,
)
from ._envlight import __doc__ as _core_doc

__doc__ = _core_doc
__version__ = "0.1.0"
#: Export formats of LightSet.save (the CLI's --format values).
FORMATS = ("json", "gltf", "pbrt", "mitsuba")

__all__ = [
    "EnvlightWarning",
    "FORMATS",
    "InputError",
    "IrradianceReference",
    "IrradianceReport",
    "Light",
    "LightSet",
    "irradiance_error",
    "lights",
    "load_map",
]
