// Test support (header-only, tests only): runs the `visualloc` tool in a
// child process with a time limit, so that a crash or a hang of the tool is
// a test failure with a reason, never the test process dying or stalling.
//
// No shell: argv is passed as is (paths with spaces need no quoting).
// stdout and stderr go to files beside `scratch_prefix` and are read back.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "visualloc/io/atomic_file.h"

namespace visualloc::testing {

struct ToolRun {
  int exit_code = -1;   // the exit status when the tool exited normally
  int signal = 0;       // the signal that ended it (a crash: SIGSEGV, SIGABRT, ...)
  bool timed_out = false;
  std::string out, err;

  bool exitedWith(int code) const { return !timed_out && signal == 0 && exit_code == code; }
  // "exit 1", "killed by signal 11 (Segmentation fault)", "still running after 60 s: killed".
  std::string describe() const {
    if (timed_out) return "still running after the time limit: killed (a hang)";
    if (signal != 0) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + "): a crash";
    return "exit " + std::to_string(exit_code);
  }
};

// Runs VISUALLOC_CLI with `args`; kills it after `timeout_s`.
inline ToolRun runTool(const std::vector<std::string>& args, const std::string& scratch_prefix,
                       double timeout_s = 60.0) {
  ToolRun r;
  const std::string out_path = scratch_prefix + ".stdout", err_path = scratch_prefix + ".stderr";
  std::vector<std::string> argv_s = {VISUALLOC_CLI};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid < 0) {
    r.err = "fork failed";
    return r;
  }
  if (pid == 0) {
    if (!std::freopen(out_path.c_str(), "w", stdout) || !std::freopen(err_path.c_str(), "w", stderr)) _exit(127);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!r.timed_out) {
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  }
  r.out = readWholeFile(out_path);
  r.err = readWholeFile(err_path);
  return r;
}

}  // namespace visualloc::testing
