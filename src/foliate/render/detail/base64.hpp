#pragma once
// Base64 (RFC 4648, with padding) of raw bytes. Internal to foliate::render.
#include <cstddef>
#include <string>

namespace foliate::detail {

std::string base64_encode(const void* data, std::size_t size);

}  // namespace foliate::detail
