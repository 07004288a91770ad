#!/usr/bin/env python3
"""Reads an `envlight lights --format usda` stage with OpenUSD (usd-core) and checks it against the
`--format json` export of the same light set: one UsdLuxDistantLight per light under the root Xform,
each light's world-space -Z equal to the travel direction (-direction), color x intensity equal to
rgb x lux-per-unit, normalize on, and an angle (degrees, diameter) in (0, the region's disk]
(the soft shadow's radius never exceeds the region's, src/core/lights/light_size.h).
Usage: check_usd.py LIGHTS.usda LIGHTS.json LUX_PER_UNIT   (exit 0: all good; 1: a mismatch)."""
import json
import math
import sys

from pxr import Gf, Usd, UsdGeom, UsdLux


def main():
    usda, js, lux = sys.argv[1], sys.argv[2], float(sys.argv[3])
    stage = Usd.Stage.Open(usda)
    assert stage, f"{usda}: OpenUSD cannot open it"
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    root = stage.GetDefaultPrim()
    assert root and root.IsA(UsdGeom.Xform), "defaultPrim is not an Xform"
    lights = [p for p in root.GetChildren() if p.IsA(UsdLux.DistantLight)]
    ref = json.load(open(js))["lights"]
    assert len(lights) == len(ref), f"{len(lights)} DistantLights, {len(ref)} in the JSON"
    worst = {"direction": 0.0, "rgb": 0.0}
    for prim, want in zip(lights, ref):
        light = UsdLux.DistantLight(prim)
        xf = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default())
        travel = xf.TransformDir(Gf.Vec3d(0, 0, -1)).GetNormalized()
        d = want["direction"]
        err = max(abs(travel[i] + d[i]) for i in range(3))
        worst["direction"] = max(worst["direction"], err)
        assert err < 1e-9, f"{prim.GetPath()}: travels along {travel}, JSON direction {d}"
        assert light.GetNormalizeAttr().Get() is True, f"{prim.GetPath()}: normalize is not on"
        ci = [c * light.GetIntensityAttr().Get() for c in light.GetColorAttr().Get()]
        for c in range(3):
            expected = want["rgb"][c] * lux
            rel = abs(ci[c] - expected) / max(abs(expected), 1e-30)
            worst["rgb"] = max(worst["rgb"], rel if expected else abs(ci[c]))
            assert rel < 1e-6 or abs(ci[c] - expected) < 1e-30, f"{prim.GetPath()}: color x intensity {ci}, JSON rgb {want['rgb']}"
        region = math.degrees(2 * math.acos(max(-1.0, 1 - want["solid_angle"] / (2 * math.pi))))
        angle = light.GetAngleAttr().Get()
        assert 0 < angle <= region * (1 + 1e-6), f"{prim.GetPath()}: angle {angle} outside (0, {region}]"
    print(f"OpenUSD read {len(lights)} DistantLights: direction within {worst['direction']:.1e}, "
          f"color x intensity within {worst['rgb']:.1e} relative, angles within their regions")


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print(f"check_usd: {e}", file=sys.stderr)
        sys.exit(1)
