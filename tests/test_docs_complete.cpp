// The docs name everything a user can type (issue 24): every long option of every command's
// --help appears in docs/*.md, and every key of every scenario table in docs/scenario.md. The
// lists come from the built command itself (its --help, and the reader's "allowed" lists of an
// unknown table and of an unknown key in each table), so a new option or key without its
// documentation fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"
#include "support/text.hpp"

namespace {

using sinsalign::testing::read_text;
using sinsalign::testing::run_cli;
using sinsalign::testing::source_file;
using sinsalign::testing::TempDir;

std::string all_docs() {
    std::string text = read_text(source_file("README.md"));
    for (const auto& e : std::filesystem::directory_iterator(source_file("docs")))
        if (e.path().extension() == ".md") text += read_text(e.path().string());
    return text;
}

/// The comma-separated names after `marker` up to the closing parenthesis.
std::vector<std::string> names_after(const std::string& text, const std::string& marker) {
    std::vector<std::string> out;
    const auto at = text.find(marker);
    if (at == std::string::npos) return out;
    const auto end = text.find(')', at);
    std::stringstream list(text.substr(at + marker.size(), end - at - marker.size()));
    std::string name;
    while (std::getline(list, name, ',')) {
        name.erase(0, name.find_first_not_of(' '));
        name.erase(name.find_last_not_of(' ') + 1);
        if (!name.empty()) out.push_back(name);
    }
    return out;
}

}  // namespace

TEST(DocsComplete, EveryOptionOfEveryCommandIsDocumented) {
    TempDir tmp;
    const std::string docs = all_docs();
    const std::regex option(R"((?:^|[\s,])(--[a-z][a-z0-9-]*))");
    int checked = 0;
    for (const char* command : {"align", "simulate", "filters", "montecarlo", "fly", "init",
                                "noise", "check", "compare", "sweep"}) {
        const auto r = run_cli(std::string(command) + " --help", tmp);
        ASSERT_EQ(r.status, 0) << command;
        std::istringstream help(r.out);
        std::string line;
        while (std::getline(help, line)) {
            if (line.rfind("  -", 0) != 0) continue;  // option lines of CLI11's help
            for (std::sregex_iterator m(line.begin(), line.end(), option), e; m != e; ++m) {
                const std::string name = (*m)[1];
                if (name == "--help" || name == "--quiet") continue;  // -h, -q in the docs
                ++checked;
                EXPECT_NE(docs.find(name), std::string::npos)
                    << "sinsalign " << command << " " << name << " is in no docs/*.md";
                break;  // the first long name of the line is the option
            }
        }
    }
    EXPECT_GT(checked, 60);
}

TEST(DocsComplete, EveryScenarioKeyIsInDocsScenario) {
    TempDir tmp;
    const std::string doc = read_text(source_file("docs/scenario.md"));
    std::ofstream(tmp / "t.toml") << "[no_such_table]\nx = 1\n";
    const auto r = run_cli("check '" + (tmp / "t.toml") + "'", tmp);
    const std::vector<std::string> tables = names_after(r.err, "allowed: ");
    ASSERT_GE(tables.size(), 10u) << r.err;
    int keys = 0;
    for (const std::string& t : tables) {
        EXPECT_NE(doc.find("[" + t + "]"), std::string::npos) << "[" << t << "]";
        std::ofstream(tmp / "k.toml") << "[" << t << "]\nno_such_key_x = 1\n";
        const auto k = run_cli("check '" + (tmp / "k.toml") + "'", tmp);
        for (const std::string& key : names_after(k.err, "allowed in [" + t + "]: ")) {
            ++keys;
            const bool named = doc.find("`" + key + "`") != std::string::npos ||
                               doc.find("`" + t + "." + key + "`") != std::string::npos;
            EXPECT_TRUE(named) << t << "." << key << " is not in docs/scenario.md";
        }
    }
    EXPECT_GT(keys, 60);
}
