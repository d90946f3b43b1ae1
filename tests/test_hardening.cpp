// Issue 16: every reproducer of the campaign is a test. Each is refused with one prefixed line or
// gives a sane result; none crashes, leaves a file behind or touches a file outside the named
// outputs. In-process tests of the helpers first, then the command end to end (SINSALIGN_CLI).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/scenario_limits.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"
#include "support/text.hpp"

extern char** environ;

using namespace sinsalign;
using sinsalign::testing::Cli;
using sinsalign::testing::CliRun;
using sinsalign::testing::no_control_bytes;
using sinsalign::testing::one_line_error;
using sinsalign::testing::read_text;
using sinsalign::testing::replace;
using sinsalign::testing::short_seed;
using sinsalign::testing::source_file;
using sinsalign::testing::TempDir;
using sinsalign::testing::write_text;
namespace fs = std::filesystem;

namespace {

// --- helpers ------------------------------------------------------------------------------------

std::string source(const std::string& rel) { return source_file(rel); }

std::string seed_text() { return read_text(source("scenarios/seed.toml")); }

/// What parse_scenario() throws for `text` ("" when it accepts it).
std::string refusal(const std::string& text, const std::string& name = "t.toml") {
    try {
        io::parse_scenario(text, name);
    } catch (const io::InputError& e) {
        return e.what();
    }
    return "";
}

bool is_sanitized_build() {
#ifdef SINSALIGN_SANITIZE
    return true;
#else
    return false;
#endif
}

}  // namespace

// --- 7. printable messages
// ------------------------------------------------------------------------

TEST(Printable, EscapesControlCharactersAndKeepsUtf8) {
    EXPECT_EQ(io::printable(std::string("a\0b", 3)), "a\\x00b");
    EXPECT_EQ(io::printable("\x1b[31mred\n"), "\\x1b[31mred\\x0a");
    EXPECT_EQ(io::printable("\x7f"), "\\x7f");
    EXPECT_EQ(io::printable("φ = 45°, α′"), "φ = 45°, α′");
    EXPECT_EQ(io::printable("\xC2\x9B"), "\\xc2\\x9b");           // C1 CSI
    EXPECT_EQ(io::printable("\xE2\x80\xAE"), "\\xe2\\x80\\xae");  // right-to-left override
    EXPECT_EQ(io::printable("\xff\xC3"), "\\xff\\xc3");           // not UTF-8
    EXPECT_EQ(io::printable("\xED\xA0\x80"), "\\xed\\xa0\\x80");  // a surrogate
    EXPECT_EQ(io::printable("back\\slash"), "back\\slash");
}

TEST(Printable, ShortensTheMiddleToExactlyMax) {
    const std::string s = io::printable(std::string(1000, 'k') + "END", 21);
    // 10 head + ellipsis + 10 tail
    EXPECT_EQ(s, std::string(10, 'k') + "\xE2\x80\xA6" + std::string(7, 'k') + "END");
    const std::string esc = io::printable(std::string(50, '\x01'), 9);
    EXPECT_EQ(esc, "\\x01\\x01\\x01\\x01\xE2\x80\xA6\\x01\\x01\\x01\\x01");  // never half an escape
    const std::string utf = io::printable(std::string(30, 'a') + "ααααααααα", 11);
    EXPECT_EQ(utf, "aaaaa\xE2\x80\xA6ααααα");  // never half a character
    for (const std::string& t : {std::string(300, 'x'), std::string("a\x01\xff b")})
        EXPECT_EQ(io::printable(io::printable(t, 40), 40), io::printable(t, 40));
}

TEST(Printable, InputErrorIsAlwaysOneLineOfPrintableText) {
    const io::InputError e(std::string("f.toml:2: key 'a") + '\0' + "b' \x1b[2J\nsecond");
    const std::string w = e.what();
    EXPECT_NE(w.find("a\\x00b"), std::string::npos) << w;
    EXPECT_NE(w.find("second"), std::string::npos) << w;
    EXPECT_TRUE(no_control_bytes(w)) << w;
    const io::InputError big(std::string(5 << 20, 'z'));
    EXPECT_LE(std::string(big.what()).size(), io::kMaxProblemChars + 3);
}

// --- 1. the TOML parser's stack
// -------------------------------------------------------------------

TEST(ScenarioLimits, HundredThousandDottedPartsAreRefusedNotACrash) {
    std::string header = "[a";
    for (int i = 1; i < 100000; ++i) header += ".a";
    header += "]\n";
    const std::string why = refusal(header + seed_text());
    EXPECT_NE(why.find("t.toml:1: a dotted key of more than 16 parts"), std::string::npos) << why;
    std::string key = "a";
    for (int i = 1; i < 100000; ++i) key += ".a";
    EXPECT_NE(refusal(key + " = 1\n").find("dotted key"), std::string::npos);
    EXPECT_NE(refusal("[site]\n" + key + " = 1\n").find("t.toml:2:"), std::string::npos);
}

TEST(ScenarioLimits, DeepArraysAndInlineTablesAreRefused) {
    EXPECT_NE(refusal("x = " + std::string(100000, '[')).find("brackets or braces"),
              std::string::npos);
    std::string inl = "x = ";
    for (int i = 0; i < 50000; ++i) inl += "{a=";
    EXPECT_NE(refusal(inl).find("brackets or braces"), std::string::npos);
    // brackets inside strings and comments are not nesting
    const std::string quoted = "[site]\nlatitude_deg = 45.0 # [[[[[[[[[[[[[[[[[[[[[[[[[[[[[\n";
    EXPECT_EQ(refusal(quoted + "\"[[[[[[[[[[[[[[[[[[[[[[[[.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a\" = 1"
                               "\n")
                  .find("nesting"),
              std::string::npos);
    EXPECT_NO_THROW(
        io::check_toml_limits("s = \"\"\"a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a\"\"\"\n"
                              "t = '''[[[[[[[[[[[[[[[[[[[[[['''\nu = \"\\\"[[[[[[[[[[[[[[[[[[[\"",
                              "x"));
    // 16 parts pass, 17 do not
    std::string k16 = "a", k17;
    for (int i = 1; i < 16; ++i) k16 += ".a";
    k17 = k16 + ".a";
    EXPECT_NO_THROW(io::check_toml_limits(k16 + " = 1", "x"));
    EXPECT_THROW(io::check_toml_limits(k17 + " = 1", "x"), io::InputError);
}

TEST(ScenarioLimits, NonAsciiOutsideCommentsIsRefusedBeforeToml) {
    // toml++ 3.3 reaches __builtin_unreachable() on these (fuzz_scenario's first finding)
    for (const std::string& t :
         {std::string("[site]\n\xc3\xa9 = 1\n"), std::string("[site]\n\"\xd0\x9c\" = 1\n"),
          std::string("a = 1 \xc3\xa9\n"), std::string("a = \"\"\"x\\\n  \xc3\xa9\"\"\"\n"),
          std::string("a = \"\\\xc3\xa9\"\n"), std::string("a = tr\xc3\xa9\n")}) {
        const std::string why = refusal(t);
        EXPECT_NE(why.find("a non-ASCII character outside a # comment"), std::string::npos) << why;
    }
    EXPECT_NO_THROW(io::check_toml_limits("\xEF\xBB\xBF# φ = 45°, Результаты\na = 1 # α′\n", "x"));
    const std::string crash =
        read_text(source("fuzz/corpus/scenario/"
                         "crash-toml-unreachable-6d42113aafd1413670e00451f4c1efcc8b57a88e.toml"));
    ASSERT_FALSE(crash.empty());
    EXPECT_NE(refusal(crash).find("non-ASCII"), std::string::npos);
}

TEST(ScenarioLimits, ValuesInMessagesAreShownWithoutTomlFormatter) {
    // toml++'s formatter casts log10(|v|) to size_t: undefined for |v| < 1, inf, nan (a finding)
    const std::string why =
        refusal(replace(seed_text(), "latitude_deg = 45.0",
                        "latitude_deg = [1e-4, -0.5, inf, nan, 3, \"s\\\"\", true]"));
    EXPECT_NE(
        why.find(
            "site.latitude_deg = [1e-04, -0.5, inf, nan, 3, \"s\\\"\", true]: must be a number"),
        std::string::npos)
        << why;
    const std::string crash = read_text(source(
        "fuzz/corpus/scenario/crash-toml-formatter-fafe567c95af4996ddc526514bb0a9d2432c11f4.toml"));
    ASSERT_FALSE(crash.empty());
    EXPECT_NE(refusal(crash), "");
}

TEST(ScenarioLimits, AHeaderWithoutAKeyIsRefusedBeforeToml) {
    // toml++ 3.3 asserts (a release build assumes) that a header names a key (a fuzz finding)
    for (const char* t : {"[,]\n", "[[,]]\n", "[ = ]\n", "  [\t.a]\n", "[", "[\n"})
        EXPECT_NE(refusal(t).find("a table header '[' not followed by a key"), std::string::npos)
            << t;
    EXPECT_NO_THROW(
        io::check_toml_limits("[a]\n[[b]]\n[ \"c\" ]\n['d']\nx = [[1], [2]]\n  [e]\n", "x"));
    const std::string crash =
        read_text(source("fuzz/corpus/scenario/"
                         "crash-toml-header-assert-1ac38034c887aadfcfcf8c0484529b250e7af03f.toml"));
    ASSERT_FALSE(crash.empty());
    EXPECT_NE(refusal(crash), "");
}

TEST(ScenarioLimits, ControlCharactersAndDatesAreRefusedBeforeToml) {
    // toml++ 3.3 asserts (a release build assumes) that a time after a date's 'T' starts with a
    // digit (fuzz_scenario: "1979-05-27T\x107:32:00Z"); no scenario value is a date or a time.
    for (const std::string& t :
         {std::string("k = 1979-05-27Tx7:32:00Z\n"), std::string("k = 1979-05-27\n"),
          std::string("k = 07:32:00\n"), std::string("k = [1, 1979-05-27T07:32:00]\n"),
          std::string("k = {a = 2026-12-18 }\n")}) {
        EXPECT_NE(refusal(t).find("a date or time value outside quotes"), std::string::npos) << t;
    }
    for (const char* t : {"k = [1, [}\n", "k = {a = [1}\n", "k = [1, {a = 1]]\n", "[a}\n"})
        EXPECT_NE(refusal(t).find("brackets and braces must pair"), std::string::npos) << t;
    EXPECT_NO_THROW(io::check_toml_limits("k = [[1, 2], [3]]\nm = {a = [1, {b = 2}]}\n", "x"));
    for (const std::string& t : {std::string("k = 1\x10\n"), std::string("# \x01\nk = 1\n"),
                                 std::string("k = \"a\x7f\"\n"), std::string("k = 1\0\n", 7)}) {
        EXPECT_NE(refusal(t).find("a control character (0x"), std::string::npos) << t;
    }
    EXPECT_NE(refusal("a = 1\nb = 2\x10\n").find(":2: a control character (0x10)"),
              std::string::npos);
    // dates inside strings and comments, numbers with exponents and dashes in keys still pass
    EXPECT_NO_THROW(io::check_toml_limits(
        "data = \"log-2026-12-18T07:32.csv\" # 2026-12-18 07:32\nx = 1e-05\nrun_2026-12 = "
        "-1234\ny = [1.5e-3, -2]\r\n\tz = 3\n",
        "x"));
    const std::string crash =
        read_text(source("fuzz/corpus/scenario/"
                         "crash-toml-time-assert-acdfcf74fdc3fd861faaa2af5869da73f6fc5084.toml"));
    ASSERT_FALSE(crash.empty());
    EXPECT_NE(refusal(crash).find("a date or time value outside quotes"), std::string::npos);
}

TEST(ScenarioLimits, ASyntaxErrorAfterALoneBracketIsNamed) {
    // the syntax message's own table search read past a line "[" (a fuzz_scenario finding:
    // std::out_of_range escaped parse_scenario)
    for (const char* t : {"a = \"\"\"x\n\n[\nd = 'l\n", "[\n", "a = 1\n[[\nb = \"\n"})
        EXPECT_NE(refusal(t).find("t.toml:"), std::string::npos) << t;
    const std::string crash = read_text(
        source("fuzz/corpus/scenario/"
               "crash-syntax-message-bracket-ff29ca36867fddb6699609b2ccab9166e938efe1.toml"));
    ASSERT_FALSE(crash.empty());
    EXPECT_NE(refusal(crash).find("t.toml:"), std::string::npos);
}

TEST(ScenarioLimits, EveryShippedScenarioPasses) {
    for (const auto& e : fs::directory_iterator(source("scenarios")))
        EXPECT_NO_THROW(io::check_toml_limits(read_text(e.path().string()), e.path().string()))
            << e.path();
}

TEST(ScenarioLimits, HugeKeyIsRefusedQuicklyAndShownShort) {
    // 3 MiB: larger than any scenario file
    const std::string three = "[site]\n\"" + std::string(3 << 20, 'k') + "\" = 1\n";
    EXPECT_NE(refusal(three).find("larger than 1048576 bytes"), std::string::npos);
    // 900 KiB: read, but the key is shown shortened and no "did you mean" search runs over it
    const auto t0 = std::chrono::steady_clock::now();
    const std::string why = refusal(
        replace(seed_text(), "[site]\n", "[site]\n\"" + std::string(900 << 10, 'k') + "\" = 1\n"));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(why.find("unknown key 'site.kkkk"), std::string::npos) << why.substr(0, 300);
    EXPECT_LT(why.size(), 1000u);
    EXPECT_LT(s, 5.0);
}

TEST(ScenarioLimits, NulAndEscapeInAKeyAreShownEscaped) {
    const std::string why =
        refusal(replace(seed_text(), "[site]\n", "[site]\n\"a\\u0000b\\u001b[31m\" = 1\n"));
    EXPECT_NE(why.find("unknown key 'site.a\\x00b\\x1b[31m'"), std::string::npos) << why;
    EXPECT_NE(why.find("allowed in [site]"), std::string::npos) << why;  // not cut at the NUL
    EXPECT_TRUE(no_control_bytes(why)) << why;
}

TEST(ScenarioLimits, AverageFromZeroBlamesTheKeyTheUserWrote) {
    const std::string why =
        refusal(replace(seed_text(), "average_from_s = 450.0", "average_from_s = 0"));
    EXPECT_NE(why.find("timing.average_from_s = 0: must be > 0"), std::string::npos) << why;
    EXPECT_EQ(why.find("(default)"), std::string::npos) << why;
    EXPECT_EQ(why.find("observer.coarse_from_s"), std::string::npos) << why;
    // a written observer key is still the one blamed
    const std::string written =
        refusal(replace(replace(seed_text(), "average_from_s = 450.0", "average_from_s = 0"),
                        "[timing]", "[observer]\nstart_s = 10.0\n[timing]"));
    EXPECT_NE(written.find("observer.start_s = 10"), std::string::npos) << written;
}

TEST(ScenarioLimits, ScenarioFromADeviceIsReadNoFurtherThanTheLimit) {
    try {
        io::load_scenario("/dev/zero");
        FAIL();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/zero: larger than"), std::string::npos)
            << e.what();
    }
}

// --- 8. the log reader's limits
// -------------------------------------------------------------------

TEST(LogLimits, DevZeroIsRefusedAtTheLineLimit) {
    try {
        io::LogSpec spec;
        spec.t1_s = 0.001;
        io::LogTicks r("/dev/zero", spec);
        FAIL();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/zero:1: line longer than 64 KiB"),
                  std::string::npos)
            << e.what();
    }
}

TEST(LogLimits, EndlessCommentLinesAreRefused) {
    TempDir d;
    std::string text;
    for (int i = 0; i < 5000; ++i) text += "# key" + std::to_string(i) + " = 1\n";
    write_text(d / "log.csv", text);
    try {
        io::LogSpec spec;
        spec.t1_s = 0.001;
        io::LogTicks r(d / "log.csv", spec);
        FAIL();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(":1001: no header in the first 1000 lines"),
                  std::string::npos)
            << e.what();
    }
}

// --- 4, 5. the output transaction
// -----------------------------------------------------------------

TEST(OutputTransaction, AllOrNothingWhenAWriterFails) {
    TempDir d;
    io::OutputTransaction out;
    out.add(d / "a.json", [](std::ostream& os) { os << "{}\n"; });
    out.add(d / "b.csv", [](std::ostream& os) {
        os << std::string(100000, 'x');
        throw io::InputError("b.csv: the writer gave up");
    });
    EXPECT_THROW(out.commit(), io::InputError);
    EXPECT_TRUE(d.entries().empty());
}

TEST(OutputTransaction, ADirectoryTargetIsRefusedBeforeAnythingIsWritten) {
    TempDir d;
    fs::create_directory(d / "dir");
    io::OutputTransaction out;
    out.add(d / "a.json", [](std::ostream& os) { os << "{}\n"; });
    try {
        out.add(d / "dir", [](std::ostream& os) { os << "x"; });
        FAIL();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
    }
    EXPECT_EQ(d.entries(), std::vector<std::string>{"dir"});
    EXPECT_TRUE(TempDir::entries_of(d.path() / "dir").empty());
    const std::string a = d / "a.json";
    const std::string dir = d / "dir";
    EXPECT_THROW(io::check_output_paths({&a, &dir}, {}), io::InputError);
    EXPECT_THROW(io::check_output_paths({&a, &a}, {}), io::InputError);
}

TEST(OutputTransaction, CommitsEveryFileAndKeepsTheMode) {
    TempDir d;
    write_text(d / "old.txt", "old\n");
    ::chmod((d / "old.txt").c_str(), 0640);
    io::OutputTransaction out;
    out.add(d / "old.txt", [](std::ostream& os) { os << "new\n"; });
    out.add_directory(d / "sub/deeper");
    out.add(d / "sub/deeper/x.csv", [](std::ostream&) {});  // its directory is made first
    bool after = false;
    out.after_commit([&] { after = true; });
    out.commit();
    EXPECT_TRUE(after);
    EXPECT_EQ(read_text(d / "old.txt"), "new\n");
    struct stat st {};
    ASSERT_EQ(::stat((d / "old.txt").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0640u);
    EXPECT_EQ(d.entries(), (std::vector<std::string>{"old.txt", "sub"}));
    EXPECT_EQ(TempDir::entries_of(d.path() / "sub/deeper"), std::vector<std::string>{"x.csv"});
}

TEST(OutputTransaction, AFailedCommitRemovesTheDirectoriesItMade) {
    TempDir d;
    io::OutputTransaction out;
    out.add_directory(d / "plots/run1");
    out.add(d / "plots/run1/a.csv", [](std::ostream& os) { os << "a\n"; });
    out.add(d / "plots/run1/b.csv", [](std::ostream&) { throw io::InputError("no"); });
    EXPECT_THROW(out.commit(), io::InputError);
    EXPECT_TRUE(d.entries().empty());
}

TEST(OutputTransaction, ASymlinkIsWrittenThrough) {
    TempDir d;
    write_text(d / "real.json", "old\n");
    fs::create_symlink("real.json", d.path() / "link.json");
    fs::create_symlink(d / "made.json", d.path() / "dangling.json");
    io::write_file_atomically(d / "link.json", [](std::ostream& os) { os << "new\n"; });
    io::write_file_atomically(d / "dangling.json", [](std::ostream& os) { os << "made\n"; });
    EXPECT_TRUE(fs::is_symlink(d.path() / "link.json"));
    EXPECT_TRUE(fs::is_symlink(d.path() / "dangling.json"));
    EXPECT_EQ(read_text(d / "real.json"), "new\n");
    EXPECT_EQ(read_text(d / "made.json"), "made\n");
    EXPECT_EQ(d.entries(),
              (std::vector<std::string>{"dangling.json", "link.json", "made.json", "real.json"}));
}

TEST(OutputTransaction, DevicesAndFifosAreWrittenNeverReplaced) {
    io::write_file_atomically("/dev/null", [](std::ostream& os) { os << "nothing\n"; });
    struct stat st {};
    ASSERT_EQ(::stat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
    try {
        io::write_file_atomically("/dev/full", [](std::ostream& os) { os << "x\n"; });
        FAIL();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/full: write failed (No space left on device)"),
                  std::string::npos)
            << e.what();
    }
    TempDir d;
    ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0600), 0);
    std::string got;
    std::thread reader([&] { got = read_text(d / "fifo"); });
    io::write_file_atomically(d / "fifo", [](std::ostream& os) { os << "through the pipe\n"; });
    reader.join();
    EXPECT_EQ(got, "through the pipe\n");
    ASSERT_EQ(::lstat((d / "fifo").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_EQ(d.entries(), std::vector<std::string>{"fifo"});
}

TEST(OutputTransaction, APlantedTempNameIsNeverFollowed) {
    TempDir d;
    write_text(d / "target.txt", "precious\n");
    // the old writer's name: path.partial-PID, predictable; the new one is random and O_EXCL
    fs::create_symlink(d / "target.txt",
                       d.path() / ("victim.json.partial-" + std::to_string(::getpid())));
    std::string seen_temp;
    io::write_file_atomically(d / "victim.json", [&](std::ostream& os) {
        for (const auto& n : d.entries())
            if (n.rfind(".victim.json.", 0) == 0) seen_temp = n;
        os << "{}\n";
    });
    EXPECT_EQ(read_text(d / "target.txt"), "precious\n");
    EXPECT_EQ(read_text(d / "victim.json"), "{}\n");
    EXPECT_EQ(d.entries().size(), 3u);
    // .victim.json.<16 random hex digits>.tmp
    ASSERT_EQ(seen_temp.size(), std::string(".victim.json.").size() + 16 + 4) << seen_temp;
    std::string again;
    io::write_file_atomically(d / "victim.json", [&](std::ostream&) {
        for (const auto& n : d.entries())
            if (n.rfind(".victim.json.", 0) == 0) again = n;
    });
    EXPECT_NE(again, seen_temp);
}

TEST(OutputTransaction, ASignalWhileWritingRemovesEveryTemp) {
    for (int sig : {SIGTERM, SIGINT}) {
        TempDir d;
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            io::OutputTransaction out;
            out.add(d / "a.json", [](std::ostream& os) { os << "{}\n"; });
            out.add(d / "b.csv", [sig](std::ostream& os) {
                os << std::string(1 << 20, 'x');
                os.flush();
                ::raise(sig);
            });
            out.commit();
            ::_exit(0);
        }
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
        EXPECT_TRUE(d.entries().empty());
    }
}

// --- the command end to end
// -----------------------------------------------------------------------

TEST(HardeningCli, DeepHeaderIsOneLineNotASegfault) {
    TempDir d;
    std::string text = "[a";
    for (int i = 1; i < 100000; ++i) text += ".a";
    write_text(d / "deep.toml", text + "]\n");
    Cli cli(d);
    const CliRun r = cli.run({"align", d / "deep.toml", "--json", d / "out.json"});
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find("deep.toml:1: a dotted key"), std::string::npos) << r.err;
    EXPECT_EQ(d.entries(), std::vector<std::string>{"deep.toml"});
}

TEST(HardeningCli, AlignOutputsAreAllOrNothing) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    fs::create_directory(d / "dir");
    Cli cli(d);
    const CliRun r =
        cli.run({"align", d / "s.toml", "-q", "--json", d / "ok.json", "--csv", d / "dir"});
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
    EXPECT_EQ(d.entries(), (std::vector<std::string>{"dir", "s.toml"}));
    EXPECT_TRUE(TempDir::entries_of(d.path() / "dir").empty());
    // a failure while writing (the second output on a full device) takes the first one back
    const CliRun full =
        cli.run({"align", d / "s.toml", "-q", "--json", d / "ok.json", "--csv", "/dev/full"});
    EXPECT_TRUE(one_line_error(full));
    EXPECT_NE(full.err.find("No space left on device"), std::string::npos) << full.err;
    EXPECT_EQ(d.entries(), (std::vector<std::string>{"dir", "s.toml"}));
}

TEST(HardeningCli, MontecarloOutputsAreAllOrNothing) {
    TempDir d;
    write_text(d / "mc.toml", short_seed(read_text(source("scenarios/seed_montecarlo.toml"))));
    fs::create_directory(d / "dir");
    Cli cli(d);
    const CliRun r = cli.run({"montecarlo", d / "mc.toml", "--runs", "2", "--seed", "1", "-q",
                              "--json", d / "ok.json", "--csv", d / "dir"});
    EXPECT_TRUE(one_line_error(r));
    const CliRun full = cli.run({"montecarlo", d / "mc.toml", "--runs", "2", "--seed", "1", "-q",
                                 "--json", d / "ok.json", "--csv", "/dev/full"});
    EXPECT_TRUE(one_line_error(full));
    EXPECT_EQ(d.entries(), (std::vector<std::string>{"dir", "mc.toml"}));
}

TEST(HardeningCli, AFullDiskLeavesNoFile) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    // a file size limit as a stand-in for a full disk: writes fail with EFBIG
    const std::string cmd = "ulimit -f 64; trap '' XFSZ; exec '" + std::string(SINSALIGN_CLI) +
                            "' align '" + (d / "s.toml") + "' -q --json '" + (d / "ok.json") +
                            "' --csv '" + (d / "big.csv") + "' 2>'" + (d / "err") + "'";
    const int rc = std::system(("/bin/bash -c \"" + cmd + "\"").c_str());
    ASSERT_TRUE(WIFEXITED(rc));
    EXPECT_EQ(WEXITSTATUS(rc), 2);
    EXPECT_NE(read_text(d / "err").find("big.csv: write failed (File too large)"),
              std::string::npos)
        << read_text(d / "err");
    fs::remove(d / "err");
    EXPECT_EQ(d.entries(), std::vector<std::string>{"s.toml"});
}

TEST(HardeningCli, SigtermOnSimulateRawLeavesNoPartialFile) {
    for (int sig : {SIGTERM, SIGINT}) {
        TempDir d;
        // a long run (40 min of T1 ticks: ~100 MB of log), so that the signal comes mid-stream
        write_text(d / "s.toml", replace(seed_text(), "duration_s = 600.0", "duration_s = 2400.0"));
        fs::create_directory(d / "out");
        Cli cli(d);
        const pid_t pid = cli.start(
            {"simulate", d / "s.toml", "--raw", d / "out/raw.csv", "--csv", d / "out/rates.csv"});
        bool seen = false;
        for (int i = 0; i < 3000 && !seen; ++i) {  // until the temp file has some data
            for (const auto& e : fs::directory_iterator(d.path() / "out"))
                if (fs::file_size(e.path()) > (1 << 20)) seen = true;
            if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        EXPECT_TRUE(seen);
        ::kill(pid, sig);
        const CliRun r = cli.wait(pid);
        EXPECT_EQ(r.status, 128 + sig) << r.err;
        EXPECT_TRUE(TempDir::entries_of(d.path() / "out").empty());
    }
}

TEST(HardeningCli, DeviceSymlinkAndPlantedTargets) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    write_text(d / "real.json", "old\n");
    fs::create_symlink("real.json", d.path() / "link.json");
    Cli cli(d);
    CliRun r = cli.run({"align", d / "s.toml", "-q", "--json", "/dev/null"});
    EXPECT_EQ(r.status, 0) << r.err;
    struct stat st {};
    ASSERT_EQ(::stat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
    r = cli.run({"align", d / "s.toml", "-q", "--json", d / "link.json"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(d.path() / "link.json"));
    EXPECT_NE(read_text(d / "real.json").find("\"filter\""), std::string::npos);
    r = cli.run({"align", d / "s.toml", "-q", "--json", "-"});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("\"filter\""), std::string::npos);
    EXPECT_EQ(d.entries(), (std::vector<std::string>{"link.json", "real.json", "s.toml"}));
}

TEST(HardeningCli, PlotPathNeverReachesAShell) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    // a stand-in for the plotting tools that records its arguments
    fs::create_directory(d / "tools");
    write_text(
        d / "tools/plot_convergence.py",
        "import sys\nopen(sys.argv[3] + '/argv.txt', 'w').write('\\n'.join(sys.argv[1:]))\n");
    Cli cli(d);
    const std::string evil = d / "x'; touch PWNED; echo '";
    const CliRun r = cli.run({"align", d / "s.toml", "-q", "--static", "--plot", evil},
                             {"SINSALIGN_TOOLS=" + (d / "tools")});
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(fs::exists(d.path() / "PWNED"));
    EXPECT_FALSE(fs::exists("PWNED"));
    EXPECT_EQ(read_text(evil + "/argv.txt"), evil + "/history.csv\n" + evil + "/result.json\n" +
                                                 evil + "\n--format\npng\n--title\ns");
}

TEST(HardeningCli, ParseErrorsAreOneLine) {
    TempDir d;
    const std::string mc = source("scenarios/seed_montecarlo.toml");
    Cli cli(d);
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"montecarlo", mc, "--runs", "1e3", "--seed", "1"},
             {"montecarlo", mc, "--runs", "1", "--seed", "1", "--threads", "99999999999"},
             {"align"},
             {"frobnicate"},
             {"align", mc, "--no-such-option"}}) {
        const CliRun r = cli.run(args);
        EXPECT_TRUE(one_line_error(r)) << args[0];
    }
    const CliRun help = cli.run({"--help"});
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.out.find("Usage:"), std::string::npos);
    EXPECT_EQ(cli.run({"align", "--help"}).status, 0);
    const CliRun version = cli.run({"--version"});
    EXPECT_EQ(version.status, 0);
    EXPECT_EQ(version.out, std::string("sinsalign ") + SINSALIGN_VERSION_FOR_TESTS + "\n");
}

TEST(HardeningCli, HostileKeysGiveOneShortLine) {
    TempDir d;
    const std::string seed = seed_text();
    write_text(d / "nul.toml", replace(seed, "[site]\n", "[site]\n\"a\\u0000b\\u001b[2J\" = 1\n"));
    write_text(d / "big.toml",
               replace(seed, "[site]\n", "[site]\n\"" + std::string(900 << 10, 'k') + "\" = 1\n"));
    write_text(d / "huge.toml",
               replace(seed, "[site]\n", "[site]\n\"" + std::string(3 << 20, 'k') + "\" = 1\n"));
    write_text(d / "a0.toml", replace(seed, "average_from_s = 450.0", "average_from_s = 0"));
    Cli cli(d);
    CliRun r = cli.run({"align", d / "nul.toml", "-q"});
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find("a\\x00b\\x1b[2J"), std::string::npos) << r.err;
    for (const char* f : {"big.toml", "huge.toml"}) {
        r = cli.run({"align", d / f, "-q"});
        EXPECT_TRUE(one_line_error(r)) << f;
        EXPECT_LT(r.err.size(), 1000u) << f;
        EXPECT_LT(r.seconds, 10.0) << f;
    }
    r = cli.run({"align", d / "a0.toml", "-q"});
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find("timing.average_from_s = 0"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("(default)"), std::string::npos) << r.err;
}

TEST(HardeningCli, CannotCreateFileSaysWhy) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    write_text(d / "plain", "a file, not a directory\n");
    Cli cli(d);
    const CliRun r =
        cli.run({"align", d / "s.toml", "-q", "--static", "--json", d / "plain/x.json"});
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find("(Not a directory)"), std::string::npos) << r.err;
}

TEST(HardeningCli, DataFromDevZeroIsBounded) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    Cli cli(d);
    CliRun r = cli.run({"align", d / "s.toml", "-q", "--data", "/dev/zero"});
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find("line longer than 64 KiB"), std::string::npos) << r.err;
    if (!is_sanitized_build()) {  // a sanitizer's shadow memory does not fit in 1 GB of address
                                  // space
        const std::string cmd = "ulimit -v 1000000; exec '" + std::string(SINSALIGN_CLI) +
                                "' align '" + (d / "s.toml") + "' -q --data /dev/zero 2>/dev/null";
        const int rc = std::system(("/bin/bash -c \"" + cmd + "\"").c_str());
        EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << rc;
    }
    // an endless stream of comment lines on standard input
    const std::string cmd = "yes '# key = value' | '" + std::string(SINSALIGN_CLI) + "' align '" +
                            (d / "s.toml") + "' -q --data - 2>'" + (d / "err") + "'";
    const int rc = std::system(("/bin/bash -c \"" + cmd + "\"").c_str());
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << rc;
    EXPECT_NE(read_text(d / "err").find("no header in the first 1000 lines"), std::string::npos);
}
