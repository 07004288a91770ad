#include "convert.h"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace envlight::py {

namespace {

std::string typeName(nb::handle h) { return nb::type_name(h.type()).c_str(); }

std::string shapeText(const nb::ndarray<nb::ro>& a) {
    std::string s = "(";
    for (size_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtypeText(const nb::dlpack::dtype& d) {
    const char* kind = d.code == uint8_t(nb::dlpack::dtype_code::Float)  ? "float"
                       : d.code == uint8_t(nb::dlpack::dtype_code::Int)  ? "int"
                       : d.code == uint8_t(nb::dlpack::dtype_code::UInt) ? "uint"
                       : d.code == uint8_t(nb::dlpack::dtype_code::Bool) ? "bool"
                                                                          : "complex";
    return std::string(kind) + std::to_string(d.bits);
}

// Copies one pixel row range into interleaved float32; T is float or double.
template <typename T>
void copyPixels(const ImageView& v, float* out) {
    const T* base = static_cast<const T*>(v.array.data());
    const int64_t sr = v.stride[0], sc = v.stride[1], sk = v.stride[2];
    if constexpr (sizeof(T) == sizeof(float)) {
        if (sk == 1 && sc == 3 && sr == 3 * int64_t(v.width)) {  // C order: one block copy
            std::memcpy(out, base, size_t(v.width) * size_t(v.height) * 3 * sizeof(float));
            return;
        }
    }
    for (int y = 0; y < v.height; ++y) {
        const T* row = base + y * sr;
        for (int x = 0; x < v.width; ++x, out += 3) {
            const T* p = row + x * sc;
            out[0] = float(p[0]);
            out[1] = float(p[sk]);
            out[2] = float(p[2 * sk]);
        }
    }
}

// float64 values that become +-Inf in float32 (finite doubles beyond FLT_MAX).
int64_t countOverflow(const ImageView& v, int64_t& first) {
    const double* base = static_cast<const double*>(v.array.data());
    int64_t n = 0;
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = base[y * v.stride[0] + x * v.stride[1] + c * v.stride[2]];
                if (std::isfinite(d) && std::fabs(d) > double(FLT_MAX)) {
                    if (n++ == 0) first = (int64_t(y) * v.width + x) * 3 + c;
                }
            }
    return n;
}

std::string position(int64_t index, int width) {
    const int64_t px = index / 3;
    return "row " + std::to_string(px / width) + ", column " + std::to_string(px % width) + ", channel " +
           std::to_string(index % 3);
}

}  // namespace

ImageView viewImage(nb::handle image) {
    ImageView v;
    if (!nb::try_cast(image, v.array, false))
        throw nb::type_error(("image must be an (H, W, 3) float32 or float64 array, got " + typeName(image) +
                              " (convert with numpy.asarray(image, dtype=numpy.float32))")
                                 .c_str());
    const nb::ndarray<nb::ro>& a = v.array;
    if (a.device_type() != nb::device::cpu::value)
        throw nb::type_error("image must be in CPU memory (a NumPy array), not on an accelerator");
    const nb::dlpack::dtype dt = a.dtype();
    if (dt == nb::dtype<float>()) {
        v.f64 = false;
    } else if (dt == nb::dtype<double>()) {
        v.f64 = true;
    } else {
        throw nb::type_error(("image dtype must be float32 or float64, got " + dtypeText(dt) +
                              " (convert with image.astype(numpy.float32); 8-bit images are not radiance)")
                                 .c_str());
    }
    if (a.ndim() != 3 || a.shape(2) != 3)
        throw nb::value_error(("image must have shape (H, W, 3) (linear RGB radiance), got shape " + shapeText(a) +
                               (a.ndim() == 3 && a.shape(2) == 4 ? "; drop alpha with image[..., :3]" : ""))
                                  .c_str());
    if (a.shape(0) == 0 || a.shape(1) == 0)
        throw nb::value_error(("image is empty: shape " + shapeText(a)).c_str());
    const int64_t maxPixels = int64_t(1) << 28;  // the map loaders' limit (LoadOptions::maxPixels)
    if (a.shape(0) > maxPixels || a.shape(1) > maxPixels || int64_t(a.shape(0)) * int64_t(a.shape(1)) > maxPixels)
        throw nb::value_error(("image of shape " + shapeText(a) + " has more than 2^28 pixels, the map loaders' limit")
                                  .c_str());
    v.height = int(a.shape(0));
    v.width = int(a.shape(1));
    for (int i = 0; i < 3; ++i) v.stride[i] = a.stride(size_t(i));
    return v;
}

EnvMap toEnvMap(const ImageView& v, InvalidPolicy policy, RepairReport& repairs) {
    EnvMap map;
    map.width = v.width;
    map.height = v.height;
    map.rgb.resize(map.pixelCount() * 3);
    int64_t firstOverflow = -1;
    const int64_t overflow = v.f64 ? countOverflow(v, firstOverflow) : 0;
    if (v.f64)
        copyPixels<double>(v, map.rgb.data());
    else
        copyPixels<float>(v, map.rgb.data());

    int64_t nan = 0, negative = 0, infinite = 0, first = -1;
    const size_t n = map.rgb.size();
    for (size_t i = 0; i < n; ++i) {
        const float x = map.rgb[i];
        const bool bad = std::isnan(x) || x < 0 || std::isinf(x);
        if (!bad) continue;
        if (first < 0) first = int64_t(i);
        nan += std::isnan(x);
        negative += x < 0;
        infinite += x > 0;  // +Inf (bad and > 0)
    }
    if (first < 0) return map;
    if (policy == InvalidPolicy::Raise) {
        std::string what = std::to_string(nan) + " NaN, " + std::to_string(negative) + " negative and " +
                           std::to_string(infinite) + " +Inf values";
        if (overflow)
            what += " (" + std::to_string(overflow) + " of them float64 beyond float32's range, the first at " +
                    position(firstOverflow, v.width) + ")";
        throw std::invalid_argument("image has " + what + ", the first at " + position(first, v.width) +
                                    "; radiance must be finite and >= 0: pass invalid='repair' to set NaN and "
                                    "negative values to 0 and clamp +Inf to the channel's largest finite value");
    }
    repairs = repairPixels(map, /*clampInfinite=*/true, "image");
    return map;
}

std::string stringArg(nb::handle value, const char* name) {
    if (!nb::isinstance<nb::str>(value))
        throw nb::type_error((std::string(name) + " must be a str, got " + typeName(value)).c_str());
    return nb::cast<std::string>(value);
}

int64_t intArg(nb::handle value, const char* name, int64_t lo, int64_t hi) {
    // bool is an int in Python, but count=True is a mistake; floats are refused, not truncated.
    if (PyBool_Check(value.ptr()) || !PyIndex_Check(value.ptr()))
        throw nb::type_error((std::string(name) + " must be an int, got " + typeName(value)).c_str());
    nb::object index = nb::steal(PyNumber_Index(value.ptr()));
    if (!index.is_valid()) throw nb::python_error();
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    const std::string got = nb::str(index).c_str();
    const bool low = overflow < 0 || (!overflow && x < lo), high = overflow > 0 || (!overflow && x > hi);
    if (low || high) {
        const bool open = hi == INT32_MAX || hi == INT64_MAX;  // "no bound but the type's"
        const std::string want = open ? (low ? ">= " + std::to_string(lo) : "<= " + std::to_string(hi))
                                      : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        throw nb::value_error((std::string(name) + " must be " + want + " (got " + got + ")").c_str());
    }
    return x;
}

double floatArg(nb::handle value, const char* name) {
    if (PyBool_Check(value.ptr()) || !(PyFloat_Check(value.ptr()) || PyIndex_Check(value.ptr()) ||
                                       PyObject_HasAttrString(value.ptr(), "__float__")))
        throw nb::type_error((std::string(name) + " must be a number, got " + typeName(value)).c_str());
    const double x = PyFloat_AsDouble(value.ptr());
    if (x == -1.0 && PyErr_Occurred()) throw nb::python_error();
    return x;
}

std::string pathArg(nb::handle value, const char* name) {
    nb::object p = nb::steal(PyOS_FSPath(value.ptr()));
    if (!p.is_valid()) {
        PyErr_Clear();
        throw nb::type_error((std::string(name) + " must be a str or os.PathLike, got " + typeName(value)).c_str());
    }
    if (!nb::isinstance<nb::str>(p))
        throw nb::type_error((std::string(name) + " must be a str path, got bytes").c_str());
    const std::string s = nb::cast<std::string>(p);
    if (s.empty()) throw nb::value_error((std::string(name) + " is empty").c_str());
    if (s.find('\0') != std::string::npos) throw nb::value_error((std::string(name) + " contains a NUL byte").c_str());
    return s;
}

namespace {
template <typename T, typename Parse>
T choiceArg(nb::handle value, const char* name, const char* choices, Parse parse) {
    const std::string s = stringArg(value, name);
    const auto r = parse(s);
    if (!r) throw nb::value_error((std::string(name) + " must be " + choices + ", got '" + s + "'").c_str());
    return *r;
}
}  // namespace

Method methodArg(nb::handle value) {
    // parseMethod also takes "median-cut"; the package documents the CLI's two names.
    return choiceArg<Method>(value, "method", "'median' or 'variance'", parseMethod);
}
Split splitArg(nb::handle value) { return choiceArg<Split>(value, "split", "'greedy' or 'dfs'", parseSplit); }
Centroid centroidArg(nb::handle value) {
    return choiceArg<Centroid>(value, "centroid", "'sphere' or 'thetaphi'", parseCentroid);
}
Weighting weightingArg(nb::handle value) {
    return choiceArg<Weighting>(value, "weighting", "'exact' or 'report'", [](const std::string& s) {
        return s == "exact" ? std::optional(Weighting::Exact)
                            : s == "report" ? std::optional(Weighting::Report) : std::nullopt;
    });
}
InvalidPolicy invalidArg(nb::handle value) {
    return choiceArg<InvalidPolicy>(value, "invalid", "'raise' or 'repair'", [](const std::string& s) {
        return s == "raise" ? std::optional(InvalidPolicy::Raise)
                            : s == "repair" ? std::optional(InvalidPolicy::Repair) : std::nullopt;
    });
}
const char* weightingName(Weighting w) { return w == Weighting::Exact ? "exact" : "report"; }

void warn(const std::string& message) {
    nb::object cls = nb::module_::import_("envlight._envlight").attr("EnvlightWarning");
    if (PyErr_WarnEx(cls.ptr(), message.c_str(), 2) != 0) throw nb::python_error();
}

}  // namespace envlight::py
