#include "lightset_py.h"

#include <nanobind/make_iterator.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "convert.h"
#include "core/image/preview.h"
#include "core/lights/irradiance.h"
#include "core/lights/light_set.h"
#include "core/lights/sat.h"
#include "docs.h"
#include "output.h"

namespace envlight::py {

ExportInfo PyLightSet::info() const {
    ExportInfo i = tree->info;
    i.countRequested = countRequested;
    i.refit = refitted ? Refit::Irradiance : Refit::None;
    i.angularRadii = angularRadii;
    return i;
}

PyLightSet PyLightSet::atCount(int n) const {
    if (n < 1 || n > int(lights.size()))
        throw nb::value_error(("at_count(n) needs 1 <= n <= len(self) = " + std::to_string(lights.size()) + " (got " +
                               std::to_string(n) + ")")
                                  .c_str());
    if (tree->info.split != Split::Greedy)
        throw nb::value_error(
            "at_count needs a greedy set (split='greedy'): dfs sets are nested only level by level; "
            "make each power of two with lights(..., split='dfs', count=n)");
    PyLightSet s;
    s.tree = tree;
    s.countRequested = n;
    for (const Box& b : tree->partition.leavesAtCount(n)) {
        const auto it = tree->nodeOfBox.find(b);
        if (it == tree->nodeOfBox.end())
            throw std::logic_error("at_count: a leaf is not a node of the split tree");
        s.lights.push_back(tree->nodeLights[size_t(it->second)]);
    }
    if (tree->refit && n <= kMaxRefitLights) {
        s.lights = tree->refit->apply(s.lights);
        s.refitted = true;
    } else if (tree->refit) {
        warn(refitSkippedWarning(n));
    }
    return s;
}

PyLightSet makeLightSet(const EnvMap& map, const std::string& source, const LightSetOptions& o, Weighting weighting,
                        const ProbeInfo& probe, std::vector<std::string>& warnings) {
    CpuTableBuilder cpu;
    LightGenerator gen(map, weighting, cpu);
    LightSetOptions with = o;
    with.angularRadii = true;
    LightSet ls = gen.generate(with);
    warnings = ls.warnings;
    auto tree = std::make_shared<SplitTree>();
    // The CLI's record of the set; what differs per set (count, refit, radii) is PyLightSet's.
    tree->info = exportInfo(map, probe, weighting, o, ls);
    tree->info.source = source;
    tree->partition = std::move(ls.partition);
    std::vector<Box> boxes;
    boxes.reserve(tree->partition.nodes.size());
    for (const PartitionNode& n : tree->partition.nodes) boxes.push_back(n.box);
    tree->nodeLights = computeLights(gen.sat(), boxes, o.centroid);
    for (size_t i = 0; i < boxes.size(); ++i)
        if (!tree->nodeOfBox.emplace(boxes[i], int(i)).second)
            throw std::logic_error("split tree: two nodes share a box");
    // Kept whenever the refit was asked for, also where this set was too large for it, so that
    // at_count(n) refits as lights(count=n) does.
    if (o.refit == Refit::Irradiance) tree->refit = gen.refit();
    PyLightSet s;
    s.lights = std::move(ls.lights);
    s.angularRadii = std::move(ls.angularRadii);
    s.countRequested = o.count;
    s.refitted = ls.refitted;
    s.tree = std::move(tree);
    return s;
}

namespace {

template <typename T>
using View = nb::ndarray<nb::numpy, const T>;

// A read-only (N, k) view of field `first` .. first + k - 1 of every light: no copy, the set
// stays alive while the array does.
template <typename T>
View<T> fieldView(const PyLightSet& s, const T* first, size_t k) {
    static_assert(sizeof(Light) % sizeof(double) == 0 && sizeof(double) % sizeof(T) == 0);
    const int64_t stride = int64_t(sizeof(Light) / sizeof(T));
    nb::handle owner = nb::find(s);
    if (k == 1) return View<T>(first, {s.lights.size()}, owner, {stride});
    return View<T>(first, {s.lights.size(), k}, owner, {stride, 1});
}

void checkSameMap(const PyLightSet& s, const ImageView& v) {
    if (v.width != s.tree->info.width || v.height != s.tree->info.height)
        throw nb::value_error(("image is " + std::to_string(v.width) + "x" + std::to_string(v.height) +
                               " (W x H) but these lights come from a " + std::to_string(s.tree->info.width) + "x" +
                               std::to_string(s.tree->info.height) + " map")
                                  .c_str());
}

nb::tuple lightTuple(const double* p, int k) {
    if (k == 2) return nb::make_tuple(p[0], p[1]);
    if (k == 3) return nb::make_tuple(p[0], p[1], p[2]);
    return nb::make_tuple(p[0], p[1], p[2], p[3]);
}

std::string lightRepr(const Light& l) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "Light(direction=(%.6g, %.6g, %.6g), rgb=(%.6g, %.6g, %.6g), solid_angle=%.6g, "
                  "region=(%d, %d, %d, %d))",
                  l.direction.x, l.direction.y, l.direction.z, l.rgb[0], l.rgb[1], l.rgb[2], l.solidAngle, l.region.x0,
                  l.region.y0, l.region.x1, l.region.y1);
    return buf;
}

}  // namespace

nb::object irradianceReportObject(const IrradianceError& e);  // module.cpp

void bindLightSet(nb::module_& m) {
    nb::class_<Light>(m, "Light", doc::kLight)
        .def_prop_ro("direction", [](const Light& l) { return lightTuple(&l.direction.x, 3); },
                     nb::for_getter(nb::sig("def direction(self, /) -> tuple[float, float, float]")),
                     "Unit vector toward the light (x, y, z), envlight's frame (+Y up, map centre +Z).")
        .def_prop_ro("rgb", [](const Light& l) { return lightTuple(l.rgb, 3); },
                     nb::for_getter(nb::sig("def rgb(self, /) -> tuple[float, float, float]")),
                     "Sum of radiance x solid angle over the region: irradiance at normal incidence.")
        .def_prop_ro("luminance", [](const Light& l) { return l.luminance; }, "Y (Rec. 709) of rgb.")
        .def_prop_ro("solid_angle", [](const Light& l) { return l.solidAngle; }, "Steradians of the region.")
        .def_prop_ro("region", [](const Light& l) { return nb::make_tuple(l.region.x0, l.region.y0, l.region.x1, l.region.y1); },
                     nb::for_getter(nb::sig("def region(self, /) -> tuple[int, int, int, int]")),
                     "Half-open pixel box (x0, y0, x1, y1).")
        .def_prop_ro("theta_phi", [](const Light& l) { return nb::make_tuple(l.theta, l.phi); },
                     nb::for_getter(nb::sig("def theta_phi(self, /) -> tuple[float, float]")),
                     "(theta, phi) of direction in radians: theta from +Y, phi in [0, 2 pi).")
        .def_prop_ro("bounds", [](const Light& l) { return lightTuple(&l.thetaMin, 4); },
                     nb::for_getter(nb::sig("def bounds(self, /) -> tuple[float, float, float, float]")),
                     "(theta_min, theta_max, phi_min, phi_max): the region's edges in radians.")
        .def("__repr__", &lightRepr);

    nb::class_<PyLightSet>(m, "LightSet", doc::kLightSet)
        .def("__len__", [](const PyLightSet& s) { return s.lights.size(); })
        .def("__getitem__",
             [](const PyLightSet& s, int64_t i) -> const Light& {
                 const int64_t n = int64_t(s.lights.size());
                 if (i < 0) i += n;
                 if (i < 0 || i >= n) throw nb::index_error("light index out of range");
                 return s.lights[size_t(i)];
             },
             nb::rv_policy::reference_internal)
        .def("__iter__",
             [](const PyLightSet& s) {
                 return nb::make_iterator(nb::type<PyLightSet>(), "LightIterator", s.lights.begin(), s.lights.end());
             },
             nb::keep_alive<0, 1>())
        .def_prop_ro("directions", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].direction.x, 3); },
                     doc::kDirections)
        .def_prop_ro("rgb", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].rgb[0], 3); }, doc::kRgb)
        .def_prop_ro("luminance", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].luminance, 1); },
                     "(N,) float64: Y (Rec. 709) of each light's rgb.")
        .def_prop_ro("solid_angle", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].solidAngle, 1); },
                     "(N,) float64: steradians covered by each light's region (they add up to 4 pi).")
        .def_prop_ro("regions", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].region.x0, 4); },
                     "(N, 4) int32: half-open pixel boxes x0, y0, x1, y1 (x: column, y: row).")
        .def_prop_ro("theta_phi", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].theta, 2); },
                     "(N, 2) float64: (theta, phi) of each direction, radians; theta from +Y, phi in [0, 2 pi).")
        .def_prop_ro("bounds", [](const PyLightSet& s) { return fieldView(s, &s.lights[0].thetaMin, 4); },
                     "(N, 4) float64: theta_min, theta_max, phi_min, phi_max of each region's edges.")
        .def_prop_ro("method", [](const PyLightSet& s) { return std::string(methodName(s.tree->info.method)); })
        .def_prop_ro("split", [](const PyLightSet& s) { return std::string(splitName(s.tree->info.split)); })
        .def_prop_ro("centroid", [](const PyLightSet& s) { return std::string(centroidName(s.tree->info.centroid)); })
        .def_prop_ro("weighting", [](const PyLightSet& s) { return std::string(weightingName(s.tree->info.weighting)); })
        .def_prop_ro("refit", [](const PyLightSet& s) { return std::string(refitName(s.info().refit)); },
                     "'irradiance' (intensities re-solved for the map's irradiance) or 'none' (the papers').")
        .def_prop_ro("source", [](const PyLightSet& s) { return s.tree->info.source; })
        .def_prop_ro("shape", [](const PyLightSet& s) { return nb::make_tuple(s.tree->info.height, s.tree->info.width); },
                     nb::for_getter(nb::sig("def shape(self, /) -> tuple[int, int]")),
                     "(H, W) of the map the lights come from.")
        .def_prop_ro("count_requested", [](const PyLightSet& s) { return s.countRequested; })
        .def_prop_ro("max_count", [](const PyLightSet& s) { return s.tree->partition.produced(); },
                     "Largest n for at_count on the set lights() made (len of that set).")
        .def("at_count",
             [](const PyLightSet& s, nb::handle n) {
                 return s.atCount(int(intArg(n, "n", 1, INT32_MAX)));
             },
             nb::arg("n").none(), nb::sig("def at_count(self, n: int) -> LightSet"), doc::kAtCount)
        .def("irradiance_error",
             [](const PyLightSet& s, nb::handle image, nb::handle normals, nb::handle invalid) {
                 const ImageView v = viewImage(image);
                 checkSameMap(s, v);
                 IrradianceOptions io;
                 io.normals = int(intArg(normals, "normals", 16, 1 << 20));
                 io.weighting = s.tree->info.weighting;
                 const InvalidPolicy policy = invalidArg(invalid);
                 RepairReport rep;
                 IrradianceError e;
                 {
                     nb::gil_scoped_release unlocked;
                     const EnvMap map = toEnvMap(v, policy, rep);
                     e = IrradianceReference(map, io).evaluate(s.lights);
                 }
                 if (rep.any()) warn("image: " + rep.summary());
                 return irradianceReportObject(e);
             },
             nb::arg("image").none(), nb::arg("normals").none() = 4096, nb::arg("invalid").none() = "raise",
             nb::sig("def irradiance_error(self, image: numpy.typing.ArrayLike, normals: int = 4096, "
                     "invalid: str = 'raise') -> IrradianceReport"),
             doc::kSetIrradianceError)
        .def("preview",
             [](const PyLightSet& s, nb::handle image, nb::handle exposure, nb::handle maxWidth, nb::handle invalid) {
                 const ImageView v = viewImage(image);
                 checkSameMap(s, v);
                 PreviewOptions po;
                 if (!exposure.is_none()) {
                     po.exposure = floatArg(exposure, "exposure");
                     if (!(po.exposure > 0) || !std::isfinite(po.exposure))
                         throw nb::value_error("exposure must be a finite number > 0 (or None: automatic)");
                 }
                 po.maxWidth = int(intArg(maxWidth, "max_width", 0, INT32_MAX));
                 const InvalidPolicy policy = invalidArg(invalid);
                 RepairReport rep;
                 auto img = std::make_unique<Rgb8Image>();
                 {
                     nb::gil_scoped_release unlocked;
                     const EnvMap map = toEnvMap(v, policy, rep);
                     *img = renderPreview(map, s.lights, po);
                 }
                 nb::capsule owner(img.get(), [](void* p) noexcept { delete static_cast<Rgb8Image*>(p); });
                 Rgb8Image* const kept = img.release();  // the capsule owns it now
                 if (rep.any()) warn("image: " + rep.summary());
                 return nb::ndarray<nb::numpy, uint8_t>(kept->pixels.data(),
                                                        {size_t(kept->height), size_t(kept->width), 3}, owner);
             },
             nb::arg("image").none(), nb::arg("exposure").none() = nb::none(), nb::arg("max_width").none() = 0, nb::arg("invalid").none() = "raise",
             nb::sig("def preview(self, image: numpy.typing.ArrayLike, exposure: float | None = None, "
                     "max_width: int = 0, invalid: str = 'raise') -> numpy.typing.NDArray[numpy.uint8]"),
             doc::kPreview)
        .def("to_json", [](const PyLightSet& s) { return exportJson(s.info(), s.lights); }, doc::kToJson)
        .def("save",
             [](const PyLightSet& s, nb::handle path, nb::handle format, nb::handle luxPerUnit) {
                 const std::string p = pathArg(path, "path");
                 std::string f;
                 if (format.is_none()) {
                     const std::string ext = std::filesystem::path(p).extension().string();
                     for (const ExportFormat& e : kExportFormats)
                         if (ext == e.extension) f = e.name;
                     if (f.empty())
                         throw nb::value_error(("cannot tell the format from '" + p + "': give format= (" +
                                                exportFormatList() + ")")
                                                   .c_str());
                 } else {
                     f = stringArg(format, "format");
                     if (!findExportFormat(f))
                         throw nb::value_error(("format must be one of " + exportFormatList() + ", got '" + f + "'").c_str());
                 }
                 GltfOptions go;
                 go.luxPerUnit = floatArg(luxPerUnit, "lux_per_unit");
                 if (!(go.luxPerUnit > 0) || !std::isfinite(go.luxPerUnit))
                     throw nb::value_error("lux_per_unit must be a finite number > 0");
                 const std::string text = exportLights(f, s.info(), s.lights, go);
                 nb::gil_scoped_release unlocked;
                 writeTextFile(p, text);
             },
             nb::arg("path").none(), nb::arg("format").none() = nb::none(), nb::arg("lux_per_unit").none() = 1.0,
             nb::sig("def save(self, path: str | os.PathLike[str], format: str | None = None, "
                     "lux_per_unit: float = 1.0) -> None"),
             doc::kSave)
        .def("__repr__", [](const PyLightSet& s) {
            return "<envlight.LightSet: " + std::to_string(s.lights.size()) + " lights, " +
                   methodName(s.tree->info.method) + " " + splitName(s.tree->info.split) + ", from " +
                   std::to_string(s.tree->info.width) + "x" + std::to_string(s.tree->info.height) + " " +
                   s.tree->info.source + ">";
        });
}

}  // namespace envlight::py
