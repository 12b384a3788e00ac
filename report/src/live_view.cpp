#include "report/live_view.hpp"

#include <httplib.h>
#include <sys/socket.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "report_page.hpp"

namespace report {

struct LiveView::Impl {
  Options options;
  httplib::Server server;
  std::thread thread;
  int port = -1;
  mutable std::mutex mutex;
  nlohmann::json payload;   // the latest data, with "live" and "version"
  std::string payloadText;  // payload dumped once per update, not once per poll
  std::atomic<std::uint64_t> version{0};
};

namespace {
constexpr const char* kLoopback = "127.0.0.1";
}

LiveView::LiveView(Options options) : impl_(std::make_unique<Impl>()) {
  if (options.port < 0 || options.port > 65535)
    throw std::invalid_argument("live view: port " + std::to_string(options.port) +
                                " outside 0..65535");
  impl_->options = options;
  update(ReportData{});
}

LiveView::~LiveView() { stop(); }

void LiveView::update(const ReportData& data) {
  nlohmann::json payload = reportPayload(data, impl_->options.report);
  payload["live"] = true;
  std::lock_guard lock(impl_->mutex);  // one version per update, also from several threads
  payload["version"] = impl_->version + 1;
  impl_->payloadText = payload.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  impl_->payload = std::move(payload);
  ++impl_->version;
}

void LiveView::start() {
  if (impl_->thread.joinable()) return;
  auto& server = impl_->server;
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  server.set_keep_alive_max_count(20);
  server.set_payload_max_length(1 << 16);  // the page only ever GETs
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, which would let a second
  // mission share the port and answer half of the first one's polls.
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  server.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(impl_->mutex);
    res.set_content(detail::renderPage(impl_->payload), "text/html; charset=utf-8");
  });
  server.Get("/data.json", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(impl_->mutex);
    res.set_header("Cache-Control", "no-store");
    res.set_content(impl_->payloadText, "application/json");
  });
  const int port = impl_->options.port == 0 ? server.bind_to_any_port(kLoopback)
                   : server.bind_to_port(kLoopback, impl_->options.port)
                       ? impl_->options.port
                       : -1;
  if (port < 0)
    throw std::runtime_error("live view: cannot listen on " + std::string(kLoopback) + ":" +
                             std::to_string(impl_->options.port) + " (in use?)");
  impl_->port = port;
  impl_->thread = std::thread([&server] { server.listen_after_bind(); });
  // httplib's stop() is a no-op until the loop runs: wait for it, so stop() always ends it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!server.is_running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  spdlog::info("live view on {}", url());
}

void LiveView::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  impl_->server.stop();
  impl_->thread.join();
}

int LiveView::port() const { return impl_->port; }

std::string LiveView::url() const {
  return "http://" + std::string(kLoopback) + ":" + std::to_string(impl_->port) + "/";
}

std::uint64_t LiveView::version() const { return impl_->version.load(); }

}  // namespace report
