#pragma once
// SHA-256 (FIPS 180-4), for the design hash in generated banners and the manifest's per-file digests.
#include <string>

namespace amcgen::codegen {

/// The digest of `bytes` as 64 lowercase hex digits.
std::string sha256_hex(const std::string& bytes);

}  // namespace amcgen::codegen
