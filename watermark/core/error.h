// Typed errors carrying a message a user can act on: the file, the problem, the first offending element.
#pragma once

#include <stdexcept>
#include <string>

namespace hwm {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Unreadable, malformed or unsupported mesh files, and meshes the library cannot take (NaN, non-manifold...).
class MeshError : public Error {
 public:
  using Error::Error;
};

// The mesh has no (or not enough) 1-to-4 subdivision connectivity for what was asked.
class NotSemiregularError : public Error {
 public:
  using Error::Error;
};

// A payload that does not fit, a parameter out of range, a key that cannot be read.
class ParameterError : public Error {
 public:
  using Error::Error;
};

// A value refused by the parameter table (schemes/parameters.h), or an unknown or malformed option: the
// caller's mistake, found before any work. The command line exits with 2 for it (docs/cli.md).
class InvalidParameter : public ParameterError {
 public:
  using ParameterError::ParameterError;
};

// Long work stopped through Progress's stop token.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace hwm
