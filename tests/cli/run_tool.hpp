#pragma once
// Runs the built `foliate` binary as a user would: fork and exec, stdin from /dev/null, stdout and stderr
// captured to files, a wall-clock timeout that kills the child, and optionally a signal (SIGINT, SIGTERM) sent
// once its stderr shows a given text or a given time after the start, or a file size limit (RLIMIT_FSIZE) for
// provoking write errors.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace foliate::test {

struct ToolOptions {
  double timeout_s = 60.0;
  /// When not empty: `interrupt_signal` is sent once the child's stderr contains this text (polled every 10 ms).
  std::string interrupt_when_stderr_has;
  /// When >= 0: `interrupt_signal` is sent this many seconds after the start.
  double interrupt_after_s = -1.0;
  int interrupt_signal = SIGINT;
  /// When >= 0: RLIMIT_FSIZE of the child in bytes, with SIGXFSZ ignored (write() then fails with EFBIG).
  long long file_size_limit = -1;
};

/// Default options with a timeout of `seconds`.
inline ToolOptions within(double seconds) {
  ToolOptions o;
  o.timeout_s = seconds;
  return o;
}

struct ToolResult {
  std::vector<std::string> args;
  int exit_code = -1;   ///< WEXITSTATUS when the child exited, else -1
  int term_signal = 0;  ///< the signal that ended the child, else 0
  bool timed_out = false;
  bool interrupted = false;  ///< the interrupt signal was sent
  double interrupt_s = 0.0;  ///< when, in seconds after the start
  double seconds = 0.0;
  std::string out, err;
  /// For INFO(): the command line, how it ended, and its stderr.
  std::string describe() const {
    std::ostringstream s;
    s << "foliate";
    for (const std::string& a : args) s << " '" << a << "'";
    s << "\n  exit " << exit_code << ", signal " << term_signal << (timed_out ? ", TIMED OUT" : "") << ", "
      << seconds << " s\n  stderr: " << err.substr(0, 4000) << "\n  stdout: " << out.substr(0, 2000);
    return s.str();
  }
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs FOLIATE_TOOL with `args`; the captured streams go to `io_dir` (created) as NNN.out / NNN.err.
inline ToolResult run_tool(const std::vector<std::string>& args, const std::filesystem::path& io_dir,
                           const ToolOptions& options = {}) {
  namespace fs = std::filesystem;
  static int counter = 0;
  fs::create_directories(io_dir);
  const std::string stem = std::to_string(1000 + ++counter).substr(1);
  const fs::path out_path = io_dir / (stem + ".out"), err_path = io_dir / (stem + ".err");

  ToolResult r;
  r.args = args;
  std::vector<std::string> argv_s{FOLIATE_TOOL};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_s = out_path.string(), err_s = err_path.string();

  const auto begin = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    r.err = "fork failed";
    return r;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int in = open("/dev/null", O_RDONLY);
    const int o = open(out_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || o < 0 || e < 0) _exit(126);
    dup2(in, 0);
    dup2(o, 1);
    dup2(e, 2);
    close(in);
    close(o);
    close(e);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (options.file_size_limit >= 0) {
      signal(SIGXFSZ, SIG_IGN);  // kept across exec: write() fails with EFBIG instead of killing the tool
      rlimit lim{rlim_t(options.file_size_limit), rlim_t(options.file_size_limit)};
      if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(125);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }

  int status = 0;
  while (true) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (elapsed > options.timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    if (!r.interrupted && ((options.interrupt_after_s >= 0 && elapsed >= options.interrupt_after_s) ||
                           (!options.interrupt_when_stderr_has.empty() &&
                            slurp(err_path).find(options.interrupt_when_stderr_has) != std::string::npos))) {
      kill(pid, options.interrupt_signal);
      r.interrupted = true;
      r.interrupt_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  return r;
}

}  // namespace foliate::test
