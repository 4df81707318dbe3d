#include "first_frame.h"

#include <cstdio>

namespace dasray::serve {

std::optional<ViewRequest> first_frame_view(const std::string& size, const ViewRequest& defaults) {
  int width = 0, height = 0;
  char end = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &width, &height, &end) != 2) return std::nullopt;
  // seq 0: the page numbers its own requests from 1.
  const nlohmann::json asked{{"type", "view"}, {"seq", 0}, {"moving", true}, {"width", width}, {"height", height}};
  return parse_client_message(asked.dump(), defaults).view;
}

}  // namespace dasray::serve
