// JSON as the tools write it (reports, lights documents). Text that comes from files and the
// command line (file names, header lines) may be any bytes, while JSON is UTF-8: an invalid
// sequence becomes U+FFFD in the output rather than an exception, so bad names cannot fail a run.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace probe {

// j serialised (indent < 0: one line), invalid UTF-8 in its strings replaced by U+FFFD.
std::string json_text(const nlohmann::ordered_json& j, int indent = -1);

}  // namespace probe
