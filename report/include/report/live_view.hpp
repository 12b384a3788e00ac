#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "report/report.hpp"

namespace report {

/// Serves the report page on the loopback interface while a mission runs: `GET /` is the
/// page, `GET /data.json` the latest data, which the page polls every second and redraws
/// when its `version` changes. Only 127.0.0.1 is bound, so nothing beyond this machine can
/// reach it. A few worker threads, short timeouts; stop() (or the destructor) ends it.
class LiveView {
 public:
  struct Options {
    int port = 8765;               ///< TCP port on 127.0.0.1; 0: any free port
    ReportOptions report;          ///< display thinning, as for report.html
  };

  explicit LiveView(Options options);
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;
  ~LiveView();

  /// Binds and starts serving in the background. Throws std::runtime_error naming the port
  /// when it cannot be bound (in use, or not permitted).
  void start();
  /// Publishes new data; open pages pick it up within a second.
  void update(const ReportData& data);
  /// Stops serving and joins the server thread; safe to call twice.
  void stop();

  int port() const;          ///< the bound port (after start())
  std::string url() const;   ///< "http://127.0.0.1:PORT/"
  std::uint64_t version() const;  ///< updates published so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace report
