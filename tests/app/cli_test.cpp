// the cathlab program as a user meets it: bad options and inputs give a clear message and a
// non-zero exit, by name, before any work is done; the main job is where the README says.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

struct Outcome {
  int code = -1;
  std::string out;  // stdout and stderr together
};

Outcome cathlab(const std::string& args) {
  Outcome r;
  const std::string cmd = std::string(CATHLAB_PROGRAM) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string temp_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("cathlab_cli_" + name);
  std::ofstream(path) << text;
  return path.string();
}

#define EXPECT_HAS(run, text) EXPECT_NE((run).out.find(text), std::string::npos) << (run).out

TEST(Cli, HelpNamesTheMainJobAndTheWireCheck) {
  const Outcome r = cathlab("help");
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r, "demo             the main job");
  EXPECT_HAS(r, "wire-check");
  EXPECT_EQ(r.out.find("not built yet"), std::string::npos) << r.out;
  const Outcome w = cathlab("wire-check --frames 2000");
  EXPECT_EQ(w.code, 0) << w.out;
  EXPECT_HAS(w, "wrong frames       0");
  EXPECT_EQ(cathlab("wire-check --frames 3.5").code, 2);
}

TEST(Cli, RunRefusesCountsThatAreNotWholeNumbers) {
  for (const char* opt : {"--frames 3.5", "--frames -1", "--size 0.5", "--every 1e-3"}) {
    const Outcome r = cathlab(std::string("run --headless ") + opt);
    EXPECT_EQ(r.code, 2) << opt << ": " << r.out;
    EXPECT_HAS(r, "must be a whole number");
  }
}

TEST(Cli, RunNamesAPortItCannotOpenAndStops) {
  const Outcome r = cathlab("run --headless --frames 5 --port /dev/cathlab-no-such-port");
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r, "/dev/cathlab-no-such-port");
  EXPECT_HAS(r, "is the box plugged in?");
}

TEST(Cli, ReplayRefusesTheOptionsItTakesFromTheLog) {
  const Outcome r = cathlab("run --replay /nonexistent.log --scene builtin:y_tube --friction 0.1");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r, "--scene, --friction cannot be combined with it");
}

TEST(Cli, RodRefusesWhatItCannotSolveByName) {
  const std::string sec = R"({"outer_diameter_mm": 1, "youngs_modulus_mpa": 100})";
  auto problem = [&](const std::string& section, const std::string& extra, const char* force_n = "0.01") {
    return R"({"reference": {"segments": [{"type": "straight", "length_mm": 10, "elements": 4, "section": )" +
           section + R"(}]}, "loads": {"point": [{"node": -1, "force_n": [0, )" + force_n + R"(, 0]}]})" + extra + "}";
  };
  const std::string ok = temp_file("ok.json", problem(sec, ""));
  EXPECT_EQ(cathlab("rod " + ok).code, 0);
  const Outcome many = cathlab("rod " + ok + " --elements 1000000");
  EXPECT_EQ(many.code, 2);
  EXPECT_HAS(many, "--elements must be an integer in 1..100000");
  const Outcome tiny = cathlab("rod " + temp_file("tiny.json", problem(R"({"outer_diameter_mm": 1e-300, "youngs_modulus_mpa": 100})", "")));
  EXPECT_EQ(tiny.code, 1);
  EXPECT_HAS(tiny, "stiffness out of range");
  const Outcome huge = cathlab("rod " + temp_file("huge.json", problem(R"({"outer_diameter_mm": 1, "youngs_modulus_mpa": 1e308})", "")));
  EXPECT_EQ(huge.code, 1);
  EXPECT_HAS(huge, "youngs_modulus_mpa: too large");
  // one iteration per load step cannot reach a large deflection (PL^2/EI = 20): exit 3 and the
  // reason on stderr
  const Outcome stuck = cathlab("rod " + temp_file("stuck.json", problem(sec, R"(, "solver": {"max_iterations": 1})", "1")));
  EXPECT_EQ(stuck.code, 3);
  EXPECT_HAS(stuck, "not converged after");
}

TEST(Cli, TheWireSoakLivesUnderSoak) {
  const Outcome r = cathlab("soak --wire --frames 20000");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_HAS(r, "wrong 0");
  EXPECT_HAS(r, "gaps exact");
  EXPECT_EQ(cathlab("rig soak").code, 2);
}

}  // namespace
