#pragma once
// Reading the fields of a client message (protocol.h): each one checked for type and range, with
// a one-line Error(argument) naming the field. Absent or null fields take the fallback.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dasray::serve {

[[noreturn]] void bad(const std::string& why);
double number(const nlohmann::json& j, const char* key, double fallback, double lo, double hi);
std::optional<double> optional_number(const nlohmann::json& j, const char* key, double lo, double hi);
bool boolean(const nlohmann::json& j, const char* key, bool fallback);
std::string text(const nlohmann::json& j, const char* key, const std::string& fallback);
// Absurd sizes are clamped to [kMinSide, kMaxSide], not refused: a browser window can be anything.
int side(const nlohmann::json& j, const char* key, int fallback);
// Exactly `count` finite numbers.
std::vector<double> numbers(const nlohmann::json& j, const char* key, std::size_t count);
void one_of(const std::string& value, const std::vector<std::string>& allowed, const char* what);

}  // namespace dasray::serve
