// libFuzzer target of one mesh reader: FOLIATE_FUZZ_FORMAT ("off", "obj", "ply" or "stl") picks it, and
// CMakeLists.txt here builds one target per format. The bytes go straight to the format's reader (the part
// of read_mesh that parses), which must throw a foliate error or return a mesh that keeps the promises of
// reader_promises.hpp. Any other exception escapes, terminates the process, and libFuzzer keeps the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "foliate/core/errors.hpp"
#include "foliate/input/detail/formats.hpp"
#include "reader_promises.hpp"

namespace {

constexpr std::string_view format = FOLIATE_FUZZ_FORMAT;

foliate::SurfaceMesh read(std::string_view bytes, foliate::TextureCoords& uv) {
  const std::filesystem::path path = std::string("fuzz.") + std::string(format);
  if (format == "off") return foliate::detail::read_off(path, bytes);
  if (format == "obj") return foliate::detail::read_obj(path, bytes, &uv);
  if (format == "ply") return foliate::detail::read_ply(path, bytes);
  return foliate::detail::read_stl(path, bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  foliate::TextureCoords uv;
  foliate::SurfaceMesh mesh;
  try {
    mesh = read(bytes, uv);
  } catch (const foliate::Error&) {
    return 0;  // a typed rejection is what a bad file should get
  }
  const std::string broken = foliate::fuzz::broken_promise(mesh, &uv);
  if (!broken.empty()) {
    std::fprintf(stderr, "fuzz_%s: broken promise: %s\n", std::string(format).c_str(), broken.c_str());
    std::abort();
  }
  return 0;
}
