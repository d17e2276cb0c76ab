// foliate_bench: runs a manifest of cases (mesh x backend x option preset) through the built `foliate` tool,
// each run in its own process with an address-space limit and a wall-clock limit, so a crash or a hang is
// recorded as a failure with its reason and the other runs go on. Writes <results>/<name>.json (every figure
// of every run, from each run's report.json, plus the machine and the tool) and <results>/<name>.md. After the
// runs of each case it computes the case's naive baseline in its own process: nested offsets of the input at
// the flow's volume fractions (baseline/offset_foliation.hpp), whose time each run's time is set against.
// With --part and --append a long manifest (benchmarks/sweep's) runs in parts merged into one results file.
// docs/benchmarks.md describes the manifest, the presets and the output.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "foliate/baseline/offset_foliation.hpp"
#include "foliate/input/io.hpp"
#include "foliate/input/validate.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/moments.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/metrics/shape.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Settings {
  fs::path manifest = FOLIATE_BENCH_DIR "/manifest.json";
  fs::path foliate = FOLIATE_BENCH_TOOL;
  fs::path data_dir = FOLIATE_BENCH_DATA;
  fs::path results = FOLIATE_BENCH_DIR "/results";
  fs::path work = FOLIATE_BENCH_WORK;
  std::string name;
  std::vector<std::string> only;  ///< case-name substrings; empty runs every case
  std::vector<std::string> backends;  ///< backends to run; empty runs the manifest's
  std::string note;
  int part = 1, parts = 1;  ///< --part K/N: only the cases whose index is K-1 modulo N
  bool append = false;
  bool quick = false;
  bool check = false;
  bool keep = false;
};

/// One run to make: a case, a backend, a preset, and the limits it runs under.
struct Job {
  std::string case_name, input, backend, preset;
  std::vector<std::string> args;  ///< the `foliate run` arguments after the input
  double timeout_s = 0;
  double memory_mb = 0;
};

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace((unsigned char)s.back())) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace((unsigned char)s[i])) ++i;
  return s.substr(i);
}

/// Output of a shell command (for `git` and `foliate --version`), trimmed; empty when it fails.
std::string capture(const std::string& command) {
  std::string out;
  if (FILE* p = popen((command + " 2>/dev/null").c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    if (pclose(p) != 0) return "";
  }
  return trim(out);
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// An absolute path inside the repository as written into the results: relative to the repository root
/// (build/apps/foliate/foliate, data/meshes/hand.off), so that committed results name no machine's folders.
/// Anything else (relative, outside the tree, not a path) is returned as it is.
std::string shown(const std::string& p) {
  static const fs::path root = fs::weakly_canonical(fs::path(FOLIATE_BENCH_DIR) / "..");
  if (p.empty() || !fs::path(p).is_absolute()) return p;
  std::error_code ec;
  const fs::path rel = fs::weakly_canonical(p, ec).lexically_relative(root);
  if (ec || rel.empty() || *rel.begin() == "..") return p;
  return rel.generic_string();
}

double loadavg_1min() {
  double l = -1;
  std::ifstream("/proc/loadavg") >> l;
  return l;
}

json machine_info() {
  json m;
  m["cores"] = std::thread::hardware_concurrency();
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      m["cpu_model"] = trim(line.substr(line.find(':') + 1));
      break;
    }
  }
  if (!m.contains("cpu_model")) m["cpu_model"] = "unknown";
  std::ifstream mem("/proc/meminfo");
  while (std::getline(mem, line)) {
    if (line.rfind("MemTotal:", 0) == 0) m["memory_mb"] = std::stod(line.substr(9)) / 1024.0;
  }
  utsname u{};
  if (uname(&u) == 0) m["kernel"] = std::string(u.sysname) + " " + u.release;
  return m;
}

json tool_info(const Settings& s) {
  json t;
  // "foliate 0.1.0 (abc1234)": the version and the commit the tool was configured from.
  const std::string v = capture(shell_quote(s.foliate.string()) + " --version");
  t["path"] = shown(fs::absolute(s.foliate).string());
  t["version_line"] = v;
  std::istringstream in(v);
  std::string word, version, commit;
  in >> word >> version >> commit;
  t["version"] = version;
  t["git_commit"] = commit.size() > 2 ? commit.substr(1, commit.size() - 2) : "unknown";
  const std::string src = FOLIATE_BENCH_DIR "/..";
  t["source_commit"] = capture("git -C " + shell_quote(src) + " rev-parse HEAD");
  t["source_dirty"] = !capture("git -C " + shell_quote(src) + " status --porcelain --untracked-files=no").empty();
  return t;
}

std::string signal_name(int sig) {
  const char* d = sigabbrev_np(sig);
  return d ? std::string("SIG") + d : "signal " + std::to_string(sig);
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    // The progress bar redraws with carriage returns: keep what follows the last one.
    const std::size_t cr = line.rfind('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!trim(line).empty()) last = trim(line);
  }
  return last;
}

std::string fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string sci(double v) {
  std::ostringstream s;
  s << std::setprecision(2) << v;
  return s.str();
}

/// In a child just forked: its own process group (so a timeout stops all of it), the address-space limit, no
/// core dumps, and stdout and stderr into `log`.
void limit_child(double memory_mb, const fs::path& log) {
  setpgid(0, 0);
  const rlim_t bytes = rlim_t(memory_mb * 1024 * 1024);
  rlimit as{bytes, bytes};
  setrlimit(RLIMIT_AS, &as);
  rlimit core{0, 0};
  setrlimit(RLIMIT_CORE, &core);
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
}

/// How a child ended: its wait status and resource usage, whether the wall-clock limit stopped it.
struct ChildEnd {
  int status = 0;
  rusage usage{};
  bool timed_out = false;
  double wall_s = 0;
  double cpu_s() const {
    return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }
};

/// Waits for the child `pid`, started at `begin`; past `timeout_s` it sends SIGTERM to the child's process
/// group (the tool stops its flow and exits 130), then SIGKILL if the child has not exited within 10 s.
ChildEnd wait_child(pid_t pid, double timeout_s, std::chrono::steady_clock::time_point begin) {
  setpgid(pid, pid);
  ChildEnd end;
  for (;;) {
    const pid_t w = wait4(pid, &end.status, WNOHANG, &end.usage);
    if (w == pid) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (elapsed > timeout_s) {
      end.timed_out = true;
      kill(-pid, SIGTERM);
      for (int i = 0; i < 200; ++i) {
        siginfo_t info{};
        if (waitid(P_PID, pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      kill(-pid, SIGKILL);
      wait4(pid, &end.status, 0, &end.usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  end.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return end;
}

/// A child's wall and CPU time, peak memory and log, into its record (run or baseline).
void record_child(json& record, const ChildEnd& end, const fs::path& log) {
  record["wall_s"] = end.wall_s;
  record["cpu_s"] = end.cpu_s();
  record["max_rss_mb"] = end.usage.ru_maxrss / 1024.0;  // kB on Linux
  record["stderr_file"] = shown(log.string());
}

/// Runs one job in its own process group and fills the record: status, reason, exit code or signal, wall
/// and CPU time, peak resident memory, and the run's report.json when it wrote one.
json run_job(const Job& job, const Settings& s, const fs::path& out_dir) {
  json r = {{"case", job.case_name}, {"input", shown(job.input)}, {"backend", job.backend}, {"preset", job.preset},
            {"args", job.args}, {"timeout_s", job.timeout_s}, {"memory_limit_mb", job.memory_mb},
            {"loadavg_before", loadavg_1min()}};
  // A fresh run: neither an older run's folder nor the resumable state a stopped one keeps beside it (which
  // would make the tool refuse the folder, 73).
  fs::remove_all(out_dir);
  fs::remove_all(out_dir.parent_path() / ("." + out_dir.filename().string() + ".state"));
  fs::create_directories(out_dir.parent_path());
  const fs::path log = out_dir.string() + ".stderr";
  std::vector<std::string> argv = {s.foliate.string(), "run", job.input, "--backend", job.backend,
                                   "--out", out_dir.string(), "--verbose"};
  argv.insert(argv.end(), job.args.begin(), job.args.end());
  std::string command;
  for (const auto& a : argv) command += (command.empty() ? "" : " ") + shell_quote(shown(a));
  r["command"] = command;

  const auto begin = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    r["status"] = "failed";
    r["reason"] = std::string("fork failed: ") + std::strerror(errno);
    return r;
  }
  if (pid == 0) {
    limit_child(job.memory_mb, log);
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
    cargv.push_back(nullptr);
    execv(cargv[0], cargv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", cargv[0], std::strerror(errno));
    _exit(127);
  }
  const ChildEnd end = wait_child(pid, job.timeout_s, begin);
  const int status = end.status;
  const bool timed_out = end.timed_out;
  record_child(r, end, log);
  const std::string tail = last_line(log);
  r["timed_out"] = timed_out;
  if (WIFEXITED(status)) r["exit_code"] = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r["signal"] = signal_name(WTERMSIG(status));

  const fs::path report_path = out_dir / "report.json";
  if (fs::is_regular_file(report_path)) {
    std::ifstream in(report_path);
    try {
      json report = json::parse(in);
      if (report.contains("input") && report["input"].is_string()) report["input"] = shown(report["input"].get<std::string>());
      r["report"] = report;
    } catch (const json::exception& e) {
      r["report_error"] = e.what();
    }
  }
  std::string reason;
  if (timed_out) {
    // --verbose logs one line per step: the last one says how far the run got.
    std::ostringstream m;
    m << "timeout after " << std::fixed << std::setprecision(0) << job.timeout_s << " s"
      << (WIFSIGNALED(status) ? " (killed: no exit within 10 s of SIGTERM)" : " (stopped by SIGTERM)")
      << (tail.empty() ? "" : "; last: " + tail);
    reason = m.str();
  } else if (WIFSIGNALED(status)) {
    reason = "crashed: " + signal_name(WTERMSIG(status)) + (tail.empty() ? "" : " (" + tail + ")");
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    reason = "exit " + std::to_string(WEXITSTATUS(status)) + ": " + (tail.empty() ? "no message" : tail);
    if (tail.find("out of memory") != std::string::npos) {
      reason += " (address-space limit " + std::to_string(int(job.memory_mb)) + " MiB)";
    }
  } else if (!r.contains("report")) {
    reason = "exit 0 but no readable report.json";
  }
  r["status"] = reason.empty() ? "ok" : "failed";
  if (!reason.empty()) r["reason"] = reason;
  if (!s.keep) {
    // Keep the report, drop the leaves (tens of MB per run on the real meshes).
    std::error_code ec;
    if (fs::is_directory(out_dir, ec)) {
      for (const auto& e : fs::directory_iterator(out_dir, ec)) {
        if (e.path().filename() != "report.json") fs::remove_all(e.path(), ec);
      }
    }
  }
  return r;
}

std::vector<std::string> strings(const json& j) {
  std::vector<std::string> v;
  if (j.is_array()) {
    for (const auto& x : j) v.push_back(x.is_string() ? x.get<std::string>() : x.dump());
  }
  return v;
}

/// The embedded shape NAME at `level` subdivisions: the same shapes as the CLI's builtin:NAME
/// (apps/foliate/cli.cpp), which has 5 subdivisions (20k faces; builtin:default 4).
foliate::SurfaceMesh shape_mesh(const std::string& name, int level) {
  if (name == "sphere") return foliate::make_sphere(0.5, level, foliate::Vec3(0.1, 0.05, 0.0));
  if (name == "bumpy") return foliate::make_harmonic_sphere(0.5, 3, 0.25, level);
  if (name == "default") return foliate::make_default_shape(level);
  if (name == "torus") return foliate::make_torus(0.5, 0.2, 4 << level, 3 << (level - 1));
  throw std::runtime_error("unknown shape " + name + " (sphere, bumpy, default, torus)");
}

/// "shape:NAME:SUBDIVISIONS": the embedded shapes at a chosen density, written once as an OFF file into `dir`.
/// Small inputs keep the quick cases quick.
fs::path generate_shape(const std::string& spec, const fs::path& dir) {
  const std::size_t colon = spec.find(':', 6);
  const std::string name = spec.substr(6, colon == std::string::npos ? std::string::npos : colon - 6);
  const int level = colon == std::string::npos ? 5 : std::max(1, std::stoi(spec.substr(colon + 1)));
  const foliate::SurfaceMesh mesh = shape_mesh(name, level);
  fs::create_directories(dir);
  const fs::path path = dir / (name + "-" + std::to_string(level) + ".off");
  foliate::write_mesh(path, mesh);
  return path;
}

/// The target fractions of a case's baseline: the enclosed-volume fractions (over leaf 0's) of the leaves after
/// leaf 0 of the case's run whose last leaf went deepest, so the offsets span every run's leaves; and that run,
/// as "backend/preset". Empty when no run of the case wrote a leaf after the input.
std::pair<std::vector<double>, std::string> case_fractions(const json& runs, const std::string& case_name) {
  std::vector<double> best;
  std::string from;
  for (const json& r : runs) {
    if (r["case"] != case_name || !r.contains("report")) continue;
    const json& leaves = r["report"].value("leaves", json::array());
    if (leaves.size() < 2) continue;
    const double v0 = leaves[0]["volume"].get<double>();
    std::vector<double> f;
    for (std::size_t k = 1; k < leaves.size(); ++k) f.push_back(leaves[k]["volume"].get<double>() / v0);
    if (best.empty() || f.back() < best.back()) {
      best = f;
      from = r["backend"].get<std::string>() + "/" + r["preset"].get<std::string>();
    }
  }
  return {best, from};
}

/// Computes the offset baseline of `input` at `fractions` and its figures, measured as the runs' are (the
/// library's metrics): leaf 0 is the input as `foliate run` validates it at default options (the runs' leaf 0),
/// nesting is counted over consecutive leaves from leaf 0 on, and the last leaf's sphericity is
/// (r_max - r_min) / r_mean about its own volume centroid: an offset knows no injection point, and may end
/// away from it (the off-centre sphere's offsets stay concentric with the sphere, past the point). With
/// `leaf_dir`, the offsets are written there as OFF files.
json baseline_figures(const std::string& input, const std::vector<double>& fractions, const fs::path& leaf_dir) {
  foliate::SurfaceMesh mesh;
  if (input.rfind("builtin:", 0) == 0) {
    const std::string name = input.substr(8);
    mesh = shape_mesh(name, name == "default" ? 4 : 5);
  } else {
    mesh = foliate::read_mesh(input);
  }
  foliate::validate(mesh);
  foliate::Interrupter never;  // the harness stops the child process at the wall-clock limit
  const foliate::OffsetFoliationOptions options;
  const foliate::OffsetFoliation off = foliate::offset_foliation(mesh, fractions, options, never);
  json b = {{"resolution", options.resolution}, {"voxel_size", off.voxel_size}, {"time_s", off.total_s},
            {"stages", off.stats.seconds}, {"counts", off.stats.counts}};

  const auto begin = std::chrono::steady_clock::now();
  std::vector<foliate::SurfaceMesh> sequence{mesh};
  for (const foliate::OffsetLeaf& l : off.leaves) sequence.push_back(l.mesh);
  const std::vector<foliate::NestingCheck> nesting = foliate::check_consecutive_nesting(sequence);
  const foliate::SurfaceMesh& last = sequence.back();
  const foliate::VolumeMoments m = foliate::volume_moments(last);
  b["final_sphericity"] = foliate::radial_extent(last, m.first / m.volume).deviation();
  b["nesting_violations"] = foliate::nesting_violations(nesting);
  b["metrics_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();

  const double diagonal = foliate::bounding_box(mesh).diagonal();
  json leaves = json::array(), genus = json::array(), components = json::array();
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    const foliate::SurfaceMesh& leaf = sequence[k];
    json j = {{"index", k}, {"vertices", leaf.vertices.size()}, {"faces", leaf.faces.size()}};
    if (k == 0) {
      j.update({{"target_fraction", 1.0}, {"volume_fraction", 1.0}, {"offset", 0.0}, {"volume", off.input_volume},
                {"components", foliate::edge_connected_components(leaf)}, {"genus", foliate::genus(leaf)},
                {"nonmanifold_edges", foliate::count_nonmanifold_edges(leaf)}});
    } else {
      const foliate::OffsetLeaf& l = off.leaves[k - 1];
      const foliate::NestingCheck& c = nesting[k - 1];
      // The offset distance relative to the bounding-box diagonal, as report.json gives leaf distances.
      j.update({{"target_fraction", l.target_fraction}, {"volume_fraction", l.volume_fraction},
                {"offset", -l.iso / diagonal}, {"volume", l.volume}, {"components", l.components},
                {"genus", l.genus}, {"nonmanifold_edges", l.nonmanifold_edges},
                {"nesting", {{"nested", c.nested()}, {"surfaces_intersect", c.surfaces_intersect},
                             {"outside_samples", c.outside_samples}, {"outside_depth", c.outside_depth / diagonal}}}});
      if (!leaf_dir.empty()) foliate::write_mesh(leaf_dir / ("offset-" + std::to_string(k) + ".off"), leaf);
    }
    genus.push_back(j["genus"]);
    components.push_back(j["components"]);
    leaves.push_back(std::move(j));
  }
  b["leaves"] = std::move(leaves);
  b["genus_sequence"] = std::move(genus);
  b["components_sequence"] = std::move(components);
  return b;
}

/// The case's baseline row: baseline_figures() in a forked child under the case's limits (its own process,
/// as each run, so its memory and CPU time are its own), read back from <out_dir>/baseline.json. The record
/// has the case, the fractions and the run they came from, status and reason, the child's wall and CPU time
/// and peak resident memory, and the figures.
json run_baseline(const Job& job, const json& runs, const Settings& s, const fs::path& out_dir) {
  const auto [fractions, from] = case_fractions(runs, job.case_name);
  json b = {{"case", job.case_name}, {"input", shown(job.input)}, {"fractions_from", from},
            {"target_fractions", fractions}, {"timeout_s", job.timeout_s}, {"memory_limit_mb", job.memory_mb},
            {"loadavg_before", loadavg_1min()}};
  if (fractions.empty()) {
    b["status"] = "failed";
    b["reason"] = "no run of the case wrote a leaf after the input";
    return b;
  }
  fs::remove_all(out_dir);
  fs::create_directories(out_dir);
  const fs::path log = out_dir.string() + ".stderr";
  const fs::path figures = out_dir / "baseline.json";
  const auto begin = std::chrono::steady_clock::now();
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = fork();
  if (pid < 0) {
    b["status"] = "failed";
    b["reason"] = std::string("fork failed: ") + std::strerror(errno);
    return b;
  }
  if (pid == 0) {
    // The parent has run no thread yet (OpenVDB's TBB pool starts here, in the child), so the fork is safe.
    limit_child(job.memory_mb, log);
    int code = 0;
    json out;
    try {
      out = baseline_figures(job.input, fractions, s.keep ? out_dir : fs::path());
    } catch (const std::exception& e) {
      out = {{"error", e.what()}};
      code = 1;
    }
    std::ofstream(figures) << out.dump(1) << "\n";
    if (code) std::cerr << "foliate_bench: baseline failed: " << out["error"].get<std::string>() << std::endl;
    _exit(code);
  }
  const ChildEnd end = wait_child(pid, job.timeout_s, begin);
  record_child(b, end, log);
  json got;
  if (std::ifstream in(figures); in) {
    try {
      got = json::parse(in);
    } catch (const json::exception&) {
    }
  }
  std::string reason;
  if (end.timed_out) {
    reason = "timeout after " + fmt(job.timeout_s, 0) + " s";
  } else if (WIFSIGNALED(end.status)) {
    reason = "crashed: " + signal_name(WTERMSIG(end.status));
  } else if (got.contains("error")) {
    reason = got["error"].get<std::string>();
  } else if (!got.contains("leaves")) {
    reason = "exit " + std::to_string(WEXITSTATUS(end.status)) + " without figures (" + last_line(log) + ")";
  }
  b["status"] = reason.empty() ? "ok" : "failed";
  if (!reason.empty()) {
    b["reason"] = reason;
  } else {
    b.update(got);
  }
  return b;
}

std::vector<Job> make_jobs(const json& manifest, const Settings& s) {
  const json& defaults = manifest.value("defaults", json::object());
  const json& presets = manifest.at("presets");
  const std::vector<std::string> backends = strings(manifest.at("backends"));
  const json quick = manifest.value("quick", json::object());
  std::vector<Job> jobs;
  // The quick section lists its own cases (small generated inputs), in the same form as the manifest's.
  int index = -1;
  for (const json& c : s.quick ? quick.at("cases") : manifest.at("cases")) {
    const std::string name = c.at("name");
    if (++index % s.parts != s.part - 1) continue;
    if (!s.only.empty() && std::none_of(s.only.begin(), s.only.end(), [&](const std::string& part) {
          return name.find(part) != std::string::npos;
        })) {
      continue;
    }
    std::string input = c.at("input");
    if (input.rfind("shape:", 0) == 0) {
      input = generate_shape(input, s.work / "inputs").string();
    } else if (input.rfind("builtin:", 0) != 0 && fs::path(input).is_relative()) {
      input = (s.data_dir / input).string();
    }
    const std::vector<std::string> case_presets =
        s.quick ? strings(quick.at("presets")) : strings(c.value("presets", manifest.at("default_presets")));
    for (const std::string& backend : backends) {
      if (!s.backends.empty() && std::find(s.backends.begin(), s.backends.end(), backend) == s.backends.end()) continue;
      for (const std::string& preset : case_presets) {
        if (!presets.contains(preset)) throw std::runtime_error("case " + name + ": unknown preset " + preset);
        const json& p = presets.at(preset);
        Job job{name, input, backend, preset, {}, 0, 0};
        for (const json* src : {&defaults, &p, &c}) {
          for (const std::string& a : strings(src->value("args", json::array()))) job.args.push_back(a);
          for (const std::string& a : strings(src->value(backend, json::array()))) job.args.push_back(a);
        }
        job.timeout_s = c.value("timeout_s", p.value("timeout_s", defaults.value("timeout_s", 300.0)));
        if (s.quick) job.timeout_s = quick.value("timeout_s", job.timeout_s);
        job.memory_mb = c.value("memory_mb", defaults.value("memory_mb", 6144.0));
        jobs.push_back(job);
      }
    }
  }
  return jobs;
}

std::string genus_text(const json& g) {
  std::string out;
  for (std::size_t i = 0; i < g.size();) {
    std::size_t j = i;
    while (j < g.size() && g[j] == g[i]) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(g[i].get<int>()) + (j - i > 1 ? "x" + std::to_string(j - i) : "");
    i = j;
  }
  return out.empty() ? "-" : out;
}

/// The stage that took the longest, with its share of the total.
std::string top_stage(const json& report) {
  const json& stages = report["timing"]["stages"];
  std::string best;
  double best_s = -1;
  for (auto it = stages.begin(); it != stages.end(); ++it) {
    // flow_total is the sum of the flow's own stages, not a stage.
    if (it.key() != "flow_total" && it.value().get<double>() > best_s) {
      best_s = it.value().get<double>();
      best = it.key();
    }
  }
  const double total = report["timing"]["total_s"].get<double>();
  return best.empty() ? "-" : best + " " + fmt(100.0 * best_s / std::max(total, 1e-9), 0) + "%";
}

/// The FEM surgeries of a report (docs/report.md `surgeries`): "step:genus->genus" each, "-" for none or
/// for reports written before the field existed.
std::string surgeries_text(const json& report) {
  std::string out;
  for (const json& e : report.value("surgeries", json::array())) {
    if (!out.empty()) out += ", ";
    out += std::to_string(e["step"].get<int>()) + ":" + std::to_string(e["genus_before"].get<int>()) + "->" +
           std::to_string(e["genus_after"].get<int>());
  }
  return out.empty() ? "-" : out;
}

/// Nesting violations, with those across a surgery (where leaves need not nest) in parentheses.
std::string nesting_text(const json& metrics) {
  // A run stopped before its geometric checks (report.json `stopped`, skipped `metrics`) has no nesting figures.
  if (!metrics.contains("nesting_violations")) return "-";
  std::string out = std::to_string(metrics["nesting_violations"].get<int>());
  const int across = metrics.value("nesting_violations_across_surgery", 0);
  return across > 0 ? out + " (" + std::to_string(across) + " at surgery)" : out;
}

std::string escape_cell(std::string s) {
  for (char& c : s) {
    if (c == '|') c = '/';
  }
  return s;
}

/// Components of each leaf of a report (leaves[].components), in the run-length form of genus_text.
std::string components_text(const json& leaves) {
  json c = json::array();
  for (const json& l : leaves) c.push_back(l.value("components", 0));
  return genus_text(c);
}

/// The baseline's longest stage, with its share of the baseline's time.
std::string top_baseline_stage(const json& b) {
  std::string best;
  double best_s = -1;
  for (auto it = b["stages"].begin(); it != b["stages"].end(); ++it) {
    if (it.value().get<double>() > best_s) {
      best_s = it.value().get<double>();
      best = it.key();
    }
  }
  return best.empty() ? "-" : best + " " + fmt(100.0 * best_s / std::max(b["time_s"].get<double>(), 1e-9), 0) + "%";
}

/// The baselines in detail: where the fractions came from, the grid, the stages, how closely the offsets hit
/// their fractions, and each run's time over the baseline's.
std::string baseline_section(const json& results) {
  const json& baselines = results.value("baselines", json::array());
  if (baselines.empty()) return "";
  std::ostringstream md;
  md << "\n## Offset baseline\n\nPer case: nested inward offsets of the input (OpenVDB signed distance grid, "
        "level sets at negative iso values by volumeToMesh; docs/benchmarks.md) at the enclosed-volume fractions "
        "of the leaves of the case's run whose last leaf went deepest. Times in seconds: the offsets' own time "
        "(grid build, iso search, extraction) and the child process's wall time, which adds reading and "
        "validating the input and the metrics. Fraction error: the largest |reached - target| / target over "
        "the leaves. Non-manifold edges: summed over the offsets (0: every offset is closed). Nesting "
        "violations count consecutive pairs from leaf 0 (the input), as the runs' do. Ratios: each run's time "
        "over the offsets' time.\n\n";
  md << "| case | fractions from | voxel | time | grid | iso search | extraction | wall | last fraction | fraction "
        "error | components | genus | non-manifold edges | nesting viol. | sphericity | run time / baseline time |\n";
  md << "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: | ---: | ---: | --- |\n";
  for (const json& b : baselines) {
    md << "| " << b["case"].get<std::string>() << " | " << (b["fractions_from"].get<std::string>().empty() ? "-" : b["fractions_from"].get<std::string>()) << " | ";
    if (b["status"] != "ok") {
      md << "**FAILED**: " << escape_cell(b["reason"].get<std::string>()) << " | - | - | - | - | - | - | - | - | - | - | - | - | - |\n";
      continue;
    }
    const json& st = b["stages"];
    double error = 0;
    int open_edges = 0;
    for (const json& l : b["leaves"]) {
      error = std::max(error, std::abs(l["volume_fraction"].get<double>() - l["target_fraction"].get<double>()) /
                                  l["target_fraction"].get<double>());
      open_edges += l["nonmanifold_edges"].get<int>();
    }
    const json& last = b["leaves"].back();
    std::string ratios;
    for (const json& r : results["runs"]) {
      if (r["case"] != b["case"] || !r.contains("baseline_ratio")) continue;
      ratios += (ratios.empty() ? "" : ", ") + r["backend"].get<std::string>() + "/" + r["preset"].get<std::string>() +
                " " + fmt(r["baseline_ratio"].get<double>(), 1);
    }
    md << sci(b["voxel_size"].get<double>()) << " | " << fmt(b["time_s"].get<double>(), 2) << " | "
       << fmt(st.value("grid_build", 0.0), 2) << " | " << fmt(st.value("iso_search", 0.0), 2) << " | "
       << fmt(st.value("extraction", 0.0), 2) << " | " << fmt(b["wall_s"].get<double>(), 1) << " | "
       << sci(last["target_fraction"].get<double>()) << " / " << sci(last["volume_fraction"].get<double>()) << " | "
       << sci(error) << " | " << genus_text(b["components_sequence"]) << " | " << genus_text(b["genus_sequence"])
       << " | " << open_edges << " | " << b["nesting_violations"] << " | " << sci(b["final_sphericity"].get<double>())
       << " | " << (ratios.empty() ? "-" : ratios) << " |\n";
  }
  return md.str();
}

/// A run's outcome: converged, not converged (with its stop reason), or how it failed. A run past its limit
/// that exits on SIGTERM timed out; one that the harness had to kill did not answer the interrupt (a hang).
std::string outcome(const json& r) {
  if (r["status"] == "ok") {
    const json& rep = r["report"];
    if (rep["converged"].get<bool>()) return "converged";
    return "not converged (" + rep["stop_reason"].get<std::string>() + ")";
  }
  if (r.value("timed_out", false)) {
    return r.contains("signal") ? "killed: no exit within 10 s of SIGTERM" : "timeout: stopped by SIGTERM";
  }
  if (r.contains("signal")) return "crashed: " + r["signal"].get<std::string>();
  if (r.contains("exit_code")) return "exit " + std::to_string(r["exit_code"].get<int>());
  return "failed";
}

/// The outcomes counted per backend, one row each.
std::string outcome_section(const json& results) {
  std::vector<std::string> backends, outcomes;
  std::map<std::pair<std::string, std::string>, int> count;
  for (const json& r : results["runs"]) {
    const std::string b = r["backend"], o = outcome(r);
    if (std::find(backends.begin(), backends.end(), b) == backends.end()) backends.push_back(b);
    if (std::find(outcomes.begin(), outcomes.end(), o) == outcomes.end()) outcomes.push_back(o);
    ++count[{o, b}];
  }
  std::sort(outcomes.begin(), outcomes.end());
  std::ostringstream md;
  md << "| outcome |";
  for (const std::string& b : backends) md << " " << b << " |";
  md << "\n| --- |";
  for (std::size_t i = 0; i < backends.size(); ++i) md << " ---: |";
  md << "\n";
  for (const std::string& o : outcomes) {
    md << "| " << o << " |";
    for (const std::string& b : backends) md << " " << count[{o, b}] << " |";
    md << "\n";
  }
  return md.str() + "\n";
}

std::string markdown(const json& results) {
  std::ostringstream md;
  const json& m = results["machine"];
  const json& t = results["tool"];
  md << "# foliate benchmarks: " << results["name"].get<std::string>() << "\n\n";
  md << "- date: " << results["created"].get<std::string>() << ", total wall time "
     << fmt(results["total_wall_s"].get<double>() / 60.0, 1) << " min\n";
  md << "- machine: " << m["cores"] << " cores, " << m["cpu_model"].get<std::string>() << ", "
     << fmt(m.value("memory_mb", 0.0) / 1024.0, 0) << " GiB\n";
  md << "- tool: foliate " << t["version"].get<std::string>() << " (" << t["git_commit"].get<std::string>()
     << "), source " << t["source_commit"].get<std::string>().substr(0, 12)
     << (t["source_dirty"].get<bool>() ? " with uncommitted changes" : "") << "\n";
  md << "- load average (1 min) before the runs: from " << fmt(results["loadavg_min"].get<double>(), 2) << " to "
     << fmt(results["loadavg_max"].get<double>(), 2) << " (above 0.5 means other jobs shared the machine)\n";
  if (results.contains("parts")) {
    const json& parts = results["parts"];
    std::vector<std::string> commits;
    for (const json& h : parts) {
      const std::string c = h.value("tool", json::object()).value("git_commit", "?");
      if (std::find(commits.begin(), commits.end(), c) == commits.end()) commits.push_back(c);
    }
    md << "- run in " << parts.size() << " parts (`--append`), the last at "
       << parts.back().value("created", "?") << "; the total wall time is theirs summed; tool commits:";
    for (const std::string& c : commits) md << " " << c;
    md << "\n";
  }
  if (!results["note"].get<std::string>().empty()) md << "- note: " << results["note"].get<std::string>() << "\n";
  md << "- command: `" << results["command"].get<std::string>() << "`\n\n";
  md << "Times in seconds, memory is the peak resident set of the run's process (MiB). Sphericity is "
        "(r_max - r_min) / r_mean of the last free surface; drift and volume error are dimensionless "
        "(docs/report.md). Genus and components are per written leaf, leaf 0 (the input) first. Each case's "
        "`baseline` row is the naive foliation: offsets of the input at the volume fractions of the case's "
        "deepest run (the section below); its time is the offsets' own (grid, iso search, extraction), its "
        "sphericity the last offset's about its centroid, and `x baseline` is a run's time over it.\n\n";
  md << outcome_section(results);
  md << "| case | backend | preset | status | time | peak MiB | steps | converged | sphericity | nesting viol. | "
        "moment drift | vol. error | genus | components | surgeries | top stage | x baseline |\n";
  md << "| --- | --- | --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | --- | --- | --- | --- | ---: |\n";
  const json& runs = results["runs"];
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const json& r = runs[i];
    md << "| " << r["case"].get<std::string>() << " | " << r["backend"].get<std::string>() << " | "
       << r["preset"].get<std::string>() << " | ";
    const bool ok = r["status"] == "ok";
    if (ok) {
      md << "ok";
    } else {
      md << "**FAILED**: " << escape_cell(r["reason"].get<std::string>());
    }
    md << " | " << fmt(r["wall_s"].get<double>(), 1) << " | " << fmt(r["max_rss_mb"].get<double>(), 0) << " | ";
    const std::string ratio = r.contains("baseline_ratio") ? fmt(r["baseline_ratio"].get<double>(), 1) : "-";
    if (r.contains("report")) {
      const json& rep = r["report"];
      const json& mt = rep["metrics"];
      md << rep["steps"] << " | "
         << (rep["converged"].get<bool>() ? std::string("yes") : "no (" + rep["stop_reason"].get<std::string>() + ")")
         << " | " << sci(mt["final_sphericity"].get<double>()) << " | " << nesting_text(mt) << " | "
         << sci(mt["moment_drift"].get<double>()) << " | " << sci(mt["volume_growth_error"].get<double>()) << " | "
         << genus_text(mt["genus_sequence"]) << " | " << components_text(rep["leaves"]) << " | " << surgeries_text(rep)
         << " | " << top_stage(rep) << " | " << ratio << " |\n";
    } else {
      md << "- | - | - | - | - | - | - | - | - | - | " << ratio << " |\n";
    }
    if (i + 1 < runs.size() && runs[i + 1]["case"] == r["case"]) continue;
    // The case's baseline row after its runs.
    for (const json& b : results.value("baselines", json::array())) {
      if (b["case"] != r["case"]) continue;
      md << "| " << b["case"].get<std::string>() << " | baseline | - | ";
      if (b["status"] != "ok") {
        md << "**FAILED**: " << escape_cell(b["reason"].get<std::string>()) << " | - | - | - | - | - | - | - | - | - | - | - | - | - |\n";
        continue;
      }
      md << "ok | " << fmt(b["time_s"].get<double>(), 1) << " | " << fmt(b["max_rss_mb"].get<double>(), 0) << " | - | - | "
         << sci(b["final_sphericity"].get<double>()) << " | " << b["nesting_violations"] << " | - | - | "
         << genus_text(b["genus_sequence"]) << " | " << genus_text(b["components_sequence"]) << " | - | "
         << top_baseline_stage(b) << " | 1.0 |\n";
    }
  }
  md << baseline_section(results);
  // High-genus inputs, FEM (with surgery, paper Section 2.9) and level set (topology changes for free) side by
  // side: one row per case and preset whose input has genus > 0.
  std::vector<std::pair<std::string, std::string>> high_genus;  // (case, preset), in manifest order
  for (const json& r : results["runs"]) {
    if (!r.contains("report")) continue;
    const json& g = r["report"]["metrics"]["genus_sequence"];
    const std::pair<std::string, std::string> key{r["case"].get<std::string>(), r["preset"].get<std::string>()};
    if (!g.empty() && g[0].get<int>() > 0 &&
        std::find(high_genus.begin(), high_genus.end(), key) == high_genus.end()) {
      high_genus.push_back(key);
    }
  }
  if (!high_genus.empty()) {
    md << "\n## High genus: FEM and level set side by side\n\nPer backend: time (s), converged, genus of the "
          "written leaves, nesting violations (those across a FEM surgery in parentheses), moment drift, and the "
          "FEM surgeries as step:genus before->after.\n\n";
    md << "| case | preset | FEM time | LS time | FEM conv. | LS conv. | FEM genus | LS genus | FEM nesting | "
          "LS nesting | FEM drift | LS drift | FEM surgeries |\n";
    md << "| --- | --- | ---: | ---: | --- | --- | --- | --- | ---: | ---: | ---: | ---: | --- |\n";
    for (const auto& [name, preset] : high_genus) {
      const json* by[2] = {nullptr, nullptr};
      for (const json& r : results["runs"]) {
        if (r["case"] != name || r["preset"] != preset) continue;
        if (r["backend"] == "fem") by[0] = &r;
        if (r["backend"] == "levelset") by[1] = &r;
      }
      using F = std::string (*)(const json&);
      auto cell = [&](int b, F f) -> std::string {
        if (!by[b]) return "-";
        if (!by[b]->contains("report")) return "failed";
        return f(*by[b]);
      };
      const F time = [](const json& r) { return fmt(r["wall_s"].get<double>(), 1); };
      const F conv = [](const json& r) {
        const json& rep = r["report"];
        return rep["converged"].get<bool>() ? std::string("yes") : "no (" + rep["stop_reason"].get<std::string>() + ")";
      };
      const F gen = [](const json& r) { return genus_text(r["report"]["metrics"]["genus_sequence"]); };
      const F nest = [](const json& r) { return nesting_text(r["report"]["metrics"]); };
      const F drift = [](const json& r) { return sci(r["report"]["metrics"]["moment_drift"].get<double>()); };
      const F surg = [](const json& r) { return surgeries_text(r["report"]); };
      md << "| " << name << " | " << preset << " | " << cell(0, time) << " | " << cell(1, time) << " | "
         << cell(0, conv) << " | " << cell(1, conv) << " | " << cell(0, gen) << " | " << cell(1, gen) << " | "
         << cell(0, nest) << " | " << cell(1, nest) << " | " << cell(0, drift) << " | " << cell(1, drift) << " | "
         << cell(0, surg) << " |\n";
    }
  }
  // Where each backend spends its time: stage seconds summed over its runs that wrote a report.
  md << "\n## Time by stage\n\nSeconds per stage summed over each backend's runs that wrote a report, and the "
        "share of those runs' total time.\n\n";
  for (const std::string backend : {"fem", "levelset"}) {
    std::map<std::string, double> stages;
    double total = 0;
    int n = 0;
    for (const json& r : results["runs"]) {
      if (r["backend"] != backend || !r.contains("report")) continue;
      ++n;
      total += r["report"]["timing"]["total_s"].get<double>();
      for (auto it = r["report"]["timing"]["stages"].begin(); it != r["report"]["timing"]["stages"].end(); ++it) {
        stages[it.key()] += it.value().get<double>();
      }
    }
    if (n == 0) continue;
    std::vector<std::pair<double, std::string>> order;
    for (const auto& [k, v] : stages) order.push_back({-v, k});
    std::sort(order.begin(), order.end());
    md << "**" << backend << "** (" << n << " runs, " << fmt(total, 1) << " s):";
    for (const auto& [neg, k] : order) {
      md << " " << k << " " << fmt(-neg, 1) << " s (" << fmt(100 * -neg / std::max(total, 1e-9), 0) << "%);";
    }
    md << "\n\n";
  }
  std::map<std::string, double> stages;
  double total = 0;
  int n = 0;
  for (const json& b : results.value("baselines", json::array())) {
    if (b["status"] != "ok") continue;
    ++n;
    total += b["time_s"].get<double>();
    for (auto it = b["stages"].begin(); it != b["stages"].end(); ++it) stages[it.key()] += it.value().get<double>();
  }
  if (n > 0) {
    md << "**baseline** (" << n << " cases, " << fmt(total, 1) << " s):";
    for (const auto& [k, v] : stages) md << " " << k << " " << fmt(v, 1) << " s (" << fmt(100 * v / std::max(total, 1e-9), 0) << "%);";
    md << "\n";
  }
  return md.str();
}

/// Problems that make `results` incomplete: missing figures or baselines, and with `quick` any run that failed
/// or did not converge and any baseline that failed.
std::vector<std::string> check_results(const json& results, std::size_t expected_runs, std::size_t expected_cases,
                                       bool quick) {
  std::vector<std::string> problems;
  auto need = [&](const json& j, const std::string& key, const std::string& where) {
    if (!j.contains(key) || j[key].is_null()) problems.push_back(where + ": missing " + key);
  };
  for (const char* k : {"name", "created", "machine", "tool", "runs", "total_wall_s"}) need(results, k, "results");
  if (!problems.empty()) return problems;
  if (!(results["machine"].value("cores", 0) > 0)) problems.push_back("machine: no core count");
  if (results["machine"].value("cpu_model", "unknown") == "unknown") problems.push_back("machine: no CPU model");
  for (const char* k : {"version", "git_commit", "source_commit"}) {
    if (results["tool"].value(k, "").empty()) problems.push_back(std::string("tool: no ") + k);
  }
  if (results["runs"].size() != expected_runs) {
    problems.push_back("runs: " + std::to_string(results["runs"].size()) + " of " + std::to_string(expected_runs));
  }
  for (const json& r : results["runs"]) {
    const std::string where = r.value("case", "?") + "/" + r.value("backend", "?") + "/" + r.value("preset", "?");
    for (const char* k : {"case", "backend", "preset", "status", "wall_s", "cpu_s", "max_rss_mb", "command"}) need(r, k, where);
    if (r.value("status", "") != "ok") {
      if (!r.contains("reason")) problems.push_back(where + ": failed without a reason");
      if (quick) problems.push_back(where + ": failed: " + r.value("reason", "?"));
      continue;
    }
    if (!r.contains("report")) {
      problems.push_back(where + ": no report");
      continue;
    }
    const json& rep = r["report"];
    for (const char* k : {"schema", "tool_version", "git_commit", "backend", "converged", "stop_reason", "steps",
                          "leaves", "metrics", "flow_steps", "timing", "counts", "peak_rss_mb", "frame"}) {
      need(rep, k, where + " report");
    }
    if (rep.contains("metrics")) {
      for (const char* k : {"final_sphericity", "nesting_violations", "moment_drift", "quadratic_moment_drift",
                            "volume_growth_error", "genus_sequence"}) {
        need(rep["metrics"], k, where + " metrics");
      }
    }
    if (rep.contains("timing")) {
      need(rep["timing"], "total_s", where + " timing");
      if (rep["timing"].value("stages", json::object()).empty()) problems.push_back(where + ": no stage timings");
    }
    if (rep.value("backend", "") != r.value("backend", "")) problems.push_back(where + ": report of another backend");
    if (rep.contains("leaves") && rep.contains("metrics") &&
        rep["leaves"].size() != rep["metrics"].value("genus_sequence", json::array()).size()) {
      problems.push_back(where + ": genus sequence and leaves differ in length");
    }
    if (quick && !rep.value("converged", false)) {
      problems.push_back(where + ": did not converge (" + rep.value("stop_reason", "?") + ")");
    }
    const json& baselines = results.value("baselines", json::array());
    const bool baseline_ok = std::any_of(baselines.begin(), baselines.end(), [&](const json& b) {
      return b.value("case", "") == r.value("case", "") && b.value("status", "") == "ok";
    });
    if (baseline_ok && !r.contains("baseline_ratio")) problems.push_back(where + ": no ratio to the case's baseline");
  }
  // One baseline per case, with every figure; leaf 0 (the input) and one offset per target fraction.
  const json& baselines = results.value("baselines", json::array());
  if (baselines.size() != expected_cases) {
    problems.push_back("baselines: " + std::to_string(baselines.size()) + " of " + std::to_string(expected_cases));
  }
  for (const json& b : baselines) {
    const std::string where = b.value("case", "?") + "/baseline";
    for (const char* k : {"case", "status", "target_fractions", "fractions_from"}) need(b, k, where);
    if (b.value("status", "") != "ok") {
      if (!b.contains("reason")) problems.push_back(where + ": failed without a reason");
      if (quick) problems.push_back(where + ": failed: " + b.value("reason", "?"));
      continue;
    }
    for (const char* k : {"time_s", "wall_s", "cpu_s", "max_rss_mb", "voxel_size", "stages", "leaves",
                          "nesting_violations", "final_sphericity", "genus_sequence", "components_sequence"}) {
      need(b, k, where);
    }
    if (b.value("leaves", json::array()).size() != b.value("target_fractions", json::array()).size() + 1) {
      problems.push_back(where + ": leaves and target fractions differ in number");
    }
  }
  return problems;
}

/// `fresh` (one part's results) merged into `old`: old's runs and baselines of other cases, backends or
/// presets stay, every record in the manifest's order (`order`), and each part's header goes into `parts`.
json merge_results(const json& old, json fresh, const std::vector<Job>& order) {
  auto header = [](const json& r) {
    json h = json::object();
    for (const char* k : {"created", "command", "note", "tool", "machine", "total_wall_s", "loadavg_min",
                          "loadavg_max", "loadavg_end"}) {
      if (r.contains(k)) h[k] = r[k];
    }
    return h;
  };
  json parts = old.contains("parts") ? old["parts"] : json::array({header(old)});
  parts.push_back(header(fresh));
  auto rank = [&](const json& r) {
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (r.value("case", "") == order[i].case_name &&
          (!r.contains("backend") || (r["backend"] == order[i].backend && r["preset"] == order[i].preset))) {
        return i;
      }
    }
    return order.size();
  };
  auto merged = [&](const char* list, auto same) {
    json all = json::array();
    for (const json& r : old.value(list, json::array())) {
      const json& now = fresh[list];
      if (std::none_of(now.begin(), now.end(), [&](const json& f) { return same(r, f); })) all.push_back(r);
    }
    for (const json& r : fresh[list]) all.push_back(r);
    std::vector<json> v(all.begin(), all.end());
    std::stable_sort(v.begin(), v.end(), [&](const json& a, const json& b) { return rank(a) < rank(b); });
    return json(v);
  };
  fresh["runs"] = merged("runs", [](const json& a, const json& b) {
    return a["case"] == b["case"] && a["backend"] == b["backend"] && a["preset"] == b["preset"];
  });
  fresh["baselines"] =
      merged("baselines", [](const json& a, const json& b) { return a["case"] == b["case"]; });
  double wall = 0, load_min = 1e9, load_max = 0;
  for (const json& h : parts) {
    wall += h.value("total_wall_s", 0.0);
    load_min = std::min(load_min, h.value("loadavg_min", 1e9));
    load_max = std::max(load_max, h.value("loadavg_max", 0.0));
  }
  fresh["created"] = parts.front().value("created", fresh["created"].get<std::string>());
  fresh["total_wall_s"] = wall;
  fresh["loadavg_min"] = load_min;
  fresh["loadavg_max"] = load_max;
  fresh["parts"] = parts;
  return fresh;
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  CLI::App app{"foliate_bench: run the benchmark manifest through the foliate tool, one process per run with "
               "time and memory limits; write <results>/<name>.json and <name>.md (docs/benchmarks.md)"};
  app.add_option("--manifest", s.manifest, "Manifest of cases, backends and presets")->capture_default_str();
  app.add_option("--foliate", s.foliate, "The foliate executable")->capture_default_str();
  app.add_option("--data-dir", s.data_dir, "Folder that relative case inputs are read from")->capture_default_str();
  app.add_option("--results", s.results, "Folder for <name>.json and <name>.md")->capture_default_str();
  app.add_option("--work", s.work, "Scratch folder for the run folders and logs")->capture_default_str();
  app.add_option("--name", s.name, "Name of the results files (default: reference, or quick with --quick)");
  app.add_option("--backend", s.backends, "Run only this backend (repeat it for more; default: the manifest's)");
  app.add_option("--only", s.only, "Run only the cases whose name contains this (repeat it, or list several, for more)");
  app.add_option("--note", s.note, "Free text recorded with the results (for example what else ran)");
  app.add_flag("--quick", s.quick, "Only the manifest's quick cases and presets (two small cases per backend)");
  app.add_flag("--check", s.check,
               "Exit 1 unless the results file is complete (and, with --quick, every run converged and every "
               "baseline succeeded)");
  app.add_flag("--keep", s.keep, "Keep the leaves of every run in the work folder");
  std::string part;
  app.add_option("--part", part, "K/N: run only the cases whose index in the manifest is K-1 modulo N");
  app.add_flag("--append", s.append,
               "Merge the runs into <name>.json as it is (replacing those of the same case, backend and "
               "preset) instead of starting it anew; parts run at the same time take turns at the file");
  CLI11_PARSE(app, argc, argv);
  if (s.name.empty()) s.name = s.quick ? "quick" : "reference";
  if (!part.empty()) {
    char rest = 0;
    if (std::sscanf(part.c_str(), "%d/%d%c", &s.part, &s.parts, &rest) != 2 || s.parts < 1 || s.part < 1 ||
        s.part > s.parts) {
      std::cerr << "foliate_bench: --part takes K/N with 1 <= K <= N, not " << part << "\n";
      return 2;
    }
  }
  try {
    std::ifstream in(s.manifest);
    if (!in) throw std::runtime_error("cannot read the manifest " + s.manifest.string());
    const json manifest = json::parse(in);
    if (!fs::exists(s.foliate)) throw std::runtime_error("no foliate tool at " + s.foliate.string());
    const std::vector<Job> jobs = make_jobs(manifest, s);
    if (jobs.empty()) throw std::runtime_error("no case selected");
    Settings all_parts = s;  // the manifest's whole order, which merged runs are sorted by
    all_parts.part = all_parts.parts = 1;
    all_parts.only.clear();
    const bool with_baseline = manifest.value("defaults", json::object()).value("baseline", true);
    fs::create_directories(s.results);
    fs::create_directories(s.work);

    std::string command;
    for (int i = 0; i < argc; ++i) command += (i ? " " : "") + shell_quote(shown(argv[i]));
    json results = {{"schema", 1}, {"name", s.name}, {"created", now_utc()}, {"command", command},
                    {"quick", s.quick}, {"note", s.note}, {"manifest", shown(fs::absolute(s.manifest).string())},
                    {"machine", machine_info()}, {"tool", tool_info(s)}, {"runs", json::array()},
                    {"baselines", json::array()}};
    const auto begin = std::chrono::steady_clock::now();
    double load_min = 1e9, load_max = 0;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const Job& job = jobs[i];
      std::cerr << "[" << i + 1 << "/" << jobs.size() << "] " << job.case_name << " " << job.backend << " "
                << job.preset << " ... " << std::flush;
      const fs::path out = s.work / s.name / (job.case_name + "-" + job.backend + "-" + job.preset);
      json r = run_job(job, s, out);
      load_min = std::min(load_min, r["loadavg_before"].get<double>());
      load_max = std::max(load_max, r["loadavg_before"].get<double>());
      std::cerr << r["status"].get<std::string>() << " " << fmt(r["wall_s"].get<double>(), 1) << " s";
      if (r.contains("reason")) std::cerr << " (" << r["reason"].get<std::string>() << ")";
      if (r.contains("report")) std::cerr << (r["report"].value("converged", false) ? ", converged" : ", not converged");
      std::cerr << "\n";
      results["runs"].push_back(std::move(r));
      if (with_baseline && (i + 1 == jobs.size() || jobs[i + 1].case_name != job.case_name)) {
        // The case's last run is done: its baseline, at the fractions its runs wrote, on the same machine now.
        std::cerr << "      " << job.case_name << " offset baseline ... " << std::flush;
        json b = run_baseline(job, results["runs"], s, s.work / s.name / (job.case_name + "-baseline"));
        load_min = std::min(load_min, b["loadavg_before"].get<double>());
        load_max = std::max(load_max, b["loadavg_before"].get<double>());
        std::cerr << b["status"].get<std::string>();
        if (b.contains("time_s")) std::cerr << " " << fmt(b["time_s"].get<double>(), 1) << " s";
        if (b.contains("reason")) std::cerr << " (" << b["reason"].get<std::string>() << ")";
        std::cerr << "\n";
        if (b.contains("time_s")) {
          // Each finished run's wall time over the baseline's time: how many naive foliations one run costs (a
          // failed run's time is its limit, not its cost).
          for (json& run : results["runs"]) {
            if (run["case"] == job.case_name && run["status"] == "ok") {
              run["baseline_ratio"] = run["wall_s"].get<double>() / b["time_s"].get<double>();
            }
          }
        }
        results["baselines"].push_back(std::move(b));
      }
      // Written after every run, so an interrupted benchmark keeps what it measured.
      write_text(s.results / (s.name + ".partial.json"), results.dump(1) + "\n");
    }
    fs::remove(s.results / (s.name + ".partial.json"));
    results["total_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    results["loadavg_min"] = load_min;
    results["loadavg_max"] = load_max;
    results["loadavg_end"] = loadavg_1min();

    const fs::path json_path = s.results / (s.name + ".json");
    const fs::path md_path = s.results / (s.name + ".md");
    {
      // Parts of one manifest may finish at the same time: one at a time reads, merges and writes the file.
      const int lock = open((s.work / (s.name + ".lock")).c_str(), O_RDWR | O_CREAT, 0644);
      if (lock < 0 || flock(lock, LOCK_EX) != 0) {
        throw std::runtime_error("cannot lock " + json_path.string());
      }
      if (s.append && fs::exists(json_path)) {
        std::ifstream old_in(json_path);
        results = merge_results(json::parse(old_in), std::move(results), make_jobs(manifest, all_parts));
      }
      write_text(json_path, results.dump(1) + "\n");
      write_text(md_path, markdown(results));
      close(lock);
    }
    std::cerr << "foliate_bench: " << json_path.string() << " and " << md_path.string() << " ("
              << fmt(results["total_wall_s"].get<double>(), 0) << " s)\n";
    if (s.check) {
      // Check the file as written, not the object in memory.
      std::ifstream back(json_path);
      std::vector<std::string> cases;
      for (const Job& j : jobs) {
        if (cases.empty() || cases.back() != j.case_name) cases.push_back(j.case_name);
      }
      const std::vector<std::string> problems = check_results(json::parse(back), jobs.size(), cases.size(), s.quick);
      for (const std::string& p : problems) std::cerr << "foliate_bench: check: " << p << "\n";
      if (!problems.empty()) return 1;
      std::cerr << "foliate_bench: check passed (" << jobs.size() << " runs and " << cases.size() << " baselines complete"
                << (s.quick ? ", all converged" : "") << ")\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "foliate_bench: " << e.what() << "\n";
    return 2;
  }
}
