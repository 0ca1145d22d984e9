// fast-cpp-csv-parser (libfccp), included through this header only.
//
// Its error type stores the file name with strncpy(buf, name, 255) into a 256-byte buffer and
// terminates it by hand, on purpose; GCC's -Wstringop-truncation still reports that line once
// it is inlined into a reader of ours. GCC decides by the pragma state at the line it points to,
// so including the parser here, under the pragma, silences that line and no line of our code.
#pragma once

#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning (and would warn about the pragma)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#endif
#include <libfccp/csv.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
