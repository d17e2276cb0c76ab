#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "foliate/core/errors.hpp"
#include "foliate/core/sha256.hpp"
#include "test_support.hpp"

using namespace foliate;

TEST_CASE("SHA-256 gives the FIPS 180-4 example digests", "[core]") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // 56 bytes: the padding needs a second block.
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("a file's SHA-256 is that of its bytes, across read blocks, and a missing file is unreadable", "[core]") {
  const std::filesystem::path dir = test::scratch_dir("sha256");
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes += char(i * 7 + i / 256);  // over three 64 KiB blocks
  std::ofstream(dir / "data.bin", std::ios::binary) << bytes;
  CHECK(file_sha256(dir / "data.bin") == sha256_hex(bytes));
  CHECK_THROWS_AS(file_sha256(dir / "missing.bin"), InputUnreadable);
}
