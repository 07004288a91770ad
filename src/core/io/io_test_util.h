// What the loader tests (src/core/io/*_test.cpp) share besides file forging (exr_test_util.h):
// a temporary folder per test, the check that a failure is one clear InputError line, pixel
// comparison, and finding the fields of a file to corrupt.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "core/io/envmap_io.h"
#include "core/io/exr_test_util.h"

namespace envlight::exrtest {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TempDirTest : public ::testing::Test {
protected:
    void SetUp() override {
        static int counter = 0;
        dir_ = std::filesystem::temp_directory_path() /
               ("envlight-io-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        std::filesystem::remove_all(dir_, ec);
    }
    std::string path(const std::string& file) const { return (dir_ / file).string(); }
    std::filesystem::path dir_;
};

// Runs `load`, which must throw InputError with a one-line message that names `name` and
// contains `expected`; returns the message.
inline std::string expectInputError(const std::function<void()>& load, const std::string& name,
                                    const std::string& expected) {
    try {
        load();
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        EXPECT_NE(msg.find(name), std::string::npos) << "message does not name the file: " << msg;
        EXPECT_NE(msg.find(expected), std::string::npos) << "expected \"" << expected << "\" in: " << msg;
        return msg;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than InputError: " << e.what();
        return {};
    }
    ADD_FAILURE() << "loaded without error; expected \"" << expected << "\"";
    return {};
}
inline std::string expectFileError(const std::string& file, const std::string& expected, const LoadOptions& o = {}) {
    return expectInputError([&] { loadEnvMap(file, o); }, file, expected);
}
inline std::string expectMemoryError(const Bytes& b, const std::string& name, const std::string& expected,
                                     const LoadOptions& o = {}) {
    return expectInputError([&] { loadEnvMapFromMemory(b.data(), b.size(), name, o); }, name, expected);
}

// Every value within relTol * |expected| (0: exact); the first few differences are reported.
inline void expectPixelsNear(const EnvMap& got, const EnvMap& want, double relTol, const std::string& what) {
    ASSERT_EQ(got.width, want.width) << what;
    ASSERT_EQ(got.height, want.height) << what;
    ASSERT_EQ(got.rgb.size(), want.rgb.size()) << what;
    int bad = 0;
    for (size_t i = 0; i < got.rgb.size(); ++i) {
        const double tol = relTol * std::fabs(want.rgb[i]);
        if (!(std::fabs(double(got.rgb[i]) - want.rgb[i]) <= tol)) {
            if (++bad <= 3)
                ADD_FAILURE() << what << ": value " << i << " (pixel " << i / 3 % size_t(got.width) << ", "
                              << i / 3 / size_t(got.width) << ") is " << got.rgb[i] << ", expected " << want.rgb[i];
        }
    }
    EXPECT_EQ(bad, 0) << what;
}

// The chunk table of a single-part file written by OpenEXR: it directly follows the header,
// so its first entry points just past its own end.
inline size_t findChunkTable(const Bytes& b, size_t chunks) {
    for (size_t p = 8; p + 8 <= b.size(); ++p)
        if (u64At(b, p) == p + 8 * chunks) return p;
    ADD_FAILURE() << "chunk table not found";
    return 0;
}
// Where the value of the header attribute `name` starts.
inline size_t findAttributeValue(const Bytes& b, const std::string& name, const std::string& type) {
    std::string key = name;
    key += '\0';
    key += type;
    key += '\0';
    const auto it = std::search(b.begin(), b.end(), key.begin(), key.end());
    if (it == b.end()) {
        ADD_FAILURE() << "attribute " << name << " not found";
        return 0;
    }
    return size_t(it - b.begin()) + key.size() + 4;
}

inline const char* const kRealMaps[] = {"city.exr", "forest.exr", "interior.exr", "studio.exr"};
inline std::string realMap(const char* file) { return std::string(ENVLIGHT_TEST_DATA) + "/" + file; }

}  // namespace envlight::exrtest
