#include "foliate/flow/checkpoint.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/sha256.hpp"

namespace foliate {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMagic = "foliate flow state";
// Raised whenever the content of any state file changes; a state of another version is refused, not guessed.
constexpr std::uint32_t kFormatVersion = 1;

std::string numbered(const char* stem, std::size_t k, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%04zu.%s", stem, k, ext);
  return name;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  write_file_atomically(path, [&](std::ostream& o) { o.write(bytes.data(), std::streamsize(bytes.size())); });
}

StateReader read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputUnreadable("cannot open " + path.string());
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputUnreadable("cannot read " + path.string());
  return StateReader(std::move(bytes), path.string());
}

void put_step(StateWriter& w, const FlowStep& s) {
  w.put(s.step);
  for (double v : {s.time, s.injection_rate, s.injected_volume, s.inverted_volume, s.original_volume, s.rho,
                   s.sphericity})
    w.put(v);
  w.put(s.rejected);
  w.put(std::uint64_t(s.surgeries.size()));
  for (const SurgeryEvent& e : s.surgeries) put_event(w, e);
}

FlowStep get_step(StateReader& r) {
  FlowStep s;
  r.get(s.step);
  for (double* v : {&s.time, &s.injection_rate, &s.injected_volume, &s.inverted_volume, &s.original_volume, &s.rho,
                    &s.sphericity})
    r.get(*v);
  r.get(s.rejected);
  for (auto n = r.get<std::uint64_t>(); n > 0; --n) s.surgeries.push_back(get_event(r));
  return s;
}

}  // namespace

std::string flow_fingerprint(const FlowBackend& backend, const SurfaceMesh& inverted_boundary,
                             const FlowOptions& options) {
  StateWriter w;
  w.put(backend.name());
  w.put(backend.option_values());
  FlowOptions o = options;
  o.max_steps = 0;
  o.time_budget_s = 0;
  w.put(option_table_values(o));
  w.put(inverted_boundary);
  return sha256_hex(w.bytes());
}

std::size_t write_checkpoint(const fs::path& dir, const std::string& fingerprint, const DriverState& state,
                             const FlowBackend& backend, std::size_t stored_steps) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create the state folder " + dir.string() + ": " + ec.message());
  for (std::size_t k = stored_steps; k < state.steps.size(); ++k) {
    StateWriter w;
    w.put(state.steps[k].surface);
    write_bytes(dir / numbered("step", k, "mesh"), w.bytes());
  }
  const std::size_t last = state.steps.size() - 1;
  {
    StateWriter w;
    backend.write_state(w);
    write_bytes(dir / numbered("backend", last, "state"), w.bytes());
  }
  StateWriter w;
  w.put(std::string(kMagic));
  w.put(kFormatVersion);
  w.put(fingerprint);
  w.put(backend.name());
  w.put(std::uint64_t(state.steps.size()));
  for (const FlowStep& s : state.steps) put_step(w, s);
  w.put(state.gain);
  w.put(state.q_cap);
  w.put(state.rejected);
  w.put(state.over_bound);
  w.put(state.stats);
  write_bytes(dir / "flow.state", w.bytes());
  // Committed: the backend states of earlier steps are no longer named by flow.state.
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("backend_", 0) == 0 && name != numbered("backend", last, "state")) fs::remove(entry.path(), ec);
  }
  return state.steps.size();
}

DriverState read_checkpoint(const fs::path& dir, const std::string& fingerprint, FlowBackend& backend,
                            Interrupter& interrupter) {
  if (!has_checkpoint(dir)) throw InputUnreadable(dir.string() + " holds no stored flow state (no flow.state)");
  StateReader r = read_bytes(dir / "flow.state");
  if (r.get<std::string>() != kMagic) r.fail("it is not a flow state");
  if (const auto version = r.get<std::uint32_t>(); version != kFormatVersion) {
    throw InvalidInput((dir / "flow.state").string() + " is a state of format version " + std::to_string(version) +
                       "; this foliate reads version " + std::to_string(kFormatVersion));
  }
  const std::string stored = r.get<std::string>(), name = r.get<std::string>();
  if (name != backend.name() || stored != fingerprint) {
    throw UsageError("the state in " + dir.string() + " is of another flow (" + name +
                     " backend): a run resumes only with its own input and options");
  }
  DriverState s;
  const auto n = r.get<std::uint64_t>();
  if (n == 0) r.fail("it holds no step");
  for (std::uint64_t k = 0; k < n; ++k) s.steps.push_back(get_step(r));
  r.get(s.gain);
  r.get(s.q_cap);
  r.get(s.rejected);
  r.get(s.over_bound);
  r.get(s.stats);
  r.expect_end();
  for (std::size_t k = 0; k < s.steps.size(); ++k) {
    check_interrupt(interrupter, "reading the stored flow state");
    StateReader m = read_bytes(dir / numbered("step", k, "mesh"));
    m.get(s.steps[k].surface);
    m.expect_end();
  }
  StateReader b = read_bytes(dir / numbered("backend", s.steps.size() - 1, "state"));
  backend.read_state(b, interrupter);
  b.expect_end();
  return s;
}

bool has_checkpoint(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "flow.state", ec);
}

void link_checkpoint(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) throw OutputError("cannot create the state folder " + to.string() + ": " + ec.message());
  for (const auto& entry : fs::directory_iterator(from)) {
    if (!entry.is_regular_file()) continue;
    const fs::path target = to / entry.path().filename();
    fs::remove(target, ec);
    fs::create_hard_link(entry.path(), target, ec);
    if (ec) fs::copy_file(entry.path(), target, fs::copy_options::overwrite_existing, ec);
    if (ec) throw OutputError("cannot put " + entry.path().string() + " into " + to.string() + ": " + ec.message());
  }
}

}  // namespace foliate
