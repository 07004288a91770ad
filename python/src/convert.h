// Python arguments into core types, with the package's error rules: a wrong Python type is a
// TypeError, a wrong value a ValueError, each one line that names the argument and what it got.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <cstdint>
#include <string>

#include "core/envmap.h"
#include "core/io/envmap_io.h"
#include "core/lights/cuts.h"
#include "core/lights/sat.h"

namespace envlight::py {

namespace nb = nanobind;

// An (H, W, 3) float32/float64 array of any strides, held (not copied) while it is converted.
struct ImageView {
    nb::ndarray<nb::ro> array;
    bool f64 = false;
    int width = 0, height = 0;
    int64_t stride[3] = {0, 0, 0};  // in elements: row, column, channel
};

// TypeError unless `image` is an array (NumPy or anything with the buffer protocol / DLPack) of
// dtype float32 or float64; ValueError unless its shape is (H, W, 3) with 1 <= H*W <= 2^28.
ImageView viewImage(nb::handle image);

enum class InvalidPolicy { Raise, Repair };

// The pixels as the core's EnvMap (interleaved float32). Safe without the GIL. NaN, negative,
// +Inf values and float64 values beyond float32's range: Raise throws std::invalid_argument
// with their counts and the first one's position; Repair fixes them as the map loaders do with
// --clamp-inf (NaN, negative -> 0, +Inf -> the channel's largest finite value) and reports.
EnvMap toEnvMap(const ImageView& view, InvalidPolicy policy, RepairReport& repairs);

// Argument helpers: TypeError for the wrong type, ValueError for a value outside the choices.
std::string stringArg(nb::handle value, const char* name);
int64_t intArg(nb::handle value, const char* name, int64_t lo, int64_t hi);
double floatArg(nb::handle value, const char* name);
std::string pathArg(nb::handle value, const char* name);  // str or os.PathLike

Method methodArg(nb::handle value);
Split splitArg(nb::handle value);
Centroid centroidArg(nb::handle value);
Weighting weightingArg(nb::handle value);
InvalidPolicy invalidArg(nb::handle value);
const char* weightingName(Weighting w);

// Raises the package's warning class (envlight.EnvlightWarning) from C++; throws
// nb::python_error if warnings are errors.
void warn(const std::string& message);

}  // namespace envlight::py
