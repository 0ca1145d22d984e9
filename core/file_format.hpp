// Every file the suite writes starts with one line naming its kind, format version and a
// checksum of the rest:
//
//   # dspbench results v1 fnv1a64=0123456789abcdef         (.csv .dat .gp and other text)
//   % dspbench table v1 fnv1a64=0123456789abcdef           (.tex)
//   <!-- dspbench report v1 fnv1a64=0123456789abcdef -->   (.html .md)
//
// fnv1a64 is over every byte after that line's '\n'. CSV readers of the suite skip the line;
// gnuplot, LaTeX, Markdown and browsers treat it as a comment. Reading a sealed file checks it:
// a missing header, truncation, a changed byte, an unknown kind, another kind than expected or a
// newer version than this build reads is an Error naming the file. Files a user writes (score
// CSVs, error lists, grids, profiles, the paper's reported numbers) are read with read_input,
// which accepts them without the line (and checks it when it is there).
#pragma once

#include <string>

namespace dspbench::file_format {

// The kinds this build writes, and the newest version of each it reads.
//   cell        results/cells/<key>.csv            one result row (the sweep's cache)
//   filter_log  results/cells/<key>.filter.csv     stage-2 filter metrics of a DSP cell
//   results     results.csv, `train --out` files   result rows
//   artefact    results/artefacts/*.csv (and .data.csv)
//   table       tables and report tables (.csv, .tex)
//   report      report figures' data, gnuplot scripts, claims.md, report.html
//   dataset     `dspbench expert --save` demonstrations, read by `train --dataset`
int current_version(const std::string& kind);  // 0 for an unknown kind

// `body` with the header line for `kind` (current version) in front; the comment style
// follows the extension of `path`.
std::string seal(const std::string& kind, const std::string& body, const std::string& path);
// seal + write_file_atomically.
void write_sealed(const std::string& path, const std::string& kind, const std::string& body);

struct Header {
  std::string kind;
  int version = 0;
  std::string digest;
  size_t body_offset = 0;  // first byte after the header line
};
// True when `text` starts with a dspbench header line (well formed or not).
bool looks_sealed(const std::string& text);

// The body of sealed `text` read from `path` (used in messages); checks everything listed at the
// top. `kind` empty accepts any known kind. `version` (optional) receives the file's version.
std::string unseal(const std::string& text, const std::string& path, const std::string& kind,
                   int* version = nullptr);
// read_file + unseal; an empty file is an error too.
std::string read_sealed(const std::string& path, const std::string& kind, int* version = nullptr);
// A file a user may have written: sealed (then checked, and the body returned) or not (then the
// whole text). `header_lines` receives 1 or 0, for line numbers in messages. Empty → Error.
std::string read_input(const std::string& path, int* header_lines = nullptr);
std::string unseal_input(const std::string& text, const std::string& path, int* header_lines = nullptr);

}  // namespace dspbench::file_format
