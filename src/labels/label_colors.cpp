// Label colour tables: ITK-SNAP label description files and 3D Slicer colour tables, and the
// default palette for labels a table does not list, and the key a cached scene is kept under.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "dasray/error.h"
#include "dasray/label_map.h"

namespace dasray {
namespace {

// ITK-SNAP's first six default label colours.
constexpr float kItkSnapColours[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};

void hsv_to_rgb(double h, double s, double v, float* rgb) {
  const double c = v * s, hp = std::fmod(h, 1.0) * 6.0, x = c * (1 - std::fabs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = x;
  else if (hp < 2) r = x, g = c;
  else if (hp < 3) g = c, b = x;
  else if (hp < 4) g = x, b = c;
  else if (hp < 5) r = x, b = c;
  else r = c, b = x;
  const double m = v - c;
  rgb[0] = float(r + m), rgb[1] = float(g + m), rgb[2] = float(b + m);
}

struct LineReader {
  const std::string& source;
  int line_number;

  [[noreturn]] void fail(const std::string& field, const std::string& found, const std::string& expected) const {
    throw Error(ErrorKind::format, source + ":" + std::to_string(line_number) + ": " + field + " '" + found +
                                       "': expected " + expected);
  }
  double number(const std::string& token, const std::string& field, double lo, double hi) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || end != token.data() + token.size() || !(v >= lo && v <= hi))
      fail(field, token, "a number in " + std::to_string(int(lo)) + ".." + std::to_string(int(hi)));
    return v;
  }
  int label(const std::string& token) const {
    const double v = number(token, "label", 0, 65535);
    if (v != std::floor(v)) fail("label", token, "an integer in 0..65535");
    return int(v);
  }
};

// `IDX R G B A VIS MSH "LABEL"`: the name is the quoted tail.
LabelStyle parse_itksnap(const std::string& line, const LineReader& in) {
  const std::size_t q0 = line.find('"'), q1 = line.rfind('"');
  if (q1 == q0) in.fail("label name", line.substr(q0), "a name in double quotes");
  std::istringstream fields(line.substr(0, q0));
  std::vector<std::string> t;
  for (std::string s; fields >> s;) t.push_back(s);
  if (t.size() != 7) in.fail("fields", std::to_string(t.size()), "7 numbers before the name: IDX R G B A VIS MSH");
  LabelStyle s;
  s.label = in.label(t[0]);
  s.r = float(in.number(t[1], "R", 0, 255) / 255), s.g = float(in.number(t[2], "G", 0, 255) / 255);
  s.b = float(in.number(t[3], "B", 0, 255) / 255);
  s.opacity = float(in.number(t[4], "A", 0, 1));
  s.visible = in.number(t[5], "VIS", 0, 1) != 0;
  s.name = line.substr(q0 + 1, q1 - q0 - 1);
  return s;
}

// `IDX NAME R G B A` (0..255); Slicer writes names without spaces (underscores instead).
LabelStyle parse_slicer(const std::string& line, const LineReader& in) {
  std::istringstream fields(line);
  std::vector<std::string> t;
  for (std::string s; fields >> s;) t.push_back(s);
  // Columns past the sixth (newer Slicer versions may append more) are ignored.
  if (t.size() < 6) in.fail("fields", std::to_string(t.size()), "6: IDX NAME R G B A (Slicer) or an ITK-SNAP line");
  LabelStyle s;
  s.label = in.label(t[0]);
  s.name = t[1];
  s.r = float(in.number(t[2], "R", 0, 255) / 255), s.g = float(in.number(t[3], "G", 0, 255) / 255);
  s.b = float(in.number(t[4], "B", 0, 255) / 255);
  s.opacity = float(in.number(t[5], "A", 0, 255) / 255);
  s.visible = s.opacity > 0;
  return s;
}

}  // namespace

LabelStyle default_label_style(int label) {
  LabelStyle s;
  s.label = label;
  s.name = "label " + std::to_string(label);
  if (label <= 0) {
    s.r = s.g = s.b = 0, s.opacity = 0, s.visible = false;
    return s;
  }
  float rgb[3];
  if (label <= 6) {
    for (int i = 0; i < 3; ++i) rgb[i] = kItkSnapColours[label - 1][i];
  } else {
    hsv_to_rgb(0.618033988749895 * label, 0.75, 0.95, rgb);
  }
  s.r = rgb[0], s.g = rgb[1], s.b = rgb[2];
  return s;
}

std::string label_style_key(const LabelColors& colors) {
  std::string key;
  char buffer[96];
  for (const auto& [label, s] : colors.entries()) {
    std::snprintf(buffer, sizeof buffer, "%d:%.4f,%.4f,%.4f,%.4f,%d;", label, s.r, s.g, s.b, s.opacity, int(s.visible));
    key += buffer;
  }
  return key;
}

LabelStyle LabelColors::style(int label) const {
  const auto it = entries_.find(label);
  return it != entries_.end() ? it->second : default_label_style(label);
}

LabelColors parse_label_colors(std::string_view text, const std::string& source_name) {
  LabelColors colors;
  std::istringstream lines{std::string(text)};
  int n = 0, entries = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const LineReader in{source_name, n};
    LabelStyle s = line.find('"') != std::string::npos ? parse_itksnap(line, in) : parse_slicer(line, in);
    if (s.label == 0) s.visible = false;  // the background is never drawn
    colors.set(s);
    ++entries;
  }
  if (entries == 0) throw Error(ErrorKind::format, source_name + ": no label lines (expected ITK-SNAP or Slicer colour table lines)");
  return colors;
}

LabelColors read_label_colors(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(ErrorKind::io, path.string() + ": cannot open the label colour table");
  std::ostringstream text;
  text << file.rdbuf();
  return parse_label_colors(text.str(), path.string());
}

TransferFunction transparent_transfer_function() {
  return TransferFunction({{0.0, {0, 0, 0, 0}}, {1.0, {0, 0, 0, 0}}}, "none");
}

}  // namespace dasray
