// envlight._envlight: the Vulkan-free core (src/core) for Python. envlight/__init__.py
// re-exports everything here; the stubs are envlight/__init__.pyi.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "convert.h"
#include "core/io/envmap_io.h"
#include "core/io/image_io.h"
#include "core/lights/export.h"
#include "core/lights/irradiance.h"
#include "core/lights/light_set.h"
#include "core/layout/probe_io.h"
#include "docs.h"
#include "lightset_py.h"

namespace nb = nanobind;
using namespace envlight;
using namespace envlight::py;
using namespace nb::literals;

namespace {

PyObject* gInputError = nullptr;

// The loaders' messages name the CLI's options; in Python they are keywords.
std::string pythonWording(std::string s) {
    const std::pair<const char*, const char*> words[] = {{"rerun with --clamp-inf", "pass clamp_inf=True"},
                                                          {"--projection ", "projection="},
                                                          {"--projection", "projection="},
                                                          {"--rotate", "rotate="},
                                                          {"--size ", "size="},
                                                          {"--max-pixels N raises", "the CLI's --max-pixels N raises"}};
    for (const auto& [flag, keyword] : words)
        for (size_t at = s.find(flag); at != std::string::npos; at = s.find(flag, at + std::strlen(keyword)))
            s.replace(at, std::strlen(flag), keyword);
    return s;
}

// projection= (None: detect from the file or the array's shape) and rotate=.
ProbeOptions probeArgs(nb::handle projection, nb::handle rotate) {
    ProbeOptions o;
    if (!projection.is_none()) {
        const std::string name = stringArg(projection, "projection");
        o.projection = parseProjection(name);
        if (!o.projection)
            throw nb::value_error(("projection must be None or one of " + projectionList() + ", got '" + name + "'").c_str());
    }
    o.rotateDegrees = floatArg(rotate, "rotate");
    if (!std::isfinite(o.rotateDegrees)) throw nb::value_error("rotate must be a finite number of degrees");
    return o;
}

// An array in the layout `o` names (or its shape says) as the lat-long map the cuts run on.
// Shapes that fit no layout are a ValueError (the array's, not a file's, problem).
LoadedProbe arrayProbe(EnvMap map, const ProbeOptions& o) {
    LoadedMap lm;
    lm.map = std::move(map);
    try {
        return probeFromMap(std::move(lm), "image", o);
    } catch (const InputError& e) {
        throw std::invalid_argument(pythonWording(e.what()));
    }
}

nb::object loadMap(nb::handle path, nb::handle projection, nb::handle rotate, nb::handle clampInf, nb::handle returnInfo) {
    const std::string p = pathArg(path, "path");
    if (!PyBool_Check(clampInf.ptr())) throw nb::type_error("clamp_inf must be a bool");
    if (!PyBool_Check(returnInfo.ptr())) throw nb::type_error("return_info must be a bool");
    ProbeOptions po = probeArgs(projection, rotate);
    po.load.clampInfinite = clampInf.ptr() == Py_True;
    auto lm = std::make_unique<LoadedProbe>();
    try {
        nb::gil_scoped_release unlocked;
        *lm = loadProbe(p, po);
    } catch (const InputError& e) {
        throw InputError(pythonWording(e.what()));
    }
    const RepairReport rep = lm->repairs;
    const std::string format = lm->format;
    const ProbeInfo probe = lm->probe;
    const size_t w = size_t(lm->map.width), h = size_t(lm->map.height);
    float* data = lm->map.rgb.data();
    // The array is the loader's buffer: the capsule owns the LoadedProbe.
    nb::capsule owner(lm.get(), [](void* q) noexcept { delete static_cast<LoadedProbe*>(q); });
    lm.release();
    nb::object array = nb::cast(nb::ndarray<nb::numpy, float>(data, {h, w, 3}, owner));
    if (rep.any()) warn(p + ": " + rep.summary());
    if (returnInfo.ptr() != Py_True) return array;
    nb::dict info;
    info["format"] = format;
    nb::dict layout;
    layout["projection"] = projectionName(probe.projection);
    layout["detected_by"] = probe.reason;
    layout["source_size"] = nb::make_tuple(probe.sourceWidth, probe.sourceHeight);
    layout["resampled"] = probe.resampled;
    layout["rotate"] = probe.rotateDegrees;
    nb::list files;
    for (const std::string& f : probe.files) files.append(f);
    layout["files"] = files;
    info["layout"] = layout;
    info["negative"] = rep.negative;
    info["nan"] = rep.nan;
    info["infinite"] = rep.infinite;
    info["summary"] = rep.summary();
    return nb::make_tuple(array, info);
}

PyLightSet lights(nb::handle image, nb::handle method, nb::handle count, nb::handle split, nb::handle centroid,
                  nb::handle refit, nb::handle weighting, nb::handle invalid, nb::handle source, nb::handle projection,
                  nb::handle rotate) {
    const ImageView v = viewImage(image);
    const ProbeOptions po = probeArgs(projection, rotate);
    LightSetOptions o;
    o.method = methodArg(method);
    o.count = intArg(count, "count", 1, INT64_MAX);
    o.split = splitArg(split);
    o.centroid = centroidArg(centroid);
    const Weighting w = weightingArg(weighting);
    const std::string refitText = stringArg(refit, "refit");
    const std::optional<Refit> r = parseRefit(refitText);
    if (!r) throw nb::value_error(("refit must be 'irradiance' or 'none', got '" + refitText + "'").c_str());
    o.refit = *r;
    const InvalidPolicy policy = invalidArg(invalid);
    const std::string src = source.is_none() ? "array" : stringArg(source, "source");
    if (const std::string why = lightSetProblem(o); !why.empty()) throw nb::value_error(why.c_str());
    RepairReport rep;
    PyLightSet set;
    std::vector<std::string> warnings;
    {
        nb::gil_scoped_release unlocked;
        const LoadedProbe probe = arrayProbe(toEnvMap(v, policy, rep), po);
        set = makeLightSet(probe.map, src, o, w, probe.probe, warnings);
    }
    if (rep.any()) warn("image: " + rep.summary());
    for (const std::string& line : warnings) warn(line);
    return set;
}

// convert(image, to, *, projection, rotate, size): the array (laid out as projection says, or
// its shape) in layout `to`; six faces as a (6, F, F, 3) array in px nx py ny pz nz order.
nb::object convertImage(nb::handle image, nb::handle to, nb::handle projection, nb::handle rotate, nb::handle size,
                        nb::handle invalid) {
    const ImageView v = viewImage(image);
    const ProbeOptions po = probeArgs(projection, rotate);
    const std::string toName = stringArg(to, "to");
    const std::optional<Projection> target = parseProjection(toName);
    if (!target) throw nb::value_error(("to must be one of " + projectionList() + ", got '" + toName + "'").c_str());
    const int side = int(intArg(size, "size", 0, 1 << 16));
    const InvalidPolicy policy = invalidArg(invalid);
    RepairReport rep;
    auto out = std::make_unique<EnvMap>();
    Layout layout;
    {
        nb::gil_scoped_release unlocked;
        const LoadedProbe probe = arrayProbe(toEnvMap(v, policy, rep), po);
        try {
            *out = convertLayout(probe.map, *target, side, po.load.maxPixels, &layout);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(pythonWording(e.what()));  // "--size" -> "size="
        }
    }
    if (rep.any()) warn("image: " + rep.summary());
    float* data = out->rgb.data();
    const size_t w = size_t(out->width), h = size_t(out->height);
    nb::capsule owner(out.get(), [](void* q) noexcept { delete static_cast<EnvMap*>(q); });
    out.release();
    if (*target == Projection::Faces)
        return nb::cast(nb::ndarray<nb::numpy, float>(data, {6, w, w, 3}, owner));
    return nb::cast(nb::ndarray<nb::numpy, float>(data, {h, w, 3}, owner));
}

nb::ndarray<nb::numpy, const double> rowsOf3(nb::handle x, const char* name) {
    nb::module_ np = nb::module_::import_("numpy");
    nb::object a;
    try {
        a = np.attr("asarray")(x, "dtype"_a = np.attr("float64"));
    } catch (const nb::python_error&) {
        throw nb::type_error((std::string(name) + " must be an (N, 3) array of numbers").c_str());
    }
    nb::ndarray<nb::numpy, const double> arr;
    if (!nb::try_cast(a, arr, false) || arr.ndim() != 2 || arr.shape(1) != 3 || arr.shape(0) == 0)
        throw nb::value_error((std::string(name) + " must have shape (N, 3) with N >= 1, got shape " +
                               std::string(nb::repr(a.attr("shape")).c_str()))
                                  .c_str());
    return arr;
}

// Lights given as arrays (another library's, say): normalised directions, finite rgb.
std::vector<Light> lightsFromArrays(nb::handle directions, nb::handle rgb) {
    const auto d = rowsOf3(directions, "directions");
    const auto c = rowsOf3(rgb, "rgb");
    if (d.shape(0) != c.shape(0))
        throw nb::value_error(("directions has " + std::to_string(d.shape(0)) + " rows but rgb has " +
                               std::to_string(c.shape(0)))
                                  .c_str());
    std::vector<Light> ls(d.shape(0));
    auto dv = d.view<const double, nb::ndim<2>>();
    auto cv = c.view<const double, nb::ndim<2>>();
    for (size_t i = 0; i < ls.size(); ++i) {
        const glm::dvec3 dir{dv(i, 0), dv(i, 1), dv(i, 2)};
        const double len = std::sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z);
        if (!(len > 0) || !std::isfinite(len))
            throw nb::value_error(("directions[" + std::to_string(i) + "] is zero or not finite").c_str());
        ls[i].direction = dir / len;
        for (int k = 0; k < 3; ++k) {
            ls[i].rgb[k] = cv(i, size_t(k));
            if (!std::isfinite(ls[i].rgb[k]))
                throw nb::value_error(("rgb[" + std::to_string(i) + "] is not finite").c_str());
        }
        ls[i].luminance = luminance(ls[i].rgb[0], ls[i].rgb[1], ls[i].rgb[2]);
    }
    return ls;
}

// envlight.IrradianceReference: the map's side of the metric, computed once (the expensive
// half: K normals x pixels), then error() per light set in O(K x lights).
struct PyReference {
    std::unique_ptr<IrradianceReference> ref;
    int width = 0, height = 0;
    Weighting weighting = Weighting::Exact;
};

PyReference makeReference(nb::handle image, nb::handle weighting, nb::handle normals, nb::handle invalid) {
    const ImageView v = viewImage(image);
    IrradianceOptions io;
    io.weighting = weightingArg(weighting);
    io.normals = int(intArg(normals, "normals", 16, 1 << 20));
    const InvalidPolicy policy = invalidArg(invalid);
    RepairReport rep;
    std::unique_ptr<IrradianceReference> ref;
    {
        nb::gil_scoped_release unlocked;
        const EnvMap map = toEnvMap(v, policy, rep);
        ref = std::make_unique<IrradianceReference>(map, io);
    }
    if (rep.any()) warn("image: " + rep.summary());
    return PyReference{std::move(ref), v.width, v.height, io.weighting};
}

void initReference(PyReference* self, nb::handle image, nb::handle weighting, nb::handle normals, nb::handle invalid) {
    new (self) PyReference(makeReference(image, weighting, normals, invalid));
}

IrradianceError referenceError(const PyReference& r, nb::handle lightsOrDirections, nb::handle rgb) {
    std::vector<Light> ls;
    PyLightSet* set = nullptr;
    if (nb::try_cast(lightsOrDirections, set, false) && set) {
        if (!rgb.is_none()) throw nb::type_error("error(light_set) takes no rgb");
        if (set->tree->info.width != r.width || set->tree->info.height != r.height)
            throw nb::value_error("the light set comes from a map of another size than this reference's");
        if (set->tree->info.weighting != r.weighting)
            throw nb::value_error("the light set's weighting differs from this reference's");
        ls = set->lights;
    } else {
        if (rgb.is_none()) throw nb::type_error("error() takes a LightSet, or directions and rgb arrays");
        ls = lightsFromArrays(lightsOrDirections, rgb);
    }
    nb::gil_scoped_release unlocked;
    return r.ref->evaluate(ls);
}

nb::object irradianceErrorOf(nb::handle image, nb::handle directions, nb::handle rgb, nb::handle weighting,
                             nb::handle normals, nb::handle invalid) {
    const std::vector<Light> ls = lightsFromArrays(directions, rgb);
    const PyReference r = makeReference(image, weighting, normals, invalid);
    IrradianceError e;
    {
        nb::gil_scoped_release unlocked;
        e = r.ref->evaluate(ls);
    }
    return nb::cast(e);
}

}  // namespace

namespace envlight::py {
nb::object irradianceReportObject(const IrradianceError& e) { return nb::cast(e); }
}  // namespace envlight::py

NB_MODULE(_envlight, m) {
    m.doc() = doc::kModule;

    nb::object bases = nb::make_tuple(nb::handle(PyExc_OSError), nb::handle(PyExc_ValueError));
    gInputError = PyErr_NewExceptionWithDoc(
        "envlight._envlight.InputError",
        "A map file that cannot or will not be read, or an output that cannot be written; the message is "
        "the CLI's one line. Both an OSError and a ValueError.",
        bases.ptr(), nullptr);
    m.attr("InputError") = nb::handle(gInputError);
    m.attr("EnvlightWarning") = nb::handle(
        PyErr_NewExceptionWithDoc("envlight._envlight.EnvlightWarning",
                                  "Repaired pixels, or fewer lights than requested (the CLI's stderr lines).",
                                  PyExc_UserWarning, nullptr));
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const InputError& e) {
            PyErr_SetString(gInputError, e.what());
        } catch (const OutputError& e) {
            PyErr_SetString(gInputError, e.what());
        }
    });

    nb::class_<IrradianceError>(m, "IrradianceReport", doc::kIrradianceReport)
        .def_ro("rel_rms", &IrradianceError::relRms, "RMS of Y_lights - Y_map over RMS of Y_map.")
        .def_ro("max_rel", &IrradianceError::maxRel, "max |Y_lights - Y_map| over max Y_map.")
        .def_ro("bias", &IrradianceError::bias, "mean(Y_lights - Y_map) / mean(Y_map): ~0 when energy is conserved.")
        .def_prop_ro("rel_rms_rgb",
                     [](const IrradianceError& e) { return nb::make_tuple(e.relRmsRgb[0], e.relRmsRgb[1], e.relRmsRgb[2]); },
                     nb::for_getter(nb::sig("def rel_rms_rgb(self, /) -> tuple[float, float, float]")),
                     "rel_rms of each of R, G, B.")
        .def_ro("normals", &IrradianceError::normals)
        .def_ro("block_size", &IrradianceError::blockSize, "> 1: the map was block-reduced (over 2^20 pixels).")
        .def_prop_ro("summary", &IrradianceError::summary, "The CLI's --report line.")
        .def("__str__", &IrradianceError::summary)
        .def("__repr__", [](const IrradianceError& e) { return "<envlight.IrradianceReport: " + e.summary() + ">"; });

    bindLightSet(m);

    // LightSet.save's formats: the core's one table (the CLI's --format), name -> extension.
    nb::dict formats;
    for (const ExportFormat& f : kExportFormats) formats[f.name] = f.extension;
    m.attr("FORMATS") = formats;
    // lights()'s defaults, which are the core pipeline's (core/lights/light_set.h), for code that
    // builds on lights() (envlight.dataset) without writing them again.
    const LightSetOptions defaults;
    nb::dict d;
    d["method"] = methodName(defaults.method);
    d["count"] = defaults.count;
    d["split"] = splitName(defaults.split);
    d["centroid"] = centroidName(defaults.centroid);
    d["refit"] = refitName(defaults.refit);
    m.attr("DEFAULTS") = d;

    nb::class_<PyReference>(m, "IrradianceReference", doc::kIrradianceReference)
        .def("__init__", &initReference, nb::arg("image").none(), nb::kw_only(), nb::arg("weighting").none() = "exact",
             nb::arg("normals").none() = 4096, nb::arg("invalid").none() = "raise",
             nb::sig("def __init__(self, image: numpy.typing.ArrayLike, *, weighting: str = 'exact', "
                     "normals: int = 4096, invalid: str = 'raise') -> None"))
        .def("error", &referenceError, nb::arg("lights").none(), nb::arg("rgb").none() = nb::none(),
             nb::sig("def error(self, lights: LightSet | numpy.typing.ArrayLike, "
                     "rgb: numpy.typing.ArrayLike | None = None) -> IrradianceReport"),
             "The metric of a LightSet, or of lights given as directions (N, 3) and rgb (N, 3).")
        .def_prop_ro("shape", [](const PyReference& r) { return nb::make_tuple(r.height, r.width); },
                     nb::for_getter(nb::sig("def shape(self, /) -> tuple[int, int]")))
        .def_prop_ro("normals", [](const PyReference& r) { return r.ref->normals().size(); })
        .def_prop_ro("block_size", [](const PyReference& r) { return r.ref->blockSize(); });

    m.def("load_map", &loadMap, nb::arg("path").none(), nb::kw_only(), nb::arg("projection").none() = nb::none(),
          nb::arg("rotate").none() = 0.0, nb::arg("clamp_inf").none() = false, nb::arg("return_info").none() = false,
          nb::sig("def load_map(path: str | os.PathLike[str], *, projection: str | None = None, rotate: float = 0.0, "
                  "clamp_inf: bool = False, return_info: bool = False) "
                  "-> numpy.typing.NDArray[numpy.float32] | tuple[numpy.typing.NDArray[numpy.float32], dict[str, object]]"),
          doc::kLoadMap);
    // The defaults are the core's (core/lights/light_set.h), as the CLI's.
    static const LightSetOptions kDefaults;
    static const std::string kLightsSig =
        std::string("def lights(image: numpy.typing.ArrayLike, method: str = '") + methodName(kDefaults.method) +
        "', count: int = " + std::to_string(kDefaults.count) + ", split: str = '" + splitName(kDefaults.split) +
        "', centroid: str = '" + centroidName(kDefaults.centroid) + "', *, refit: str = '" + refitName(kDefaults.refit) +
        "', weighting: str = 'exact', invalid: str = 'raise', source: str | None = None, "
        "projection: str | None = None, rotate: float = 0.0) -> LightSet";
    m.def("lights", &lights, nb::arg("image").none(), nb::arg("method").none() = methodName(kDefaults.method),
          nb::arg("count").none() = kDefaults.count, nb::arg("split").none() = splitName(kDefaults.split),
          nb::arg("centroid").none() = centroidName(kDefaults.centroid), nb::kw_only(),
          nb::arg("refit").none() = refitName(kDefaults.refit), nb::arg("weighting").none() = "exact",
          nb::arg("invalid").none() = "raise", nb::arg("source").none() = nb::none(),
          nb::arg("projection").none() = nb::none(), nb::arg("rotate").none() = 0.0, nb::sig(kLightsSig.c_str()),
          doc::kLights);
    m.def("convert", &convertImage, nb::arg("image").none(), nb::arg("to").none() = "latlong", nb::kw_only(),
          nb::arg("projection").none() = nb::none(), nb::arg("rotate").none() = 0.0, nb::arg("size").none() = 0,
          nb::arg("invalid").none() = "raise",
          nb::sig("def convert(image: numpy.typing.ArrayLike, to: str = 'latlong', *, projection: str | None = None, "
                  "rotate: float = 0.0, size: int = 0, invalid: str = 'raise') -> numpy.typing.NDArray[numpy.float32]"),
          doc::kConvert);
    m.def("irradiance_error", &irradianceErrorOf, nb::arg("image").none(), nb::arg("directions").none(), nb::arg("rgb").none(),
          nb::kw_only(), nb::arg("weighting").none() = "exact", nb::arg("normals").none() = 4096, nb::arg("invalid").none() = "raise",
          nb::sig("def irradiance_error(image: numpy.typing.ArrayLike, directions: numpy.typing.ArrayLike, "
                  "rgb: numpy.typing.ArrayLike, *, weighting: str = 'exact', normals: int = 4096, "
                  "invalid: str = 'raise') -> IrradianceReport"),
          doc::kIrradianceError);
}
