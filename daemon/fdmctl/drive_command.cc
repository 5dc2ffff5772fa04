// fdmctl drive MACHINE OPERATION: drives a machine directly through fdmd (drive_client.h): home,
// jog, heater targets, a test road, a program file or a range of its z steps, the emergency
// stop, and a console that reads the same operations as words from standard input.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "args.h"
#include "commands.h"
#include "drive_client.h"
#include "fdm/common/input_file.h"
#include "fdm/common/units.h"
#include "quantities.h"

namespace fdm::cli {
namespace {

using nlohmann::json;

constexpr const char* kCommand = "fdmctl drive";
// The longest console line; a longer one is refused whole.
constexpr size_t kMaxConsoleLine = 1024;
// A program file is uploaded whole: at most the API's request body limit.
constexpr uint64_t kMaxProgramBytes = uint64_t{64} << 20;

constexpr const char* kHelp =
    "Usage: fdmctl drive MACHINE OPERATION [ARGS] [OPTIONS]\n"
    "\n"
    "Drives a machine directly through fdmd, while no job is on it (stop excepted). Each\n"
    "operation waits until the machine has executed it and prints what was done; --no-wait\n"
    "returns once fdmd has queued it. Ctrl-C stops the waiting only: the commands stay queued\n"
    "on the machine, and 'fdmctl drive MACHINE stop' stops them.\n"
    "\n"
    "Operations:\n"
    "  home [x|y|z|xy|xyz...]       home the axes named (default: all three)\n"
    "  jog [--x L] [--y L] [--z L] [--speed S]\n"
    "                               move by these lengths from where the head is (home first);\n"
    "                               z moves the platform\n"
    "  temp liquefier|chamber DEGREES [--wait]\n"
    "                               set a heater's target in degrees Celsius; --wait holds the\n"
    "                               machine's queue until it is reached\n"
    "  extrude [--length L] [--width L] [--thickness L]\n"
    "                               lay a test road along +x at the profile's flow for its\n"
    "                               width and thickness (default 20mm, 0.5mm, 0.254mm)\n"
    "  program FILE.fdmprog [--steps N-M]\n"
    "                               upload a machine program and run it, or only its z steps\n"
    "                               N to M (1-based) after its homing and heating\n"
    "  stop                         the emergency stop, ahead of every queued command; a job\n"
    "                               being built becomes interrupted\n"
    "  console                      read operations from standard input, one a line, as words:\n"
    "                               home, jog x 10mm y -5mm speed 20mm/s, temp liquefier 270\n"
    "                               wait, extrude 20mm width 0.5mm, program FILE steps 3-5,\n"
    "                               stop, status, help, quit\n"
    "\n"
    "Lengths carry their unit (10mm, -0.5in), speeds too (20mm/s).\n"
    "Exit codes: 0 done; 64 wrong usage, or a value the machine refuses (a jog out of the\n"
    "envelope); 65 a damaged program file; 66 an unknown machine or a missing file; 1 the machine\n"
    "is busy with a job, not connected or faulted, or fdmd is not running; 130 Ctrl-C while\n"
    "waiting. The console exits with the code of the first line that failed.\n"
    "\n";

const std::vector<FlagSpec>& Flags() {
  static const std::vector<FlagSpec> kFlags = {
      SocketFlag(),
      {"no-wait", false, "return once fdmd has queued it, without waiting for the machine", ""},
      {"x", true, "jog: move the head in x by this length (10mm, -0.5in)", "LENGTH"},
      {"y", true, "jog: move the head in y by this length", "LENGTH"},
      {"z", true, "jog: move the platform in z by this length", "LENGTH"},
      {"speed", true, "jog: the travel speed (default 20mm/s)", "SPEED"},
      {"wait", false, "temp: hold the machine's queue until the heater reaches the target", ""},
      {"length", true, "extrude: the test road's length (default 20mm)", "LENGTH"},
      {"width", true, "extrude: its width (default 0.5mm)", "LENGTH"},
      {"thickness", true, "extrude: its thickness (default 0.254mm)", "LENGTH"},
      {"steps", true, "program: only z steps N to M, 1-based and inclusive (3-5, or 4)", "N-M"},
  };
  return kFlags;
}

// An operation's word, the flags it takes, and the flag a bare console word stands for.
struct OperationSpec {
  std::string_view word;
  std::vector<std::string> flags;
  std::string bare_flag;  // "extrude 20mm" is "extrude --length 20mm"
};

const std::vector<OperationSpec>& Operations() {
  static const std::vector<OperationSpec> kOperations = {
      {"home", {}, ""},           {"jog", {"x", "y", "z", "speed"}, ""},
      {"temp", {"wait"}, ""},     {"extrude", {"length", "width", "thickness"}, "length"},
      {"program", {"steps"}, ""}, {"stop", {}, ""},
  };
  return kOperations;
}

std::string OperationWords() {
  std::string words;
  for (const OperationSpec& op : Operations()) {
    words += fmt::format("{}{}", words.empty() ? "" : ", ", op.word);
  }
  return words;
}

Result<const OperationSpec*> FindOperation(std::string_view word) {
  if (word == "temperature") word = "temp";
  for (const OperationSpec& op : Operations()) {
    if (op.word == word) return &op;
  }
  return Status::InvalidArgument(
      fmt::format("unknown operation '{}' (operations: {}, console)", word, OperationWords()));
}

// One drive operation: the endpoint's body, and for `program` the file to upload first.
struct Action {
  json body;
  std::string program_file;
};

Result<double> LengthMm(const Args& a, const std::string& flag) {
  Result<Length> l = ParseLength(*a.Get(flag));
  if (!l) return l.error().WithContext("--" + flag);
  return l->mm();
}

// "3-5" or "4": the 1-based z steps of a program.
Result<std::pair<uint32_t, uint32_t>> ParseSteps(const std::string& text) {
  const auto number = [&](std::string_view s) -> std::optional<uint32_t> {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string_view::npos) {
      return std::nullopt;
    }
    const uint32_t n = static_cast<uint32_t>(std::stoul(std::string(s)));
    return n == 0 ? std::nullopt : std::optional<uint32_t>(n);
  };
  const size_t dash = text.find('-');
  const std::optional<uint32_t> from = number(std::string_view(text).substr(0, dash));
  const std::optional<uint32_t> to =
      dash == std::string::npos ? from : number(std::string_view(text).substr(dash + 1));
  if (!from || !to || *to < *from) {
    return Status::InvalidArgument(
        fmt::format("--steps: '{}' is not N or N-M, 1-based z steps with N <= M (3-5)", text));
  }
  return std::pair{*from, *to};
}

Status Arguments(const OperationSpec& op, const std::vector<std::string>& words, size_t least,
                 size_t most, std::string_view what) {
  if (words.size() < least || words.size() > most) {
    return Status::InvalidArgument(
        fmt::format("{} takes {}{}", op.word, what,
                    words.size() > most ? fmt::format(", not '{}'", words[most]) : ""));
  }
  return Status::Ok();
}

// The action of `op` with its arguments `words` and the flags in `a`.
Result<Action> ActionFor(const OperationSpec& op, const std::vector<std::string>& words,
                         const Args& a) {
  for (const FlagSpec& f : Flags()) {
    if (f.name == "socket" || f.name == "no-wait" || !a.Has(f.name)) continue;
    if (std::find(op.flags.begin(), op.flags.end(), f.name) == op.flags.end()) {
      return Status::InvalidArgument(fmt::format("--{} is not an option of {}", f.name, op.word));
    }
  }
  Action action;
  json& b = action.body;
  if (op.word == "home") {
    FDM_RETURN_IF_ERROR(Arguments(op, words, 0, 1, "at most the axes (x, y, z, xy, xyz)"));
    b = {{"op", "home"}};
    if (!words.empty()) b["axes"] = words[0];
  } else if (op.word == "jog") {
    FDM_RETURN_IF_ERROR(Arguments(op, words, 0, 0, "only --x, --y, --z and --speed"));
    b = {{"op", "jog"}};
    for (const char* axis : {"x", "y", "z"}) {
      if (!a.Has(axis)) continue;
      FDM_ASSIGN_OR_RETURN(b[fmt::format("d{}_mm", axis)], LengthMm(a, axis));
    }
    if (b.size() == 1) return Status::InvalidArgument("jog: give --x, --y or --z (10mm)");
    if (a.Has("speed")) {
      Result<double> speed = ParseSpeed(*a.Get("speed"));
      if (!speed) return speed.error().WithContext("--speed");
      b["speed_mm_s"] = *speed;
    }
  } else if (op.word == "temp") {
    FDM_RETURN_IF_ERROR(Arguments(op, words, 2, 2, "a heater (liquefier or chamber) and degrees"));
    Result<double> degrees = ParseTemperature(words[1]);
    if (!degrees) return degrees.error().WithContext("temp");
    b = {{"op", "temperature"},
         {"heater", words[0]},
         {"target_c", *degrees},
         {"wait", a.Has("wait")}};
  } else if (op.word == "extrude") {
    FDM_RETURN_IF_ERROR(Arguments(op, words, 0, 0, "only --length, --width and --thickness"));
    b = {{"op", "extrude"}};
    for (const char* flag : {"length", "width", "thickness"}) {
      if (!a.Has(flag)) continue;
      FDM_ASSIGN_OR_RETURN(b[fmt::format("{}_mm", flag)], LengthMm(a, flag));
    }
  } else if (op.word == "program") {
    FDM_RETURN_IF_ERROR(Arguments(op, words, 1, 1, "one program file"));
    action.program_file = words[0];
    b = {{"op", "program"}};
    if (a.Has("steps")) {
      FDM_ASSIGN_OR_RETURN(const auto steps, ParseSteps(*a.Get("steps")));
      b["from_step"] = steps.first;
      b["to_step"] = steps.second;
    }
  } else {
    FDM_RETURN_IF_ERROR(Arguments(op, words, 0, 0, "no arguments"));
    b = {{"op", "stop"}};
  }
  return action;
}

// Uploads the program of `action` (if any) and performs it.
Status Execute(DriveClient& client, Action action, bool wait) {
  if (!action.program_file.empty()) {
    FDM_ASSIGN_OR_RETURN(const InputFile file,
                         InputFile::Read(action.program_file, kMaxProgramBytes));
    FDM_ASSIGN_OR_RETURN(const UploadedProgram p,
                         client.UploadProgram(file.bytes(), action.program_file));
    fmt::print("{}: uploaded as program {}: {} commands, {} z steps, about {:.0f} s\n",
               action.program_file, p.hash, p.commands, p.z_steps, p.estimated_s);
    action.body["program"] = p.hash;
  }
  WaitOptions options;
  options.program = !action.program_file.empty();
  return Perform(client, action.body, wait, options, kCommand).status();
}

// Reads one line of at most kMaxConsoleLine bytes into `line`; false at the end of the input. A
// longer line is read to its end and `too_long` set.
bool ReadLine(std::FILE* in, std::string& line, bool& too_long) {
  line.clear();
  too_long = false;
  int c = 0;
  bool any = false;
  while ((c = std::getc(in)) != EOF) {
    any = true;
    if (c == '\n') break;
    if (line.size() < kMaxConsoleLine) {
      line.push_back(static_cast<char>(c));
    } else {
      too_long = true;
    }
  }
  return any;
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

Status PrintStatus(DriveClient& client) {
  FDM_ASSIGN_OR_RETURN(const MachineView m, client.Machine());
  fmt::print("{}: link {}, {}, executed up to machine index {}{}{}\n", client.machine(), m.link,
             m.activity, m.exec_next ? std::to_string(*m.exec_next) : "unknown",
             m.job ? fmt::format(", job {}", *m.job) : "",
             m.last_error.empty() ? "" : fmt::format("; last fault: {}", m.last_error));
  return Status::Ok();
}

// One console line's operation: its words as the command line's arguments, a word that names a
// flag of the operation taken as that flag ("jog x 10mm" is "jog --x 10mm").
Status ConsoleOperation(DriveClient& client, const std::vector<std::string>& words, bool wait) {
  FDM_ASSIGN_OR_RETURN(const OperationSpec* op, FindOperation(words[0]));
  std::vector<std::string> argv;
  for (size_t i = 1; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (std::find(op->flags.begin(), op->flags.end(), w) != op->flags.end()) {
      argv.push_back("--" + w);
    } else if (!op->bare_flag.empty() && i == 1 && ParseLength(w)) {
      argv.push_back("--" + op->bare_flag);
      argv.push_back(w);
    } else {
      argv.push_back(w);
    }
  }
  std::vector<FlagSpec> flags;
  for (const FlagSpec& f : Flags()) {
    if (std::find(op->flags.begin(), op->flags.end(), f.name) != op->flags.end()) {
      flags.push_back(f);
    }
  }
  FDM_ASSIGN_OR_RETURN(const Args a, Args::Parse(argv, flags, [](const std::string&) {
                         return std::optional<std::string>();
                       }));
  if (a.help()) return Status::InvalidArgument("type 'help' for the operations");
  FDM_ASSIGN_OR_RETURN(Action action, ActionFor(*op, a.positional(), a));
  return Execute(client, std::move(action), wait);
}

constexpr const char* kConsoleHelp =
    "operations, one a line (lengths with their unit):\n"
    "  home [x|y|z|xy|xyz]\n"
    "  jog [x L] [y L] [z L] [speed S]      e.g. jog x 10mm y -5mm speed 20mm/s\n"
    "  temp liquefier|chamber DEGREES [wait]\n"
    "  extrude [L] [width L] [thickness L]  e.g. extrude 20mm\n"
    "  program FILE [steps N-M]\n"
    "  stop                                 the emergency stop\n"
    "  status                               the machine's link, activity and last fault\n"
    "  help, quit\n";

// The console: every line of standard input, as above; the exit code of the first that failed.
int Console(DriveClient& client, bool wait) {
  const bool tty = ::isatty(0) == 1;
  int exit_code = kExitOk;
  std::string line;
  bool too_long = false;
  for (size_t number = 1;; ++number) {
    if (tty) {
      fmt::print("{}> ", client.machine());
      std::fflush(stdout);
    }
    if (!ReadLine(stdin, line, too_long)) break;
    Status s;
    const std::vector<std::string> words = Words(line);
    if (too_long) {
      s = Status::InvalidArgument(fmt::format("longer than {} bytes", kMaxConsoleLine));
    } else if (words.empty() || words[0].front() == '#') {
      continue;
    } else if (words[0] == "quit" || words[0] == "exit") {
      break;
    } else if (words[0] == "help") {
      fmt::print("{}", kConsoleHelp);
    } else if (words[0] == "status") {
      s = PrintStatus(client);
    } else {
      s = ConsoleOperation(client, words, wait);
    }
    std::fflush(stdout);
    if (!s.ok()) {
      fmt::print(stderr, "{}: line {}: {}\n", kCommand, number, s.message());
      if (exit_code == kExitOk) exit_code = ExitCodeFor(s);
    }
  }
  if (tty) fmt::print("\n");
  return exit_code;
}

}  // namespace

int RunDrive(const std::vector<std::string>& argv) {
  Args args;
  if (std::optional<int> exit = ParseOrExit(kCommand, argv, Flags(), kHelp, args)) return *exit;
  const std::vector<std::string>& pos = args.positional();
  if (pos.size() < 2) {
    fmt::print(stderr, "{}: give a MACHINE and an OPERATION ({}, console) (see {} --help)\n",
               kCommand, OperationWords(), kCommand);
    return kExitUsage;
  }
  DriveClient client(*args.Get("socket"), pos[0]);
  const bool wait = !args.Has("no-wait");
  if (pos[1] == "console") {
    if (pos.size() > 2) {
      fmt::print(stderr, "{}: console takes no arguments, not '{}'\n", kCommand, pos[2]);
      return kExitUsage;
    }
    return Console(client, wait);
  }
  Status s = [&]() -> Status {
    FDM_ASSIGN_OR_RETURN(const OperationSpec* op, FindOperation(pos[1]));
    FDM_ASSIGN_OR_RETURN(
        Action action, ActionFor(*op, std::vector<std::string>(pos.begin() + 2, pos.end()), args));
    return Execute(client, std::move(action), wait);
  }();
  if (s.ok()) return kExitOk;
  fmt::print(
      stderr, "{}: {}{}\n", kCommand, s.message(),
      s.code() == StatusCode::kInvalidArgument ? fmt::format(" (see {} --help)", kCommand) : "");
  return ExitCodeFor(s);
}

}  // namespace fdm::cli
