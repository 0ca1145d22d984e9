// Shared by the fuzz targets: what a parser may do with arbitrary bytes is return or throw
// dspbench::Error (a message for the user). Anything else (a crash, a sanitizer report, another
// exception type escaping, an allocation blow-up) is a bug libFuzzer reports.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"

#define DSPBENCH_FUZZ_TARGET(body)                                                \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {       \
    if (size > (1u << 16)) return 0; /* parsers are linear; big inputs only slow */ \
    const std::string text(reinterpret_cast<const char*>(data), size);            \
    try {                                                                         \
      body                                                                        \
    } catch (const dspbench::Error& e) {                                          \
      if (std::string(e.what()).empty()) __builtin_trap(); /* every error says what */ \
    }                                                                             \
    return 0;                                                                     \
  }
