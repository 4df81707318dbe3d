#pragma once
// The network side (Boost.Beast): an acceptor, HTTP sessions answering through route(), and
// WebSocket sessions that queue renders and stream frames back. One I/O thread; rendering
// happens on the RenderQueue's worker. SIGINT/SIGTERM stop it cleanly.
#include "server_context.h"

namespace dasray::serve {

// Binds, prints the URL (with the token when one is required) and serves until a signal
// arrives. Throws Error(io) when the address cannot be bound.
void run_server(ServerContext& ctx);

}  // namespace dasray::serve
