#include "dasray/das_rule.h"

#include "dasray/error.h"

namespace dasray {

std::string das_rule_name(DasRule rule) { return rule == DasRule::bounded ? "bounded" : "paper"; }

DasRule parse_das_rule(std::string_view name, const std::string& what) {
  if (name == "paper") return DasRule::paper;
  if (name == "bounded") return DasRule::bounded;
  throw Error(ErrorKind::argument, what + " '" + std::string(name) + "': expected paper or bounded");
}

}  // namespace dasray
