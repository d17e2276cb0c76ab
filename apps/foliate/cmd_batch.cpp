// foliate batch: foliate many inputs, each in its own `foliate run` process, and summarize them (docs/batch.md).
// A process per input, so a crash or a bad mesh ends only its own run; the runs write their folders atomically,
// so a folder with report.json is a finished run and a rerun skips it.
#include <fcntl.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/version.hpp"
#include "run_options.hpp"

namespace foliate::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct BatchArgs {
  std::vector<std::string> inputs;
  std::string out;
  int jobs = 0;  ///< 0: the default (docs/cli.md)
  bool quiet = false;
  RunArgs run;  ///< run's options, parsed here only to check them; the given ones are passed on as written
  std::vector<const CLI::Option*> run_flags;  ///< the options add_run_options registered
};

enum class Outcome { NotStarted, Running, Converged, NotConverged, Failed, Skipped, Interrupted };

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::NotStarted: return "not_started";
    case Outcome::Running: return "running";
    case Outcome::Converged: return "converged";
    case Outcome::NotConverged: return "not_converged";
    case Outcome::Failed: return "failed";
    case Outcome::Skipped: return "skipped";
    case Outcome::Interrupted: return "interrupted";
  }
  return "";
}

struct Item {
  std::string input, name;
  fs::path folder, log;
  Outcome outcome = Outcome::NotStarted;
  bool redo = false;  ///< the folder holds an interrupted run, which the new one replaces (--force)
  fs::file_time_type old_report_time{};  ///< of a redone folder's report.json, to tell the new one from it
  pid_t pid = -1;
  Clock::time_point begin;
  int exit_code = -1, signal = 0;  ///< -1: no exit status (skipped, not started)
  double wall_s = -1;
  std::string reason;
  ordered_json report;  ///< the run's report.json, null when there is none
};

// The batch's own handler: which signal came, so the same one goes to the runs. As in main's handler, a second
// one ends the batch at once; the runs then get SIGTERM from the kernel (PR_SET_PDEATHSIG) and stop too.
volatile std::sig_atomic_t g_signal = 0;
void on_batch_signal(int sig) {
  g_signal = sig;
  std::signal(sig, SIG_DFL);
}

/// The cores this process may use: its affinity mask (a Slurm allocation or taskset), not the machine's count.
int usable_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return int(std::max(1u, std::thread::hardware_concurrency()));
}

ordered_json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return ordered_json::parse(in);
  } catch (const ordered_json::exception&) {
    return nullptr;
  }
}

/// The error the run printed last: its last "foliate: " line that is not a warning, else its last line.
std::string error_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("foliate: ", 0) == 0 && line.rfind("foliate: warning:", 0) != 0) last_error = line.substr(9);
  }
  return last_error.empty() ? last : last_error;
}

/// The figures of report.json the summary shows, under the report's own names (docs/report.md).
ordered_json figures(const ordered_json& r) {
  if (r.is_null()) return nullptr;
  const ordered_json& m = r.value("metrics", ordered_json::object());
  const auto get = [](const ordered_json& j, const char* key) { return j.contains(key) ? j[key] : ordered_json(); };
  ordered_json f;
  f["converged"] = get(r, "converged");
  f["stop_reason"] = get(r, "stop_reason");
  f["steps"] = get(r, "steps");
  f["leaves"] = r.contains("leaves") ? ordered_json(r["leaves"].size()) : ordered_json();
  f["threads"] = get(r, "threads");
  f["total_s"] = r.contains("timing") ? get(r["timing"], "total_s") : ordered_json();
  f["peak_rss_mb"] = get(r, "peak_rss_mb");
  for (const char* key : {"final_sphericity", "initial_surface_error", "moment_drift", "volume_growth_error",
                          "nesting_violations"}) {
    f[key] = get(m, key);
  }
  return f;
}

std::string number(const ordered_json& j, const char* format = "%.3g") {
  if (!j.is_number()) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, j.get<double>());
  return buf;
}

class Batch {
 public:
  explicit Batch(BatchArgs& a) : a_(a) {}
  int run();

 private:
  void plan();
  void spawn(Item& item);
  void finish(Item& item, int status);
  void show(const std::string& event, bool keep);
  std::string counts() const;
  void write_summary(double wall_s) const;
  std::string exe_;
  BatchArgs& a_;
  std::vector<Item> items_;
  std::vector<std::string> passed_;  ///< run options given to the batch, passed on to every run
  int user_threads_ = 0;  ///< --threads as given, 0 when not
  int jobs_ = 1, threads_ = 1;
  bool tty_ = false, line_open_ = false, interrupted_ = false;
  int done_ = 0, failed_ = 0, skipped_ = 0, running_ = 0;
};

void Batch::plan() {
  check_run_args(a_.run, "batch");
  for (const CLI::Option* opt : a_.run_flags) {
    if (opt->count() == 0) continue;
    const std::string flag = "--" + opt->get_lnames().front();
    if (flag == "--threads") user_threads_ = std::stoi(opt->results().front());  // checked >= 1 by CLI11
    if (opt->get_expected_max() == 0) {  // a flag
      passed_.push_back(flag);
    } else {
      // "--flag=value": a value that starts with '-' (an injection point) is not taken for a flag.
      for (const std::string& value : opt->results()) passed_.push_back(flag + "=" + value);
    }
  }
  // Each input's folder is its file name without the extension; two inputs must not share one, and none may
  // take the name of the batch's own files.
  std::map<std::string, std::string> seen;
  for (const std::string& input : a_.inputs) {
    Item item;
    item.input = input;
    item.name = fs::path(input).stem().string();
    if (item.name.empty() || item.name == "." || item.name == "..") {
      throw UsageError("batch: '" + input + "' has no file name to name its output folder");
    }
    if (item.name == "logs" || item.name == "summary.json" || item.name == "summary.md") {
      throw UsageError("batch: " + input + " would write " + (fs::path(a_.out) / item.name).string() +
                       ", which the batch uses for its own files (logs/, summary.json, summary.md); rename it");
    }
    const auto [it, fresh] = seen.emplace(item.name, input);
    if (!fresh) {
      throw UsageError("batch: " + it->second + " and " + input + " would both write " +
                       (fs::path(a_.out) / item.name).string() +
                       " (each input's folder is its file name without the extension); rename one");
    }
    item.folder = fs::path(a_.out) / item.name;
    item.log = fs::path(a_.out) / "logs" / (item.name + ".log");
    items_.push_back(std::move(item));
  }

  std::error_code ec;
  if (fs::exists(a_.out, ec) && !fs::is_directory(a_.out, ec)) {
    throw OutputError(a_.out + " exists and is not a folder");
  }
  if (!fs::is_directory(a_.out, ec) && !fs::create_directory(a_.out, ec)) {
    throw OutputError("cannot create " + a_.out + ": " + ec.message());
  }
  if (!fs::is_directory(fs::path(a_.out) / "logs", ec) && !fs::create_directory(fs::path(a_.out) / "logs", ec)) {
    throw OutputError("cannot create " + (fs::path(a_.out) / "logs").string() + ": " + ec.message());
  }
  // A folder with report.json is a finished run (written atomically), except one whose run was interrupted,
  // during the flow or after it (report.json's `stopped`): that one is redone.
  int to_run = 0;
  for (Item& item : items_) {
    const fs::path report = item.folder / "report.json";
    if (fs::is_regular_file(report, ec)) {
      ordered_json r = read_json(report);
      const bool interrupted = !r.is_null() && (r.value("stop_reason", "") == "interrupted" ||
                                                (r.contains("stopped") && r["stopped"].is_object() &&
                                                 r["stopped"].value("reason", "") == "interrupted"));
      if (!r.is_null() && !interrupted) {
        item.outcome = Outcome::Skipped;
        item.reason = "finished earlier (" + r.value("stop_reason", std::string("?")) + ")";
        item.report = std::move(r);
        ++skipped_;
        continue;
      }
      if (!r.is_null()) {
        item.redo = true;
        item.old_report_time = fs::last_write_time(report, ec);
      }
    }
    ++to_run;
  }

  const int cores = usable_cores();
  // Inputs are independent, so one run per core keeps every core busy without the synchronization a run's own
  // threads pay (the FEM runs mostly one thread); with --threads T, as many runs as fit T threads each.
  jobs_ = a_.jobs > 0 ? a_.jobs : std::max(1, cores / std::max(1, user_threads_));
  // One TBB pool per process: each run gets its share of the cores, counted over the runs that can be at once.
  threads_ = user_threads_ > 0 ? user_threads_ : std::max(1, cores / std::max(1, std::min(jobs_, to_run)));
}

void Batch::spawn(Item& item) {
  std::vector<std::string> args = {exe_, "run", item.input, "--out", item.folder.string()};
  if (user_threads_ == 0) {
    args.push_back("--threads");
    args.push_back(std::to_string(threads_));
  }
  args.insert(args.end(), passed_.begin(), passed_.end());
  // A rerun redoes a stopped input from its start, so its runs store no flow state for --resume.
  args.push_back("--no-checkpoint");
  if (item.redo) args.push_back("--force");  // replaces the interrupted run only once the new one is complete
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);

  const int log = open(item.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw OutputError("cannot create " + item.log.string() + ": " + std::strerror(errno));
  const int null = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();
  item.begin = Clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    close(log);
    if (null >= 0) close(null);
    throw IoError(std::string("batch: fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Only async-signal-safe calls until exec. Its own process group: a Ctrl-C on the terminal reaches the batch
    // alone, which passes it on once (a second one would end the run at once, before it writes its leaves).
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(kSoftware);
    if (null >= 0) dup2(null, 0);
    dup2(log, 1);
    dup2(log, 2);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so that it holds before the first signal is passed on
  close(log);
  if (null >= 0) close(null);
  item.pid = pid;
  item.outcome = Outcome::Running;
  ++running_;
  show(item.name + " started", false);
}

void Batch::finish(Item& item, int status) {
  --running_;
  item.wall_s = std::chrono::duration<double>(Clock::now() - item.begin).count();
  if (WIFEXITED(status)) item.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) {
    item.signal = WTERMSIG(status);
    item.exit_code = 128 + item.signal;  // as a shell reports it
  }
  std::error_code ec;
  const fs::path report = item.folder / "report.json";
  if (fs::is_regular_file(report, ec) && (!item.redo || fs::last_write_time(report, ec) != item.old_report_time)) {
    item.report = read_json(report);
  }
  char wall[32];
  std::snprintf(wall, sizeof wall, "%.1f s", item.wall_s);
  const bool has_report = !item.report.is_null();
  if (item.exit_code == kOk && has_report) {
    const bool converged = item.report.value("converged", false);
    item.outcome = converged ? Outcome::Converged : Outcome::NotConverged;
    item.reason = item.report.value("stop_reason", "");
    ++done_;
    show(item.name + (converged ? " converged" : " not converged (" + item.reason + ")") + ", " + wall, false);
    return;
  }
  if (g_signal != 0 && (item.exit_code == kInterrupted || item.signal != 0)) {
    item.outcome = Outcome::Interrupted;
    item.reason = item.signal ? std::string("killed by ") + strsignal(item.signal) : "interrupted";
    show(item.name + " interrupted" + (has_report ? "; the leaves computed so far are written" : ""), true);
    return;
  }
  item.outcome = Outcome::Failed;
  ++failed_;
  if (item.signal != 0) {
    item.reason = std::string("killed by signal ") + std::to_string(item.signal) + " (" + strsignal(item.signal) + ")";
  } else {
    item.reason = error_line(item.log);
    if (item.reason.empty()) item.reason = item.exit_code == kOk ? "no report.json" : "no message";
  }
  show(item.name + " failed, exit " + std::to_string(item.exit_code) + ": " + item.reason, true);
}

std::string Batch::counts() const {
  int finished = done_ + failed_ + skipped_;
  for (const Item& item : items_) finished += item.outcome == Outcome::Interrupted;
  std::ostringstream s;
  s << "[" << finished << "/" << items_.size() << "] done " << done_ << " failed " << failed_;
  if (skipped_ > 0) s << " skipped " << skipped_;
  s << " running " << running_;
  return s.str();
}

void Batch::show(const std::string& event, bool keep) {
  if (a_.quiet) return;
  const std::string line = counts() + ": " + event;
  if (tty_) {
    // One line, redrawn in place (cut to the terminal's width, or it would wrap and not be redrawn); a failure
    // stays on screen above it, whole.
    winsize w{};
    const bool cut = !keep && ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 1;
    std::cerr << "\r" << (cut ? line.substr(0, w.ws_col - 1) : line) << "\033[K";
    line_open_ = !keep;
    if (keep) std::cerr << "\n";
  } else {
    std::cerr << line << "\n";
  }
  std::cerr << std::flush;
}

int Batch::run() {
  const auto begin = Clock::now();
  std::error_code ec;
  exe_ = fs::read_symlink("/proc/self/exe", ec).string();
  if (exe_.empty()) exe_ = "foliate";  // argv[0] only: the runs exec /proc/self/exe
  std::signal(SIGINT, on_batch_signal);
  std::signal(SIGTERM, on_batch_signal);
  plan();
  tty_ = isatty(STDERR_FILENO);

  // Say which inputs a rerun leaves alone and which interrupted runs it redoes (the first few names of each).
  const auto names = [&](bool skipped) {
    std::string list;
    int count = 0;
    for (const Item& item : items_) {
      if (skipped ? item.outcome != Outcome::Skipped : !item.redo) continue;
      if (count < 5) list += (count > 0 ? ", " : "") + item.name;
      ++count;
    }
    return std::make_pair(count, count > 5 ? list + ", ..." : list);
  };
  if (!a_.quiet) {
    const auto [skipped, skipped_names] = names(true);
    const auto [redone, redone_names] = names(false);
    if (skipped > 0) {
      std::cerr << "foliate: batch: " << skipped << " of " << items_.size() << " inputs already finished in "
                << a_.out << ", skipped (" << skipped_names << "); delete a folder to redo it\n";
    }
    if (redone > 0) {
      std::cerr << "foliate: batch: redoing " << redone << " interrupted (" << redone_names
                << "); each new run replaces its folder once it is complete\n";
    }
  }

  std::size_t next = 0;
  bool passed_on = false;
  while (true) {
    if (g_signal != 0 && !passed_on) {
      interrupted_ = true;
      passed_on = true;
      for (const Item& item : items_) {
        if (item.outcome == Outcome::Running) kill(item.pid, g_signal);
      }
      show(std::string("interrupted (") + strsignal(g_signal) + "); waiting for the running inputs", true);
    }
    while (g_signal == 0 && running_ < jobs_ && next < items_.size()) {
      Item& item = items_[next++];
      if (item.outcome == Outcome::NotStarted) spawn(item);
    }
    if (running_ == 0 && (g_signal != 0 || next == items_.size())) break;
    bool reaped = false;
    for (Item& item : items_) {
      if (item.outcome != Outcome::Running) continue;
      int status = 0;
      if (waitpid(item.pid, &status, WNOHANG) == item.pid) {
        finish(item, status);
        reaped = true;
      }
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (line_open_) std::cerr << "\n";

  const double wall_s = std::chrono::duration<double>(Clock::now() - begin).count();
  write_summary(wall_s);
  if (!a_.quiet) {
    int converged = 0, interrupted = 0, not_started = 0;
    for (const Item& item : items_) {
      converged += item.outcome == Outcome::Converged;
      interrupted += item.outcome == Outcome::Interrupted;
      not_started += item.outcome == Outcome::NotStarted;
    }
    std::cerr << "foliate: batch of " << items_.size() << " in " << a_.out << ": " << done_ << " done (" << converged
              << " converged), " << failed_ << " failed, " << skipped_ << " skipped";
    if (interrupted_) std::cerr << ", " << interrupted << " interrupted, " << not_started << " not started";
    std::cerr << "; " << number(wall_s, "%.1f") << " s; summary in " << (fs::path(a_.out) / "summary.md").string() << "\n";
  }
  if (interrupted_) return kInterrupted;
  return failed_ > 0 ? kBatchFailures : kOk;
}

/// A table cell: '|' escaped, one line.
std::string cell(std::string s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '|') s.insert(i++, "\\");
    if (s[i] == '\n') s[i] = ' ';
  }
  return s;
}

void Batch::write_summary(double wall_s) const {
  ordered_json inputs = ordered_json::array();
  std::map<std::string, int> totals;
  for (const char* o : {"converged", "not_converged", "failed", "skipped", "interrupted", "not_started"}) totals[o] = 0;
  for (const Item& item : items_) {
    ++totals[outcome_name(item.outcome)];
    ordered_json e;
    e["name"] = item.name;
    e["input"] = item.input;
    e["folder"] = item.folder.string();
    e["log"] = item.outcome == Outcome::Skipped || item.outcome == Outcome::NotStarted ? ordered_json()
                                                                                       : ordered_json(item.log.string());
    e["outcome"] = outcome_name(item.outcome);
    e["exit_code"] = item.exit_code >= 0 ? ordered_json(item.exit_code) : ordered_json();
    e["signal"] = item.signal != 0 ? ordered_json(item.signal) : ordered_json();
    e["reason"] = item.reason;
    e["wall_s"] = item.wall_s >= 0 ? ordered_json(item.wall_s) : ordered_json();
    e["report"] = figures(item.report);
    inputs.push_back(std::move(e));
  }
  ordered_json j;
  j["schema"] = 1;
  j["tool_version"] = version();
  j["git_commit"] = git_commit();
  j["out"] = a_.out;
  j["jobs"] = jobs_;
  j["threads_per_run"] = threads_;
  j["run_options"] = passed_;
  j["interrupted"] = interrupted_;
  j["wall_s"] = wall_s;
  j["totals"] = {{"inputs", items_.size()},       {"converged", totals["converged"]},
                 {"not_converged", totals["not_converged"]}, {"failed", totals["failed"]},
                 {"skipped", totals["skipped"]},   {"interrupted", totals["interrupted"]},
                 {"not_started", totals["not_started"]}};
  j["inputs"] = inputs;
  const std::string text = j.dump(2) + "\n";
  write_file_atomically(fs::path(a_.out) / "summary.json", [&](std::ostream& o) { o << text; });

  std::ostringstream md;
  std::string options;
  for (const std::string& p : passed_) options += (options.empty() ? "" : " ") + p;
  md << "# foliate batch: " << a_.out << "\n\n"
     << items_.size() << " inputs, " << jobs_ << " at a time, each with --threads " << threads_ << ", " << number(wall_s, "%.1f")
     << " s wall time" << (interrupted_ ? ", interrupted" : "") << ". Run options: "
     << (options.empty() ? "none" : "`" + options + "`") << ". foliate " << version() << " (" << git_commit() << ").\n\n"
     << totals["converged"] << " converged, " << totals["not_converged"] << " not converged, " << totals["failed"]
     << " failed, " << totals["skipped"] << " skipped (finished earlier)";
  if (interrupted_) md << ", " << totals["interrupted"] << " interrupted, " << totals["not_started"] << " not started";
  md << ".\n\n| input | outcome | exit | reason | wall s | leaves | steps | initial surface error | moment drift | "
        "volume error | nesting violations |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ordered_json& e : inputs) {
    const ordered_json& f = e["report"];
    const auto fig = [&](const char* key, const char* format = "%.3g") {
      return f.is_null() ? std::string() : number(f[key], format);
    };
    md << "| " << cell(e["input"].get<std::string>()) << " | " << e["outcome"].get<std::string>() << " | "
       << (e["exit_code"].is_null() ? "" : std::to_string(e["exit_code"].get<int>())) << " | "
       << cell(e["reason"].get<std::string>()) << " | " << number(e["wall_s"], "%.1f") << " | " << fig("leaves", "%.0f")
       << " | " << fig("steps", "%.0f") << " | " << fig("initial_surface_error") << " | " << fig("moment_drift")
       << " | " << fig("volume_growth_error") << " | " << fig("nesting_violations", "%.0f") << " |\n";
  }
  const std::string md_text = md.str();
  write_file_atomically(fs::path(a_.out) / "summary.md", [&](std::ostream& o) { o << md_text; });
}

}  // namespace

void add_batch(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<BatchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "batch", "Foliate many inputs, one `foliate run` process each, into --out/NAME; write summary.json and summary.md");
  cmd->add_option("inputs", a->inputs, "Input meshes; each goes to --out/NAME, NAME its file name without the extension")
      ->required();
  cmd->add_option("--out", a->out, "Output folder of the batch (created): one folder per input, logs/, summaries")
      ->required();
  cmd->add_option("-j,--jobs", a->jobs,
                  "Runs at a time (default: the usable cores, divided by --threads when given)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet,-q", a->quiet, "No progress lines on stderr");
  const std::size_t before = cmd->get_options().size();
  add_run_options(*cmd, a->run);
  const std::vector<CLI::Option*> all = cmd->get_options();
  a->run_flags.assign(all.begin() + std::ptrdiff_t(before), all.end());
  cmd->get_option("--threads")->description(
      "Worker threads (TBB) of each run; default: the usable cores divided by the runs at a time");
  cmd->callback([a, &exit_code] { exit_code = Batch(*a).run(); });
}

}  // namespace foliate::cli
