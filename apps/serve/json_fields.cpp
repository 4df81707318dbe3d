#include "json_fields.h"

#include <algorithm>
#include <cmath>

#include "dasray/error.h"
#include "protocol.h"

namespace dasray::serve {

using nlohmann::json;

[[noreturn]] void bad(const std::string& why) { throw Error(ErrorKind::argument, why); }

double number(const json& j, const char* key, double fallback, double lo, double hi) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return fallback;
  if (!it->is_number()) bad(std::string("'") + key + "': expected a number");
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
    bad(std::string("'") + key + "' " + std::to_string(v) + ": expected " + std::to_string(lo) + " to " +
        std::to_string(hi));
  return v;
}

std::optional<double> optional_number(const json& j, const char* key, double lo, double hi) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  return number(j, key, 0, lo, hi);
}

bool boolean(const json& j, const char* key, bool fallback) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return fallback;
  if (!it->is_boolean()) bad(std::string("'") + key + "': expected true or false");
  return it->get<bool>();
}

std::string text(const json& j, const char* key, const std::string& fallback) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return fallback;
  if (!it->is_string()) bad(std::string("'") + key + "': expected a string");
  return it->get<std::string>();
}

int side(const json& j, const char* key, int fallback) {
  const double v = number(j, key, fallback, -1e308, 1e308);
  return static_cast<int>(std::clamp(std::round(v), double(kMinSide), double(kMaxSide)));
}

std::vector<double> numbers(const json& j, const char* key, std::size_t count) {
  const json& a = j[key];
  if (!a.is_array() || a.size() != count)
    bad(std::string("'") + key + "': expected an array of " + std::to_string(count) + " numbers or null");
  std::vector<double> v;
  for (const json& x : a) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) bad(std::string("'") + key + "': expected finite numbers");
    v.push_back(x.get<double>());
  }
  return v;
}

void one_of(const std::string& value, const std::vector<std::string>& allowed, const char* what) {
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  bad(std::string("unknown ") + what + " '" + value + "': expected one of " + list);
}

}  // namespace dasray::serve
