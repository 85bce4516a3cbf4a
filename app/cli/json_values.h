// Numbers read from JSON inputs (batch jobs, GUI scripts, render and eval options) with their range checked
// before any conversion: nlohmann's get<int>() and get<float>() cast a double, and a cast of 1e300 to int
// or float is undefined (fuzz_batch found one). Each throws InvalidParameter naming the field (its path too).
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace hwm::cli {

// j[key] as an integer in [lo, hi], or `fallback` when absent.
inline int json_int(const nlohmann::json& j, const char* key, int fallback, int lo, int hi) {
  if (!j.contains(key)) return fallback;
  const nlohmann::json& v = j[key];
  const double x = v.is_number() ? v.get<double>() : std::nan("");
  if (!(x == std::floor(x) && x >= lo && x <= hi))
    throw InvalidParameter(std::string(key) + " must be an integer from " + std::to_string(lo) + " to " +
                               std::to_string(hi) + ", not " + v.dump(),
                           key);
  return static_cast<int>(x);
}

// A JSON value as a finite float.
inline float json_float(const nlohmann::json& v, const std::string& what) {
  const double x = v.is_number() ? v.get<double>() : std::nan("");
  if (!(std::abs(x) <= std::numeric_limits<float>::max()))
    throw InvalidParameter(what + " must be a finite number, not " + v.dump(), what);
  return static_cast<float>(x);
}

inline float json_float(const nlohmann::json& j, const char* key, float fallback) {
  return j.contains(key) ? json_float(j[key], key) : fallback;
}

// j[key] as a finite double, or `fallback` when absent.
inline double json_number(const nlohmann::json& j, const char* key, double fallback) {
  if (!j.contains(key)) return fallback;
  const nlohmann::json& v = j[key];
  const double x = v.is_number() ? v.get<double>() : std::nan("");
  if (!std::isfinite(x)) throw InvalidParameter(std::string(key) + " must be a finite number, not " + v.dump(), key);
  return x;
}

}  // namespace hwm::cli
