// What the output tests (core/io/output_file_test.cpp, app/output_cli_test.cpp) share: a private
// folder per test (mkdtemp: new, unpredictable), its listing, device checks, and reading a file back.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace envlight::outputtest {

class OutputTestDir : public ::testing::Test {
protected:
    void SetUp() override {
        std::string t = (std::filesystem::temp_directory_path() / "envlight-output-test-XXXXXX").string();
        ASSERT_NE(::mkdtemp(t.data()), nullptr);
        dir_ = t;
    }
    void TearDown() override {
        std::error_code ec;
        std::filesystem::remove_all(dir_, ec);
    }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    std::vector<std::string> files() const {
        std::vector<std::string> v;
        for (const auto& e : std::filesystem::directory_iterator(dir_)) v.push_back(e.path().filename().string());
        std::sort(v.begin(), v.end());
        return v;
    }
    // `name` is still the character device major:minor and the only entry of the folder:
    // nothing was renamed over it and no temporary was left beside it.
    void expectOnlyCharDevice(const std::string& name, unsigned major, unsigned minor) const {
        struct stat st {};
        ASSERT_EQ(::lstat(path(name).c_str(), &st), 0);
        EXPECT_TRUE(S_ISCHR(st.st_mode));
        EXPECT_EQ(st.st_rdev, makedev(major, minor));
        EXPECT_EQ(files(), std::vector<std::string>{name});
    }
    std::filesystem::path dir_;
};

inline std::string readFile(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace envlight::outputtest
