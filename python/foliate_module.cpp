// The Python module foliate (docs/python.md): foliate(), inspect(), read_mesh() and write_mesh() over the
// library, with meshes as numpy arrays, report.json's document as a dict and the library's typed errors as
// Python exceptions that carry the CLI's exit codes.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"
#include "foliate/core/version.hpp"
#include "foliate/input/io.hpp"
#include "foliate/pipeline/foliation.hpp"
#include "foliate/pipeline/inspect.hpp"
#include "foliate/pipeline/report.hpp"

namespace py = pybind11;

namespace foliate::python {
namespace {

/// The Python classes of the library's errors, created once at import; the module keeps them alive.
struct ErrorClasses {
  PyObject* error = nullptr;
  PyObject* usage = nullptr;
  PyObject* invalid_input = nullptr;
  PyObject* input_unreadable = nullptr;
  PyObject* solver = nullptr;
  PyObject* resource = nullptr;
  PyObject* output = nullptr;
  PyObject* io = nullptr;
  PyObject* interrupted = nullptr;
};
ErrorClasses errors;

PyObject* add_error_class(py::module_& m, const char* name, PyObject* bases, int exit_code, const char* doc) {
  const std::string qualified = std::string("foliate.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!cls) throw py::error_already_set();
  py::handle(cls).attr("exit_code") = exit_code;
  m.add_object(name, py::handle(cls));
  return cls;
}

/// Raises `cls(message)` with `result` (the leaves so far) as its attribute `result`.
[[noreturn]] void raise_with_result(PyObject* cls, const std::string& message, const py::object& result) {
  py::object e = py::reinterpret_steal<py::object>(PyObject_CallFunction(cls, "s", message.c_str()));
  if (!e) throw py::error_already_set();
  e.attr("result") = result;
  PyErr_SetObject(cls, e.ptr());
  throw py::error_already_set();
}

/// Lets Ctrl-C stop a run that holds no GIL. Python's C-level SIGINT handler only marks the signal; the
/// Python-level handler (KeyboardInterrupt by default) runs when the main thread calls PyErr_CheckSignals.
/// So polls from the thread that started the run take the GIL briefly and call it; an exception the handler
/// raises is kept and the run stops. Polls from other threads (the Mesh_3 watcher, TBB workers) only read
/// the flag: Python runs signal handlers on the main thread alone.
class PythonInterrupter : public Interrupter {
 public:
  bool wasInterrupted(int) override {
    if (stop_.load(std::memory_order_relaxed)) return true;
    if (std::this_thread::get_id() != owner_) return false;
    // Stages poll in inner loops; taking the GIL at every poll would slow them down for nothing.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check_ < std::chrono::milliseconds(20)) return false;
    last_check_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      pending_ = py::error_already_set();
      stop_.store(true, std::memory_order_relaxed);
    }
    return stop_.load(std::memory_order_relaxed);
  }

  /// With the GIL held, after the run: raises what the signal handler raised, if it raised. A
  /// KeyboardInterrupt becomes foliate.Interrupted (a KeyboardInterrupt too) with the leaves so far.
  void raise_pending(const py::object& result) {
    if (!pending_) return;
    py::error_already_set e = std::move(*pending_);
    pending_.reset();
    if (e.matches(PyExc_KeyboardInterrupt)) {
      raise_with_result(errors.interrupted, "interrupted (Ctrl-C); the exception's result holds the leaves so far",
                        result);
    }
    throw e;
  }

 private:
  std::thread::id owner_ = std::this_thread::get_id();
  std::chrono::steady_clock::time_point last_check_{};
  std::atomic<bool> stop_{false};
  std::optional<py::error_already_set> pending_;
};

py::array_t<double> vertices_array(const std::vector<Vec3>& vertices) {
  py::array_t<double> a({py::ssize_t(vertices.size()), py::ssize_t(3)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    for (int c = 0; c < 3; ++c) w(py::ssize_t(i), c) = vertices[i][c];
  }
  return a;
}

py::array_t<std::int32_t> faces_array(const std::vector<Face>& faces) {
  py::array_t<std::int32_t> a({py::ssize_t(faces.size()), py::ssize_t(3)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int c = 0; c < 3; ++c) w(py::ssize_t(i), c) = faces[i][std::size_t(c)];
  }
  return a;
}

/// The mesh of two array-likes: vertices (n, 3) of numbers, faces (m, 3) of integers. Shape and dtype errors
/// are ValueError and TypeError, as numpy's own; what the values mean (indices out of range, an open
/// surface) is for the validation to judge.
SurfaceMesh to_mesh(const py::handle& vertices, const py::handle& faces) {
  const py::module_ np = py::module_::import("numpy");
  const py::array v = np.attr("asarray")(vertices, "float64");
  const py::array f = np.attr("asarray")(faces);
  if (v.ndim() != 2 || v.shape(1) != 3) throw py::value_error("vertices must have shape (n, 3)");
  if (f.ndim() != 2 || f.shape(1) != 3) throw py::value_error("faces must have shape (m, 3)");
  const char kind = f.dtype().kind();
  if (f.size() > 0 && kind != 'i' && kind != 'u') throw py::type_error("faces must be an integer array");
  // The converted arrays must outlive the views into them.
  const auto v64 = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  const auto f64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(f);
  const auto vc = v64.unchecked<2>();
  const auto fc = f64.unchecked<2>();
  SurfaceMesh mesh;
  mesh.vertices.resize(std::size_t(vc.shape(0)));
  for (py::ssize_t i = 0; i < vc.shape(0); ++i) mesh.vertices[std::size_t(i)] = Vec3(vc(i, 0), vc(i, 1), vc(i, 2));
  mesh.faces.resize(std::size_t(fc.shape(0)));
  for (py::ssize_t i = 0; i < fc.shape(0); ++i) {
    for (int c = 0; c < 3; ++c) {
      const std::int64_t index = fc(i, c);
      // Wider indices would wrap into valid ones; the validation judges every index that fits.
      if (index < std::numeric_limits<int>::min() || index > std::numeric_limits<int>::max()) {
        throw py::value_error("face " + std::to_string(i) + " has index " + std::to_string(index) +
                              ", beyond 32 bits");
      }
      mesh.faces[std::size_t(i)][std::size_t(c)] = int(index);
    }
  }
  return mesh;
}

std::optional<Vec3> to_point(const py::object& point) {
  if (point.is_none()) return std::nullopt;
  const py::array p = py::module_::import("numpy").attr("asarray")(point, "float64");
  if (p.size() != 3) throw py::value_error("injection must be three coordinates (x, y, z)");
  const auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(p.attr("reshape")(3));
  return Vec3(c.at(0), c.at(1), c.at(2));
}

using Setter = std::function<void(const py::handle&)>;

[[noreturn]] void wrong_type(const std::string& key, const char* wanted, const py::handle& value) {
  throw py::type_error("option " + key + " must be " + wanted + ", got " +
                       std::string(py::str(py::type::of(value).attr("__name__"))));
}

/// One option's value from Python, with the type the option struct holds: bools must be bools, integers
/// integers (numpy's too), reals any number but a bool.
template <class T>
T cast_option(const std::string& key, const py::handle& value) {
  PyObject* p = value.ptr();
  if constexpr (std::is_same_v<T, bool>) {
    if (!PyBool_Check(p) && !py::isinstance(value, py::module_::import("numpy").attr("bool_"))) {
      wrong_type(key, "a bool", value);
    }
    return PyObject_IsTrue(p) == 1;
  } else if constexpr (std::is_integral_v<T>) {
    if (PyBool_Check(p) || !PyIndex_Check(p)) wrong_type(key, "an integer", value);
    const long long x = PyLong_AsLongLong(py::reinterpret_steal<py::object>(PyNumber_Index(p)).ptr());
    if (PyErr_Occurred()) throw py::error_already_set();
    if (x < (long long)std::numeric_limits<T>::min() ||
        (x > 0 && (unsigned long long)x > (unsigned long long)std::numeric_limits<T>::max())) {
      throw UsageError("option " + key + " = " + std::to_string(x) + " does not fit its integer type");
    }
    return T(x);
  } else {
    if (PyBool_Check(p) || !(PyFloat_Check(p) || PyIndex_Check(p) || PyObject_HasAttrString(p, "__float__"))) {
      wrong_type(key, "a number", value);
    }
    const double x = PyFloat_AsDouble(p);
    if (PyErr_Occurred()) throw py::error_already_set();
    return T(x);
  }
}

/// The Python key of a backend option: its CLI flag without the dashes, e.g. --fem-eps1 -> fem_eps1.
std::string key_of_flag(const char* flag) {
  std::string key = flag;
  key.erase(0, key.find_first_not_of('-'));
  for (char& c : key) {
    if (c == '-') c = '_';
  }
  return key;
}

/// Adds a setter per entry of a backend's option table (flow/option_table.hpp).
struct SetterAdder {
  std::map<std::string, Setter>& setters;
  template <class T>
  void operator()(const OptionSpec& spec, T& value) const {
    const std::string key = key_of_flag(spec.flag);
    setters[key] = [key, target = &value](const py::handle& v) { *target = cast_option<T>(key, v); };
  }
  template <class E>
  void operator()(const OptionSpec& spec, E& value, const OptionChoices<E>& choices) const {
    const std::string key = key_of_flag(spec.flag);
    setters[key] = [key, target = &value, choices](const py::handle& v) {
      if (!py::isinstance<py::str>(v)) wrong_type(key, "a string", v);
      const std::string name = py::cast<std::string>(v);
      std::string names;
      for (const auto& [choice, e] : choices) {
        if (name == choice) {
          *target = e;
          return;
        }
        names += std::string(names.empty() ? "" : ", ") + choice;
      }
      throw UsageError("option " + key + " = '" + name + "' must be one of " + names);
    };
  }
};

/// Every keyword foliate() takes besides its named parameters: the flow and leaf options under the CLI's
/// names, and both backends' tables. TypeError for any other key, as Python says of an unexpected argument.
void apply_options(FoliationOptions& o, const py::kwargs& kwargs) {
  std::map<std::string, Setter> setters;
  auto add = [&setters](const std::string& key, auto* target) {
    using T = std::remove_pointer_t<decltype(target)>;
    setters[key] = [key, target](const py::handle& v) { *target = cast_option<T>(key, v); };
  };
  add("margin", &o.frame.margin);
  add("leaf_edge", &o.leaf_edge_length);
  add("leaf_faces", &o.simplify.target_faces);
  add("contain_leaves", &o.contain_leaves);
  add("contain_gap", &o.containment.gap);
  add("max_memory", &o.max_memory_mb);
  add("self_intersection_check", &o.validation.check_self_intersections);
  add("flatten_folds", &o.validation.flatten_folds);
  add("repair", &o.repair.enabled);
  add("resume", &o.checkpoint.resume);
  setters["state_dir"] = [&o](const py::handle& v) {
    if (!py::isinstance<py::str>(v) && !py::hasattr(v, "__fspath__")) wrong_type("state_dir", "a path", v);
    o.checkpoint.dir = py::cast<std::string>(py::module_::import("os").attr("fspath")(v));
  };
  visit_options(o.flow, SetterAdder{setters});
  visit_options(o.fem, SetterAdder{setters});
  visit_options(o.levelset, SetterAdder{setters});
  for (const auto& [k, v] : kwargs) {
    const std::string key = py::cast<std::string>(k);
    const auto it = setters.find(key);
    if (it == setters.end()) throw py::type_error("foliate() got an unexpected keyword argument '" + key + "'");
    it->second(v);
  }
}

/// What foliate() returns, as plain holders: their arrays and dicts are made once, so every attribute access
/// gives the same object (a numpy view into a C++ mesh would die with the Foliation).
struct PyLeaf {
  int index = 0, step = 0, genus = 0;
  double time = 0, volume = 0, inverted_volume = 0, injected_volume = 0;
  py::array vertices, faces;
};

struct PyFoliation {
  py::list leaves;
  py::dict report;
  bool converged = false;
  std::string stop_reason;
  py::array injection_point;
};

py::object to_python(const Foliation& f, const FoliationOptions& options, double seconds) {
  PyFoliation r;
  for (const Leaf& leaf : f.leaves) {
    PyLeaf l;
    l.index = leaf.index;
    l.step = leaf.step;
    l.genus = leaf.genus;
    l.time = leaf.time;
    l.volume = leaf.volume;
    l.inverted_volume = leaf.inverted_volume;
    l.injected_volume = leaf.injected_volume;
    l.vertices = vertices_array(leaf.mesh.vertices);
    l.faces = faces_array(leaf.mesh.faces);
    r.leaves.append(py::cast(std::move(l)));
  }
  RunOutputOptions out;
  out.input_name = "arrays";
  r.report = py::module_::import("json").attr("loads")(report_json(f, options, out, seconds));
  r.converged = f.flow.converged;
  r.stop_reason = to_string(f.flow.stop_reason);
  r.injection_point = vertices_array({f.injection_point}).attr("reshape")(3);
  return py::cast(std::move(r));
}

py::object run(const py::handle& vertices, const py::handle& faces, const std::string& backend, int leaves,
               const py::object& injection, const py::kwargs& kwargs) {
  FoliationOptions options;
  options.backend = backend;
  options.leaves = leaves;
  options.injection_point = to_point(injection);
  apply_options(options, kwargs);
  SurfaceMesh mesh = to_mesh(vertices, faces);

  PythonInterrupter interrupter;
  Foliation f;
  const auto begin = std::chrono::steady_clock::now();
  {
    py::gil_scoped_release nogil;
    f = foliate_mesh(std::move(mesh), options, interrupter);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  py::object result = to_python(f, options, seconds);
  interrupter.raise_pending(result);
  if (f.stop.reason == StopReason::Interrupted) {
    raise_with_result(errors.interrupted, "interrupted; the exception's result holds the leaves so far", result);
  }
  if (f.stop.reason == StopReason::MaxMemory) {
    raise_with_result(errors.resource, f.stop.error + "; the exception's result holds the leaves so far", result);
  }
  if (f.flow.stop_reason == StopReason::SolverError) {
    raise_with_result(errors.solver, "solver failure: " + f.flow.error + "; the exception's result holds the leaves so far",
                      result);
  }
  return result;
}

py::object inspect(const py::handle& vertices, const py::handle& faces, const py::object& injection,
                   bool self_intersection_check, bool flatten_folds, bool repair) {
  InspectOptions options;
  options.injection_point = to_point(injection);
  options.validation.check_self_intersections = self_intersection_check;
  options.validation.flatten_folds = flatten_folds;
  options.repair.enabled = repair;
  SurfaceMesh mesh = to_mesh(vertices, faces);
  std::string json;
  PythonInterrupter interrupter;
  bool interrupted = false;
  {
    py::gil_scoped_release nogil;
    try {
      json = inspect_json(std::move(mesh), options, "", interrupter);
    } catch (const Interrupted&) {
      interrupted = true;  // during --repair
    }
  }
  if (interrupted) {
    interrupter.raise_pending(py::none());
    raise_with_result(errors.interrupted, "interrupted during the repair", py::none());
  }
  return py::module_::import("json").attr("loads")(json);
}

std::string path_text(const py::object& path) {
  return py::cast<std::string>(py::module_::import("os").attr("fspath")(path));
}

py::tuple read_mesh_file(const py::object& path) {
  const std::string p = path_text(path);
  SurfaceMesh mesh;
  {
    py::gil_scoped_release nogil;
    mesh = read_mesh(p);
  }
  return py::make_tuple(vertices_array(mesh.vertices), faces_array(mesh.faces));
}

void write_mesh_file(const py::object& path, const py::handle& vertices, const py::handle& faces) {
  const std::string p = path_text(path);
  const SurfaceMesh mesh = to_mesh(vertices, faces);
  py::gil_scoped_release nogil;
  write_mesh(p, mesh);
}

}  // namespace
}  // namespace foliate::python

PYBIND11_MODULE(foliate, m) {
  using namespace foliate::python;
  namespace f = foliate;
  // Every docstring begins with the Python signature; pybind11's own would repeat it in C++ types.
  py::options docstrings;
  docstrings.disable_function_signatures();
  m.doc() = "Foliate the interior of a closed triangle mesh into nested leaves (docs/python.md).";
  m.attr("__version__") = f::version();

  // The base's exit code is the CLI's for an error of no more specific class.
  errors.error = add_error_class(m, "Error", PyExc_Exception, 70,
                                 "Base of every error foliate raises on purpose; exit_code is the CLI's.");
  errors.usage = add_error_class(m, "UsageError", errors.error, 64, "A bad option value or conflicting options.");
  errors.invalid_input = add_error_class(m, "InvalidInput", errors.error, 65,
                                         "The mesh cannot be foliated (open, non-manifold, NaN, ...).");
  errors.input_unreadable =
      add_error_class(m, "InputUnreadable", errors.error, 66, "The input file is missing or cannot be opened.");
  errors.solver = add_error_class(m, "SolverError", errors.error, 70,
                                  "A numerical stage failed; from foliate(), result holds the leaves so far.");
  errors.resource = add_error_class(m, "ResourceError", errors.solver, 70,
                                    "The memory bound (max_memory) was exceeded or an allocation failed; from "
                                    "foliate(), result holds the leaves so far.");
  errors.output = add_error_class(m, "OutputError", errors.error, 73, "An output file cannot be created.");
  errors.io = add_error_class(m, "IoError", errors.error, 74, "Reading or writing failed part-way.");
  // Also a KeyboardInterrupt, so that code written for Ctrl-C (and `except Exception`, which lets it through)
  // treats it as one.
  const py::tuple interrupted_bases = py::make_tuple(py::handle(errors.error), py::handle(PyExc_KeyboardInterrupt));
  errors.interrupted = add_error_class(m, "Interrupted", interrupted_bases.ptr(), 130,
                                       "Ctrl-C stopped a run; from foliate(), result holds the leaves so far. "
                                       "Also a KeyboardInterrupt.");
  // foliate() sets `result` on the instances it raises; the class attribute makes it None on the others.
  py::handle(errors.solver).attr("result") = py::none();
  py::handle(errors.resource).attr("result") = py::none();
  py::handle(errors.interrupted).attr("result") = py::none();

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const f::UsageError& e) {
      PyErr_SetString(errors.usage, e.what());
    } catch (const f::InvalidInput& e) {
      PyErr_SetString(errors.invalid_input, e.what());
    } catch (const f::InputUnreadable& e) {
      PyErr_SetString(errors.input_unreadable, e.what());
    } catch (const f::ResourceError& e) {
      PyErr_SetString(errors.resource, e.what());
    } catch (const f::SolverError& e) {
      PyErr_SetString(errors.solver, e.what());
    } catch (const f::OutputError& e) {
      PyErr_SetString(errors.output, e.what());
    } catch (const f::IoError& e) {
      PyErr_SetString(errors.io, e.what());
    } catch (const f::Interrupted& e) {
      PyErr_SetString(errors.interrupted, e.what());
    } catch (const f::Error& e) {
      PyErr_SetString(errors.error, e.what());
    }
  });

  py::class_<PyLeaf>(m, "Leaf", "One leaf: a closed surface in the input's coordinates, outermost is index 0.")
      .def_readonly("index", &PyLeaf::index, "0 is the input boundary; outermost to innermost")
      .def_readonly("step", &PyLeaf::step, "the flow step that produced it")
      .def_readonly("time", &PyLeaf::time, "the flow's time at that step")
      .def_readonly("volume", &PyLeaf::volume, "enclosed volume, input coordinates")
      .def_readonly("genus", &PyLeaf::genus)
      .def_readonly("inverted_volume", &PyLeaf::inverted_volume, "enclosed volume in the inverted domain")
      .def_readonly("injected_volume", &PyLeaf::injected_volume, "volume injected up to this step, inverted domain")
      .def_readonly("vertices", &PyLeaf::vertices, "float64 array (n, 3)")
      .def_readonly("faces", &PyLeaf::faces, "int32 array (m, 3), counter-clockwise seen from outside")
      .def("__repr__", [](const PyLeaf& l) {
        return "<foliate.Leaf " + std::to_string(l.index) + ": step " + std::to_string(l.step) + ", volume " +
               std::string(py::str(py::float_(l.volume))) + ", genus " + std::to_string(l.genus) + ", " +
               std::to_string(l.vertices.shape(0)) + " vertices>";
      });
  py::class_<PyFoliation>(m, "Foliation", "The result of foliate(): the leaves and the report.")
      .def_readonly("leaves", &PyFoliation::leaves, "list of Leaf, outermost (the input) to innermost")
      .def_readonly("report", &PyFoliation::report, "report.json's document (docs/report.md) as a dict")
      .def_readonly("converged", &PyFoliation::converged)
      .def_readonly("stop_reason", &PyFoliation::stop_reason,
                    "report.json's stop_reason (docs/report.md): sphericity when converged")
      .def_readonly("injection_point", &PyFoliation::injection_point, "float64 array (3,), input coordinates")
      .def("__repr__", [](const PyFoliation& r) {
        return "<foliate.Foliation: " + std::to_string(py::len(r.leaves)) + " leaves, " +
               (r.converged ? std::string("converged") : "not converged: " + r.stop_reason) + ">";
      });

  m.def("foliate", &run, py::arg("vertices"), py::arg("faces"), py::arg("backend") = "fem", py::arg("leaves") = 10,
        py::arg("injection") = py::none(),
        "foliate(vertices, faces, backend='fem', leaves=10, injection=None, **options) -> Foliation\n\n"
        "Foliates the solid bounded by the closed mesh (vertices (n, 3), faces (m, 3)) with the backend 'fem' or\n"
        "'levelset' into `leaves` nested leaves (0 keeps every step) around `injection` (default: a deep interior\n"
        "point). `options` are the CLI's flags without the dashes, '-' as '_': the flow's (dtau, alpha,\n"
        "sphericity, max_steps, time_budget, ...), margin, leaf_edge, leaf_faces, contain_leaves, contain_gap,\n"
        "max_memory (MiB), self_intersection_check, flatten_folds, repair, state_dir and resume (a stored flow state),\n"
        "and every fem_* and ls_* backend option (docs/python.md). The GIL is released during\n"
        "the run; Ctrl-C raises foliate.Interrupted.");
  m.def("inspect", &inspect, py::arg("vertices"), py::arg("faces"), py::arg("injection") = py::none(),
        py::arg("self_intersection_check") = true, py::arg("flatten_folds") = true, py::arg("repair") = false,
        "inspect(vertices, faces, injection=None, self_intersection_check=True, flatten_folds=True, repair=False)\n"
        "-> dict\n\n"
        "Validates the mesh and returns what `foliate inspect` prints: repairs, warnings, counts, genus, volume,\n"
        "bounding box, the injection point (the default one unless given) and the inverted domain; with\n"
        "repair=True an invalid mesh is repaired as `foliate inspect --repair` does (input_repair says how).");
  m.def("read_mesh", &read_mesh_file, py::arg("path"),
        "read_mesh(path) -> (vertices float64 (n, 3), faces int32 (m, 3)) from an .obj, .off, .ply or .stl file.");
  m.def("write_mesh", &write_mesh_file, py::arg("path"), py::arg("vertices"), py::arg("faces"),
        "write_mesh(path, vertices, faces): writes an .obj, .off, .ply or .stl file (chosen by the extension).");
}
