#include "http_server.h"

#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <cstdio>
#include <deque>
#include <memory>

#include "access_policy.h"
#include "dasray/error.h"
#include "first_frame.h"
#include "frame_renderer.h"
#include "http_routes.h"
#include "protocol.h"
#include "slice_renderer.h"

namespace dasray::serve {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// A WebSocket client: reads view messages, queues one render at a time for it, and writes
// frames back. At most one frame waits to be written: a newer one replaces it.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, ServerContext& ctx) : ws_(std::move(socket)), ctx_(ctx), id_(ctx.next_client()) {
    for (ClientId& id : slice_ids_) id = ctx.next_client();
  }
  ~WsSession() { forget_all(); }

  void run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kMaxMessageBytes);
    // A frame goes out as one WebSocket frame (not Beast's default 4 KB fragments) on a socket
    // without Nagle's delay: fragments waiting for the page's delayed ACKs cost a scroll step
    // ~40 ms on localhost (bench/serve_scroll.mjs).
    ws_.auto_fragment(false);
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ec);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->read();
    });
  }

 private:
  struct Outgoing {
    std::shared_ptr<const std::string> data;
    bool binary;
    std::string kind;  // binary: "frame" or the slice's plane; a newer one of the same kind replaces it
  };

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {  // closed, reset, or a message over the size limit: drop the client
      forget_all();
      return;
    }
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    handle(text);
    read();
  }

  void handle(const std::string& text) {
    std::int64_t seq = -1;
    try {
      const ClientMessage m = parse_client_message(text, ctx_.options().view_defaults);
      if (m.type == "open") {
        if (m.open.labels) ctx_.open_labels(m.open.path);
        else ctx_.open(m.open.path);
        send(nlohmann::json{{"type", "opening"}, {"path", m.open.path}}.dump(), false);
        return;
      }
      if (m.type == "orient") {
        ctx_.reorient(m.orient);
        send(nlohmann::json{{"type", "opening"}, {"path", "reoriented"}}.dump(), false);
        return;
      }
      if (m.type == "slice" || m.type == "roi") {
        seq = m.slice.seq;
        queue_slice(m.slice, m.type == "roi");
        return;
      }
      seq = m.view.seq;
      if (m.type == "pick") return queue_pick(m.view, m.pick);
      queue_render(m.view);
    } catch (const Error& e) {
      send(error_message(seq, e.what()), false);
    }
  }

  void queue_render(const ViewRequest& view) {
    const auto received = Clock::now();
    std::weak_ptr<WsSession> weak = weak_from_this();
    auto scale = scale_;
    ctx_.queue().submit(id_, [this_ctx = &ctx_, weak, scale, view, received](const std::atomic<bool>& cancel) {
      if (weak.expired()) return;
      const auto scan = this_ctx->store().current();
      if (!scan) return;
      const double queue_ms = std::chrono::duration<double, std::milli>(Clock::now() - received).count();
      std::string message;
      bool binary = true;
      try {
        std::optional<std::string> frame = render_frame(*scan, view, *scale, cancel, queue_ms);
        if (!frame) return;  // cancelled by a newer request
        message = std::move(*frame);
      } catch (const Error& e) {
        message = error_message(view.seq, e.what());
        binary = false;
      }
      if (auto self = weak.lock()) {
        auto data = std::make_shared<const std::string>(std::move(message));
        net::post(self->ws_.get_executor(), [self, data, binary] { self->send_shared(data, binary); });
      }
    });
  }

  // A pick marches the clicked pixel's ray (surface_pick.h): on the slice worker (its own slot), so a 3D
  // render in flight is not cancelled by it.
  void queue_pick(const ViewRequest& view, const PickRequest& pick) {
    std::weak_ptr<WsSession> weak = weak_from_this();
    ctx_.slice_queue().submit(slice_ids_[4], [this_ctx = &ctx_, weak, view, pick](const std::atomic<bool>&) {
      if (weak.expired()) return;
      const auto scan = this_ctx->store().current();
      if (!scan) return;
      std::string message;
      try {
        message = pick_reply(*scan, view, pick).dump();
      } catch (const Error& e) {
        message = error_message(view.seq, e.what());
      }
      if (auto self = weak.lock()) {
        auto data = std::make_shared<const std::string>(std::move(message));
        net::post(self->ws_.get_executor(), [self, data] { self->send_shared(data, false); });
      }
    });
  }

  void forget_all() {
    ctx_.queue().forget(id_);
    for (ClientId id : slice_ids_) ctx_.slice_queue().forget(id);
  }

  // Each pane (and the ROI) has its own latest-wins slot on the slice worker, so scrolling one
  // pane never drops another pane's update.
  ClientId slice_slot(const SliceRequest& r, bool roi) const {
    if (roi) return slice_ids_[3];
    return slice_ids_[r.plane == "axial" ? 0 : r.plane == "coronal" ? 1 : 2];
  }

  void queue_slice(const SliceRequest& request, bool roi) {
    const auto received = Clock::now();
    std::weak_ptr<WsSession> weak = weak_from_this();
    ctx_.slice_queue().submit(slice_slot(request, roi), [this_ctx = &ctx_, weak, request, roi,
                                                          received](const std::atomic<bool>&) {
      if (weak.expired()) return;
      const auto scan = this_ctx->store().current();
      if (!scan) return;
      const double queue_ms = std::chrono::duration<double, std::milli>(Clock::now() - received).count();
      std::string message;
      bool binary = !roi;
      try {
        message = roi ? roi_reply(*scan, request).dump() : render_slice(*scan, request, queue_ms);
      } catch (const Error& e) {
        message = error_message(request.seq, e.what());
        binary = false;
      }
      if (auto self = weak.lock()) {
        auto data = std::make_shared<const std::string>(std::move(message));
        net::post(self->ws_.get_executor(),
                  [self, data, binary, kind = request.plane] { self->send_shared(data, binary, kind); });
      }
    });
  }

  void send(std::string text, bool binary) { send_shared(std::make_shared<const std::string>(std::move(text)), binary); }

  // `kind`: which pane a binary message is for ("frame" for 3D, else the slice's plane).
  void send_shared(std::shared_ptr<const std::string> data, bool binary, const std::string& kind = "frame") {
    // The message being written is queue_.front(); replace a waiting frame of the same pane,
    // never that one.
    if (binary) {
      for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i)
        if (queue_[i].binary && queue_[i].kind == kind) {
          queue_[i].data = std::move(data);
          return;
        }
    } else if (queue_.size() > 32) {
      return;  // a client that never reads: stop queueing error texts for it
    }
    queue_.push_back({std::move(data), binary, kind});
    if (!writing_) write();
  }

  void write() {
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(*queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    if (ec) {
      forget_all();
      queue_.clear();
      return;
    }
    queue_.pop_front();
    if (!queue_.empty()) write();
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  ServerContext& ctx_;
  ClientId id_;
  ClientId slice_ids_[5] = {};  // axial, coronal, sagittal, roi, pick
  std::shared_ptr<ResolutionGovernor> scale_ = std::make_shared<ResolutionGovernor>(make_moving_governor());
  std::deque<Outgoing> queue_;
  bool writing_ = false;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, ServerContext& ctx, std::shared_ptr<const AccessPolicy> policy)
      : stream_(std::move(socket)), ctx_(ctx), policy_(std::move(policy)) {}
  void run() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(64 * 1024);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream) return close();
    if (ec) {
      if (ec != beast::error::timeout && ec != net::error::operation_aborted) reply_error(400, "bad request");
      return;
    }
    http::request<http::string_body> request = parser_->release();
    const Target target = parse_target(std::string_view(request.target().data(), request.target().size()));
    if (!allowed(request)) return reply_error(403, "refused: this server answers only its own pages (see the server's log)");
    if (websocket::is_upgrade(request) && target.path == "/ws") {
      if (!token_ok(target, ctx_.options().token)) return reply_error(403, "missing or wrong access token");
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), ctx_)->run(std::move(request));
      return;
    }
    if (target.path == "/api/first.jpg" && request.method() == http::verb::get && token_ok(target, ctx_.options().token))
      return serve_first_frame(target, request);
    reply(route(std::string(request.method_string()), target, ctx_), request);
  }

  void reply(const Reply& reply, const http::request<http::string_body>& request, const std::string& server_timing = {}) {
    auto response = std::make_shared<http::response<http::string_body>>(http::status(reply.status), request.version());
    response->set(http::field::server, "dasray");
    response->set(http::field::content_type, reply.content_type);
    response->set(http::field::cache_control, "no-store");
    if (!server_timing.empty()) {
      // The page reads how long the render took (PerformanceResourceTiming.serverTiming); no
      // other site may even load the picture (not as an <img> of its own page either).
      response->set("Server-Timing", server_timing);
      response->set("Cross-Origin-Resource-Policy", "same-origin");
    }
    response->keep_alive(request.keep_alive());
    if (request.method() != http::verb::head) response->body() = reply.body;
    response->prepare_payload();
    write(response);
  }

  // first_frame.h: rendered on the render worker (this thread serves every socket), answered
  // here. Reached only past the Host, Origin and token checks.
  void serve_first_frame(const Target& target, const http::request<http::string_body>& request) {
    const auto size = target.query.find("size");
    const std::optional<ViewRequest> view =
        size == target.query.end() ? std::nullopt : first_frame_view(size->second, ctx_.options().view_defaults);
    if (!view) return reply({400, "application/json", R"({"error":"/api/first.jpg needs ?size=WxH"})"}, request);
    if (!has_first_frame(ctx_.store().current().get()))
      return reply({404, "application/json", R"({"error":"no first frame: no scan, or it opens with its labels"})"},
                   request);
    auto asked = std::make_shared<http::request<http::string_body>>(request);
    ctx_.queue().submit(ctx_.next_client(), [self = shared_from_this(), view = *view, asked](const std::atomic<bool>& cancel) {
      const auto scan = self->ctx_.store().current();
      Reply answer{404, "application/json", R"({"error":"the scan changed"})"};
      std::string timing;
      try {
        ResolutionGovernor scale = make_moving_governor();
        if (std::optional<RenderedView> r = scan ? render_view(*scan, view, scale, cancel, 0) : std::nullopt) {
          answer = {200, "image/jpeg", std::string(r->bytes.begin(), r->bytes.end())};
          timing = "render;dur=" + std::to_string(r->header["stats"]["render_ms"].get<double>());
        }
      } catch (const Error& e) {
        answer = {400, "application/json", nlohmann::json{{"error", e.what()}}.dump()};
      }
      net::post(self->stream_.get_executor(), [self, answer = std::move(answer), timing = std::move(timing), asked] {
        self->reply(answer, *asked, timing);
      });
    });
  }

  // The Host, Origin and Fetch Metadata checks (access_policy.h), before anything is read or upgraded; a
  // refusal is logged in one line, since the page that was refused never shows it.
  bool allowed(const http::request<http::string_body>& request) {
    // A header's value by its field or its name; nothing when absent.
    const auto header = [&](const auto& key) -> std::optional<std::string_view> {
      const auto it = request.find(key);
      if (it == request.end()) return std::nullopt;
      return std::string_view(it->value().data(), it->value().size());
    };
    const AccessDecision d = check_access(*policy_, header(http::field::host).value_or(""), header(http::field::origin),
                                          {header("Sec-Fetch-Site"), header("Sec-Fetch-Mode")});
    if (d.allowed) return true;
    beast::error_code ec;
    const auto peer = stream_.socket().remote_endpoint(ec);
    std::fprintf(stderr, "dasray serve: refused %s %s from %s: %s\n", std::string(request.method_string()).c_str(),
                 std::string(request.target().substr(0, 200)).c_str(),
                 ec ? "?" : peer.address().to_string().c_str(), d.reason.c_str());
    return false;
  }

  void reply_error(int status, const std::string& message) {
    auto response = std::make_shared<http::response<http::string_body>>(http::status(status), 11);
    response->set(http::field::content_type, "application/json");
    response->body() = nlohmann::json{{"error", message}}.dump();
    response->keep_alive(false);
    response->prepare_payload();
    write(response);
  }

  void write(std::shared_ptr<http::response<http::string_body>> response) {
    http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
      if (ec || !response->keep_alive()) return self->close();
      self->read();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  ServerContext& ctx_;
  std::shared_ptr<const AccessPolicy> policy_;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, tcp::endpoint endpoint, ServerContext& ctx) : ioc_(ioc), acceptor_(ioc), ctx_(ctx) {
    beast::error_code ec;
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec)
      throw Error(ErrorKind::io, "cannot listen on " + endpoint.address().to_string() + ":" +
                                     std::to_string(endpoint.port()) + ": " + ec.message());

    AccessPolicy policy{endpoint.address().to_string(), port(), ctx.options().allowed_hosts};
    policy_ = std::make_shared<const AccessPolicy>(std::move(policy));
  }
  unsigned short port() const { return acceptor_.local_endpoint().port(); }
  void accept() {
    acceptor_.async_accept(net::make_strand(ioc_), [self = shared_from_this()](beast::error_code ec, tcp::socket s) {
      if (ec == net::error::operation_aborted) return;
      if (!ec) std::make_shared<HttpSession>(std::move(s), self->ctx_, self->policy_)->run();
      self->accept();
    });
  }
  void close() {
    beast::error_code ec;
    acceptor_.close(ec);
  }

 private:
  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  ServerContext& ctx_;
  std::shared_ptr<const AccessPolicy> policy_;
};

}  // namespace

void run_server(ServerContext& ctx) {
  net::io_context ioc(1);
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(ctx.options().host == "localhost" ? "127.0.0.1" : ctx.options().host, ec);
  if (ec) throw Error(ErrorKind::argument, "--host '" + ctx.options().host + "': not an IP address");
  auto listener = std::make_shared<Listener>(ioc, tcp::endpoint(address, ctx.options().port), ctx);
  listener->accept();

  net::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&](beast::error_code, int signal) {
    std::fprintf(stderr, "dasray serve: signal %d, shutting down\n", signal);
    listener->close();
    ctx.stop();
    ioc.stop();
  });

  const std::string host = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  std::string url = "http://" + host + ":" + std::to_string(listener->port()) + "/";
  if (!ctx.options().token.empty()) url += "?token=" + ctx.options().token;
  std::printf("dasray serve: %s\n", url.c_str());
  std::fflush(stdout);
  ioc.run();
  ctx.stop();
}

}  // namespace dasray::serve
