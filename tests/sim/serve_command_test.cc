// The `fdm-sim serve` executable: its flags and their errors, and a whole run: a host streams a
// program through the --link symlink, SIGTERM ends the run, the report is written whole and the
// symlink and the control socket are gone.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "serve_test_host.h"

extern char** environ;

namespace fdm::sim {
namespace {

using namespace std::chrono_literals;
using testing::Host;
using testing::MakeProgram;
namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// fdm-sim serve as a child process, its output in files of a folder of its own.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    dir_ = fs::temp_directory_path() /
           fmt::format("serve_cmd_{}_{}", getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::vector<std::string> argv = {FDM_SIM_BIN, "serve"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, (dir_ / "out").c_str(), O_WRONLY | O_CREAT, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, (dir_ / "err").c_str(), O_WRONLY | O_CREAT, 0644);
    EXPECT_EQ(posix_spawn(&pid_, FDM_SIM_BIN, &fa, nullptr, cargv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid_ > 0 && exit_ < 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    fs::remove_all(dir_);
  }
  fs::path dir() const { return dir_; }
  std::string out() const { return Slurp(dir_ / "out"); }
  std::string err() const { return Slurp(dir_ / "err"); }

  // Waits for the process to end; its exit code, or -1 (killed, or still running after 10 s).
  int Wait() {
    for (int i = 0; i < 5000 && exit_ < 0; ++i) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      std::this_thread::sleep_for(2ms);
    }
    return exit_;
  }
  // Waits until the first line of output is there (the serve is up); false after 10 s.
  bool WaitForStart() {
    for (int i = 0; i < 5000; ++i) {
      if (out().find('\n') != std::string::npos) return true;
      std::this_thread::sleep_for(2ms);
    }
    return false;
  }
  void Signal(int sig) { kill(pid_, sig); }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
  int exit_ = -1;
};

TEST(ServeCommand, HelpTellsEveryFlag) {
  Child c({"--help"});
  ASSERT_EQ(c.Wait(), 0) << c.err();
  const std::string help = c.out();
  for (const char* flag : {"--link", "--control", "--report", "--config", "--set", "--machine-id",
                           "--baud", "--queue-commands", "--receive-buffer-bytes", "--link-timeout",
                           "--speed", "--underrun-after", "--bit-error-rate", "--drop-rate",
                           "--noise-direction", "--fault", "--seed"}) {
    EXPECT_NE(help.find(flag), std::string::npos) << flag << " is missing from --help";
  }
}

struct BadRun {
  std::vector<std::string> args;
  int exit;
  std::string message;  // a part of the error
};

TEST(ServeCommand, BadFlagsAndConfigValuesAreRefusedByName) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("serve_cmd_cfg_{}", getpid());
  fs::create_directories(dir);
  const std::string config = (dir / "sim.json").string();
  std::ofstream(config) << R"({"link": {"baud_bits_per_s": 12, "machine_id": "x"}})";
  const std::string unknown = (dir / "unknown.json").string();
  std::ofstream(unknown) << R"({"link": {"baud": 250000}})";
  const std::vector<BadRun> runs = {
      {{"--baud", "0"}, 64, "--baud: expected an integer from 300 to 4000000, found '0'"},
      {{"--speed", "fast"}, 64, "--speed"},
      {{"--speed", "0"}, 64, "--speed"},
      {{"--link-timeout", "3"}, 64, "--link-timeout: expected a duration with its unit"},
      {{"--bit-error-rate", "0.5"}, 64, "--bit-error-rate"},
      {{"--queue-commands", "20000"}, 64, "--queue-commands"},
      {{"--receive-buffer-bytes", "16"}, 64, "--receive-buffer-bytes"},
      {{"--noise-direction", "up"}, 64, "--noise-direction"},
      {{"--fault", "gremlins@1s"}, 64, "unknown fault 'gremlins'"},
      {{"--fault", "stall"}, 64, "KIND@WHEN"},
      {{"--fault", "stall@2parsecs"}, 64, "--fault"},
      {{"--machine-id", std::string(65, 'm')}, 64, "--machine-id"},
      {{"--frobnicate"}, 64, "frobnicate"},
      {{"--config", config}, 65, "link.baud_bits_per_s"},
      {{"--config", unknown}, 65, "link.baud: unknown key"},
      {{"--config", (dir / "missing.json").string()}, 66, "missing.json"},
  };
  for (const BadRun& r : runs) {
    Child c(r.args);
    EXPECT_EQ(c.Wait(), r.exit) << r.args[0] << ": " << c.err();
    EXPECT_NE(c.err().find(r.message), std::string::npos)
        << "for " << r.args[0] << " expected '" << r.message << "' in: " << c.err();
  }
  fs::remove_all(dir);
}

TEST(ServeCommand, ServesUntilSigtermThenWritesTheReportAndLeavesNothing) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("serve_cmd_run_{}", getpid());
  fs::create_directories(dir);
  const std::string link = (dir / "tty").string(), control = (dir / "ctl").string(),
                    report = (dir / "report.json").string();
  Child c({"--link", link, "--control", control, "--report", report, "--speed", "max",
           "--machine-id", "sim-1600", "--link-timeout", "400ms"});
  ASSERT_TRUE(c.WaitForStart()) << c.err();
  EXPECT_NE(c.out().find("sim-1600 on /dev/pts/"), std::string::npos) << c.out();
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(fs::exists(control));
  const std::vector<hwlink::Command> program = MakeProgram(3, 8);
  {
    Host host(link);
    ASSERT_TRUE(host.ok());
    host.Submit(program, 0, program.size());
    ASSERT_TRUE(host.WaitFor([&](Host& h) { return h.exec_next_locked() == program.size(); }));
  }
  EXPECT_FALSE(fs::exists(report)) << "written on exit, not before";
  c.Signal(SIGTERM);
  ASSERT_EQ(c.Wait(), 0) << c.err();
  EXPECT_NE(c.err().find("stopped by SIGTERM"), std::string::npos) << c.err();
  nlohmann::json r = nlohmann::json::parse(Slurp(report), nullptr, false);
  ASSERT_FALSE(r.is_discarded()) << Slurp(report);
  EXPECT_EQ(r["commands_executed"].get<uint64_t>(), program.size());
  EXPECT_EQ(r["last_executed_index"].get<int64_t>(), static_cast<int64_t>(program.size() - 1));
  EXPECT_TRUE(r["completed"].get<bool>());
  EXPECT_FALSE(fs::exists(fs::symlink_status(link))) << "the symlink is left behind";
  EXPECT_FALSE(fs::exists(fs::symlink_status(control))) << "the socket is left behind";
  fs::remove_all(dir);
}

TEST(ServeCommand, SigintWithoutReportFilePrintsTheReport) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("serve_cmd_int_{}", getpid());
  fs::create_directories(dir);
  const std::string link = (dir / "tty").string();
  fs::create_symlink("/nonexistent-stale-pty", link);  // from a run that was killed
  Child c({"--link", link});
  ASSERT_TRUE(c.WaitForStart()) << c.err();
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(fs::read_symlink(link), "/nonexistent-stale-pty");
  c.Signal(SIGINT);
  ASSERT_EQ(c.Wait(), 0) << c.err();
  const std::string out = c.out();
  const size_t json = out.find('{');
  ASSERT_NE(json, std::string::npos) << out;
  nlohmann::json r = nlohmann::json::parse(out.substr(json), nullptr, false);
  ASSERT_FALSE(r.is_discarded()) << out;
  EXPECT_EQ(r["commands_executed"].get<uint64_t>(), 0u);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
  fs::remove_all(dir);
}

TEST(ServeCommand, AFileInTheWayOfTheSymlinkIsLeftAlone) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("serve_cmd_way_{}", getpid());
  fs::create_directories(dir);
  const std::string link = (dir / "tty").string();
  std::ofstream(link) << "precious";
  Child c({"--link", link});
  EXPECT_EQ(c.Wait(), 64) << c.err();
  EXPECT_NE(c.err().find("not a symlink"), std::string::npos) << c.err();
  EXPECT_EQ(Slurp(link), "precious");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fdm::sim
