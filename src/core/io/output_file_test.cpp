// The output rules of core/io/output_file.h, each on the test's own temporary folder (device
// nodes are made there with mknod, never the machine's /dev/*).
#include "core/io/output_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/io/image_io.h"
#include "core/io/output_test_util.h"

namespace envlight {
namespace {

namespace fs = std::filesystem;

using outputtest::readFile;

class OutputFileTest : public outputtest::OutputTestDir {
protected:
    // A character device node in our folder; false where we may not make one (no CAP_MKNOD).
    bool makeCharDevice(const std::string& name, unsigned major, unsigned minor) const {
        return ::mknod(path(name).c_str(), S_IFCHR | 0666, makedev(major, minor)) == 0;
    }
};

void writeFile(const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// `f` must throw OutputError with one line that names `name` and contains `expected`.
void expectOutputError(const std::function<void()>& f, const std::string& name, const std::string& expected) {
    try {
        f();
        ADD_FAILURE() << "no OutputError (expected \"" << expected << "\")";
    } catch (const OutputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        EXPECT_NE(msg.find(name), std::string::npos) << "does not name " << name << ": " << msg;
        EXPECT_NE(msg.find(expected), std::string::npos) << "expected \"" << expected << "\" in: " << msg;
    }
}

TEST_F(OutputFileTest, aRegularFileIsReplacedWholeWithNoTemporaryLeft) {
    writeFile(path("out.json"), "old contents, longer than the new ones");
    writeOutputFile(path("out.json"), std::string("new"));
    EXPECT_EQ(readFile(path("out.json")), "new");
    EXPECT_EQ(files(), std::vector<std::string>{"out.json"});
}

TEST_F(OutputFileTest, replacingKeepsTheReplacedFilesMode) {
    writeFile(path("out.json"), "old");
    ASSERT_EQ(::chmod(path("out.json").c_str(), 0640), 0);
    writeOutputFile(path("out.json"), std::string("new"));
    struct stat st {};
    ASSERT_EQ(::stat(path("out.json").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0640u);
    // A new file gets the usual 0666 minus the umask.
    writeOutputFile(path("fresh.json"), std::string("x"));
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ASSERT_EQ(::stat(path("fresh.json").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0666u & ~mask);
}

TEST_F(OutputFileTest, aCharacterDeviceIsWrittenInPlaceNeverReplaced) {
    if (!makeCharDevice("null", 1, 3)) GTEST_SKIP() << "mknod not permitted here (needs CAP_MKNOD; CI runs as root)";
    writeOutputFile(path("null"), std::string("discarded"));
    writePng(path("null"), Rgb8Image(4, 2));
    expectOnlyCharDevice("null", 1, 3);
}

TEST_F(OutputFileTest, aFullDiskIsAnOutputErrorNamingThePath) {
    if (!makeCharDevice("full", 1, 7)) GTEST_SKIP() << "mknod not permitted here (needs CAP_MKNOD; CI runs as root)";
    expectOutputError([&] { writeOutputFile(path("full"), std::string("x")); }, path("full"), "No space left on device");
    expectOutputError([&] { writePng(path("full"), Rgb8Image(4, 2)); }, path("full"), "No space left on device");
    struct stat st {};
    ASSERT_EQ(::lstat(path("full").c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
    EXPECT_EQ(files(), std::vector<std::string>{"full"});
}

TEST_F(OutputFileTest, aFifoIsWrittenDirectly) {
    ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
    std::string got;
    std::thread reader([&] { got = readFile(path("fifo")); });
    writeOutputFile(path("fifo"), std::string("through the pipe"));
    reader.join();
    EXPECT_EQ(got, "through the pipe");
    struct stat st {};
    ASSERT_EQ(::lstat(path("fifo").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    // Through a symlink (as /dev/stdout is one): the FIFO gets the bytes, the link stays.
    fs::create_symlink("fifo", path("link"));
    std::thread reader2([&] { got = readFile(path("fifo")); });
    writeOutputFile(path("link"), std::string("via the link"));
    reader2.join();
    EXPECT_EQ(got, "via the link");
    EXPECT_TRUE(fs::is_symlink(path("link")));
    EXPECT_EQ(files(), (std::vector<std::string>{"fifo", "link"}));
}

TEST_F(OutputFileTest, aSymlinkIsFollowedToItsTargetAndKept) {
    fs::create_directory(path("sub"));
    writeFile(path("sub/real.json"), "old");
    fs::create_symlink("sub/real.json", path("link.json"));
    fs::create_symlink("link.json", path("chain.json"));  // a link to a link
    writeOutputFile(path("chain.json"), std::string("new"));
    EXPECT_TRUE(fs::is_symlink(path("link.json")));
    EXPECT_TRUE(fs::is_symlink(path("chain.json")));
    EXPECT_EQ(readFile(path("sub/real.json")), "new");
    EXPECT_EQ(files(), (std::vector<std::string>{"chain.json", "link.json", "sub"}));
    // A dangling link creates its target, beside the target (not beside the link).
    fs::create_symlink("sub/new.json", path("dangling.json"));
    writeOutputFile(path("dangling.json"), std::string("created"));
    EXPECT_TRUE(fs::is_symlink(path("dangling.json")));
    EXPECT_EQ(readFile(path("sub/new.json")), "created");
    std::vector<std::string> sub;
    for (const auto& e : fs::directory_iterator(path("sub"))) sub.push_back(e.path().filename().string());
    std::sort(sub.begin(), sub.end());
    EXPECT_EQ(sub, (std::vector<std::string>{"new.json", "real.json"}));
}

TEST_F(OutputFileTest, aSymlinkLoopIsAnOutputError) {
    fs::create_symlink("b", path("a"));
    fs::create_symlink("a", path("b"));
    expectOutputError([&] { writeOutputFile(path("a"), std::string("x")); }, path("a"), "symbolic links");
    EXPECT_EQ(files(), (std::vector<std::string>{"a", "b"}));
}

TEST_F(OutputFileTest, plantedFilesAtTheOldPredictableTemporaryNamesAreUntouched) {
    writeFile(path("victim"), "precious");
    const std::string pid = std::to_string(::getpid());
    std::vector<std::string> planted;
    for (int i = 0; i < 4; ++i) planted.push_back("out.png.tmp-" + pid + "-" + std::to_string(i));
    planted.push_back("out.png.tmp-000000");
    for (const std::string& p : planted) fs::create_symlink("victim", path(p));
    for (int i = 0; i < 3; ++i) writePng(path("out.png"), Rgb8Image(8, 8));
    EXPECT_EQ(readFile(path("victim")), "precious");
    for (const std::string& p : planted) {
        EXPECT_TRUE(fs::is_symlink(path(p))) << p;
        EXPECT_EQ(fs::read_symlink(path(p)), "victim") << p;
    }
    EXPECT_EQ(readFile(path("out.png")).substr(1, 3), "PNG");
}

TEST_F(OutputFileTest, temporariesAreShortUnpredictableAndGoneWithoutCommit) {
    std::set<std::string> names;
    {
        OutputFile a(path("out.exr"));
        OutputFile b(path("out.exr"));
        a.write(std::string("partial"));
        for (const std::string& f : files()) names.insert(f);
        EXPECT_EQ(names.size(), 2u);  // two temporaries, nothing at the target yet
        for (const std::string& n : names) {
            EXPECT_EQ(n.rfind(kOutputTempPrefix, 0), 0u) << n;
            EXPECT_LE(n.size(), 22u) << n;  // short: any legal target name stays writable
        }
    }  // destroyed without commit(): both removed
    EXPECT_TRUE(files().empty());
}

TEST_F(OutputFileTest, aLegal255ByteNameIsWritable) {
    const std::string longest(251, 'n');
    writePng(path(longest + ".png"), Rgb8Image(2, 2));
    EXPECT_EQ(files(), std::vector<std::string>{longest + ".png"});
    expectOutputError([&] { writeOutputFile(path(longest + "x.png"), std::string("x")); }, "nnnn", "File name too long");
}

TEST_F(OutputFileTest, aFolderAsOutputIsAnOutputErrorAndLeavesNothing) {
    fs::create_directory(path("d.png"));
    expectOutputError([&] { writePng(path("d.png"), Rgb8Image(2, 2)); }, path("d.png"), "is a folder");
    expectOutputError([&] { writeOutputFile(path("d.png") + "/", std::string("x")); }, path("d.png"), "folder");
    EXPECT_EQ(files(), std::vector<std::string>{"d.png"});
    EXPECT_TRUE(fs::is_empty(path("d.png")));
}

TEST_F(OutputFileTest, aMissingFolderIsAnOutputErrorNamingThePath) {
    expectOutputError([&] { writePng(path("missing/p.png"), Rgb8Image(2, 2)); }, path("missing/p.png"), "does not exist");
    writeFile(path("file"), "x");
    expectOutputError([&] { writePng(path("file/p.png"), Rgb8Image(2, 2)); }, path("file/p.png"), "Not a directory");
    EXPECT_EQ(files(), std::vector<std::string>{"file"});
}

TEST_F(OutputFileTest, controlCharactersInAPathAreEscapedInTheMessage) {
    expectOutputError([&] { writeOutputFile(path("missing\n\x1b[31m/x.json"), std::string("x")); }, "\\x0a\\x1b[31m",
                      "does not exist");
}

TEST_F(OutputFileTest, anOutputThatIsAnInputIsRefused) {
    writeFile(path("map.exr"), "input bytes");
    const std::vector<std::string> inputs{path("map.exr"), "builtin:sky", "-"};
    expectOutputError([&] { refuseToOverwriteInputs(path("map.exr"), inputs); }, path("map.exr"), "is the input");
    // The same file by another path, a symlink, a hard link: device and inode decide.
    fs::create_directory(path("sub"));
    expectOutputError([&] { refuseToOverwriteInputs(path("sub/../map.exr"), inputs); }, "map.exr", "is the input");
    fs::create_symlink("map.exr", path("link.exr"));
    expectOutputError([&] { refuseToOverwriteInputs(path("link.exr"), inputs); }, "link.exr", "is the input");
    fs::create_hard_link(path("map.exr"), path("hard.exr"));
    expectOutputError([&] { refuseToOverwriteInputs(path("hard.exr"), inputs); }, "hard.exr", "is the input");
    // An input named through a symlink, the output directly.
    expectOutputError([&] { refuseToOverwriteInputs(path("map.exr"), {path("link.exr")}); }, "map.exr", "is the input");
    EXPECT_NO_THROW(refuseToOverwriteInputs(path("other.exr"), inputs));
    EXPECT_NO_THROW(refuseToOverwriteInputs("-", inputs));
    EXPECT_EQ(readFile(path("map.exr")), "input bytes");
}

// The cleanup handler, in a child process: it creates a temporary, reports that it exists and
// waits for the signal. The signal must remove the temporary and end the child by that signal
// (the conventional status: a shell reports 128 + signal).
TEST_F(OutputFileTest, aSignalRemovesTheTemporaryAndEndsTheProcessByThatSignal) {
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
        int pipeFd[2];
        ASSERT_EQ(::pipe(pipeFd), 0);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::close(pipeFd[0]);
            try {
                OutputFile out(path("big.exr"));
                out.write(std::string(1 << 20, 'x'));
                const char ready = 'r';
                if (::write(pipeFd[1], &ready, 1) != 1) ::_exit(90);
                for (;;) ::pause();
            } catch (...) {
                ::_exit(91);
            }
        }
        ::close(pipeFd[1]);
        char c = 0;
        ASSERT_EQ(::read(pipeFd[0], &c, 1), 1);
        ::close(pipeFd[0]);
        const std::vector<std::string> during = files();
        ASSERT_EQ(during.size(), 1u);
        EXPECT_EQ(during[0].rfind(kOutputTempPrefix, 0), 0u);
        ASSERT_EQ(::kill(child, sig), 0);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        EXPECT_TRUE(WIFSIGNALED(status)) << "signal " << sig << ", status " << status;
        if (WIFSIGNALED(status)) {
            EXPECT_EQ(WTERMSIG(status), sig);
        }
        EXPECT_TRUE(files().empty()) << "signal " << sig << " left " << (files().empty() ? "" : files()[0]);
    }
}

}  // namespace
}  // namespace envlight
