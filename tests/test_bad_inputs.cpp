// The bad-input corpus (issue #16): every case of tests/bad_inputs/cases.tsv run through the CLI
// (check, run, --from, measurements, sweep, mesh info). A case passes when the command ends by
// itself (no signal) with the stated exit code and message, prints no HDF5 error stack or
// "terminate called", and prints under 64 KB (an error never echoes a huge input back).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name, expect, args;
  int exit_code = 0;
};

// gtest shows a case by its name, not its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

const std::string kCorpus = std::string(DIBBLE_SOURCE_DIR) + "/tests/bad_inputs";

std::vector<Case> load_cases() {
  std::vector<Case> out;
  std::ifstream in(kCorpus + "/cases.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, '\t');) f.push_back(cell);
    Case c;
    c.name = f.size() > 0 ? f[0] : "malformed";
    if (f.size() == 4) c.exit_code = std::atoi(f[1].c_str()), c.expect = f[2], c.args = f[3];
    else c.exit_code = -100;  // a malformed line fails its own case, visibly
    out.push_back(c);
  }
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

std::string cli() {
  const char* other = std::getenv("DIBBLE_TEST_CLI");
  return other ? other : DIBBLE_CLI;
}

// The checkpoint cases' inputs, made once per process: base.toml run to its end, the checkpoint
// cut to its first half and with one byte changed, and the run's results file.
struct RemovedAtExit {
  std::string dir;
  ~RemovedAtExit() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

const std::string& fixtures() {
  static RemovedAtExit made;
  static const std::string dir = [] {
    const std::string d = fresh_dir("dibble_bad_inputs_" + std::to_string(::getpid()));
    const std::string cmd = cli() + " run " + kCorpus + "/base.toml --out " + d + "/base > " + d + "/base.log 2>&1";
    if (std::system(cmd.c_str()) != 0) return d;  // the base_run case then fails with its log
    std::ifstream ck(d + "/base/checkpoint.h5", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(ck)), std::istreambuf_iterator<char>());
    std::ofstream(d + "/cut.h5", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
    bytes[bytes.size() * 2 / 3] ^= 0x5a;  // in the particle data, past HDF5's own headers
    std::ofstream(d + "/flip.h5", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return d;
  }();
  made.dir = dir;
  return dir;
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, EndsWithItsExitCodeAndMessage) {
  const Case& c = GetParam();
  ASSERT_NE(c.exit_code, -100) << "cases.tsv: the line of case '" << c.name << "' needs 4 TAB-separated fields";
  const bool needs_fixtures = c.args.find("{ckpt") != std::string::npos || c.args.find("{results}") != std::string::npos;
  const std::string fx = needs_fixtures ? fixtures() : std::string();
  const std::string out = fresh_dir("dibble_bad_input_" + c.name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);  // {out} is for the command to create
  std::string args = replace_all(c.args, "{d}", kCorpus);
  args = replace_all(args, "{out}", out);
  args = replace_all(args, "{ckpt_cut}", fx + "/cut.h5");
  args = replace_all(args, "{ckpt_flip}", fx + "/flip.h5");
  args = replace_all(args, "{ckpt}", fx + "/base/checkpoint.h5");
  args = replace_all(args, "{results}", fx + "/base/results.h5");
  const std::string log = out + ".log";
  const std::string cmd = cli() + " " + args + " > " + log + " 2>&1";
  const int status = std::system(("bash -c '" + replace_all(cmd, "'", "'\\''") + "'").c_str());
  const std::string text = read_text(log);
  const std::string shown = text.size() > 4000 ? text.substr(0, 2000) + "\n...\n" + text.substr(text.size() - 2000) : text;
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << cmd << "\n" << shown;
  const int code = WEXITSTATUS(status);
  // bash reports a child killed by signal N as 128 + N.
  EXPECT_LT(code, 128) << "killed by signal " << code - 128 << ": " << cmd << "\n" << shown;
  EXPECT_EQ(code, c.exit_code) << cmd << "\n" << shown;
  EXPECT_NE(text.find(c.expect), std::string::npos) << "expected the output to contain:\n  " << c.expect << "\n" << cmd << "\n" << shown;
  EXPECT_LT(text.size(), 64u * 1024) << "an error message should not echo the input: " << text.size() << " bytes";
  EXPECT_EQ(text.find("HDF5-DIAG"), std::string::npos) << shown;
  EXPECT_EQ(text.find("terminate called"), std::string::npos) << shown;
  fs::remove_all(out);
  fs::remove(log);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// The corpus is what it claims to be: at least the cases this file's header promises.
TEST(BadInputCorpus, CoversEveryCommandItNames) {
  const auto cases = load_cases();
  EXPECT_GE(cases.size(), 70u);
  for (const char* verb : {"check ", "run ", "--from ", "measurements ", "sweep ", "mesh info "}) {
    size_t n = 0;
    for (const auto& c : cases) n += c.args.find(verb) != std::string::npos;
    EXPECT_GE(n, 3u) << verb;
  }
}

}  // namespace
