// Typed errors carrying a message a user can act on: the file, the problem, the first offending element.
// One type per meaning: InvalidParameter is the caller's mistake found before any work (a usage error: the
// command line exits 2), every other Error is a failure of the work itself (exit 1). engine/, which knows no
// watermark, throws std::invalid_argument; app/ turns it into InvalidParameter where it calls engine/.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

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

// A payload that does not fit the mesh, a key that cannot be read: the request is well formed, the work cannot
// do it.
class ParameterError : public Error {
 public:
  using Error::Error;
};

// A value refused by the parameter table (schemes/parameters.h), an unknown or malformed option or JSON field,
// a wrong count of arguments: the caller's mistake, found before any work. The command line exits with 2 for it
// (docs/cli.md). `field` is the path of what was refused where it is known ("epsilon_rob", "remesh.levels",
// "renders[2].camera"), empty otherwise; the message names it too.
class InvalidParameter : public ParameterError {
 public:
  explicit InvalidParameter(const std::string& message, std::string field = "")
      : ParameterError(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }
  // The same error one level down: `where` ("JOB", "script action 3") in front of the message, and `parent`
  // ("remesh") in front of both the message's field and the path.
  InvalidParameter within(const std::string& where, const std::string& parent = "") const {
    const std::string path = parent.empty() ? field_ : field_.empty() ? parent : parent + "." + field_;
    const std::string text = (parent.empty() ? std::string() : parent + ".") + what();
    return InvalidParameter(where.empty() ? text : where + ": " + text, path);
  }
  // The same message with `parent` in front of the path only (a job's "params" object).
  InvalidParameter under(const std::string& parent) const {
    return InvalidParameter(what(), field_.empty() ? parent : parent + "." + field_);
  }

 private:
  std::string field_;
};

// Long work stopped through Progress's stop token.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace hwm
