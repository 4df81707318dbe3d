#pragma once
// Which step rule ray-casting DAS uses (docs/ALGORITHM.md, "The bounded rule").
#include <string>
#include <string_view>

namespace dasray {

// paper: eq. 8-9 with our d-material cap, exactly as the paper's tables are reproduced.
// bounded: the longest step whose pre-integrated segment provably stays within
// DasParams::tolerance and provably crosses no isovalue (a per-block gradient bound),
// clamped to [D1, D2]; crossings are still refined by Algorithm 1.
enum class DasRule { paper, bounded };

// "paper" / "bounded"; parse throws Error(argument) naming `what` and the valid names.
std::string das_rule_name(DasRule rule);
DasRule parse_das_rule(std::string_view name, const std::string& what = "--das-rule");

}  // namespace dasray
