#pragma once
// The page template, generated at build time by web/build.mjs (report_page.cpp in the
// build folder), and the page assembly shared by the report writer and the live view.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace report::detail {

/// The page up to and after the embedded data (three.js and the viewer inlined).
extern const std::string_view kReportPageHead;
extern const std::string_view kReportPageTail;

/// The page around `payload` (reportPayload's shape), escaped for a <script> element.
std::string renderPage(const nlohmann::json& payload);

}  // namespace report::detail
