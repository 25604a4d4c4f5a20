// Shared by place.cpp and gazetteer.cpp: fold_place_name() into a caller's buffer, so that
// indexing 350,000 names does not allocate a string for each.
#pragma once

#include <string>
#include <string_view>

namespace probe {

void fold_place_name_into(std::string_view text, std::string* out);

}  // namespace probe
