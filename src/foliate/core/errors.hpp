#pragma once
// Typed exceptions of the library. The library never exits: apps/ maps each type to an exit code
// (docs/cli.md lists them).
#include <stdexcept>
#include <string>

namespace foliate {

/// Base of every error the library throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A request that makes no sense (bad option value, conflicting options). Exit 64.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// The input exists and was read, but its data cannot be foliated (open mesh, NaN, ...). Exit 65.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// The input is missing or cannot be opened. Exit 66.
class InputUnreadable : public Error {
 public:
  using Error::Error;
};

/// A numerical stage failed (factorization, non-convergence, degenerate geometry). Exit 70.
class SolverError : public Error {
 public:
  using Error::Error;
};

/// A resource bound was exceeded: the memory bound (FoliationOptions::max_memory_mb, --max-memory) or an
/// allocation that failed. Exit 70, as a solver failure: the run did not finish, and the leaves so far are kept.
class ResourceError : public SolverError {
 public:
  using SolverError::SolverError;
};

/// A flow step whose front came out unusable (folded: its enclosed volume did not grow, or self-intersecting),
/// which a smaller step may avoid: the driver takes the step back and retries it with less injection
/// (flow/driver.hpp). Exit 70 when the retries run out.
class StepRejected : public SolverError {
 public:
  using SolverError::SolverError;
};

/// An output file or folder cannot be created. Exit 73.
class OutputError : public Error {
 public:
  using Error::Error;
};

/// Reading or writing failed part-way. Exit 74.
class IoError : public Error {
 public:
  using Error::Error;
};

/// The user interrupted a long stage (Ctrl-C). Exit 130.
class Interrupted : public Error {
 public:
  using Error::Error;
};

}  // namespace foliate
