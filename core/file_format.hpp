// Every file the suite writes says what it is: its kind, format version and a checksum (FNV-1a
// 64) of its content, checked whenever the suite reads it back.
//
// CSV files (.csv) stay plain CSV (RFC 4180, the header on line 1, so csv.DictReader, pandas,
// R and DuckDB read them as they are); that record is in a sidecar beside them:
//
//   results.csv.meta.json   {"bytes": 1234, "fnv1a64": "0123456789abcdef", "format": "dspbench",
//                            "kind": "results", "version": 1}
//
// fnv1a64 is over every byte of the CSV. Every other format has a comment syntax, and keeps the
// record as its first line; fnv1a64 is then over every byte after that line's '\n':
//
//   # dspbench report v1 fnv1a64=0123456789abcdef          (.dat .gp .dataset and other text)
//   % dspbench table v1 fnv1a64=0123456789abcdef           (.tex)
//   <!-- dspbench report v1 fnv1a64=0123456789abcdef -->   (.html .md)
//
// CSV files written before the sidecar (with the '#' line on top) still read. Reading checks
// everything: a missing header line or sidecar, truncation, a changed byte, an unknown kind,
// another kind than expected or a newer version than this build reads is an Error naming the
// file. Files a user writes (score CSVs, error lists, grids, profiles, the paper's reported
// numbers) are read with read_input, which accepts them bare (and checks a header line or
// sidecar when there is one).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace dspbench::file_format {

// The kinds this build writes, and the newest version of each it reads.
//   cell        results/cells/<key>.csv            one result row (the sweep's cache)
//   filter_log  results/cells/<key>.filter.csv     stage-2 filter metrics of a DSP cell
//   filter_diagnosis  results/cells/<key>.diagnosis.csv  the filter per sample, window by window (dsp/filter_diagnosis.hpp)
//   results     results.csv, `train --out` files   result rows
//   artefact    results/artefacts/*.csv (and .data.csv)
//   table       tables and report tables (.csv, .tex)
//   report      report figures' data, gnuplot scripts, claims.md, report.html
//   dataset     `dspbench expert --save` demonstrations, read by `train --dataset`
//   experiment  results/experiment.toml: the experiment `dspbench run` ran (benchmark/experiment.hpp)
int current_version(const std::string& kind);  // 0 for an unknown kind

// `body` with the header line for `kind` (current version) in front; the comment style
// follows the extension of `path`. For a .csv this is the older, sealed-in-line form, which
// the readers still accept; write_sealed writes CSVs plain with a sidecar instead.
std::string seal(const std::string& kind, const std::string& body, const std::string& path);
// Writes `body` as a `kind` file: a .csv plain plus its sidecar, anything else seal()ed. Each
// file is written atomically; the sidecar goes first, so a CSV that exists has had its sidecar
// written (an interrupted rewrite leaves a pair whose checksums disagree, which reading reports).
void write_sealed(const std::string& path, const std::string& kind, const std::string& body);

// Appends to `files` what write_sealed writes, in its order, as (path, text): the sidecar then the
// plain CSV, or the one seal()ed file. For writers that write several files as one unit
// (write_files_atomically) or render everything before writing anything.
void add_sealed_files(std::vector<std::pair<std::string, std::string>>& files, const std::string& path,
                      const std::string& kind, const std::string& body);
// True for the files whose record is a sidecar (.csv).
bool uses_sidecar(const std::string& path);
// `path` + ".meta.json".
std::string sidecar_path(const std::string& path);
// The sidecar's JSON text for `body` written as a `kind` file (current version).
std::string sidecar_text(const std::string& kind, const std::string& body);

struct Header {
  std::string kind;
  int version = 0;
  std::string digest;
  size_t body_offset = 0;  // first byte after the header line
};
// True when `text` starts with a dspbench header line (well formed or not).
bool looks_sealed(const std::string& text);

// The body of `text` read from `path`; checks everything listed at the top, against the header
// line when `text` has one, else against the sidecar of `path` on disk. `kind` empty accepts any
// known kind. `version` (optional) receives the file's version.
std::string unseal(const std::string& text, const std::string& path, const std::string& kind,
                   int* version = nullptr);
// read_file + unseal; an empty file is an error too.
std::string read_sealed(const std::string& path, const std::string& kind, int* version = nullptr);

struct Contents {
  std::string body;
  int version = 0;
  int header_lines = 0;  // 1 for a header line, 0 for a sidecar: add to line numbers in messages
};
// read_sealed, also telling where the body starts.
Contents read_checked(const std::string& path, const std::string& kind);
// True when `text` (read from `path`), by its header line or its sidecar, is a `kind` file of a
// newer version than this build reads: a file not to overwrite, unlike a damaged one.
bool is_newer_format(const std::string& text, const std::string& path, const std::string& kind);

// A file a user may have written: sealed or with a sidecar (then checked, and the body
// returned) or bare (then the whole text). `header_lines` receives 1 or 0, for line numbers in
// messages. Empty → Error.
std::string read_input(const std::string& path, int* header_lines = nullptr);
std::string unseal_input(const std::string& text, const std::string& path, int* header_lines = nullptr);

}  // namespace dspbench::file_format
